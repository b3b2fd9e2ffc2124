"""fuzzylite's vocabulary on random systems (``vocab_generate.py``, its own profile: the default
corpus and tests/fuzz/known.json are untouched): the engine against the exact reference
(``reference/vocab.py``) and against pyfuzzylite 8.0.6 in the peers venv.

Every system is evaluated as a time series (a ``State``, so lock_previous holds values) in one
batch and point by point. Tolerances (scale = the range width 10, or |value| when larger):
- reference: 1e-9 · scale; Tsukamoto outputs 1e-6 · scale (a curve's inverse has an infinite
  slope at 1, where a degree's last bit moves the point by ~1e-8); every rule's degree 1e-9;
  "nothing fired" exactly. Points where the reference came within 1e-12 of a decision rounding
  can tip (``SequentialReference.near``) are not compared, at most 10 % of them.
- pyfuzzylite (same sampling: 100 midpoints): 1e-9 · scale; where fuzzylite gives NaN (nothing
  fired, its default switched off) our ``fallback`` is set.
"""

from __future__ import annotations

import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from fuzzydsl.engine import Engine  # noqa: E402
from fuzzydsl.interop.fll import to_fll  # noqa: E402
from fuzzydsl.parser import parse  # noqa: E402
from tests.fuzz import check_peers  # noqa: E402
from tests.fuzz.reference.vocab import SequentialReference  # noqa: E402
from tests.fuzz.vocab_generate import points, system  # noqa: E402

SEEDS = range(120)
NEAR = 1e-12
RESOLUTION = 100


def _series(engine: Engine, pts: list[dict[str, float]]) -> tuple[dict, dict]:
    """(batch evaluation, point-by-point evaluation), each with its own fresh state."""
    names = engine.input_names
    batch = engine.evaluate({n: np.array([p[n] for p in pts]) for n in names},
                            state=engine.new_state(), firing=True)
    state = engine.new_state()
    single = [engine.evaluate(dict(p), state=state, firing=True) for p in pts]
    return batch, {"values": single}


def test_engine_matches_reference() -> None:
    compared = skipped = 0
    for seed in SEEDS:
        s = parse(system(seed))
        pts = points(seed, [v.name for v in s.inputs])
        batch, single = _series(s.engine, pts)
        ref = SequentialReference(s)
        previous: dict[str, Fraction] = {}
        for k, p in enumerate(pts):
            values, degrees = ref.evaluate(p, previous)
            if ref.near < NEAR:
                skipped += 1  # a tie: carry on from the engine's values, as it decided
                previous.update({o.name: Fraction(float(batch[o.name][k])) for o in s.outputs})
                continue
            compared += 1
            for got, fire, fell in ((batch, batch.firing[k], batch.fallback),
                                    (None, single["values"][k].firing, None)):
                np.testing.assert_allclose(fire, [float(d) for d in degrees], atol=1e-9,
                                           err_msg=f"seed {seed} point {k}: rule degrees")
            for o in s.outputs:
                want = values[o.name]
                tol = (1e-6 if o.is_tsukamoto else 1e-9) * max(10.0, abs(float(want.value)))
                one = single["values"][k]
                for what, v, fb in (("batch", batch[o.name][k], batch.fallback[o.name][k]),
                                    ("point", one[o.name], one.fallback[o.name])):
                    assert abs(float(v) - float(want.value)) <= tol, \
                        f"seed {seed} point {k} {o.name} ({what}): {v!r} vs {float(want.value)!r}"
                    assert bool(fb) == (not want.fired), f"seed {seed} point {k} {o.name}: fired"
    assert skipped <= 0.1 * (compared + skipped), (skipped, compared)


@pytest.mark.skipif(check_peers.available() is not None, reason=str(check_peers.available()))
def test_engine_matches_pyfuzzylite() -> None:
    jobs, systems = [], {}
    for seed in SEEDS:
        s = parse(system(seed, peer=True))
        names = [v.name for v in s.inputs]
        pts = points(seed, names)
        try:
            fll = to_fll(s, resolution=RESOLUTION)
        except ValueError as exc:  # the exporter's refusal, with its reason
            assert "hedged consequents" in str(exc), exc
            continue
        systems[seed] = s
        jobs.append({"key": str(seed), "fll": fll, "sequence": True,
                     "points": {n: [p[n] for p in pts] for n in names}})
    assert len(jobs) >= 0.8 * len(SEEDS)
    results = check_peers.run(jobs)
    compared = total = 0
    for job in jobs:
        seed, r = int(job["key"]), results[job["key"]]
        assert "error" not in r, (seed, r)
        s = systems[seed]
        engine = Engine(s, resolution=RESOLUTION, grid="midpoint")
        got = engine.evaluate({n: np.array(v) for n, v in job["points"].items()},
                              state=engine.new_state())
        # up to the first point where rounding can tip a decision (a degree of 5e-17 where
        # exactly 0 is meant decides lowest(1)): the series may part there for good
        ref = SequentialReference(s)
        n = len(next(iter(job["points"].values())))
        upto = n
        for k in range(n):
            ref.evaluate({name: v[k] for name, v in job["points"].items()}, {})
            if ref.near < NEAR:
                upto = k
                break
        compared += upto
        total += n
        for o in s.outputs:
            theirs = np.array([np.nan if v is None else v for v in r["outputs"][o.name]])[:upto]
            got_o = got[o.name][:upto]
            fell_o = got.fallback[o.name][:upto]
            nothing = np.isnan(theirs)
            ours, fell = np.asarray(got_o), np.asarray(fell_o)
            tol = 1e-9 * np.maximum(10.0, np.abs(ours))
            wrong = ~nothing & ~(np.abs(ours - np.where(nothing, 0.0, theirs)) <= tol)
            assert not wrong.any(), (seed, o.name, int(np.argmax(wrong)), ours[wrong][:3],
                                     theirs[wrong][:3])
            assert not (nothing & ~fell).any(), (seed, o.name, "fuzzylite found no rule")
    assert compared >= 0.8 * total, (compared, total)
