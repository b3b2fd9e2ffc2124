"""Engine semantics: inputs, defaults, Sugeno outputs, sampled defuzzifiers, batches, the IR."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.engine import Engine, Evaluation

ROOT = Path(__file__).resolve().parents[1]

GATED = """
system gated {{ {settings} }}
input a [0, 1] {{ mid = triangle(0.4, 0.5, 0.6)  hi = ramp(0, 1) }}
output y [0, 10] default 7 {{ T = triangle(1, 2, 6) }}
output z [0, 10] {{ T = triangle(1, 2, 6) }}
rules {{ if a is mid then y is T, z is T }}
"""


def test_no_rule_fires_gives_the_default_or_the_middle_of_the_range() -> None:
    system = fuzzydsl.loads(GATED.format(settings=""))
    res = system.evaluate({"a": np.array([0.1, 0.5])}, firing=True)
    # a = 0.1: 'mid' is 0 there, so nothing fires: y takes its declared default 7; z declares
    # none and takes the middle of [0, 10] (MATLAB's choice), never NaN.
    assert res["y"][0] == 7.0 and res["z"][0] == 5.0
    assert list(res.fallback["y"]) == [True, False] and list(res.fallback["z"]) == [True, False]
    # a = 0.5: the rule fires fully, both give the triangle's centroid (1 + 2 + 6)/3 = 3.
    assert res["y"][1] == pytest.approx(3.0) and res["z"][1] == pytest.approx(3.0)


def test_scalar_inputs_give_floats_and_arrays_keep_their_shape() -> None:
    system = fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz")
    one = system.evaluate({"e": 0.3, "ed": -0.1})
    assert isinstance(one["dKp"], float)
    grid = system.evaluate({"e": np.zeros((3, 4)), "ed": np.linspace(-1, 1, 4)})
    assert grid["dKi"].shape == (3, 4)
    res = system.evaluate({"e": np.zeros(5), "ed": 0.2}, firing=True)
    assert isinstance(res, Evaluation) and res.firing.shape == (5, 49)
    assert system.evaluate({"e": 0.1, "ed": 0.2}, firing=True).firing.shape == (49,)


def test_batch_equals_one_at_a_time() -> None:
    for path in ("fuzzy_pi.fz", "avoidance.fz"):
        system = fuzzydsl.load(ROOT / "rules" / path)
        rng = np.random.default_rng(3)
        # a little outside the ranges too, to exercise clamping; more points than one block
        pts = {v.name: rng.uniform(v.low - 0.1 * (v.high - v.low), v.high + 0.1 * (v.high - v.low),
                                   2500) for v in system.inputs}
        batch = system.evaluate(pts)
        for k in range(0, 2500, 97):
            single = system.evaluate({n: float(x[k]) for n, x in pts.items()})
            for name, value in single.items():
                assert value == pytest.approx(batch[name][k], abs=1e-13)


def test_out_of_range_inputs_are_clamped_by_default() -> None:
    system = fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz")
    assert system.evaluate({"e": 1.7, "ed": -3.0}) == system.evaluate({"e": 1.0, "ed": -1.0})


def test_out_of_range_error_mode_names_the_input_and_value() -> None:
    system = fuzzydsl.loads(GATED.format(settings="out_of_range = error"))
    assert system.evaluate({"a": 1.0})["y"] == 7.0  # the range ends are inside
    with pytest.raises(fuzzydsl.FuzzyValueError, match=r"'a' = 1\.5 is outside its range"):
        system.evaluate({"a": 1.5})
    with pytest.raises(fuzzydsl.FuzzyValueError, match=r"'a' = -0\.2"):
        system.evaluate({"a": np.array([0.5, -0.2, 3.0])})
    per_input = fuzzydsl.loads("""
    system s {}
    input a [0, 1] out_of_range error { hi = ramp(0, 1) }
    input b [0, 1] { hi = ramp(0, 1) }
    output y [0, 1] { T = triangle(0, 0.5, 1) }
    rules { if a is hi and b is hi then y is T }
    """)
    per_input.evaluate({"a": 0.5, "b": 9.0})  # b clamps
    with pytest.raises(fuzzydsl.FuzzyValueError, match="'a'"):
        per_input.evaluate({"a": 9.0, "b": 0.5})


def test_nan_input_is_a_clear_error() -> None:
    system = fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz")
    with pytest.raises(fuzzydsl.FuzzyValueError, match="'ed' is NaN"):
        system.evaluate({"e": 0.0, "ed": float("nan")})


def test_missing_and_unknown_inputs_list_the_expected_ones() -> None:
    system = fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz")
    with pytest.raises(fuzzydsl.FuzzyValueError, match="missing input 'ed'.*expects e, ed"):
        system.evaluate({"e": 0.0})
    with pytest.raises(fuzzydsl.FuzzyValueError) as err:
        system.evaluate({"e": 0.0, "edd": 0.1})
    assert "unknown input 'edd'" in err.value.message and err.value.hint == "did you mean 'ed'?"
    with pytest.raises(fuzzydsl.FuzzyValueError, match="must be a real number"):
        system.evaluate({"e": "fast", "ed": 0.1})


SUGENO = """
system ts {{ }}
input a [0, 1] {{ low = ramp(1, 0)  high = ramp(0, 1) }}
input b [0, 2] {{ any = rectangle(0, 2) }}
output z [-10, 10] defuzzifier {defuzz} {{ c1 = constant(2)  l1 = linear(3, -1, 0.5) }}
rules {{
    if a is low then z is c1
    if a is high then z is l1 weight 0.5
}}
"""


def test_sugeno_weighted_average_and_weighted_sum_by_hand() -> None:
    # a = 0.25, b = 1: w1 = 1 − a = 0.75, w2 = 0.5·a = 0.125 (weight 0.5);
    # z1 = 2, z2 = 3·a − 1·b + 0.5 = 0.25 (coefficients in input order, constant last).
    # weighted average = (0.75·2 + 0.125·0.25) / 0.875 = 1.53125 / 0.875 = 1.75
    # weighted sum     =  0.75·2 + 0.125·0.25           = 1.53125
    avg = fuzzydsl.loads(SUGENO.format(defuzz="weighted_average"))
    assert avg.evaluate({"a": 0.25, "b": 1.0})["z"] == pytest.approx(1.75, abs=1e-14)
    wsum = fuzzydsl.loads(SUGENO.format(defuzz="weighted_sum"))
    assert wsum.evaluate({"a": 0.25, "b": 1.0})["z"] == pytest.approx(1.53125, abs=1e-14)


def test_sugeno_with_no_rule_firing_falls_back() -> None:
    system = fuzzydsl.loads("""
    system ts {}
    input a [0, 1] { mid = triangle(0.4, 0.5, 0.6) }
    output z [-10, 10] default 1.5 { c1 = constant(2) }
    rules { if a is mid then z is c1 }
    """)
    res = system.evaluate({"a": 0.0}, firing=True)
    assert res["z"] == 1.5 and res.fallback["z"] is True


# Sampled defuzzifiers on a 5-point universe, small enough to compute by hand.
SAMPLED = """
system s {{ defuzzifier = {defuzz}  resolution = 5 }}
input a [0, 1] {{ hi = ramp(0, 1) }}
output y [0, 4] {{ T = {term} }}
rules {{ if a is hi then y is T }}
"""


@pytest.mark.parametrize("defuzz,term,want", [
    # ramp on linspace(0, 4, 5) = 0..4: μ = 0, .25, .5, .75, 1 → Σμx/Σμ = 7.5/2.5 = 3
    ("centroid", "ramp(0, 4)", 3.0),
    # running sums 0, .25, .75, 1.5, 2.5 first reach half of 2.5 at x = 3
    ("bisector", "ramp(0, 4)", 3.0),
    # μ = 0, 1, 1, 1, 0 on a plateau: mean / smallest / largest of the maxima
    ("mom", "trapezoid(0, 1, 3, 4)", 2.0),
    ("som", "trapezoid(0, 1, 3, 4)", 1.0),
    ("lom", "trapezoid(0, 1, 3, 4)", 3.0),
    ("centroid", "trapezoid(0, 1, 3, 4)", 2.0),
])
def test_sampled_defuzzifiers_follow_matlab_on_linspace(defuzz: str, term: str, want: float) -> None:
    system = fuzzydsl.loads(SAMPLED.format(defuzz=defuzz, term=term))
    assert system.evaluate({"a": 1.0})["y"] == pytest.approx(want, abs=1e-14)


def test_midpoint_grid_is_pyfuzzylites_rule() -> None:
    # 5 cells on [0, 4]: x = 0.4, 1.2, 2.0, 2.8, 3.6; μ = x/4 → Σμx/Σμ = 6.6/2.5 = 2.64
    system = fuzzydsl.loads(SAMPLED.format(defuzz="centroid", term="ramp(0, 4)"))
    assert Engine(system, grid="midpoint").evaluate({"a": 1.0})["y"] == pytest.approx(2.64)


def test_ir_layout_of_table_one() -> None:
    ir = fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz").engine.ir
    assert ir.n_rules == 49 and ir.terms.shape == (49, 2) and ir.consequents.shape == (49, 2)
    assert np.all(ir.kind == 0)  # every cell is a conjunction
    # row-major over the table: rule 7·i + j tests e is term i and ed is term j
    assert ir.terms[7 * 2 + 5].tolist() == [2, 5]
    # cell (NS, PM) of Table 1 is Z/PS: terms 3 and 4 of dKp / dKi
    assert ir.consequents[7 * 2 + 5].tolist() == [3, 4]
    assert ir.program.shape[1] == 4 and ir.program_start[-1] == len(ir.program)
    out = ir.outputs[0]
    assert out.exact and out.fallback == 0.0 and out.piecewise_linear
    for t in range(out.n_terms):  # each polyline spans the whole universe
        x, y = out.polyline(t)
        assert x[0] == out.low and x[-1] == out.high and y.max() == 1.0
