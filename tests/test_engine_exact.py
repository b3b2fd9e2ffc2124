"""The exact centroid: hand-computed areas and moments, and agreement with very fine sampling."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.engine import Engine

ROOT = Path(__file__).resolve().parents[1]

# One input a in [0, 1] whose two terms give firing strengths 1 − a and a directly.
TWO_RULES = """
system two {{ implication = {imp}  aggregation = {agg} }}
input a [0, 1] {{ low = ramp(1, 0)  high = ramp(0, 1) }}
output y [0, 10] {{ A = trapezoid(0, 2, 4, 6)  B = trapezoid(4, 6, 8, 10) }}
rules {{
    if a is low then y is A
    if a is high then y is B
}}
"""


def two(imp: str, agg: str) -> fuzzydsl.System:
    return fuzzydsl.loads(TWO_RULES.format(imp=imp, agg=agg))


def test_single_triangle_centroid_is_the_mean_of_its_vertices() -> None:
    # A triangle's centroid is (a + b + c) / 3. With prod implication any firing level only
    # scales it, so the centroid stays put; with min at level 1 nothing is clipped.
    text = """
    system t {{ implication = {imp} }}
    input a [0, 1] {{ high = ramp(0, 1) }}
    output y [0, 10] {{ T = triangle(1, 2, 6) }}
    rules {{ if a is high then y is T }}
    """
    prod = fuzzydsl.loads(text.format(imp="prod"))
    assert prod.evaluate({"a": 0.3})["y"] == pytest.approx((1 + 2 + 6) / 3, abs=1e-12)
    mini = fuzzydsl.loads(text.format(imp="min"))
    assert mini.evaluate({"a": 1.0})["y"] == pytest.approx(3.0, abs=1e-12)


def test_two_clipped_trapezoids_max_min_by_hand() -> None:
    # a = 0.25: A clipped at 0.75, B clipped at 0.25; μ = max of the two:
    #   [0, 1.5]    rises 0 → 0.75        area 0.5625  moment 0.5625 (centroid 1)
    #   [1.5, 4.5]  flat 0.75             area 2.25    moment 6.75
    #   [4.5, 5.5]  A falls 0.75 → 0.25   area 0.5     moment 1/6·(0.75·14.5 + 0.25·15.5)
    #               (A's side (6 − x)/2 meets B's plateau 0.25 at x = 5.5)  = 2.458333…
    #   [5.5, 9.5]  flat 0.25 (B)         area 1.0     moment 7.5
    #   [9.5, 10]   falls 0.25 → 0        area 0.0625  moment 0.0625·(9.5 + 0.5/3)
    # area = 35/8, moment = 143/8 → centroid 143/35.
    y = two("min", "max").evaluate({"a": 0.25})["y"]
    assert y == pytest.approx(143 / 35, abs=1e-12)


def test_two_scaled_trapezoids_max_prod_by_hand() -> None:
    # a = 0.25: μ = max(0.75·A, 0.25·B). The falling side 0.375·(6 − x) of 0.75·A meets the
    # rising side 0.125·(x − 4) of 0.25·B at x = 5.5 (height 0.1875):
    #   [0, 2] area 0.75, moment 1;  [2, 4] area 1.5, moment 4.5;
    #   [4, 5.5] 0.75 → 0.1875: area 0.703125, moment 1.5/6·(0.75·13.5 + 0.1875·15) = 3.234375
    #   [5.5, 6] 0.1875 → 0.25: area 0.109375, moment 0.5/6·(0.1875·17 + 0.25·17.5) = 0.630208…
    #   [6, 8] area 0.5, moment 3.5;  [8, 10] area 0.25, moment 0.25·(8 + 2/3)
    # area = 61/16, moment = 481/32 → centroid 481/122.
    y = two("prod", "max").evaluate({"a": 0.25})["y"]
    assert y == pytest.approx(481 / 122, abs=1e-12)


def test_two_clipped_trapezoids_sum_min_by_hand() -> None:
    # sum aggregation adds the clipped shapes, so area and moment add:
    #   A clipped at 0.75: trapezoid on [0, 6], top [1.5, 4.5]: area 0.75·(6 + 3)/2 = 3.375,
    #   symmetric about 3 → moment 10.125. B clipped at 0.25: [4, 10], top [4.5, 9.5]:
    #   area 0.25·(6 + 5)/2 = 1.375, symmetric about 7 → moment 9.625.
    # centroid = 19.75 / 4.75 = 79/19.
    y = two("min", "sum").evaluate({"a": 0.25})["y"]
    assert y == pytest.approx(79 / 19, abs=1e-12)


def test_two_scaled_trapezoids_sum_prod_by_hand() -> None:
    # 0.75·A + 0.25·B: area 0.75·4 + 0.25·4 = 4, moment 0.75·4·3 + 0.25·4·7 = 16 → 4.
    y = two("prod", "sum").evaluate({"a": 0.25})["y"]
    assert y == pytest.approx(4.0, abs=1e-12)


@pytest.mark.parametrize("imp,agg", [("min", "max"), ("prod", "max"), ("min", "sum"),
                                     ("prod", "sum")])
def test_exact_agrees_with_fine_midpoint_sampling_on_fuzzy_pi(imp: str, agg: str) -> None:
    # The midpoint rule on N cells errs by O(h²) for a continuous piecewise-linear μ (O(h) only
    # at jumps, which these partitions do not have): h = range/200001 gives ≪ 1e-6 of the range.
    text = (ROOT / "rules" / "fuzzy_pi.fz").read_text()
    text = text.replace("implication = min", f"implication = {imp}")
    text = text.replace("aggregation = max", f"aggregation = {agg}")
    system = fuzzydsl.loads(text)
    rng = np.random.default_rng(7)
    pts = {"e": rng.uniform(-1, 1, 15), "ed": rng.uniform(-1, 1, 15)}
    exact = Engine(system).evaluate(pts)
    fine = Engine(system, resolution=200001, grid="midpoint").evaluate(pts)
    for out in system.outputs:
        assert np.all(np.abs(exact[out.name] - fine[out.name]) <= 1e-6 * (out.high - out.low))


def test_exact_agrees_with_fine_matlab_sampling_within_its_end_bias() -> None:
    # MATLAB's discrete Σμx/Σμ on linspace weights the two end samples a full step instead of
    # half: centroid error ≈ (h/2)·(μ(lo)|lo − c| + μ(hi)|hi − c|)/area ≤ h·range/area, O(h)
    # because fuzzy_pi's shoulders reach the ends. Bound on the area: in a Ruspini partition some
    # rule always fires at ≥ 0.5, and its term clipped at 0.5 has area ≥ (range/6)·(0.5 − 0.125)
    # ≥ range/16 (a shoulder of width range/6). So |error| ≤ 16·h = 16·range/200000 = 8e-5·range.
    system = fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz")
    rng = np.random.default_rng(8)
    pts = {"e": rng.uniform(-1, 1, 20), "ed": rng.uniform(-1, 1, 20)}
    exact = system.evaluate(pts)
    fine = Engine(system, resolution=200001).evaluate(pts)
    for out in system.outputs:
        assert np.all(np.abs(exact[out.name] - fine[out.name]) <= 1e-4 * (out.high - out.low))


def test_default_resolution_is_exact_where_possible_else_101_samples() -> None:
    pi = fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz")
    assert all(o.exact for o in pi.engine.ir.outputs)
    smooth = fuzzydsl.loads("""
    system g {}
    input a [0, 1] { high = ramp(0, 1) }
    output y [0, 10] { G = gaussian(3, 1) }
    rules { if a is high then y is G }
    """)
    (out,) = smooth.engine.ir.outputs
    assert not out.exact and out.resolution == 101


def test_exact_where_impossible_is_an_error_at_the_setting() -> None:
    text = """system g {
    resolution = exact
}
input a [0, 1] { high = ramp(0, 1) }
output y [0, 10] { G = gaussian(3, 1) }
rules { if a is high then y is G }
"""
    with pytest.raises(fuzzydsl.FuzzyValueError) as err:  # refused at load time, as by `check`
        fuzzydsl.loads(text)
    assert err.value.span.line == 2  # the `resolution = exact` line
    assert "piecewise-linear" in err.value.message
    assert "'y'" in err.value.message


def test_exact_with_a_sampled_defuzzifier_is_an_error() -> None:
    with pytest.raises(fuzzydsl.FuzzyValueError, match="bisector"):  # at load time
        fuzzydsl.loads("""
    system g { defuzzifier = bisector  resolution = exact }
    input a [0, 1] { high = ramp(0, 1) }
    output y [0, 10] { T = triangle(1, 2, 6) }
    rules { if a is high then y is T }
    """)


def _random_term(rng: np.random.Generator) -> str:
    xs = np.sort(rng.uniform(-2, 12, 4)).round(3)  # may stick out of the universe [0, 10]
    kind = rng.integers(4)
    if kind == 0:
        return f"triangle({xs[0]}, {xs[1]}, {xs[2]})"
    if kind == 1:
        return f"trapezoid({xs[0]}, {xs[1]}, {xs[2]}, {xs[3]})"
    if kind == 2:
        return f"ramp({xs[1]}, {xs[0]})"
    ys = rng.uniform(0, 1, 4).round(3)
    return "points(" + ", ".join(f"{x}, {y}" for x, y in zip(xs, ys)) + ")"


@pytest.mark.parametrize("seed", range(8))
def test_exact_agrees_with_fine_sampling_on_random_piecewise_linear_systems(seed: int) -> None:
    # Random overlapping terms (up to 5 deep, unordered, non-normal 'points' shapes), all four
    # exact combinations. Continuous shapes: the midpoint rule errs by O(h²) ≈ 1e-8 here.
    rng = np.random.default_rng(seed)
    imp, agg = ("min", "prod")[seed % 2], ("max", "sum")[(seed // 2) % 2]
    for _attempt in range(50):  # redraw what the loader's checks reject (terms outside [0, 10])
        n = int(rng.integers(2, 6))
        terms = "  ".join(f"T{k} = {_random_term(rng)}" for k in range(n))
        rules = "\n".join(f"if a is A{k // 3} and b is B{k % 3} then y is T{int(rng.integers(n))}"
                          for k in range(9))
        try:
            system = fuzzydsl.loads(f"""
            system r {{ implication = {imp}  aggregation = {agg} }}
            input a [0, 1] {{ A0 A1 A2 = partition(triangle) }}
            input b [0, 1] {{ B0 B1 B2 = partition(triangle) }}
            output y [0, 10] {{ {terms} }}
            rules {{
            {rules}
            }}""")
            break
        except fuzzydsl.FuzzyError:
            continue
    pts = {"a": rng.uniform(0, 1, 10), "b": rng.uniform(0, 1, 10)}
    exact = Engine(system).evaluate(pts, firing=True)
    fine = Engine(system, resolution=100001, grid="midpoint").evaluate(pts, firing=True)
    assert np.array_equal(exact.fallback["y"], fine.fallback["y"])
    assert np.all(np.abs(exact["y"] - fine["y"]) <= 1e-6 * 10)
