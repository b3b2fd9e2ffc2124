"""engine/exact_firing.py against the exact reference evaluator (tests/fuzz/reference, which
shares no code with the engine): on generated systems, at random points and at points on and one
ulp beside every term parameter, each rule's rational strength equals the reference's exactly
where its literals' shapes and hedges are rational (piecewise linear, the quadratic
splines; very, extremely, not), and is no further from it than the
engine's own double elsewhere.
Then the near-tie it exists for (issue 11, engine-35): mom decided on the exact strengths."""

from __future__ import annotations

import sys
from fractions import Fraction
from pathlib import Path
from typing import Any

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import fuzzydsl  # noqa: E402
from fuzzydsl.defuzz.ties import AGGREGATIONS, TNORMS  # noqa: E402
from fuzzydsl.engine.exact_firing import RATIONAL_HEDGES, ROUNDED, ExactStrengths  # noqa: E402
from fuzzydsl.ir import IR, OP_LOAD  # noqa: E402
from tests.fuzz.generate import seeded  # noqa: E402
from tests.fuzz.points import points  # noqa: E402
from tests.fuzz.reference import OutOfRange, Reference  # noqa: E402
from tests.fuzz.spec import render  # noqa: E402



def _rational(ir: IR, r: int) -> bool:
    """Whether every literal of rule r has a rational definition (shape and hedges)."""
    for op, i, t, ch in ir.rule_program(r).tolist():
        if op == OP_LOAD and (ir.inputs[i].shape(t) not in ROUNDED
                              or any(h not in RATIONAL_HEDGES for h in ir.chain(ch))):
            return False
    return True


def _clamped(system: Any, p: dict[str, float]) -> list[float]:
    return [min(max(p[v.name], float(v.low)), float(v.high)) for v in system.inputs]


@pytest.mark.parametrize("block", range(4))
def test_exact_strengths_equal_the_reference_on_generated_systems(block: int) -> None:
    checked = exact_rules = 0
    for seed in range(block * 40, block * 40 + 40):
        try:
            system = fuzzydsl.loads(render(seeded(seed)))
        except fuzzydsl.FuzzyError:
            continue  # a spec the language refuses (the text fuzzer's business)
        ir = system.engine.ir
        strengths = ExactStrengths(ir)
        ref = Reference(system)
        rational = [_rational(ir, r) for r in range(ir.n_rules)]
        for p in points(system, seed):
            try:
                want = ref.evaluate(p).firing
            except OutOfRange:
                continue
            got = strengths(_clamped(system, p))
            if got is None:
                assert ir.and_ not in TNORMS or ir.or_ not in AGGREGATIONS, seed
                break  # a norm without a rational definition here: the doubles decide
            assert len(got) == len(want) == ir.n_rules
            for r, (g, w) in enumerate(zip(got, want)):
                checked += 1
                if rational[r]:
                    exact_rules += 1
                    assert g == w, (seed, p, r, float(g), float(w))
                else:  # a square root or a smooth shape: no worse than the engine's double
                    engine = float(system.evaluate(p, firing=True).firing[r])
                    assert abs(float(g - w)) <= abs(engine - float(w)) + 2.0 ** -50, (
                        seed, p, r, float(g), float(w), engine)
    assert checked > 1000 and exact_rules > checked // 4, (checked, exact_rules)


# tests/fuzz/known/engine-35.fz as shrunk before the fix (known/ keeps only failing cases)
ENGINE_35 = """system g35 { defuzzifier = mom  aggregation = algebraic_sum }
input x0 [-2.5, 2.5] {
    t1 = triangle(-2, -0.8333333333333333, 0.8)
    t2 = triangle(-0.8333333333333333, 0.8, 2)
}
output y0 [-100, 100] {
    t0 = trapezoid(-100, -20, 50, 100)
    t1 = trapezoid(-5, -5, 50, 70)
}
rules {
    if x0 is t1 then y0 is t0
    if x0 is t2 then y0 is t1
}
"""


def test_the_engine_35_tie_is_decided_on_the_exact_strengths() -> None:
    """1 ulp above t1's peak the engine's quotient rounds t1's degree to 1.0 (the correctly
    rounded one is 1 − 2⁻⁵³); with 1.0, 1 ⊕ w₂ = 1 ties the two plateaus and mom averages both
    (15); on the exact strengths the overlap is higher by w₂·2⁻⁵³ and mom is its middle."""
    system = fuzzydsl.loads(ENGINE_35)
    point = {"x0": -0.8333333333333331}
    assert system.evaluate(point, firing=True).firing[0] == 1.0  # the double that misleads
    want = Reference(system).evaluate(point).outputs["y0"].value
    assert Fraction(system.evaluate(point)["y0"]) == want
    batch = system.evaluate({"x0": [point["x0"]] * 3 + [0.3]})["y0"]
    assert list(batch[:3]) == [float(want)] * 3
