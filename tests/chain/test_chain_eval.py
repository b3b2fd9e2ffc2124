"""A chain evaluates as its systems composed by hand: random chains of random systems
(``random_chains.py``), each member loaded from its own text and evaluated with its own engine,
the values handed over here (clamped where the next input clamps, as docs/language.md says),
against ``fuzzydsl.chain.evaluate`` on the chain file (sections, imports, statements in random
order). Fails if the chain loader wires a port to the wrong variable, evaluates members out of
order, drops or adds a clamp, or mixes up the chain's inputs or outputs."""

from __future__ import annotations

import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl import chain
from fuzzydsl.errors import FuzzyError

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
from tests.chain.random_chains import RandomChain, random_chain  # noqa: E402

SEEDS = range(40)


def _loads_ok(text: str) -> bool:
    try:
        fuzzydsl.loads(text)
    except FuzzyError:
        return False
    return True


def _clamps(system: Any, var: Any) -> bool:
    return (var.out_of_range or system.settings.out_of_range or "clamp") == "clamp"


def _composed(rc: RandomChain, systems: dict[str, Any], pts: dict[str, Any]) -> dict[str, Any]:
    values: dict[str, dict[str, Any]] = {}
    for name, _ in rc.members:  # generated in a valid order: every feed comes from before
        system = systems[name]
        given = {}
        for v in system.inputs:
            feed = rc.feeds[(name, v.name)]
            if feed[0] == "input":
                given[v.name] = pts[feed[1]]
            else:
                x = values[feed[1]][feed[2]]
                given[v.name] = np.clip(x, v.low, v.high) if _clamps(system, v) else x
        res = system.evaluate(given)
        values[name] = {o.name: res[o.name] for o in system.outputs}
    return {out: values[m][o] for out, m, o in rc.outputs}


def _points(rc: RandomChain, systems: dict[str, Any], seed: int, n: int) -> dict[str, Any]:
    rng = np.random.default_rng(seed)
    pts = {}
    for u in rc.inputs:
        member, var = next(k for k, f in rc.feeds.items() if f == ("input", u))
        v = systems[member].variables[var]
        xs = rng.uniform(v.low, v.high, n)
        xs[:2] = (v.low, v.high)
        pts[u] = xs
    return pts


def _both(rc: RandomChain, systems: dict[str, Any], ch: Any, pts: dict[str, Any]
          ) -> tuple[Any, Any] | None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            want = _composed(rc, systems, pts)
        except FuzzyError:  # a value the next input refuses (out_of_range = error)
            with pytest.raises(FuzzyError):
                chain.evaluate(ch, pts)
            return None
        return want, chain.evaluate(ch, pts)


@pytest.mark.parametrize("seed", SEEDS)
def test_chain_is_its_systems_composed(seed: int, tmp_path: Any) -> None:
    rc = random_chain(seed, load_ok=_loads_ok)
    ch = chain.load(rc.write(tmp_path))
    systems = {name: fuzzydsl.loads(text) for name, text in rc.members}
    assert set(ch.input_names) == set(rc.inputs)
    assert sorted(ch.output_names) == sorted(o for o, _, _ in rc.outputs)
    pts = _points(rc, systems, seed, 48)
    got = _both(rc, systems, ch, pts)
    if got is not None:
        want, have = got
        for name in want:
            np.testing.assert_array_equal(np.asarray(have[name]), np.asarray(want[name]))
    one = {u: float(x[5]) for u, x in pts.items()}  # one point: floats in, floats out
    got = _both(rc, systems, ch, one)
    if got is not None:
        want, have = got
        for name in want:
            assert isinstance(have[name], float)
            assert have[name] == float(want[name])
