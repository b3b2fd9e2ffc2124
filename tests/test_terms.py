"""Issue 16's terms (arc, binary, concave, semi_ellipse, function) through the pipeline, on cases
the tests did not choose: random parameters and points (hypothesis and seeded draws), each
checked against the exact reference evaluator (tests/fuzz/reference, which shares no code with
the engine), generated C (double and float, gcc), and pyfuzzylite 8.0.6 in the peers venv.

A degree is observed through a Takagi-Sugeno output: ``if x is t then y is one`` with
``constant(1)`` and ``weighted_sum`` makes y = μ_t(x) exactly in every backend.
"""

from __future__ import annotations

import math
import random
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import fuzzydsl  # noqa: E402
from fuzzydsl import membership  # noqa: E402
from fuzzydsl.errors import FuzzyError  # noqa: E402
from tests.fuzz import check_c, check_peers  # noqa: E402
from tests.fuzz.generate import RandomChooser, _Anchors, _formula_of_x  # noqa: E402
from tests.fuzz.reference import formula as ref_formula  # noqa: E402
from tests.fuzz.reference import shapes as ref_shapes  # noqa: E402

SHAPES4 = ("arc", "binary", "concave", "semi_ellipse")
DEGREE_TOL = 1e-14  # engine against the exact reference: a few roundings of a degree
FLOAT_TOL = 2e-5  # float C against the engine on the float-rounded system
PEER_TOL = 1e-7  # pyfuzzylite's r² − (x − c)² cancels near a foot: √ε·r ≈ 1e-8 there


def _params(rng: random.Random, shape: str, lo: float, hi: float) -> tuple[float, float]:
    a, b = sorted(rng.uniform(lo - 0.2 * (hi - lo), hi + 0.2 * (hi - lo)) for _ in range(2))
    if b - a < 1e-6 * (hi - lo):
        b = a + 0.1 * (hi - lo)
    if shape == "semi_ellipse":
        return a, b
    if shape == "binary":
        return a, a + rng.choice((1.0, -1.0, 1e-3, -1e-3, 1e6, -1e6))
    return (a, b) if rng.random() < 0.5 else (b, a)


def _points(rng: random.Random, p: tuple[float, ...], lo: float, hi: float) -> list[float]:
    xs = {lo, hi, 0.5 * (lo + hi)} | {rng.uniform(lo, hi) for _ in range(12)}
    for v in p:
        if lo <= v <= hi:
            xs |= {v, math.nextafter(v, -math.inf), math.nextafter(v, math.inf)}
    return sorted(x for x in xs if lo <= x <= hi)


def _system(shapes_params: list[tuple[str, str]], lo: float = 0.0, hi: float = 1.0) -> str:
    """One input u, one Sugeno output per term whose value is that term's degree (the input is
    not called x: fuzzylite's Function reserves that name)."""
    terms = "\n".join(f"    t{k} = {call}" for k, (_, call) in enumerate(shapes_params))
    outs = "\n".join(f"output y{k} [0, 1] default 0 {{ one = constant(1) }}"
                     for k in range(len(shapes_params)))
    rules = "\n".join(f"    if u is t{k} then y{k} is one" for k in range(len(shapes_params)))
    return (f"system s {{ defuzzifier = weighted_sum }}\ninput u [{lo!r}, {hi!r}] {{\n{terms}\n}}\n"
            f"{outs}\nrules {{\n{rules}\n}}\n")


def _load(text: str) -> "fuzzydsl.System":
    """Parse and validate the model, without the linter's judgement (random terms may well lie
    outside the range: that is a lint finding, not a wrong number)."""
    return fuzzydsl.loads(text, "t.fz", validate=False)


# --- engine against the reference, shape by shape ---------------------------------------------


finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)


@settings(max_examples=300, deadline=None)
@given(shape=st.sampled_from(SHAPES4), a=finite, b=finite, x=finite)
def test_shapes_match_the_exact_reference(shape: str, a: float, b: float, x: float) -> None:
    if shape == "semi_ellipse":
        a, b = min(a, b), max(a, b)
    if a == b or (shape == "semi_ellipse" and not a < b):
        return
    xs = [x, a, b, math.nextafter(a, math.inf), math.nextafter(b, -math.inf), (a + b) / 2]
    got = membership.evaluate(shape, (a, b), np.array(xs))
    for xv, g in zip(xs, got):
        want = ref_shapes.mu(shape, (Fraction(a), Fraction(b)), Fraction(xv))
        assert abs(float(g) - float(want)) <= DEGREE_TOL, (shape, a, b, xv, g, float(want))


def test_shapes_refuse_degenerate_parameters_located() -> None:
    for call, says in (("arc(0.3, 0.3)", "start and end must differ"),
                       ("binary(0.5, 0.5)", "direction must lie above start"),
                       ("concave(0.2, 0.2)", "inflection and end must differ"),
                       ("semi_ellipse(0.6, 0.2)", "start < end")):
        text = _system([("", call)])
        with pytest.raises(FuzzyError) as err:
            _load(text)
        shown = err.value.render() if hasattr(err.value, "render") else str(err.value)
        assert says in shown and "t.fz:3:10" in shown, shown


# --- function terms ---------------------------------------------------------------------------


def _random_formulas(n: int, seed: int) -> list[tuple[str, float, float]]:
    out = []
    for k in range(n):
        ch = RandomChooser(seed + k)
        lo = ch.choice((0.0, -1.0, -50.0, 1000.0))
        hi = lo + ch.choice((1.0, 2.0, 100.0))
        out.append((_formula_of_x(ch, _Anchors(ch, lo, hi)), lo, hi))
    return out


@pytest.mark.parametrize("formula, lo, hi", _random_formulas(40, 7000))
def test_function_terms_match_the_reference(formula: str, lo: float, hi: float) -> None:
    system = _load(_system([("function", f"function({formula})")], lo, hi))
    tree = ref_formula.parse(system.inputs[0].terms[0].formula)  # the model's canonical text
    assert tree == ref_formula.parse(formula)  # reads as what was written
    rng = random.Random(formula)
    xs = _points(rng, (), lo, hi)
    got = system.evaluate({"u": np.array(xs)})["y0"]
    for xv, g in zip(xs, got):
        want = ref_formula.degree(ref_formula.evaluate(tree, {"x": Fraction(xv)}))
        assert abs(float(g) - float(want)) <= 1e-12, (formula, xv, g, float(want))


def test_function_precedence_and_operators() -> None:
    cases = {"-x^2": -0.49, "2^3^2 * x / 512": 0.7, "x - 1 - 1": -1.3, "x % 0.3": 0.1,
             "fmod(0 - x, 0.3)": -0.1, "round(2.5) + round(3.5)": 6.0, "min(x, 0.5)": 0.5,
             "max(x, 0.5)": 0.7, "gt(x, 0.7) + ge(x, 0.7) + eq(x, 0.7)": 2.0, "2 ** -1": 0.5,
             "--x": 0.7, "pi - pi + e - e": 0.0, "atan2(x, 1)": math.atan2(0.7, 1)}
    from fuzzydsl import formula as f

    for text, want in cases.items():
        root = f.parse(text)
        got = float(f.evaluate(root, {"x": np.float64(0.7)}))
        assert abs(got - want) <= 1e-15, (text, got, want)
        assert f.parse(f.text(root)) == root, text  # the canonical text reads back the same


@pytest.mark.parametrize("formula, col, says", [
    ("sinn(x)", 22, "unknown function 'sinn'"),
    ("pow(x)", 22, "pow(...) takes 2 arguments, got 1"),
    ("x + y", 26, "unknown name 'y'"),
    ("2 * )", 26, "unexpected ')'"),
    ("sin", 22, "'sin' is a function"),
])
def test_function_errors_point_inside_the_formula(formula: str, col: int, says: str) -> None:
    text = ("system s {}\ninput x [0, 1] {\n"
            f"    a = triangle(0, 0.5, 1)\n    right = function({formula})\n}}\n"
            "output y [0, 1] { lo = triangle(0, 0, 1) }\nrules { if x is a then y is lo }\n")
    with pytest.raises(FuzzyError) as err:
        fuzzydsl.loads(text, "e.fz")
    shown = err.value.render()
    assert f"e.fz:4:{col}:" in shown and says in shown, shown
    caret = shown.splitlines()[2]
    assert caret.index("^") == col - 1 + 4, shown  # the source line is shown indented by 4


def test_sugeno_function_reads_the_inputs_only() -> None:
    ok = ("system s { defuzzifier = weighted_average }\ninput u [0, 10] { lo hi = partition() }\n"
          "input v [0, 1] { a = triangle(0, 0, 1) }\n"
          "output z [-5, 5] default 0 { f = function(sin(u) + v^2)  c = constant(1) }\n"
          "rules { if u is lo then z is f\n if u is hi then z is c }\n")
    s = fuzzydsl.loads(ok)
    u, v = np.array([0.0, 2.5, 7.5]), np.array([0.5, 0.25, 1.0])
    w_lo = np.clip(1 - u / 10, 0, 1)
    want = (w_lo * (np.sin(u) + v ** 2) + (1 - w_lo) * 1.0) / 1.0
    got = s.evaluate({"u": u, "v": v})["z"]
    assert np.allclose(got, want, rtol=0, atol=1e-14)
    for i in range(3):  # the one-point path
        assert abs(s.evaluate({"u": float(u[i]), "v": float(v[i])})["z"] - want[i]) <= 1e-14
    with pytest.raises(FuzzyError, match="reads the inputs"):
        fuzzydsl.loads(ok.replace("v^2", "w^2"))
    with pytest.raises(FuzzyError, match="not both"):
        fuzzydsl.loads(ok.replace("v^2", "x"))


# --- C (double and float) ---------------------------------------------------------------------


def _c_cases(seed: int) -> list[tuple[str, str]]:
    rng = random.Random(seed)
    items = []
    for k in range(24):
        shape = SHAPES4[k % 4]
        a, b = _params(rng, shape, 0.0, 1.0)
        items.append((shape, f"{shape}({a!r}, {b!r})"))
    for formula, lo, hi in _random_formulas(8, 9100):
        if lo == 0.0 and hi == 1.0:
            items.append(("function", f"function({formula})"))
    return items


def _float_text(text: str) -> str:
    """Every number of the system rounded to a float32 (what float C holds)."""
    import re

    return re.sub(r"(?<![\w.])\d+\.\d+(?:e[+-]?\d+)?|\d+e[+-]?\d+",
                  lambda m: repr(float(np.float32(float(m.group())))), text)


@pytest.mark.skipif(check_c.CC is None, reason="no C compiler (gcc or cc) on this machine")
@pytest.mark.parametrize("real", ["double", "float"])
def test_generated_c_matches_the_engine(real: str, tmp_path: Path) -> None:
    text = _system(_c_cases(11))
    if real == "float":
        text = _float_text(text)
    system = _load(text)
    rng = random.Random(5)
    xs = sorted({rng.random() for _ in range(60)} | {0.0, 1.0, 0.5})
    params = [p for t in system.inputs[0].terms if t.shape != "function" for p in t.params]
    xs = sorted(set(xs) | {v for p in params if 0 <= p <= 1
                           for v in (p, math.nextafter(p, 2), math.nextafter(p, -1))})
    if real == "float":
        xs = sorted({float(np.float32(v)) for v in xs})
    built, fails, refused = check_c.build([("k", system)], real, tmp_path)
    assert not fails and not refused, (fails, refused)
    res = check_c.evaluate(built, {"k": [{"u": v} for v in xs]})["k"]
    assert "values" in res, res
    ours = system.evaluate({"u": np.array(xs)})
    tol = DEGREE_TOL if real == "double" else FLOAT_TOL
    for o, out in enumerate(system.outputs):
        got = np.array([row[o] for row in res["values"]])
        want = np.asarray(ours[out.name])
        bad = np.abs(got - want) > tol
        assert not bad.any(), (out.name, system.inputs[0].terms[o].shape,
                               np.array(xs)[bad][:3], got[bad][:3], want[bad][:3])


EVERY_FUNCTION = ("sin(u) + cos(u) + tan(u) + asin(u) + acos(u) + atan(u) + sinh(u) + cosh(u) + "
                  "tanh(u) + asinh(u) + acosh(1 + u) + atanh(u / 2) + exp(u) + log(1 + u) + "
                  "log10(1 + u) + log1p(u) + sqrt(u) + abs(u - 0.5) + fabs(0.5 - u) + floor(3 * u)"
                  " + ceil(3 * u) + round(4 * u) + pow(u, 2.5) + atan2(u, 0.5) + fmod(u, 0.3) + "
                  "u % 0.3 + min(u, 0.4) + max(u, 0.6) + gt(u, 0.5) + ge(u, 0.5) + lt(u, 0.5) + "
                  "le(u, 0.5) + eq(u, 0.5) + neq(u, 0.5) + e - pi + u^2 + u**-1 * 0.01 + -u^2 + "
                  "2^3^0.5")
SUGENO_ALL = ("system all { defuzzifier = weighted_sum }\ninput u [0.01, 1] { a = triangle(0, 0, 2) }"
              f"\noutput z [-100, 100] default 0 {{ f = function({EVERY_FUNCTION}) }}\n"
              "rules { if u is a then z is f }\n")


@pytest.mark.skipif(check_c.CC is None, reason="no C compiler (gcc or cc) on this machine")
@pytest.mark.parametrize("real", ["double", "float"])
def test_every_function_in_c_matches_the_engine_and_the_reference(real: str,
                                                                   tmp_path: Path) -> None:
    system = _load(SUGENO_ALL)
    rng = random.Random(3)
    xs = sorted({float(np.float32(rng.uniform(0.01, 1))) for _ in range(50)} | {0.5, 0.25})
    tree = ref_formula.parse(EVERY_FUNCTION)
    ours = np.asarray(system.evaluate({"u": np.array(xs)})["z"])
    for xv, o in zip(xs, ours):
        want = ref_formula.evaluate(tree, {"u": Fraction(xv)}) * (1 - Fraction(xv) / 2)  # μ_a
        assert abs(float(o) - float(want)) <= 1e-12 * max(1.0, abs(float(want))), (xv, o)
    built, fails, refused = check_c.build([("k", system)], real, tmp_path)
    assert not fails and not refused, (fails, refused)
    got = np.array([row[0] for row in check_c.evaluate(built, {"k": [{"u": v} for v in xs]})["k"]
                    ["values"]])
    tol = 1e-12 if real == "double" else 1e-4
    assert np.all(np.abs(got - ours) <= tol * np.maximum(1.0, np.abs(ours))), (got - ours)


@pytest.mark.skipif(check_c.CC is None, reason="no C compiler")
@pytest.mark.parametrize("cc", ["gcc", "clang"])
@pytest.mark.parametrize("real", ["double", "float"])
def test_generated_c_is_warning_free(cc: str, real: str, tmp_path: Path) -> None:
    import shutil
    import subprocess

    from fuzzydsl.compile.c import generate_c, write_c

    if shutil.which(cc) is None:
        pytest.skip(f"no {cc}")
    text = _system(_c_cases(12) + [("function", "function(x % 0.5 + min(x, 0.2) - max(0, x) "
                                                "+ fmod(x, 0.3) + floor(x) * round(x))")])
    files = generate_c(_load(text), float_type=real, mode="exact")
    files.update(generate_c(_load(SUGENO_ALL), float_type=real, mode="exact"))
    write_c(files, tmp_path)
    for name in files:
        if name.endswith(".c"):
            r = subprocess.run([cc, "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-c",
                                str(tmp_path / name), "-o", str(tmp_path / "o.o")],
                               capture_output=True, text=True)
            assert r.returncode == 0, r.stderr


# --- pyfuzzylite ------------------------------------------------------------------------------


def test_pyfuzzylite_agrees_on_every_new_term() -> None:
    why = check_peers.available()
    if why:
        pytest.skip(why)
    items = _c_cases(13)
    system = _load(_system(items))
    rng = random.Random(17)
    pts = [{"u": v} for v in sorted({rng.random() for _ in range(80)} | {0.0, 1.0})]
    job, refused = check_peers.prepare("terms", system, pts)
    assert refused is None, refused
    theirs = check_peers.run([job])["terms"]
    assert "error" not in theirs, theirs
    ours = system.evaluate({"u": np.array([p["u"] for p in pts])})
    for k, out in enumerate(system.outputs):
        t = np.array([0.0 if v is None else v for v in theirs["outputs"][out.name]])
        bad = np.abs(t - np.asarray(ours[out.name])) > PEER_TOL
        assert not bad.any(), (items[k], np.array([p["u"] for p in pts])[bad][:3])


# --- formats, fmt, editors --------------------------------------------------------------------


def test_fll_round_trip_keeps_every_term(tmp_path: Path) -> None:
    from fuzzydsl.interop.fll import read, to_fll

    items = _c_cases(14) + [("function", "function(-x^2 + 2 * x)")]
    system = _load(_system(items))
    text = to_fll(system)
    assert "Binary" in text and ("inf" in text) and "Function 0 - x^2 + 2 * x" in text
    back = read.loads(text).system  # readers do not lint
    xs = np.linspace(0, 1, 257)
    a, b = system.evaluate({"u": xs}), back.evaluate({"u": xs})
    for out in system.outputs:
        assert np.array_equal(np.asarray(a[out.name]), np.asarray(b[out.name])), out.name
    for t, u in zip(system.inputs[0].terms, back.inputs[0].terms):
        if t.shape != "function":
            assert (t.shape, t.params) == (u.shape, u.params) or t.shape == "binary"


def test_fll_reads_an_output_declared_before_and_refuses_one_after_with_its_place() -> None:
    from fuzzydsl.interop.fll import read

    text = ("Engine: e\nInputVariable: a\n  range: 0 1\n  term: lo Triangle 0 0 1\n"
            "OutputVariable: y\n  range: 0 1\n  defuzzifier: WeightedAverage\n  default: 0\n"
            "  term: c Constant 0.25\nOutputVariable: d\n  range: 0 1\n"
            "  defuzzifier: WeightedAverage\n  default: 0\n  term: f Function fabs(y - a)\n"
            "RuleBlock:\n  rule: if a is lo then y is c and d is f\n")
    system = read.loads(text, "e.fll").system
    assert system.sequential == "Takagi-Sugeno formulas that read outputs"
    # a = 0.5: lo fires at 0.5; y = 0.25, so d = |0.25 - 0.5|
    assert abs(system.evaluate({"a": 0.5})["d"] - 0.25) <= 1e-15
    # d before y: d's formula would read a value not yet computed
    swapped = text.replace("OutputVariable: y", "OutputVariable: t").replace(
        "OutputVariable: d", "OutputVariable: y").replace("OutputVariable: t", "OutputVariable: d")
    swapped = swapped.replace("term: c Constant 0.25", "term: f Function fabs(y - a)", 1)
    swapped = swapped.replace("term: f Function fabs(y - a)\nRule", "term: c Constant 0.25\nRule")
    swapped = swapped.replace("then y is c and d is f", "then d is f and y is c")
    with pytest.raises(FuzzyError) as err:
        read.loads(swapped, "e.fll")
    shown = err.value.render()
    assert "e.fll:9:25:" in shown and "reads output 'y', declared after 'd'" in shown, shown
    assert "Traceback" not in shown


def test_fis_and_fcl_say_why_they_cannot_hold_a_term() -> None:
    from fuzzydsl.interop.common import UnsupportedError
    from fuzzydsl.interop.fcl.write import dumps as fcl
    from fuzzydsl.interop.fis.write import dumps as fis

    for call in ("arc(0.2, 0.8)", "semi_ellipse(0, 1)", "function(x)"):
        system = _load(_system([("", call)]).replace("weighted_sum", "weighted_average"))
        with pytest.raises((UnsupportedError, FuzzyError)) as err:
            fis(system)
        assert "MATLAB has no membership function" in str(err.value)
    system = _load(_system([("", "function(x)")]))
    with pytest.raises((UnsupportedError, FuzzyError), match="FCL has no function"):
        fcl(system)
    assert "Arc 0.2 0.8" in fcl(_load(_system([("", "arc(0.2, 0.8)")]))).text


def test_fmt_round_trip_is_idempotent() -> None:
    from fuzzydsl.fmt import format_text

    text = _system(_c_cases(15)) + "# a comment\n"
    once = format_text(text)
    assert format_text(once) == once
    assert _load(once) == _load(text)


def test_highlight_and_completion_know_the_new_forms() -> None:
    from pygments.token import Name

    from fuzzydsl.highlight import FzLexer
    from fuzzydsl.lsp.complete import complete

    toks = list(FzLexer().get_tokens("a = arc(0, 1)\nb = function(sin(x) ^ 2 ** 1 % 3 * -x + 1)\n"))
    from pygments.token import Error

    assert not [v for t, v in toks if t is Error]
    builtins = {v for t, v in toks if t is Name.Builtin}
    assert {"arc", "function"} <= builtins
    labels = {i.label for i in complete("input x [0, 1] {\n  a = ", None)}
    assert set(SHAPES4) | {"function"} <= labels
    inside = {i.label for i in complete("input x [0, 1] {\n  a = function(sin(", None)}
    assert {"atan2", "pi", "x"} <= inside and "triangle" not in inside


def test_lookup_table_and_fixed_point_name_the_steps() -> None:
    from fuzzydsl.compile.jumps import static_jumps
    from fuzzydsl.ir import lower

    s = _load(_system([("", "binary(0.25, 1)"), ("", "function(gt(x, 0.625) * x)")]))
    found = {j.cause.split("'")[1] + "." + j.cause.split("'")[2].strip(".").split()[0]: j.at
             for j in static_jumps(s, lower(s))}
    at = sorted(v for a in found.values() for v in a)
    assert at[0] == 0.25 and abs(at[1] - 0.625) <= 1e-12, found


def test_a_pickled_system_evaluates_its_formulas_in_another_process(tmp_path: Path) -> None:
    import pickle
    import subprocess

    text = _system([("", "function(0.5 + 0.5 * sin(7 * x))")])
    (tmp_path / "s.pkl").write_bytes(pickle.dumps(_load(text)))  # before its engine is cached
    want = float(_load(text).evaluate({"u": 0.3})["y0"])
    code = ("import pickle, sys; s = pickle.loads(open(sys.argv[1], 'rb').read()); "
            "print(repr(float(s.evaluate({'u': 0.3})['y0'])))")
    r = subprocess.run([sys.executable, "-c", code, str(tmp_path / "s.pkl")], capture_output=True,
                       text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert float(r.stdout) == want


def test_fll_export_refuses_a_variable_named_x_beside_function_terms() -> None:
    from fuzzydsl.interop.fll import to_fll

    text = _system([("", "function(x)")]).replace("input u", "input x").replace("if u is",
                                                                               "if x is")
    with pytest.raises(FuzzyError) as err:
        to_fll(_load(text))
    assert "reserves the name 'x'" in err.value.render() and ":2:7:" in err.value.render()
