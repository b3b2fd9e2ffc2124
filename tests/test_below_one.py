"""A degree is 1 only where it is exactly 1 (issue 11, engine-126 / peer-126).

``1 − μ`` for 0 < μ < 2⁻⁵⁴ rounds to 1.0 in doubles, so ``not T`` one ulp from T's foot looked
like a full 1: a drastic product (``max(a, b) == 1``) fired where its definition gives 0, and a
mom/som/lom plateau at 1 took in a literal that is below it. ``norms.below_one`` keeps such a
value at the largest double below 1, in the engine and in the generated C.

The expectations are the exact reference's (tests/fuzz/reference, Fractions, no code shared with
the engine): whether a value is 1, whether a rule fires, and the output value, on hypothesis-drawn
degrees, hedge chains, and systems probed at their term feet and the doubles beside them.
"""

from __future__ import annotations

import math
import shutil
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import fuzzydsl  # noqa: E402
from fuzzydsl import norms  # noqa: E402
from tests.fuzz.reference import Reference, operators  # noqa: E402
from tests.fuzz.reference.numbers import Margin  # noqa: E402

EXACT_HEDGES = ("very", "extremely", "not", "any")  # rational in the reference: exact values

#: degrees that matter here: exact 0 and 1, the tiny ones whose complement rounds to 1, a 1 − tiny,
#: and anything else
degrees = st.one_of(
    st.sampled_from([0.0, 1.0, 2.0 ** -54, 2.0 ** -53, 2.0 ** -60, 5e-324, 1.0 - 2.0 ** -53]),
    st.floats(min_value=5e-324, max_value=2.0 ** -50),
    st.floats(min_value=0.0, max_value=1.0))


def _exact_chain(mu: float, chain: list[str]) -> Fraction:
    v = Fraction(mu)
    for h in chain:
        v = Fraction(1) - v if h == "not" else operators.hedge(h, v, Margin())
    return v


@settings(max_examples=400, deadline=None, derandomize=True, database=None)
@given(x=degrees)
def test_a_complement_is_one_exactly_where_the_degree_is_zero(x: float) -> None:
    c = float(norms.complement(np.array([x]))[0])
    exact = 1 - Fraction(x)
    assert (c == 1.0) == (exact == 1)
    assert abs(Fraction(c) - exact) <= Fraction(2) ** -53  # at most one ulp below 1
    assert c == float(exact) or float(exact) == 1.0  # correctly rounded where that is below 1


@settings(max_examples=400, deadline=None, derandomize=True, database=None)
@given(mu=degrees, chain=st.lists(st.sampled_from(EXACT_HEDGES), min_size=1, max_size=5))
def test_a_hedge_chain_is_one_exactly_where_its_exact_value_is(mu: float, chain: list[str]) -> None:
    got = float(norms.hedge_chain(np.array([mu]), chain)[0])
    exact = _exact_chain(mu, chain)
    # a value or complement below 2^-1000 underflows on the way (very of 5e-324 is 0): the
    # subnormal strengths are another matter (engine-153/155), not this rounding
    assume(exact == 1 or 1 - exact >= Fraction(2) ** -1000)
    assert (got == 1.0) == (exact == 1), (mu, chain, got, float(1 - exact))
    assert (got == 0.0) <= (exact < Fraction(2) ** -1000)  # zero only by underflow
    assert abs(Fraction(got) - exact) <= Fraction(2) ** -50


def _drastic_system(shape: str, params: tuple[float, ...], lo: float, hi: float,
                    defuzzifier: str) -> str:
    args = ", ".join(repr(p) for p in params)
    return f"""system s {{ and = drastic_product defuzzifier = {defuzzifier} }}
input x [{lo!r}, {hi!r}] {{ a = triangle({lo!r}, {(lo + hi) / 2!r}, {hi!r}) t = {shape}({args}) }}
output y [0, 1] default 0.25 {{ lo = ramp(0, 1) hi = triangle(0.5, 0.75, 1) }}
rules {{
    if x is a and x is not t then y is lo
    if x is t then y is hi
}}
"""


@st.composite
def drastic_cases(draw: st.DrawFn) -> tuple[str, list[float]]:
    """A drastic-product rule on ``not t`` and points at t's foot and the doubles beside it."""
    lo = draw(st.floats(-10, 0, allow_nan=False))
    hi = lo + draw(st.floats(1, 20, allow_nan=False))
    foot = draw(st.floats(lo, lo + 0.9 * (hi - lo), allow_nan=False))
    width = draw(st.floats(1e-3, hi - foot, allow_nan=False))
    shape = draw(st.sampled_from(["s_shape", "ramp", "triangle", "trapezoid"]))
    params = {"s_shape": (foot, foot + width), "ramp": (foot, foot + width),
              "triangle": (foot, foot + width / 2, foot + width),
              "trapezoid": (foot, foot + width / 3, foot + width / 2, foot + width)}[shape]
    pts = [foot]
    for _ in range(4):
        pts += [math.nextafter(pts[-1], math.inf)]
    pts += [math.nextafter(foot, -math.inf)]
    defuzzifier = draw(st.sampled_from(["centroid", "mom", "som", "lom"]))
    return _drastic_system(shape, params, lo, hi, defuzzifier), [p for p in pts if lo <= p <= hi]


@settings(max_examples=60, deadline=None, derandomize=True, database=None)
@given(case=drastic_cases())
def test_the_engine_fires_a_drastic_product_where_the_reference_does(case) -> None:
    text, pts = case
    system = fuzzydsl.loads(text)
    ref = Reference(system)
    batch = system.engine.evaluate({"x": np.array(pts)}, firing=True)
    for j, x in enumerate(pts):
        want = ref.evaluate({"x": x})
        one = system.engine.evaluate({"x": x}, firing=True)
        for firing in (one.firing, batch.firing[j]):
            assert [w > 0 for w in firing] == [w > 0 for w in want.firing], (x, text)
            assert all(abs(Fraction(float(w)) - e) <= 1e-12 for w, e in zip(firing, want.firing))
        v = want.outputs["y"]
        for got in (one["y"], batch["y"][j]):
            assert abs(got - float(v.value)) <= 1e-9, (x, got, float(v.value), text)


ENGINE_126 = """system g126 { and = drastic_product }
input x0 [-0.56, 3.14] {
    t0 = bell(1, 0.6, 1)
    t1 = s_shape(-0.437, 1)
}
output y0 [0.42, 0.42000099999999996] {
    t3 = ramp(0.42, 0.420001)
}
rules {
    if x0 is t0 and x0 is not t1 then y0 is t3
}
"""


def test_the_engine_126_case_does_not_fire() -> None:
    """The corpus case (seed 126, shrunk): x0 one ulp above s_shape's foot, where the exact
    'not t1' is 1 − 3e-33; the reference gives no strength, so the output is its middle."""
    system = fuzzydsl.loads(ENGINE_126)
    x = math.nextafter(-0.437, math.inf)
    got = system.engine.evaluate({"x0": x}, firing=True)
    assert list(got.firing) == [0.0]
    want = Reference(system).evaluate({"x0": x})
    assert want.firing == [0] and not want.outputs["y0"].fired
    assert got["y0"] == float(want.outputs["y0"].value)


@pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None,
                    reason="no C compiler (cc or gcc) on this machine")
@settings(max_examples=15, deadline=None, derandomize=True, database=None)
@given(case=drastic_cases())
def test_the_generated_c_fires_where_the_engine_does(case) -> None:
    """The C's fz_not / fz_below1 are the engine's norms.below_one: the values agree at the
    points where 1 − μ rounds to 1 (a rule that fired in one and not in the other moves the
    value by far more than the tolerance: the default 0.25 is no value the rules give)."""
    text, pts = case
    system = fuzzydsl.loads(text)
    native = system.compile("c")
    cols = {"x": np.array(pts)}
    want = system.engine.evaluate(cols)
    got = native.evaluate(cols)
    assert np.allclose(got["y"], want["y"], rtol=0, atol=1e-9), text


SELDOM_BESIDE_A_PEAK = """system h { }
input x0 [-0.56, 3.14] { t0 t1 t2 t3 = partition(triangle) }
output y0 [-20, 20] default -10 { t0 = constant(-13.9) }
rules { if x0 is not seldom t1 then y0 is t0 }
"""


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="issue 11 (open): the engine's triangle degree one ulp "
                   "beside its peak is 1.0, the correctly rounded degree 1 - 2^-53; a square-root "
                   "hedge near 1 (seldom's upper branch, 1 - sqrt((1 - mu)/2)) turns that ulp "
                   "into 7.45e-9. Needs the degree near 1 as 1 - (b - x)/(b - a), in every backend")
def test_seldom_beside_a_peak_fires_as_the_reference_says() -> None:
    """Found by test_differential's hypothesis test once it was strict: x0 one ulp below t1's
    peak 0.67333…, where the reference (degree rounded once, then exact) gives 2^-27."""
    system = fuzzydsl.loads(SELDOM_BESIDE_A_PEAK)
    peak = system.inputs[0].terms[1].params[1]
    for x in (math.nextafter(peak, -math.inf), math.nextafter(peak, math.inf)):
        want = Reference(system).evaluate({"x0": x}).firing[0]
        got = system.engine.evaluate({"x0": x}, firing=True).firing[0]
        assert abs(Fraction(float(got)) - want) <= 1e-9, (x, float(got), float(want))
