"""Block-wise evaluation changes nothing: the engine cuts a batch into blocks of points (and the
sampled path cuts those into smaller blocks with reused scratch buffers); the values must be the
ones of a single unblocked pass and of one call per point, for every defuzzifier."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.engine import core as engine_core
from fuzzydsl.engine import outputs as engine_module  # the block sizes
from fuzzydsl.engine import Engine

ROOT = Path(__file__).resolve().parents[1]
SYSTEMS = sorted((ROOT / "tests" / "systems").glob("*.fz"))
SAMPLED = ("centroid", "bisector", "mom", "som", "lom")
N = 10_000
TOL = 1e-12


def _variant(path: Path, defuzzifier: str | None) -> fuzzydsl.System:
    """The system as written (None), or with every Mamdani output on ``defuzzifier``."""
    system = fuzzydsl.load(path)
    if defuzzifier is None:
        return system
    outputs = tuple(o if o.is_sugeno
                    else o.model_copy(update={"defuzzifier": defuzzifier}) for o in system.outputs)
    return system.model_copy(update={"outputs": outputs})


def _points(system: fuzzydsl.System) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(11)
    # a little beyond the ranges too (clamping), except where out-of-range input is an error
    pts = {}
    for v in system.inputs:
        clamp = (v.out_of_range or system.settings.out_of_range) == "clamp"
        pad = 0.05 * (v.high - v.low) if clamp else 0.0
        pts[v.name] = rng.uniform(v.low - pad, v.high + pad, N)
    return pts


def _singles() -> list[int]:
    # every block edge of the default sizes nearby, plus a spread of the rest
    edges = [k * b + d for b in (engine_module.CHUNK, 1024, 1297, 650, 50) for k in range(1, 5)
             for d in (-1, 0)]
    return sorted({i for i in edges + list(range(0, N, 97)) if 0 <= i < N})


@pytest.mark.parametrize("defuzzifier", [None, *SAMPLED])
@pytest.mark.parametrize("path", SYSTEMS, ids=[p.stem for p in SYSTEMS])
def test_blocks_equal_one_pass_and_one_point_at_a_time(path: Path, defuzzifier: str | None,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    system = _variant(path, defuzzifier)
    if defuzzifier is not None and all(o.is_sugeno for o in system.outputs):
        pytest.skip("Takagi-Sugeno outputs only")
    resolution = None if defuzzifier is None else 101
    pts = _points(system)
    blocked = Engine(system, resolution=resolution).evaluate(pts, firing=True)
    with monkeypatch.context() as m:  # one block for everything
        m.setattr(engine_module, "CHUNK", 10 * N)
        m.setattr(engine_core, "CHUNK", 10 * N)
        m.setattr(engine_module, "SAMPLED_BLOCK", 10**12)
        whole = Engine(system, resolution=resolution)
        assert all(p.sugeno or p.exact or p.block >= N for p in whole.outputs)
        one_pass = whole.evaluate(pts, firing=True)
    single = Engine(system, resolution=resolution)
    for name in blocked:
        assert np.all(np.abs(blocked[name] - one_pass[name]) <= TOL * (1 + np.abs(one_pass[name])))
        assert np.array_equal(blocked.fallback[name], one_pass.fallback[name])
    assert np.array_equal(blocked.firing, one_pass.firing)
    for i in _singles():
        res = single.evaluate({k: float(x[i]) for k, x in pts.items()}, firing=True)
        for name, value in res.items():
            assert abs(value - blocked[name][i]) <= TOL * (1 + abs(value)), (name, i)
            assert res.fallback[name] == blocked.fallback[name][i]
        assert np.array_equal(res.firing, blocked.firing[i])


def test_one_point_of_python_numbers_reads_like_arrays() -> None:
    # plain floats/ints take a shortcut past the array machinery: same values, same errors
    system = fuzzydsl.load(ROOT / "rules" / "avoidance.fz")
    engine = Engine(system, resolution=101)
    rng = np.random.default_rng(5)
    for _ in range(20):
        pt = {v.name: float(rng.uniform(v.low - 1, v.high + 1)) for v in system.inputs}
        fast = engine.evaluate(pt, firing=True)
        slow = engine.evaluate({k: np.array(x) for k, x in pt.items()}, firing=True)
        assert dict(fast) == dict(slow) and fast.fallback == slow.fallback
        assert np.array_equal(fast.firing, slow.firing)
    strict = fuzzydsl.loads("""
    system s { out_of_range = error }
    input a [0, 1] { hi = ramp(0, 1) }
    output y [0, 1] { T = triangle(0, 0.5, 1) }
    rules { if a is hi then y is T }
    """)
    for bad in (float("nan"), 1.5, -2):
        with pytest.raises(fuzzydsl.FuzzyValueError) as fast_err:
            strict.evaluate({"a": bad})
        with pytest.raises(fuzzydsl.FuzzyValueError) as slow_err:
            strict.evaluate({"a": np.array(bad)})
        assert str(fast_err.value) == str(slow_err.value)
    assert strict.evaluate({"a": 1}) == strict.evaluate({"a": np.array(1.0)})


def _zigzag(a: float, b: float, k: int, rng: np.random.Generator) -> str:
    xs = np.linspace(a, b, k)
    ys = np.concatenate([[0.0], rng.uniform(0.1, 1, k - 2).round(3), [0.0]])
    return "points(" + ", ".join(f"{x:.4f}, {y}" for x, y in zip(xs, ys)) + ")"


@pytest.mark.parametrize("imp,agg", [("min", "max"), ("min", "sum"), ("prod", "max"),
                                     ("prod", "sum")])
def test_exact_nothing_fired_falls_back_at_every_batch_size(imp: str, agg: str) -> None:
    # Many-vertex terms (like fuzzylite's Discrete): the exact area where nothing fires is
    # F(0) − F(0) from differently rounded products; it must still be the fallback, whatever the
    # batch size (it used to come out ~1e-17 > 0 for some sizes, and a centroid from noise).
    rng = np.random.default_rng(0)
    system = fuzzydsl.loads(f"""
    system d {{ implication = {imp}  aggregation = {agg} }}
    input a [0, 1] {{ left = triangle(0, 0.333, 0.666)  right = triangle(0.333, 0.666, 1) }}
    output y [0, 1] default 0.25 {{ L = {_zigzag(0, 0.666, 60, rng)}  R = {_zigzag(0.333, 1, 60, rng)} }}
    rules {{ if a is left then y is R  if a is right then y is L }}
    """)
    engine = Engine(system)
    assert engine.evaluate({"a": 0.0}) == {"y": 0.25}
    for n in range(1, 40):
        res = engine.evaluate({"a": np.zeros(n)}, firing=True)
        assert res.fallback["y"].all() and np.all(res["y"] == 0.25), n
