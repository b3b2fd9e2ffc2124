"""The linter's partial evaluation (fuzzydsl.lint.evaluate) agrees with the reference engine."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fuzzydsl.type2.fou import is_type2

from fuzzydsl import load, loads
from fuzzydsl.lint.evaluate import firing

RULES = Path(__file__).resolve().parents[2] / "rules"

HEDGED = """
system hedged { and = prod  or = probor }
input a [0, 1] { L M H = partition(triangle) }
input b [-2, 2] { N P = partition(gaussian) }
output u [0, 1] default 0 { L H = partition(triangle) }
rules {
    if a is very L or not (b is somewhat P) then u is L weight 0.7
    if a is not extremely M and (b is seldom N or a is H) then u is H
}
"""


# interval type-2 rule bases have no type-1 engine to match (tests/type2/ checks their firing)
@pytest.mark.parametrize("system", [s for s in (load(p) for p in sorted(RULES.glob("*.fz")))
                                    if not is_type2(s)] + [loads(HEDGED)],
                         ids=lambda s: s.name)
def test_firing_matches_the_engine(system):
    rng = np.random.default_rng(1)
    pts = {v.name: rng.uniform(v.low, v.high, 500) for v in system.inputs}
    ours = np.vstack([np.broadcast_to(firing(system, r, pts), (500,)) for r in system.rules]).T
    theirs = np.asarray(system.engine.firing(pts))
    np.testing.assert_allclose(ours, theirs, atol=1e-12)
