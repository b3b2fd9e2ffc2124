"""Issue 11, items 1-6: the numerical defects of the engine and the C that copies its formulas.

Each defect has its reproducer from the issue as a regression test, and a property on random
parameters and points (hypothesis) against an independent expectation: exact rational arithmetic
(``fractions.Fraction``) of the definitions, or a property every backend must keep. The C backend
is built for small systems (``-std=c99 -Wall -Wextra -Werror -pedantic``) and held to the same
properties in double and float.
"""

from __future__ import annotations

import ctypes
import shutil
import subprocess
import sys
from fractions import Fraction as Q
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st

import fuzzydsl
from fuzzydsl import defuzz, membership, norms
from fuzzydsl.compile.c import generate_c, write_c
from fuzzydsl.engine import Engine, NumericalError

ROOT = Path(__file__).resolve().parents[1]
CC = shutil.which("cc") or shutil.which("gcc")
CFLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2", "-shared", "-fPIC"]
EPS = 2.0 ** -53  # unit roundoff of double
TINY_LEVELS = [1.0, 0.3, 1e-3, 1e-16, 1e-300, 2.2250738585072014e-308]
needs_cc = pytest.mark.skipif(CC is None, reason="no C compiler")


def SETTINGS_N(n: int) -> settings:  # noqa: N802 - reads like the decorator it makes
    return settings(max_examples=n, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow])


SETTINGS = SETTINGS_N(150)


# --- helpers ---------------------------------------------------------------------------------


def _num(v: float) -> str:
    return repr(float(v))


def exact_trapezoid(x: float, a: float, b: float, c: float, d: float) -> Q:
    """The definition in rationals: rises on [a, b], 1 on [b, c], falls on [c, d]."""
    X, A, B, C, D = (Q(v) for v in (x, a, b, c, d))
    if X < A or X > D:
        return Q(0)
    if B <= X <= C:
        return Q(1)
    if X < B:
        return (X - A) / (B - A)
    return (D - X) / (D - C)


def exact_spline(x: float, s: float, e: float, falling: bool) -> Q:
    """s_shape (z_shape when falling) in rationals: 2t² to the middle, 1 − 2(1 − t)² after."""
    X, S, E = Q(x), Q(s), Q(e)
    t = min(max((X - S) / (E - S), Q(0)), Q(1))
    v = 2 * t * t if t <= Q(1, 2) else 1 - 2 * (1 - t) ** 2
    return 1 - v if falling else v


class CBuild:
    """A system's generated C (exact mode), built as a shared library, called per point."""

    def __init__(self, system: Any, real: str, directory: Path) -> None:
        files = generate_c(system, float_type=real)
        write_c(files, directory)
        c = next(n for n in files if n.endswith(".c"))
        so = directory / f"lib{c[:-2]}.so"
        r = subprocess.run([CC, *CFLAGS, str(directory / c), "-o", str(so), "-lm"],
                           capture_output=True, text=True)
        assert r.returncode == 0, f"{c} does not build cleanly:\n{r.stderr}"
        self.lib = ctypes.CDLL(str(so))
        self.fn = self.lib[f"fz_{c[:-2]}_eval_batch"]
        self.dtype = np.float32 if real == "float" else np.float64
        self.n_out = len(system.outputs)

    def __call__(self, X: np.ndarray) -> np.ndarray:
        Xc = np.ascontiguousarray(X, dtype=self.dtype)
        Y = np.full((Xc.shape[0], self.n_out), -12345.0, dtype=self.dtype)
        self.fn(Xc.ctypes.data_as(ctypes.c_void_p), Y.ctypes.data_as(ctypes.c_void_p),
                ctypes.c_long(Xc.shape[0]))
        return Y.astype(np.float64)


def degree_system(terms: list[tuple[str, str]], low: float, high: float) -> Any:
    """One input x, and per term an output y<k> = the term's degree at x: a Takagi-Sugeno
    weighted_sum of one rule 'if x is T then y is one' (default 0), so that every backend's
    degree can be read off exactly (0 where it does not fire)."""
    names = [f"t{k}" for k in range(len(terms))]
    decl = "\n".join(f"    {n} = {shape}" for n, (_, shape) in zip(names, terms))
    outs = "\n".join(f"output y{k} [0, 1] default 0 defuzzifier weighted_sum {{ one = constant(1) }}"
                     for k in range(len(terms)))
    rules = "\n".join(f"    if x is {n} then y{k} is one" for k, n in enumerate(names))
    return fuzzydsl.loads(f"system degrees {{}}\ninput x [{_num(low)}, {_num(high)}] {{\n{decl}\n}}\n"
                          f"{outs}\nrules {{\n{rules}\n}}\n")


# --- item 1: exact 0 outside the support, exact 1 on the plateau -------------------------------

PARTITION = """
system feet { resolution = 101  defuzzifier = DEFUZZ }
input x [-0.56, 3.14] { a b c = partition(triangle) }
output y [0, 10] default 5 { low = triangle(0, 1, 2)  high = triangle(8, 9, 10) }
rules { if x is a then y is low }
"""


@pytest.mark.parametrize("defuzz", ["centroid", "bisector", "mom", "som", "lom"])
def test_issue_reproducer_a_foot_fires_no_rule(defuzz: str) -> None:
    """x = 1.29 is the foot of 'a': no rule fires, y is its default 5 (was 1.0, 0.1, 1.9)."""
    system = fuzzydsl.loads(PARTITION.replace("DEFUZZ", defuzz))
    ev = system.evaluate({"x": 1.29}, firing=True)
    assert ev["y"] == 5.0 and ev.fallback["y"] and ev.firing[0] == 0.0
    batch = Engine(system).evaluate({"x": np.array([1.29, 1.29 + 1e-9, 1.29 - 1e-9])})["y"]
    assert batch[0] == 5.0 and batch[1] == 5.0 and batch[2] != 5.0  # just inside it fires


def test_issue_reproducer_sugeno_foot_is_zero() -> None:
    system = fuzzydsl.loads("""system s {}
    input x [-0.56, 3.14] { a b c = partition(triangle) }
    output y [0, 10] default 5 defuzzifier weighted_sum { k = constant(3) }
    rules { if x is a then y is k }""")
    assert system.evaluate({"x": 1.29}) == {"y": 5.0}  # was 3.3e-16


def _trapezoid_params() -> st.SearchStrategy[tuple[float, float, float, float]]:
    """Ordered a <= b <= c <= d with a < d, often with vertical sides or b = c (a triangle)."""
    base = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)
    widths = st.one_of(st.just(0.0), st.floats(1e-9, 1e3), st.floats(1e-3, 10.0))
    return st.tuples(base, widths, widths, widths).filter(lambda p: p[1] + p[2] + p[3] > 0).map(
        lambda p: (p[0], p[0] + p[1], p[0] + p[1] + p[2], p[0] + p[1] + p[2] + p[3])).filter(
        lambda p: p[0] <= p[1] <= p[2] <= p[3] and p[0] < p[3])


def _points_near(p: tuple[float, ...], extra: list[float]) -> np.ndarray:
    """The breakpoints, their float neighbours, and some more points."""
    bp = np.array(p, dtype=float)
    return np.concatenate([bp, np.nextafter(bp, np.inf), np.nextafter(bp, -np.inf),
                           np.array(extra, dtype=float)])


@SETTINGS
@given(_trapezoid_params(), st.lists(st.floats(-2e3, 2e3), min_size=1, max_size=20))
@example((-0.56, -0.56, -0.56, 1.29), [1.29])
@example((0.0, 0.3, 0.3, 0.7), [0.7, 0.3])
def test_trapezoid_is_exact_at_feet_and_plateau_and_accurate_inside(p, extra) -> None:
    """Engine rows and membership.trapezoid: bit-identical, exactly 0 outside (a, d) and exactly
    1 on [b, c] (vertical sides: 1 from b on / up to c), and within 3 roundings of the exact
    value inside: a small degree keeps its relative accuracy (the old 1 + (x − b)/(b − a) form
    gave 1e-16 at the foot)."""
    a, b, c, d = p
    x = _points_near(p, extra)
    mu = membership.trapezoid(x, a, b, c, d)
    system = degree_system([("t", f"trapezoid({_num(a)}, {_num(b)}, {_num(c)}, {_num(d)})")],
                           min(a, *x) - 1, max(d, *x) + 1)
    rows = Engine(system).inputs[0].rows(x, defuzz.Workspace())[0]
    assert np.array_equal(rows, mu)
    for xv, m in zip(x, mu):
        want = exact_trapezoid(xv, a, b, c, d)
        if want == 0:
            assert m == 0.0, (xv, m)
        elif want == 1:
            assert m == 1.0, (xv, m)
        else:
            assert abs(Q(float(m)) - want) <= 3 * EPS * want + Q(2) ** -1074, (xv, m, float(want))


@SETTINGS
@given(st.integers(2, 9), st.floats(-100, 100), st.floats(1e-3, 100),
       st.lists(st.floats(0, 1), min_size=1, max_size=30))
def test_partition_neighbours_sum_to_one_within_four_roundings(n, low, width, fracs) -> None:
    """partition(triangle): at every point the degrees sum to 1 within 2⁻⁵¹ (measured in exact
    arithmetic on the float degrees; docs: membership.trapezoid), and at most two are nonzero."""
    high = low + width
    assume(high > low)
    names = " ".join(f"p{k}" for k in range(n))
    system = fuzzydsl.loads(f"system s {{}}\ninput x [{_num(low)}, {_num(high)}] {{ {names} = "
                            f"partition(triangle) }}\noutput y [0, 1] {{ a = triangle(0, 0.5, 1) }}\n"
                            f"rules {{ if x is p0 then y is a }}")
    v = system.inputs[0]
    bps = sorted({q for t in v.terms for q in t.params})
    x = np.clip(np.concatenate([low + np.array(fracs) * width, bps, np.nextafter(bps, np.inf)]),
                low, high)
    mu = np.array([membership.evaluate(t.shape, t.params, x) for t in v.terms])
    for k in range(len(x)):
        total = sum(Q(float(m)) for m in mu[:, k])
        assert abs(total - 1) <= Q(2) ** -51, (x[k], mu[:, k])
        assert np.count_nonzero(mu[:, k]) <= 2


SHAPES_WITH_SUPPORT = [
    # (shape text, points outside the support (μ = 0), points on the plateau (μ = 1))
    ("triangle(0.1, 0.4, 0.7)", [0.0, 0.1, 0.7, 0.9], [0.4]),
    ("trapezoid(-0.3, -0.3, 0.2, 0.6)", [0.6, 0.8], [-0.3, 0.0, 0.2]),
    ("trapezoid(0.2, 0.5, 0.9, 0.9)", [-0.5, 0.2], [0.5, 0.9]),
    ("rectangle(0.25, 0.75)", [0.2, 0.8], [0.25, 0.5, 0.75]),
    ("ramp(0.2, 0.6)", [0.0, 0.2], [0.6, 0.9]),
    ("ramp(0.6, 0.2)", [0.6, 0.9], [0.0, 0.2]),
    ("s_shape(0.2, 0.6)", [0.0, 0.2], [0.6, 0.9]),
    ("z_shape(0.2, 0.6)", [0.6, 0.9], [0.0, 0.2]),
    ("pi_shape(0.1, 0.3, 0.5, 0.9)", [0.0, 0.1, 0.9], [0.3, 0.4, 0.5]),
    ("cosine(0.5, 0.6)", [0.2, 0.8, 0.9], [0.5]),
    ("points(0.1, 0, 0.3, 1, 0.5, 1, 0.7, 0.4, 0.9, 0)", [0.0, 0.1, 0.9, 1.0], [0.3, 0.4, 0.5]),
    ("singleton(0.3)", [0.2, 0.30000000000000004], [0.3]),
]


def _shape_degrees(system: Any, x: np.ndarray) -> np.ndarray:
    out = Engine(system).evaluate({"x": x})
    return np.array([out[f"y{k}"] for k in range(len(system.outputs))])


def _check_support(deg: np.ndarray, x: np.ndarray, cases: Any, what: str) -> None:
    for k, (shape, zeros, ones) in enumerate(cases):
        for xv in zeros:
            got = deg[k][x == xv]
            assert np.all(got == 0.0), f"{what}: {shape} at {xv!r} gives {got} instead of 0"
        for xv in ones:
            got = deg[k][x == xv]
            assert np.all(got == 1.0), f"{what}: {shape} at {xv!r} gives {got} instead of 1"
        assert np.all((deg[k] >= 0) & (deg[k] <= 1)), f"{what}: {shape} leaves [0, 1]"


def test_every_shape_is_exactly_zero_outside_and_one_on_its_plateau_in_the_engine() -> None:
    system = degree_system([("", s) for s, _, _ in SHAPES_WITH_SUPPORT], -1, 2)
    special = [v for _, z, o in SHAPES_WITH_SUPPORT for v in z + o]
    x = np.concatenate([np.linspace(-1, 2, 3001), special])
    _check_support(_shape_degrees(system, x), x, SHAPES_WITH_SUPPORT, "engine")


@needs_cc
@pytest.mark.parametrize("real", ["double", "float"])
def test_every_shape_is_exact_at_feet_and_plateau_in_generated_c(real, tmp_path) -> None:
    """The same in C, double and float (the points are cast to the C type, so are the term
    parameters: a foot given as a parameter stays a foot), and C agrees with the engine."""
    system = degree_system([("", s) for s, _, _ in SHAPES_WITH_SUPPORT], -1, 2)
    pts = sorted({v for _, z, o in SHAPES_WITH_SUPPORT for v in z + o})
    rng = np.random.default_rng(11)
    x = np.concatenate([np.array(pts), rng.uniform(-1, 2, 4000)])
    if real == "float":
        x = x.astype(np.float32).astype(np.float64)
    c = CBuild(system, real, tmp_path)(x[:, None]).T
    f32 = lambda vs: [float(np.float32(v)) for v in vs]  # noqa: E731
    cases = SHAPES_WITH_SUPPORT if real == "double" else [
        (s, [v for v in f32(z) if v not in f32(o)], f32(o)) for s, z, o in SHAPES_WITH_SUPPORT]
    _check_support(c, x, cases, f"C {real}")
    engine = _shape_degrees(system, x)
    if real == "double":
        assert np.max(np.abs(c - engine)) <= 1e-15
    else:  # away from the parameters (float moves steps and feet by its rounding)
        params = [q for v in system.inputs for t in v.terms for q in t.params]
        away = np.min(np.abs(x[:, None] - np.array(params)[None, :]), axis=1) > 1e-6
        assert np.max(np.abs(c - engine)[:, away]) <= 2e-6


def _random_trapezoids(n: int, seed: int) -> list[tuple[float, float, float, float]]:
    """Seeded random trapezoids: a quarter each with a vertical left side, a vertical right side,
    b = c (triangles), and widths over nine decades."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        a = rng.uniform(-10, 10)
        w = 10.0 ** rng.uniform(-6, 1, 3)
        if k % 4 == 0:
            w[0] = 0.0
        if k % 4 == 1:
            w[2] = 0.0
        if k % 4 == 2:
            w[1] = 0.0
        p = (a, a + w[0], a + w[0] + w[1], a + w[0] + w[1] + w[2])
        if p[0] <= p[1] <= p[2] <= p[3] and p[0] < p[3]:
            out.append(p)
    return out


@needs_cc
@pytest.mark.parametrize("real", ["double", "float"])
def test_c_trapezoids_on_random_parameters(real, tmp_path) -> None:
    """60 random trapezoids in one generated C file: exactly 0 at the feet and beyond, exactly 1
    on the plateau (at the parameters and their neighbours in the C type), and in double
    bit-identical to the engine everywhere."""
    ps = _random_trapezoids(60, seed=5)
    system = degree_system([("", f"trapezoid({', '.join(_num(v) for v in p)})") for p in ps],
                           -20, 30)
    ftype = np.float32 if real == "float" else np.float64
    bp = np.array([v for p in ps for v in p], dtype=ftype)
    x = np.concatenate([bp, np.nextafter(bp, ftype(np.inf)), np.nextafter(bp, ftype(-np.inf)),
                        np.random.default_rng(6).uniform(-20, 30, 3000).astype(ftype)])
    x = x.astype(np.float64)
    got = CBuild(system, real, tmp_path)(x[:, None]).T
    for k, p in enumerate(ps):
        a, b, c, d = (float(ftype(v)) for v in p)  # the parameters as C sees them
        # the definition's 0 and 1 (comparisons of floats are exact)
        zero = (x < a) | (x > d) | ((x == a) & (a < b)) | ((x == d) & (c < d))
        one = (b <= x) & (x <= c)
        assert np.all(got[k][zero] == 0.0), (real, p, x[zero][got[k][zero] != 0])
        assert np.all(got[k][one] == 1.0), (real, p, x[one][got[k][one] != 1])
        assert np.all((got[k] >= 0) & (got[k] <= 1))
        if real == "double":
            assert np.array_equal(got[k], membership.trapezoid(x, *p))


# --- item 4: z_shape and pi_shape keep their tails -------------------------------------------


def test_issue_reproducer_z_shape_tail_still_fires() -> None:
    system = fuzzydsl.loads("""system z {}
    input x [0, 1] { z = z_shape(0.2, 0.6) }
    output y [0, 1] default 0.5 { a = triangle(0, 0.1, 0.2) }
    rules { if x is z then y is a }""")
    ev = system.evaluate({"x": 0.599999999}, firing=True)
    want = exact_spline(0.599999999, 0.2, 0.6, falling=True)
    assert not ev.fallback["y"]
    assert abs(Q(float(ev.firing[0])) - want) <= 1e-6 * want  # ~1.25e-17, was 0


@SETTINGS
@given(st.floats(-10, 10), st.floats(1e-6, 10), st.lists(st.floats(0, 1), min_size=1,
                                                        max_size=20), st.booleans())
def test_s_and_z_shape_are_accurate_relative_to_their_value(start, width, fracs, falling) -> None:
    """s_shape and z_shape against the definition in rationals: relative accuracy 1e-12 at
    every point, the tails included (z = 1 − s lost everything below 1e-16)."""
    end = start + width
    assume(end > start)
    x = np.concatenate([start + np.array(fracs) * (end - start),
                        np.nextafter([start, end], -np.inf), np.nextafter([start, end], np.inf)])
    f = membership.z_shape if falling else membership.s_shape
    got = f(x, start, end)
    for xv, g in zip(x, got):
        want = exact_spline(xv, start, end, falling)
        assert abs(Q(float(g)) - want) <= Q(1, 10 ** 12) * want + Q(2) ** -1070, (xv, g)


def test_pi_shape_keeps_its_falling_tail() -> None:
    x = np.array([0.9 - 1e-9, 0.9 - 1e-12])
    got = membership.pi_shape(x, 0.1, 0.3, 0.5, 0.9)
    for xv, g in zip(x, got):
        want = exact_spline(xv, 0.5, 0.9, falling=True)
        assert abs(Q(float(g)) - want) <= 1e-9 * want


def test_cosine_keeps_its_tails() -> None:
    """Near the ends of the support μ ≈ (π d/w)² (d the distance to the end): the sin² form keeps
    it to the series' accuracy; ½(1 + cos) had an absolute error of 1e-16."""
    c, w = 0.5, 0.6
    d = np.array([1e-5, 1e-7, 1e-9])
    for x in (c - w / 2 + d, c + w / 2 - d):
        got = membership.cosine(x, c, w)
        dist = w / 2 - np.abs(x - c)
        approx = (np.pi * dist / w) ** 2
        assert np.all(np.abs(got - approx) <= approx * ((np.pi * dist / w) ** 2 / 3 + 1e-12))


# --- item 3: norms stay in [0, 1]; a NaN is an error, not a default ----------------------------

UNIT = st.one_of(st.sampled_from([0.0, 1.0, 0.5, 1e-300, 5e-324, 1 - EPS, 1 - 2 * EPS, EPS,
                                  0.1, 0.9]),
                 st.floats(0, 1), st.floats(0, 1e-15), st.floats(1 - 1e-12, 1))

T_EXACT: dict[str, Callable[[Q, Q], Q]] = {
    "einstein_product": lambda a, b: a * b / (2 - (a + b - a * b)),
    "hamacher_product": lambda a, b: a * b / (a + b - a * b) if a + b else Q(0),
    "prod": lambda a, b: a * b,
    "bounded_difference": lambda a, b: max(Q(0), a + b - 1),
}
S_EXACT: dict[str, Callable[[Q, Q], Q]] = {
    "hamacher_sum": lambda a, b: (a + b - 2 * a * b) / (1 - a * b) if a * b != 1 else Q(1),
    "einstein_sum": lambda a, b: (a + b) / (1 + a * b),
    "probor": lambda a, b: a + b - a * b,
    "bounded_sum": lambda a, b: min(Q(1), a + b),
}


@SETTINGS_N(400)
@given(UNIT, UNIT)
@example(0.1, 1.0)
@example(1.0000000000000002 - 2.2e-16, 1.0)
def test_every_norm_stays_in_the_unit_interval_and_near_its_definition(a, b) -> None:
    for name, f in {**norms.TNORMS, **norms.SNORMS}.items():
        v = float(f(np.float64(a), np.float64(b)))
        assert 0.0 <= v <= 1.0, (name, a, b, v)
        exact = (T_EXACT.get(name) or S_EXACT.get(name))
        if exact is not None:
            want = exact(Q(a), Q(b))
            # relative accuracy (tails of the t-norms) or a few ulp of 1 (s-norms near 1)
            assert abs(Q(v) - want) <= 8 * EPS * want + Q(2) ** -1060, (name, a, b, v)
    for name, h in norms.HEDGES.items():
        v = float(h(np.float64(a)))
        assert 0.0 <= v <= 1.0, (name, a, v)


def test_issue_reproducer_hamacher_sum_of_three() -> None:
    assert float(norms.fold(norms.s_hamacher_sum, [np.float64(0.1), 1.0, 1.0])) == 1.0  # was 2.0


EINSTEIN = """system e { and = einstein_product  or = hamacher_sum }
input x [0, 1] {
    A = ramp(0, 1)
    B = trapezoid(0, 0.1, 0.1, 1)
    C = triangle(0, 0.1, 0.5)
    Z = ramp(0.5, 1)
}
output y [0, 1] default 0.5 { lo = triangle(0, 0.25, 0.5)  hi = triangle(0.5, 0.75, 1) }
rules {
    if x is B then y is lo
    if (x is A or x is B or x is C) and x is Z then y is hi
}
"""


def test_issue_reproducer_einstein_of_hamacher_is_not_nan() -> None:
    """hamacher_sum(0.1, 1, 1) was 2.0, einstein_product(2, 0) NaN, and the NaN became the
    default 0.5; the second rule does not fire (Z = 0), so y is lo's centroid 0.25."""
    ev = fuzzydsl.loads(EINSTEIN).evaluate({"x": 0.1}, firing=True)
    assert list(ev.firing) == [1.0, 0.0]
    assert not ev.fallback["y"] and abs(ev["y"] - 0.25) < 1e-12


def test_eval_firing_report_is_consistent(tmp_path) -> None:
    path = tmp_path / "e.fz"
    path.write_text(EINSTEIN)
    r = subprocess.run([sys.executable, "-m", "fuzzydsl.cli", "eval", str(path), "x=0.1",
                        "--firing"], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert "no rule fired" not in r.stdout and "1 of 2 rules fired" in r.stdout


def test_eval_says_when_rules_fired_but_the_set_is_empty(tmp_path) -> None:
    """A rule fires for y but its term falls between two samples: fallback, not 'no rule'."""
    path = tmp_path / "o.fz"
    path.write_text("""system o { resolution = 11 }
    input x [0, 1] { on = rectangle(0, 1) }
    output y [0, 1] default 0.5 { narrow = triangle(0.01, 0.02, 0.03) }
    rules { if x is on then y is narrow }""")
    r = subprocess.run([sys.executable, "-m", "fuzzydsl.cli", "eval", str(path), "x=0.5",
                        "--firing"], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert "no rule fired" not in r.stdout and "give an empty set" in r.stdout
    assert "1 of 1 rule fired" in r.stdout  # (one rule: singular, issue 13 item 8)


@pytest.mark.parametrize("points", [0.3, np.array([0.1, 0.3, 0.9])])
def test_a_nan_strength_is_an_error_not_the_default(monkeypatch, points) -> None:
    """A norm that misbehaves (simulated) must surface, never become the output's default."""
    monkeypatch.setitem(norms.TNORMS, "einstein_product",
                        lambda a, b: np.full(np.broadcast(a, b).shape, np.nan))
    engine = Engine(fuzzydsl.loads(EINSTEIN))
    with pytest.raises(NumericalError, match="firing strength is nan at x=0"):
        engine.evaluate({"x": points})


def test_not_stays_in_the_unit_interval_through_the_engine() -> None:
    system = fuzzydsl.loads("""system n { and = einstein_product  or = hamacher_sum }
    input x [0, 1] { A = ramp(0, 1)  B = ramp(1, 0)  C = triangle(0, 0.5, 1) }
    output y [0, 1] default 0.5 { lo = triangle(0, 0.25, 0.5)  hi = triangle(0.5, 0.75, 1) }
    rules {
        if not (x is A or x is B or x is C) then y is lo
        if not (x is A and not (x is B or x is C)) then y is hi
    }""")
    x = np.concatenate([np.linspace(0, 1, 10001), [0.1, 0.5, 1 - 1e-16]])
    fire = Engine(system).firing({"x": x})
    assert np.all((fire >= 0) & (fire <= 1))


# --- item 5: the nilpotent norms decide a + b = 1 as the definition does ---------------------


NILPOTENT = """system nil { and = nilpotent_minimum  or = nilpotent_maximum }
input x [-0.56, 3.14] { a b = partition(triangle)  c = triangle(-0.56, 1, 3.14) }
output y [0, 1] default 0.5 { lo = triangle(0, 0.25, 0.5)  hi = triangle(0.5, 0.75, 1) }
rules {
    if x is a or x is b then y is hi
    if x is a and x is b then y is lo
    if x is c or x is not c then y is hi
    if x is c and x is not c then y is lo
}
"""


def test_nilpotent_ties_of_complementary_degrees() -> None:
    """a + b = 1 in exact arithmetic everywhere (a partition; c and not c): nilpotent_maximum is
    1 and nilpotent_minimum 0 at every point, however the degrees round."""
    x = np.concatenate([np.linspace(-0.56, 3.14, 20001), [1.29, 0.3, 2.7]])
    fire = Engine(fuzzydsl.loads(NILPOTENT)).firing({"x": x})
    assert np.all(fire[:, 0] == 1.0) and np.all(fire[:, 2] == 1.0)
    assert np.all(fire[:, 1] == 0.0) and np.all(fire[:, 3] == 0.0)


@needs_cc
@pytest.mark.parametrize("real", ["double", "float"])
def test_nilpotent_ties_in_generated_c(real, tmp_path) -> None:
    system = fuzzydsl.loads(NILPOTENT)
    x = np.linspace(-0.56, 3.14, 5001)
    got = CBuild(system, real, tmp_path)(x[:, None])[:, 0]
    want = Engine(system).evaluate({"x": x})["y"]
    assert np.max(np.abs(got - want)) <= (1e-12 if real == "double" else 1e-5)


@SETTINGS_N(400)
@given(UNIT, UNIT)
def test_nilpotent_side_is_the_exact_sign_outside_the_tie_band(a, b) -> None:
    side = float(norms.nilpotent_side(np.float64(a), np.float64(b)))
    d = Q(a) + Q(b) - 1
    if abs(d) > Q(norms.TIE) or min(a, b) < norms.TIE_FLOOR:
        assert side == (d > 0) - (d < 0), (a, b, side)
    else:
        assert side == 0.0
    # the identities stay exact: T(a, 1) = a, S(a, 0) = a
    assert float(norms.t_nilpotent_minimum(np.float64(a), 1.0)) == a
    assert float(norms.s_nilpotent_maximum(np.float64(a), 0.0)) == (a if a < 1 else 1.0)


# --- item 2: the exact centroid at weak firing, whatever the batch -----------------------------

EXACT_T0 = """system c { and = min  or = max  implication = min  aggregation = sum  resolution = exact }
input x [0, 1] { on = rectangle(0, 1) }
output y [0, 1] default 0 { t0 = ramp(-0.038, -0.028)  t1 = rectangle(0.779, 1.097) }
rules { if x is on then y is t0 weight W }
"""


@pytest.mark.parametrize("w", TINY_LEVELS)
def test_issue_reproducer_exact_centroid_of_a_weak_rule(w: float) -> None:
    """μ = min(w, 1) on [0, 1]: the centroid is 0.5 at every w (was −0.125 at 1e-16, 0.375 in a
    batch of 2,000)."""
    system = fuzzydsl.loads(EXACT_T0.replace("W", repr(w)))
    assert abs(system.evaluate({"x": 0.5})["y"] - 0.5) <= 1e-12
    batch = Engine(system).evaluate({"x": np.full(2000, 0.5)})["y"]
    assert np.all(np.abs(batch - 0.5) <= 1e-12)


def _lines(terms: list[tuple[Q, ...]]) -> list[list[tuple[Q, Q]]]:
    return [[(a, Q(0)), (b, Q(1)), (c, Q(1)), (d, Q(0))] for a, b, c, d in terms]


def _at(poly: list[tuple[Q, Q]], x: Q) -> Q:
    """A trapezoid's polyline at x (0 beyond its feet)."""
    for (x0, y0), (x1, y1) in zip(poly, poly[1:]):
        if x0 <= x <= x1 and x1 > x0:
            return y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    return Q(0)


def exact_centroid(terms: list[tuple[Q, ...]], levels: list[Q], impl: str, agg: str,
                   lo: Q, hi: Q) -> Q | None:
    """The centroid of μ(x) = AGG_r IMPL(h_r, T_r(x)) over [lo, hi], in rationals: cut [lo, hi]
    at every vertex, every point where a line meets a level and every crossing of two (scaled or
    clipped) lines, so that μ is linear between cuts; integrate each piece exactly."""
    polys = _lines(terms)
    cuts = {lo, hi}
    segs = []
    for poly in polys:
        for (x0, y0), (x1, y1) in zip(poly, poly[1:]):
            cuts.update({x0, x1})
            if x1 > x0:
                segs.append((x0, y0, x1, y1))
    for h in levels:
        for x0, y0, x1, y1 in segs:
            if y1 != y0:
                x = x0 + (h - y0) * (x1 - x0) / (y1 - y0)
                if x0 < x < x1:
                    cuts.add(x)
    scaled = [(x0, y0 * h, x1, y1 * h) for h in levels for x0, y0, x1, y1 in segs] + \
        [(x0, min(y0, h), x1, min(y1, h)) for h in levels for x0, y0, x1, y1 in segs]
    for i, (a0, ay0, a1, ay1) in enumerate(scaled):
        for b0, by0, b1, by1 in scaled[i + 1:]:
            lo_, hi_ = max(a0, b0), min(a1, b1)
            if hi_ <= lo_:
                continue
            sa, sb = (ay1 - ay0) / (a1 - a0), (by1 - by0) / (b1 - b0)
            if sa != sb:
                x = (by0 - sb * b0 - ay0 + sa * a0) / (sa - sb)
                if lo_ < x < hi_:
                    cuts.add(x)
    xs = sorted(c for c in cuts if lo <= c <= hi)

    def mu(x: Q) -> Q:
        vals = [min(h, _at(p, x)) if impl == "min" else h * _at(p, x)
                for h, p in zip(levels, polys)]
        return max(vals) if agg == "max" else sum(vals, Q(0))

    area = moment = Q(0)
    for a, b in zip(xs, xs[1:]):
        # μ is linear on (a, b): its one-sided end values from two interior points
        m1, m2 = mu(a + (b - a) / 3), mu(a + 2 * (b - a) / 3)
        fa, fb = 2 * m1 - m2, 2 * m2 - m1
        area += (b - a) * (fa + fb) / 2
        moment += (b - a) / 6 * (fa * (2 * a + b) + fb * (a + 2 * b))
    return moment / area if area > 0 else None


def _term_strategy() -> st.SearchStrategy[tuple[float, float, float, float]]:
    k = st.integers(0, 40)
    return st.tuples(k, k, k, k).map(lambda t: tuple(sorted(v / 40 - 0.25 for v in t))).filter(
        lambda p: p[0] < p[3] and p[1] < 1 and p[2] > 0)  # the plateau meets [0, 1]


@SETTINGS_N(60)
@given(st.lists(_term_strategy(), min_size=1, max_size=3),
       st.lists(st.sampled_from(TINY_LEVELS + [0.7, 0.05]), min_size=1, max_size=3),
       st.sampled_from(["min", "prod"]), st.sampled_from(["max", "sum"]))
def test_exact_centroid_matches_rationals_at_every_level_and_batch_size(terms, levels, impl, agg):
    """Exact centroid vs the rational centroid: within 1e-12 of the range for every level down to
    the smallest normal double, and the same bits for every batch size 1..N (the point among
    others whose levels differ)."""
    levels = (levels * 3)[:len(terms)]
    decl = "  ".join(f"t{k} = trapezoid({', '.join(_num(v) for v in p)})"
                     for k, p in enumerate(terms))
    rules = "\n".join(f"    if x{k} is on then y is t{k} weight {w!r}"
                      for k, w in enumerate(levels))
    inputs = "\n".join(f"input x{k} [0, 1] {{ on = ramp(0, 1) }}" for k in range(len(terms)))
    system = fuzzydsl.loads(f"system c {{ implication = {impl}  aggregation = {agg}  resolution "
                            f"= exact }}\n{inputs}\noutput y [0, 1] default 0 {{ {decl} }}\n"
                            f"rules {{\n{rules}\n}}\n")
    want = exact_centroid([tuple(Q(v) for v in p) for p in terms], [Q(w) for w in levels],
                          impl, agg, Q(0), Q(1))
    engine = Engine(system)
    ev = engine.evaluate({f"x{k}": 1.0 for k in range(len(terms))}, firing=True)
    one = ev["y"]
    assert ev.fallback["y"] == (want is None)
    if want is None:
        return
    assert abs(Q(one) - want) <= Q(1, 10 ** 12), (one, float(want))
    rng = np.random.default_rng(len(terms))
    for n in (1, 2, 3, 7, 16, 17, 100, 2049):
        pts = {f"x{k}": rng.uniform(0, 1, n) for k in range(len(terms))}
        for k in range(len(terms)):
            pts[f"x{k}"][n // 2] = 1.0
        assert engine.evaluate(pts)["y"][n // 2] == one, n


# --- hedges: 'not' of a hedged degree near 1 keeps its value (no 1 − (1 − ε) cancellation) ----

NOT_EXTREMELY = """system g102 {}
input x1 [1000, 1010] { t1 = triangle(1000, 1005, 1010) }
output y0 [-3000000000000, 3000000000000] { t3 = constant(3000000000000) }
rules { if x1 is not extremely t1 then y0 is t3 }
"""
X_1ULP = float(np.nextafter(1005.0, np.inf))


def test_known_engine_102_not_extremely_fires_weakly() -> None:
    """tests/fuzz/known engine-102: μ = 1 − 2.3e-14 one ulp past the peak; extremely μ =
    1 − 2(1 − μ)² rounds to 1, so 1 − extremely μ gave 0 ("nothing fired", the default) where
    the exact strength is 2(1 − μ)² ≈ 1e-27 and the weighted average is the rule's 3e12."""
    system = fuzzydsl.loads(NOT_EXTREMELY)
    ev = system.evaluate({"x1": X_1ULP}, firing=True)
    mu = Q(float(membership.triangle(np.array([X_1ULP]), 1000, 1005, 1010)[0]))
    want = 2 * (1 - mu) ** 2
    assert not ev.fallback["y0"] and ev["y0"] == 3e12
    assert abs(Q(ev.firing[0]) - want) <= 4 * EPS * want
    batch = Engine(system).evaluate({"x1": np.array([X_1ULP, 1005.0, 1002.0])})
    assert batch["y0"][0] == 3e12


@needs_cc
@pytest.mark.parametrize("real", ["double", "float"])
def test_known_engine_102_in_generated_c(real, tmp_path) -> None:
    """The C carries the same complement: it fires one float/double past the peak as well."""
    system = fuzzydsl.loads(NOT_EXTREMELY)
    x = X_1ULP if real == "double" else float(np.nextafter(np.float32(1005.0), np.float32(2e3)))
    got = CBuild(system, real, tmp_path)(np.array([[x]]))[0, 0]
    assert got == pytest.approx(3e12, rel=1e-6)


def _exact_chain(mu: float, chain: list[str]) -> tuple[Any, Any]:
    """The hedge chain in 60-digit arithmetic on the double μ (the reference's semantics), and
    the smallest nonzero value on the way (below 2⁻¹⁰²² doubles lose relative accuracy)."""
    import mpmath

    with mpmath.workdps(60):
        v = mpmath.mpf(mu)
        least = v if v > 0 else mpmath.mpf(1)
        for h in chain:
            if h == "not":
                v = 1 - v
            elif h == "any":
                v = mpmath.mpf(1)
            elif h == "very":
                v = v * v
            elif h == "somewhat":
                v = mpmath.sqrt(v)
            elif h == "extremely":
                v = 2 * v * v if v <= 0.5 else 1 - 2 * (1 - v) ** 2
            else:  # seldom
                v = mpmath.sqrt(v / 2) if v <= 0.5 else 1 - mpmath.sqrt((1 - v) / 2)
            if 0 < v < least:
                least = v
            if 0 < 1 - v < least:
                least = 1 - v
        return v, least


def _near_edges() -> st.SearchStrategy[float]:
    """Degrees anywhere, and within a few ulps or a tiny distance of 0, ½ and 1."""
    def ulps(base: float, k: int) -> float:
        return float(np.clip(base + k * np.spacing(base if base else 1.0), 0.0, 1.0))

    return st.one_of(st.floats(0, 1),
                     st.builds(ulps, st.sampled_from([0.5, 1.0]), st.integers(-40, 40)),
                     st.builds(lambda e: 1.0 - 2.0 ** -e, st.integers(1, 60)),
                     st.floats(0, 1e-10))


@SETTINGS_N(400)
@given(_near_edges(), st.lists(st.sampled_from(["very", "somewhat", "extremely", "seldom"]),
                               max_size=3), st.booleans())
def test_hedge_chains_are_accurate_relative_to_their_value(mu, hedges, negated) -> None:
    """norms.hedge_chain (the engine's literal rows) against 60-digit arithmetic: within a few
    roundings *relative to the result*, so a degree 1e-27 is not 0 (the old step-by-step
    1 − v lost everything below 2⁻⁵³). Chains whose values (or complements) pass below the
    normal doubles are left out: there a double has no relative accuracy to keep."""
    import mpmath

    chain = hedges + (["not"] if negated else [])
    got = float(norms.hedge_chain(np.array([mu]), chain)[0])
    want, least = _exact_chain(mu, chain)
    assume(least >= 2.0 ** -1000)
    assert 0.0 <= got <= 1.0
    with mpmath.workdps(60):
        err = abs(mpmath.mpf(got) - want)
        assert err <= 64 * EPS * want, (mu, chain, got, float(want))


def test_hedge_chain_matches_the_single_hedges_away_from_one() -> None:
    """Where no complement is involved the chain is the plain hedge, bit for bit."""
    x = np.linspace(0, 1, 1001)
    for h in ("very", "somewhat", "extremely", "seldom", "any"):
        assert np.array_equal(norms.hedge_chain(x, [h]), norms.HEDGES[h](x)) or h in (
            "extremely", "seldom")  # their upper branch now reads the carried complement
        assert np.max(np.abs(norms.hedge_chain(x, [h]) - norms.HEDGES[h](x))) <= 4 * EPS


# --- mom / som / lom / bisector: near-ties decided on exact values ----------------------------

TIES = {
    # tests/fuzz/known engine-35: algebraic sum 0.97 ⊕ 1.4e-16 rounds to 0.97, mom averaged
    # both plateaus (-14) where the exact maximum is the second one's (24)
    "engine-35": ("""system g35 { defuzzifier = mom  aggregation = algebraic_sum }
input x0 [-2.5, 2.5] { t1 = triangle(-2, -0.8, 0.8)  t2 = triangle(-0.8333333333333333, 0.8, 2) }
output y0 [-100, 100] { t0 = trapezoid(-100, -20, 50, 100)  t1 = trapezoid(-5, -5, 50, 70) }
rules { if x0 is t1 then y0 is t0
        if x0 is t2 then y0 is t1 }""", {"x0": -0.8333333333333331}),
    # engine-4: hamacher_product of a 5.6e-17 level is increasing in μ but rounds flat; som
    # took the first of the rounded maxima (-0.44) instead of the true maximum
    "engine-4": ("""system g4 { implication = hamacher_product  defuzzifier = som }
input x1 [-1, 1] { t1 = trapezoid(-0.5, 0.5, 1, 1) }
output y1 [-0.56, 3.14] { NB = triangle(-0.6, 1, 2) }
rules { if x1 is t1 then y1 is NB }""", {"x1": -0.49999999999999994}),
    # engine-153 with prod: a 1e-300 weight (the weak-level path), bisector's half reached
    # exactly (with min-max the bisector stays on the doubles, as the C: ties.applies)
    "engine-153": ("""system g153 { resolution = 100  implication = prod }
input x1 [-100, 100] { t6 = trapezoid(66.7, 100, 100, 100) }
output y0 [0, 1] defuzzifier bisector { t0 = trapezoid(0, 0.8, 0.9, 1) }
rules { if x1 is not t6 then y0 is t0 weight 1e-300 }""", {"x1": 74.88434179760992}),
}


@pytest.mark.parametrize("name", sorted(TIES))
def test_known_sampled_near_ties_agree_with_the_exact_reference(name: str) -> None:
    """The reproducers of tests/fuzz/known against the exact reference (tests/fuzz/reference,
    Fractions, no engine code), one point and inside a batch."""
    sys.path.insert(0, str(ROOT))
    from tests.fuzz.reference import Reference

    text, point = TIES[name]
    system = fuzzydsl.loads(text)
    out = system.outputs[0]
    want = Reference(system).evaluate(point).outputs[out.name].value
    scale = out.high - out.low
    assert abs(system.evaluate(point)[out.name] - float(want)) <= 1e-9 * scale
    rng = np.random.default_rng(3)
    cols = {k: np.concatenate([rng.uniform(v - 1e-3, v + 1e-3, 40), [v]]) for k, v in point.items()}
    got = Engine(system).evaluate(cols)[out.name][-1]
    assert abs(got - float(want)) <= 1e-9 * scale


TIE_IMPLICATIONS = ["prod", "hamacher_product", "einstein_product", "bounded_difference"]
TIE_AGGREGATIONS = ["max", "probor", "sum", "bounded_sum", "einstein_sum", "hamacher_sum"]


@SETTINGS_N(60)
@given(st.sampled_from(TIE_IMPLICATIONS), st.sampled_from(TIE_AGGREGATIONS),
       st.sampled_from(["mom", "som", "lom", "bisector"]),
       st.one_of(st.just(0.0), st.floats(-0.9, -1e-3), st.floats(1e-3, 0.9)),
       st.floats(0.05, 0.9), st.integers(-3, 3),
       st.sampled_from([21, 33, 101]))
def test_sampled_maxima_at_term_feet_agree_with_the_exact_reference(impl, agg, how, a, width,
                                                                    ulps, n) -> None:
    """Two overlapping terms, points a few ulps from a foot (degrees ~1e-16 next to ~1): the
    ties rounding creates are decided as the exact reference decides them. (Feet far from 0
    only: the reference rounds its rationals at 2⁻⁵¹² relative, so it cannot see a 1e-247
    degree next to 1 either.)"""
    sys.path.insert(0, str(ROOT))
    from tests.fuzz.reference import Reference

    b = min(a + width, 0.95)
    assume(b > a)
    text = (f"system t {{ implication = {impl}  aggregation = {agg}  resolution = {n} }}\n"
            f"input x [-1, 1] {{ p = triangle(-1, {_num(a)}, {_num(b)})  "
            f"q = triangle({_num(a)}, {_num(b)}, 1) }}\n"
            f"output y [0, 1] defuzzifier {how} {{ lo = trapezoid(0, 0.1, 0.6, 0.8)  "
            f"hi = trapezoid(0.2, 0.3, 0.7, 1) }}\n"
            f"rules {{ if x is p then y is lo\n  if x is q then y is hi }}\n")
    system = fuzzydsl.loads(text)
    x = float(a + ulps * np.spacing(a if a else 1.0))
    want = Reference(system).evaluate({"x": x}).outputs["y"].value
    assert abs(system.evaluate({"x": x})["y"] - float(want)) <= 1e-9, (x, text)


def test_known_engine_45_subnormal_level_with_a_non_max_aggregation() -> None:
    """tests/fuzz/known engine-45: x = 5e-324 gives a 1.5e-323 level; prod with the output term
    made products of a few subnormal units, so the centroid was 0.3 where the exact one is
    0.267. With one rule firing every aggregation is scale-free (S(0, μ) = μ), so the weak-level
    rescaling applies to drastic_sum & co. there as well."""
    sys.path.insert(0, str(ROOT))
    from tests.fuzz.reference import Reference

    for agg in ("drastic_sum", "probor", "einstein_sum", "hamacher_sum", "nilpotent_maximum"):
        system = fuzzydsl.loads(f"""system g45 {{ implication = prod  aggregation = {agg} }}
        input x2 [0, 1] {{ t1 = triangle(0, 0.3, 0.7) }}
        output y1 [-1, 1] {{ t2 = triangle(-1, 0.8, 1) }}
        rules {{ if x2 is t1 then y1 is t2 }}""")
        want = float(Reference(system).evaluate({"x2": 5e-324}).outputs["y1"].value)
        assert abs(system.evaluate({"x2": 5e-324})["y1"] - want) <= 2e-9, agg
        batch = Engine(system).evaluate({"x2": np.array([0.5, 5e-324, 0.1])})["y1"]
        assert abs(batch[1] - want) <= 2e-9, agg
