"""The engine's fast paths and backends against the reference forms they replace.

- ``ExactPairwise`` (inclusion–exclusion, at most two overlapping terms) against the layered
  ``ExactMaxMin`` on random partitions and random levels (hypothesis), weak levels included;
- ``Engine(system, backend="c")`` and ``system.compile("c")`` against the numpy engine on fresh
  points, with the engine's input errors in front and a clear error without a C compiler;
- ``System.evaluate`` returns an ``Evaluation`` (a dict) whose type a downstream mypy sees.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fuzzydsl
from fuzzydsl import defuzz
from fuzzydsl.defuzz.pairwise import ExactPairwise, applies
from fuzzydsl.engine import Engine, Evaluation
from fuzzydsl.errors import FuzzyValueError

ROOT = Path(__file__).resolve().parents[1]


@st.composite
def partitions(draw: st.DrawFn) -> tuple[list[tuple[str, tuple[float, ...]]], float, float]:
    """Terms over [0, 1] of which at most two overlap: triangles/trapezoids whose feet reach at
    most the next term's peak start (random widths, shoulders, gaps allowed)."""
    n = draw(st.integers(2, 6))
    cuts = sorted(draw(st.lists(st.floats(0.0, 1.0), min_size=2 * n, max_size=2 * n)))
    shapes = []
    for k in range(n):
        b, c = cuts[2 * k], cuts[2 * k + 1]
        a = cuts[2 * k - 1] if k else draw(st.sampled_from([b, max(0.0, b - 0.2)]))
        d = cuts[2 * k + 2] if k + 1 < n else draw(st.sampled_from([c, min(1.0, c + 0.2)]))
        shapes.append(("trapezoid", (a, b, c, d)))
    return shapes, 0.0, 1.0


@given(partitions(), st.lists(st.floats(0.0, 1.0), min_size=6, max_size=6),
       st.sampled_from([1.0, 1e-9, 1e-200]))
@settings(max_examples=150, deadline=None)
def test_pairwise_equals_the_layered_form(part, levels, scale) -> None:
    shapes, lo, hi = part
    from fuzzydsl.membership import SHAPES

    verts = [SHAPES[s].polyline(p, lo, hi)[0] for s, p in shapes]
    pieces = defuzz.Pieces(shapes, verts, lo, hi, split_crossings=True)
    terms = np.arange(len(shapes))
    assert applies(pieces, terms)
    h = (np.array(levels[: len(shapes)]) * scale)[:, None]
    want_a, want_m = defuzz.ExactMaxMin(pieces, 0.5).area_moment(h)
    got_a, got_m = ExactPairwise(pieces, 0.5, terms).area_moment(h)
    top = float(np.max(h))
    # areas are at most the range times the top level; both forms are exact up to rounding
    assert abs(got_a[0] - want_a[0]) <= 1e-12 * max(top, 1e-300)
    assert abs(got_m[0] - want_m[0]) <= 1e-12 * max(top, 1e-300)
    point_a, point_m = ExactPairwise(pieces, 0.5, terms).point(h[:, 0].tolist())
    assert point_a == got_a[0] and point_m == got_m[0]  # the one-point path: the same doubles


def test_table1_uses_the_pairwise_form_and_agrees_with_the_layered_one() -> None:
    system = fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz")
    fast, layered = Engine(system), Engine(system)
    assert all(isinstance(p.exact_form, ExactPairwise) for p in fast.outputs)
    for p in layered.outputs:
        p.exact_form, p.tiny_form = p.tiny_form, None
    rng = np.random.default_rng(5)
    pts = {v.name: rng.uniform(-1.1, 1.1, 5000) for v in system.inputs}
    a, b = fast.evaluate(pts), layered.evaluate(pts)
    for name, width in (("dKp", 0.6), ("dKi", 0.12)):
        assert np.max(np.abs(a[name] - b[name])) <= 1e-12 * width


def test_evaluate_returns_an_evaluation_dict() -> None:
    system = fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz")
    res = system.evaluate({"e": 0.3, "ed": -0.2})
    assert isinstance(res, Evaluation) and isinstance(res, dict)
    assert set(res) == {"dKp", "dKi"} and res.fallback == {"dKp": False, "dKi": False}
    with pytest.raises(AttributeError, match="firing=True"):
        res.firing
    assert system.evaluate({"e": 0.3, "ed": -0.2}, firing=True).firing.shape == (49,)


needs_cc = pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None,
                              reason="no C compiler on this machine")


@pytest.fixture(autouse=True)
def _cache(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path_factory.getbasetemp() / "cache"))


@needs_cc
@pytest.mark.parametrize("name", ["fuzzy_pi", "avoidance", "angular_pi"])
def test_c_backend_agrees_with_the_engine_on_fresh_points(name: str) -> None:
    system = fuzzydsl.load(ROOT / "rules" / f"{name}.fz")
    native = system.compile("c")
    rng = np.random.default_rng(17)
    pts = {v.name: rng.uniform(v.low, v.high, 3000) for v in system.inputs}
    want, got = system.evaluate(pts), native.evaluate(pts)
    for out in system.outputs:
        assert np.max(np.abs(got[out.name] - want[out.name])) <= 1e-9 * (out.high - out.low)
    one = {k: float(v[7]) for k, v in pts.items()}
    for k, v in native.evaluate(one).items():
        assert isinstance(v, float) and abs(v - want[k][7]) <= 1e-9


@needs_cc
def test_c_backend_checks_inputs_like_the_engine() -> None:
    system = fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz")
    native = Engine(system, backend="c")
    for bad in ({"e": 0.1}, {"e": float("nan"), "ed": 0.0}, {"e": "x", "ed": 0.0}):
        with pytest.raises(FuzzyValueError) as theirs:
            system.evaluate(bad)
        with pytest.raises(FuzzyValueError) as ours:
            native.evaluate(bad)
        assert str(ours.value) == str(theirs.value)


def test_no_c_compiler_is_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    from fuzzydsl.compile.native import NativeUnavailable

    monkeypatch.setenv("CC", "no-such-cc-xyz")
    system = fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz")
    with pytest.raises(NativeUnavailable, match="no C compiler found"):
        Engine(system, backend="c")
    with pytest.raises(ValueError, match="unknown backend"):
        Engine(system, backend="fortran")


@pytest.mark.parametrize("defuzzifier", ["centroid", "bisector", "mom", "som", "lom"])
def test_sampled_outputs_do_not_depend_on_a_common_weak_scale(defuzzifier: str) -> None:
    """With the prod implication and max aggregation, every sampled defuzzifier depends on the
    rule strengths only up to a common positive factor: rule weights of 2^-1000 (products down in
    the subnormals) give the values of weight 1 (issue 11: weak firing on sampled outputs)."""
    base = fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz")
    settings = base.settings.model_copy(update={"implication": "prod"})
    outputs = tuple(o.model_copy(update={"defuzzifier": defuzzifier, "resolution": 101})
                    for o in base.outputs)
    strong = base.model_copy(update={"settings": settings, "outputs": outputs})
    weak = strong.model_copy(update={"rules": tuple(r.model_copy(update={"weight": 2.0 ** -1000})
                                                    for r in strong.rules)})
    rng = np.random.default_rng(3)
    pts = {v.name: rng.uniform(-1, 1, 400) for v in base.inputs}
    a, b = Engine(strong).evaluate(pts), Engine(weak).evaluate(pts)
    for out in base.outputs:
        assert not b.fallback[out.name].any()
        assert np.max(np.abs(a[out.name] - b[out.name])) <= 1e-12 * (out.high - out.low)


@pytest.mark.parametrize("x0", [1e-300, 3e-306, 1.4e-308])
def test_tiny_firing_on_a_sampled_output_keeps_its_centroid(x0: float) -> None:
    """tests/fuzz/known engine-183: one rule firing at a tiny (normal) level on a gaussian
    output; min(w, μ_k) is exact, so the centroid is Σ min(w, μ_k)·x_k / Σ min(w, μ_k) in
    rationals, though the products w·x_k underflow in doubles."""
    from fractions import Fraction

    from fuzzydsl.membership import evaluate as membership

    system = fuzzydsl.loads(TINY_GAUSSIAN)
    w = float(membership("triangle", (0, 0.6, 1), np.array([x0]))[0])
    assert np.finfo(float).tiny <= w < 1e-271  # below the engine's rescaling threshold 2^-900
    x = np.linspace(0.5, 0.5000000025, 101)
    mu = np.minimum(w, membership("gaussian", (0.5, 3e-11), x))
    num = sum(Fraction(float(m)) * Fraction(float(xi)) for m, xi in zip(mu, x))
    den = sum(Fraction(float(m)) for m in mu)
    want = float(num / den)
    got = system.evaluate({"x0": x0})["y1"]
    assert abs(got - want) <= max(1e-12 * 2.5e-9, 4 * float(np.spacing(want)))  # a few ulps


TINY_GAUSSIAN = """system g { }
input x0 [0, 1] { t1 = triangle(0, 0.6, 1) }
output y1 [0.5, 0.5000000025] default 0.5000000001 { NB = gaussian(0.5, 3e-11) }
rules { if x0 is t1 then y1 is NB }
"""


@pytest.mark.parametrize("x0", [5e-324, 1e-310, 1.3e-308])
def test_a_subnormal_strength_does_not_fire(x0: float) -> None:
    """docs/language.md: a strength below the smallest normal double counts as 0 (norms.flush):
    its few bits cannot carry the output stage's products. The rule is reported as not fired,
    in the batch and one point at a time, and the output takes its default."""
    system = fuzzydsl.loads(TINY_GAUSSIAN)
    assert 0 < x0 / 0.6 < np.finfo(float).tiny
    for got in (system.engine.evaluate({"x0": x0}, firing=True),
                system.engine.evaluate({"x0": np.array([x0, x0])}, firing=True)):
        assert np.all(np.asarray(got.firing) == 0.0)
        assert np.all(got.fallback["y1"])
        assert np.all(np.asarray(got["y1"]) == 0.5000000001)


def test_one_point_at_a_tiny_level_is_the_batch_value() -> None:
    """A pairwise output whose area is below the rescaling threshold: the one-point path hands
    it to the batch plan (found by test_inputs' hypothesis test at x = 2.2e-309)."""
    system = fuzzydsl.loads("""system g { }
input x [0, 1] { a = triangle(0, 1, 2) }
output y [0, 1] default 0.25 { lo mid hi = partition(triangle) }
rules { if x is a then y is hi }
""")
    engine = Engine(system)
    assert isinstance(engine.outputs[0].exact_form, ExactPairwise)
    for x in (2.3e-308, 1e-300, 1e-250, 0.3):  # down to the smallest normal (issue 11 item 2)
        one = engine.evaluate({"x": x})
        batch = engine.evaluate({"x": np.array([x, 0.5])})
        assert one.fallback["y"] is False and one["y"] == batch["y"][0]
        assert 0.5 < one["y"] <= 1.0  # the centroid of the clipped 'hi' shoulder


@needs_cc
def test_c_backend_reused_input_buffer_leaks_into_nothing() -> None:
    """The C backend reads its points from a per-thread buffer reused between calls: a result
    (and the public ``read_inputs``) must not change when the next call of the same size
    overwrites it, and repeated calls on different points agree with the reference."""
    system = fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz")
    native = Engine(system, backend="c")
    rng = np.random.default_rng(3)
    batches = [{"e": rng.uniform(-1.5, 1.5, 500), "ed": rng.uniform(-1.5, 1.5, 500)}
               for _ in range(3)]
    X0, _, _ = native.read_inputs(batches[0])
    X0_copy = X0.copy()
    results = [native.evaluate(b) for b in batches]
    kept = [{k: np.array(v, copy=True) for k, v in r.items()} for r in results]
    native.evaluate(batches[0])
    assert np.array_equal(X0, X0_copy)
    for b, r, k in zip(batches, results, kept):
        want = system.evaluate(b)
        for name in want:
            assert np.array_equal(r[name], k[name])
            assert np.max(np.abs(r[name] - want[name])) <= 1e-9
