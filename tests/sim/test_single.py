"""The one-run loop (single.py, what ``fuzzyc simulate`` runs) against the lockstep loop, and the
batched rule-base call against one point at a time."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzydsl.sim import RobotParams, make_batch_controller, make_controller, simulate_runs
from fuzzydsl.sim.rulebases import evaluate_rows, load_rule_base
from fuzzydsl.sim.single import simulate_one

sys.path.insert(0, str(Path(__file__).parent))
from test_batch import random_runs  # noqa: E402


@pytest.mark.parametrize("name", ["pi", "fuzzy_pi", "two_fuzzy_pi", "straight", "best"])
@pytest.mark.parametrize("frame", ["body", "world"])
def test_one_run_loop_follows_the_lockstep_loop(name, frame):
    # Random runs with obstacles, beam cones, IR noise, latency and wheel-radius errors. The two
    # loops run different code (Python floats and the one-run controllers against arrays and the
    # batched controllers); they must stop for the same reason at the same step and trace the same
    # path. Tolerance 1e-9 m / rad: the two differ only by rounding (math.hypot/atan2 against
    # numpy's, the table's scalar path against its array path: ~1e-16 per step).
    params = RobotParams(accel_frame=frame)
    runs = random_runs(np.random.default_rng(hash((name, frame)) % 2**32), 6, max_steps=300)
    batched = simulate_runs(make_batch_controller(name, {}, params), runs, params, record=True)
    for run, (mb, tb) in zip(runs, batched):
        ctrl = make_controller(name, {}, params)
        ctrl.reset()
        ms, ts = simulate_one(ctrl, run, params)
        assert ts is not None and tb is not None
        assert (ms.reason, ms.steps, ms.collisions) == (mb.reason, mb.steps, mb.collisions)
        for f in ("x", "y", "phi", "vx", "vy", "omega"):
            np.testing.assert_allclose(getattr(ts, f), getattr(tb, f), rtol=0, atol=1e-9, err_msg=f)
        np.testing.assert_array_equal(ts.bumper, tb.bumper)
        np.testing.assert_array_equal(ts.mode, tb.mode)
        np.testing.assert_allclose(ts.ir, tb.ir, rtol=0, atol=1e-9)
        assert ms.travelled == pytest.approx(mb.travelled, abs=1e-9)
        assert ms.min_clearance == pytest.approx(mb.min_clearance, abs=1e-9)


def test_a_scenario_runs_the_one_run_loop_unless_it_asks_for_the_batched_one(tmp_path, monkeypatch):
    import fuzzydsl.sim.runner as runner
    from fuzzydsl.sim import load_scenario, run_scenario

    calls = []

    def spy(*a, **k):
        calls.append(1)
        return simulate_one(*a, **k)

    monkeypatch.setattr(runner, "simulate_one", spy)
    text = "[target]\nx = 800.0\ny = 300.0\nphi = 20.0\n[controller]\nname = \"straight\"\n"
    p, q = tmp_path / "s.toml", tmp_path / "b.toml"
    p.write_text(text)
    q.write_text(text.replace("[controller]", "[simulation]\nloop = \"batched\"\n[controller]"))
    a = run_scenario(load_scenario(p))
    assert calls == [1]
    b = run_scenario(load_scenario(q))
    assert calls == [1]  # the batched file did not take the one-run loop
    assert a.reason == b.reason == "settled" and a.n == b.n
    assert abs(a.x[-1] - b.x[-1]) < 1e-9 and a.x[-1] != 0.0


@settings(max_examples=25, deadline=None)
@given(sizes=st.lists(st.integers(1, 300), min_size=1, max_size=4), seed=st.integers(0, 2**32 - 1),
       which=st.sampled_from(["avoidance.fz", "fuzzy_pi.fz", "angular_pi.fz"]))
def test_engine_rows_do_not_depend_on_the_batch(sizes, seed, which):
    # One engine call for a whole batch gives every row the value it has alone (batch sizes and
    # positions drawn by hypothesis), so an engine-backed run's numbers do not depend on its batch.
    rb = load_rule_base(which, "engine", None)
    rng = np.random.default_rng(seed)
    names = {"avoidance.fz": ["IR1", "IR2", "IR3", "IR8", "IR9"], "fuzzy_pi.fz": ["e", "ed"],
             "angular_pi.fz": ["e", "de", "d"]}[which]
    n = sum(sizes)
    lo, hi = (0.3, 2.6) if which == "avoidance.fz" else (-1.0, 1.0)
    X = {k: rng.uniform(0.0 if k == "d" else lo, hi, n) for k in names}
    whole = evaluate_rows(rb, X)
    s = 0
    for size in sizes:
        part = evaluate_rows(rb, {k: v[s:s + size] for k, v in X.items()})
        for k in whole:
            assert np.array_equal(part[k], whole[k][s:s + size]), k
        s += size
    i = int(rng.integers(0, n))
    alone = evaluate_rows(rb, {k: v[i:i + 1] for k, v in X.items()})
    for k in whole:
        assert alone[k][0] == whole[k][i] and math.isfinite(alone[k][0])


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 400),
       which=st.sampled_from([("fuzzy_pi.fz", 41), ("angular_pi.fz", None), ("avoidance.fz", None)]))
def test_table_fast_path_is_the_tables_evaluate(seed, n, which):
    # evaluate_rows skips the table's general input checks; it must give evaluate's floats, also
    # for inputs outside the ranges (clamped), and leave NaN to evaluate's error.
    from fuzzydsl.compile.lut import LookupTable
    from fuzzydsl.errors import FuzzyError

    rb = load_rule_base(which[0], "lut", which[1])
    assert isinstance(rb, LookupTable)
    rng = np.random.default_rng(seed)
    X = {k: rng.uniform(-2.0, 3.0, n) for k in rb.input_names}
    got = evaluate_rows(rb, X)
    want = rb.evaluate(dict(X))
    assert got.keys() == want.keys()
    for k in want:
        assert np.array_equal(got[k], np.asarray(want[k]).reshape(-1)), k
    X[rb.input_names[0]][int(rng.integers(0, n))] = np.nan
    with pytest.raises(FuzzyError):
        evaluate_rows(rb, X)
