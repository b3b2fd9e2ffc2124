"""The reference evaluator against values worked out by hand (not by any engine), and the
generator against the language it must cover.

If the reference is wrong, every differential check built on it is wrong, so it gets its own
specification: closed-form centroids, the issue's reproducers with their stated right answers,
norms at their singular points, hedges, Sugeno sums, sampled defuzzifiers on tiny grids.
"""

from __future__ import annotations

import sys
from fractions import Fraction
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from fuzzydsl.loading import loads  # noqa: E402
from tests.fuzz import check_spec  # noqa: E402
from tests.fuzz.generate import (HEDGES, MAMDANI, PARTITION_SHAPES, SHAPES, SNORMS, SUGENO,  # noqa: E402
                                 TNORMS, seeded)
from tests.fuzz.reference import OutOfRange, Reference  # noqa: E402
from tests.fuzz.reference import operators as ops  # noqa: E402
from tests.fuzz.spec import PartitionSpec, TableSpec, TermSpec, render  # noqa: E402


def ref(text: str, **point: float) -> dict:
    r = Reference(loads(text, validate=False)).evaluate(point)
    return {k: (v.value, v.fired) for k, v in r.outputs.items()}


SIMPLE = """
system s {{ {settings} }}
input x [0, 1] {{ a = triangle(0, 0, 1)  b = triangle(0, 1, 1) }}
output y [0, 10] default 5 {{ {terms} }}
rules {{ {rules} }}
"""


def test_exact_centroid_of_one_triangle_is_its_mean_vertex() -> None:
    text = SIMPLE.format(settings="", terms="t = triangle(1, 2, 6)", rules="if x is a then y is t")
    assert ref(text, x=0.0)["y"] == (Fraction(3), True)  # (1 + 2 + 6) / 3


def test_exact_centroid_of_a_clipped_trapezoid() -> None:
    # min-implication at 1/2 cuts trapezoid(0, 2, 4, 6) to trapezoid(0, 1, 5, 6) at height 1/2:
    # symmetric about 3
    text = SIMPLE.format(settings="", terms="t = trapezoid(0, 2, 4, 6)", rules="if x is a then y is t")
    assert ref(text, x=0.5)["y"] == (Fraction(3), True)
    # max of two clipped terms, x = 0.25: rectangle [0, 2] at μ_a = 3/4, [8, 10] at μ_b = 1/4:
    # area 3/2 + 1/2 = 2, moment 1·3/2 + 9·1/2 = 6 -> 3
    text = SIMPLE.format(settings="", terms="l = rectangle(0, 2)  h = rectangle(8, 10)",
                         rules="if x is a then y is l  if x is b then y is h")
    assert ref(text, x=0.25)["y"] == (Fraction(3), True)


def test_sum_aggregation_adds_the_areas() -> None:
    text = SIMPLE.format(settings="aggregation = sum implication = prod",
                         terms="l = rectangle(0, 2)  h = rectangle(0, 4)",
                         rules="if x is a then y is l  if x is a then y is h")
    # x = 0.5: both rules at 1/2; μ = 1 on [0, 2], 1/2 on (2, 4]: area 3, moment 2 + 3 = 5
    assert ref(text, x=0.5)["y"] == (Fraction(5, 3), True)


def test_issue_item_1_a_foot_fires_nothing() -> None:
    text = """
    system s { resolution = 101 }
    input x [-0.56, 3.14] { a b c = partition(triangle) }
    output y [0, 10] default 5 { low = triangle(0, 1, 2) high = triangle(8, 9, 10) }
    rules { if x is a then y is low }
    """
    assert ref(text, x=1.29)["y"] == (Fraction(5), False)


def test_issue_item_2_the_weak_centroid_is_exact() -> None:
    text = """
    system s { implication = min aggregation = sum resolution = exact }
    input x [0, 1] { on = rectangle(0, 1) }
    output y [0, 1] default 0 { t0 = ramp(-0.038, -0.028) t1 = rectangle(0.779, 1.097) }
    rules { if x is on then y is t0 weight 1e-16 }
    """
    value, fired = ref(text, x=0.5)["y"]
    assert fired and value == Fraction(1, 2)  # a flat line at 1e-16 over [0, 1]


def test_issue_item_3_norms_stay_in_the_unit_interval() -> None:
    one, tenth = Fraction(1), Fraction(1, 10)
    assert ops.s_hamacher_sum(ops.s_hamacher_sum(tenth, one), one) == 1
    text = """
    system s { and = einstein_product or = hamacher_sum resolution = 101 }
    input x [0, 1] { A = triangle(0, 0, 0.5)  B = triangle(0, 0.5, 1)  C = triangle(0.5, 1, 1)
                     Z = rectangle(0, 1) }
    output y [0, 1] default 0.5 { lo = triangle(0, 0, 0.5)  hi = triangle(0.5, 1, 1) }
    rules { if x is B then y is lo   if (x is A or x is B or x is C) and x is Z then y is hi }
    """
    value, fired = ref(text, x=0.1)["y"]
    assert fired and value != Fraction(1, 2)


@pytest.mark.parametrize("a, b", [(Fraction(k, 7), Fraction(m, 5)) for k in range(8) for m in range(6)])
def test_every_norm_maps_the_unit_square_into_the_unit_interval(a: Fraction, b: Fraction) -> None:
    for norm in list(ops.TNORMS.values()) + list(ops.SNORMS.values()):
        assert 0 <= norm(a, b) <= 1
    for name, t in ops.TNORMS.items():
        assert t(a, 1) == a, name  # 1 is the identity of a t-norm
    for name, s in ops.SNORMS.items():
        assert s(a, 0) == a, name  # 0 is the identity of an s-norm


def test_nilpotent_ties_follow_the_definition() -> None:
    a, b = Fraction(3, 10), Fraction(7, 10)  # a + b = 1 exactly: not > 1, not < 1
    assert ops.t_nilpotent_minimum(a, b) == 0
    assert ops.s_nilpotent_maximum(a, b) == 1


def test_hedges() -> None:
    q = Fraction(1, 4)
    assert [ops.hedge(h, q) for h in ("very", "somewhat", "extremely", "seldom", "any")] == [
        Fraction(1, 16), Fraction(1, 2), Fraction(1, 8), ops.hedge("somewhat", Fraction(1, 8)), 1]
    assert ops.hedge("extremely", Fraction(3, 4)) == 1 - 2 * Fraction(1, 16)


def test_hedges_apply_innermost_first_then_not() -> None:
    text = SIMPLE.format(settings="", terms="t = rectangle(0, 10)",
                         rules="if x is not very somewhat b then y is t")
    r = Reference(loads(text, validate=False)).evaluate({"x": 0.25})
    assert r.firing == [1 - Fraction(1, 4)]  # very(somewhat(1/4)) = 1/4, then not


def test_sugeno_weighted_average_and_sum() -> None:
    text = """
    system s { }
    input x [0, 2] { a = triangle(0, 0, 2)  b = triangle(0, 2, 2) }
    output y [-10, 10] default 0 { c = constant(4)  l = linear(3, -1) }
    output z [-10, 10] default 0 defuzzifier weighted_sum { c = constant(4)  l = linear(3, -1) }
    rules { if x is a then y is c, z is c   if x is b then y is l, z is l }
    """
    # x = 0.5: w = (3/4, 1/4); z_l = 3·0.5 − 1 = 1/2
    out = ref(text, x=0.5)
    assert out["y"] == (Fraction(3, 4) * 4 + Fraction(1, 4) * Fraction(1, 2), True)
    assert out["z"] == out["y"]  # the weights sum to 1 here
    out = ref(text.replace("x [0, 2]", "x [0, 2] out_of_range clamp"), x=7.0)  # clamped to 2
    assert out["y"] == (Fraction(5), True)


def test_sampled_defuzzifiers_on_a_five_point_grid() -> None:
    base = """
    system s {{ resolution = 5 defuzzifier = {d} }}
    input x [0, 1] {{ a = rectangle(0, 1) }}
    output y [0, 4] default 0 {{ t = points((0, 0.25), (1, 1), (3, 1), (4, 0)) }}
    rules {{ if x is a then y is t }}
    """
    # samples at 0..4: μ = 1/4, 1, 1, 1, 0
    want = {"centroid": Fraction(0 + 1 + 2 + 3, 1) / Fraction(13, 4),
            "bisector": Fraction(2),  # running sums 1/4, 5/4, 9/4 >= 13/8 at x = 2
            "mom": Fraction(2), "som": Fraction(1), "lom": Fraction(3)}
    for d, v in want.items():
        assert ref(base.format(d=d), x=0.5)["y"] == (v, True), d


def test_out_of_range_error_and_clamp() -> None:
    text = SIMPLE.format(settings="out_of_range = error", terms="t = rectangle(0, 10)",
                         rules="if x is a then y is t")
    with pytest.raises(OutOfRange):
        Reference(loads(text, validate=False)).evaluate({"x": 1.5})


def test_partitions_follow_the_docs() -> None:
    # triangle with shoulders on [0, 1], 3 terms: spacing 1/2
    assert check_spec.partition(None, None, 3, 0.0, 1.0) == [
        ("trapezoid", (0, 0, 0, Fraction(1, 2))),
        ("triangle", (0, Fraction(1, 2), 1)),
        ("trapezoid", (Fraction(1, 2), 1, 1, 1))]
    assert check_spec.partition("trapezoid", False, 2, 0.0, 4.0)[0] == (
        "trapezoid", (-3, -1, 1, 3))  # plateau of width s/2 = 2 around 0


def test_the_generator_covers_the_language() -> None:
    shapes, tn, sn, hedges, defuzz, parts, seen = set(), set(), set(), set(), set(), set(), set()
    for seed in range(600):
        spec = seeded(seed)
        text = render(spec)
        for v in spec.inputs + spec.outputs:
            for it in v.items:
                if isinstance(it, TermSpec):
                    shapes.add(it.shape)
                else:
                    parts.add((it.shape, it.shoulders))
            seen.update({f"{v.kind}-option-{a}" for a in ("default", "defuzzifier", "resolution",
                                                            "out_of_range") if getattr(v, a) is not None})
            if v.resolution == "exact":
                seen.add("output-exact")
        for k, val in spec.settings:
            (tn if k in ("and", "implication") else sn if k in ("or", "aggregation")
             else defuzz if k == "defuzzifier" else seen).add(check_spec._canon(val)
                                                              if k != "resolution" else f"res-{val}")
        for block in spec.blocks:
            for it in block:
                if isinstance(it, TableSpec):
                    seen.add("stack" if it.when else "table")
        hedges.update(h for h in HEDGES if f" {h} " in text)
        seen.update(w for w in (" not ", " with ", "(", "weight 0\n", "weight 1e-16") if w in text)
    assert shapes >= set(SHAPES) | {"constant", "linear"}
    assert tn >= set(TNORMS) and sn >= set(SNORMS) | {"sum"}
    assert defuzz >= set(MAMDANI) | set(SUGENO)
    assert hedges == set(HEDGES)
    assert {p[0] for p in parts} >= set(PARTITION_SHAPES) | {None}
    assert {p[1] for p in parts} == {None, True, False}
    assert {"table", "stack", "res-exact", "output-exact", "input-option-out_of_range",
            "output-option-default", "output-option-defuzzifier", "output-option-resolution",
            " not ", " with "} <= seen


def test_every_generated_system_loads_and_reads_as_written() -> None:
    for seed in range(300):
        spec = seeded(seed)
        system = loads(render(spec), validate=False)
        assert check_spec.check(spec, system) == [], seed


# --- each check can fail: planted defects are caught ---------------------------------------------

from tests.fuzz import check_engine, check_interop, check_lut  # noqa: E402
from tests.fuzz.points import points as sample_points  # noqa: E402

PLANT = """
system s { }
input x [0, 1] { lo = triangle(0, 0, 1)  hi = triangle(0, 1, 1) }
output y [0, 10] default 5 { a = triangle(0, 2, 4)  b = triangle(6, 8, 10) }
rules { if x is lo then y is a   if x is hi then y is b }
"""


def _planted():
    system = loads(PLANT, validate=False)
    return system, sample_points(system, 1)


def test_the_engine_check_sees_an_error_of_a_millionth(monkeypatch) -> None:
    system, pts = _planted()
    expected = check_engine.reference_results(Reference(system), pts)
    assert check_engine.check(system, pts, expected) == []
    real = type(system.engine).evaluate

    def off(self, inputs, **kw):
        out = real(self, inputs, **kw)
        out.outputs["y"] = out.outputs["y"] + 1e-5  # 1e-6 of the range
        return out

    monkeypatch.setattr(type(system.engine), "evaluate", off)
    assert any(f.category == "value" for f in check_engine.check(system, pts, expected))


def test_the_round_trip_check_sees_a_moved_vertex(monkeypatch) -> None:
    from fuzzydsl.interop.formats import FORMATS

    system, pts = _planted()
    fmt = FORMATS[".fcl"]
    real = fmt.load

    def moved(text, path):
        return real(text.replace("trian 6 8 10", "trian 6.5 8 10"), path)

    monkeypatch.setitem(FORMATS, ".fcl", type(fmt)(fmt.name, fmt.extension, moved, fmt.dump,
                                                  fmt.description))
    exported = fmt.dump(system).text
    assert "trian 6 8 10" in exported, exported
    fails, _ = check_interop.check(system, pts)
    assert any(f.check == "fcl" and f.category == "value" for f in fails)


def test_the_lut_check_sees_an_understated_bound(monkeypatch) -> None:
    import fuzzydsl.compile.lut as lut

    system, pts = _planted()
    real = lut.compile_lut

    def understated(*a, **kw):
        t = real(*a, **kw)
        t.max_error = t.max_error * 0.0
        return t

    monkeypatch.setattr(lut, "compile_lut", understated)
    fails, said = check_lut.check(system, pts, 3)
    assert said is None and any(f.category == "bound" for f in fails)


def test_the_spec_check_sees_a_misread_rule() -> None:
    spec = seeded(0)
    for seed in range(50):
        spec = seeded(seed)
        if spec.blocks and any(spec.blocks):
            break
    system = loads(render(spec), validate=False)
    first = system.rules[0]
    wrong = system.model_copy(update={"rules": (first.model_copy(update={"weight": 0.25}),)
                                      + system.rules[1:]})
    assert check_spec.check(spec, wrong)


def test_transcendental_values_keep_their_sign() -> None:
    from tests.fuzz.reference.numbers import cos_2pi, exp

    assert float(cos_2pi(Fraction(3, 8))) == pytest.approx(-(2 ** 0.5) / 2, rel=1e-15)
    assert float(cos_2pi(Fraction(1, 3))) == pytest.approx(-0.5, rel=1e-15)
    assert float(exp(Fraction(-1))) == pytest.approx(0.36787944117144233, rel=1e-15)
    # a raised cosine past a quarter of its width: 0.5·(1 + cos(2π·0.3837...)) < 0.5
    text = SIMPLE.format(settings="", terms="t = rectangle(0, 10)", rules="if x is c then y is t")
    text = text.replace("b = triangle(0, 1, 1)", "b = triangle(0, 1, 1)  c = cosine(0.5, 1)")
    r = Reference(loads(text, validate=False)).evaluate({"x": 0.875})
    # a degree is the exact value rounded once to a double
    assert r.firing == [Fraction(float(Fraction(1, 2) * (1 + cos_2pi(Fraction(3, 8)))))]
    assert float(r.firing[0]) == pytest.approx(0.5 * (1 - 2 ** 0.5 / 2), rel=1e-14)
