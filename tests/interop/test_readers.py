"""The three readers: what each foreign construct becomes, and errors located in the foreign file."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

from interop_semantics import meaning  # noqa: E402

from fuzzydsl.engine import Engine  # noqa: E402
from fuzzydsl.errors import FuzzyError, FuzzySyntaxError, FuzzyValueError  # noqa: E402
from fuzzydsl.interop import fcl, fis, fll  # noqa: E402
from fuzzydsl.interop.common import LOST, NOTE, UnsupportedError  # noqa: E402
from fuzzydsl.membership import evaluate  # noqa: E402
from fuzzydsl.model import And, Is, Or  # noqa: E402

FIXTURES = Path(__file__).with_name("fixtures")


def read(name: str):
    path = FIXTURES / name
    mod = {".fis": fis, ".fcl": fcl, ".fll": fll}[path.suffix]
    return mod.loads(path.read_text(), str(path))


# --- the same system in three formats -----------------------------------------------------------


def test_one_system_in_three_formats_computes_the_same() -> None:
    """heater.fis/.fcl/.fll say the same thing; on a common grid (exact centroid) they agree."""
    systems = [read(n).system for n in ("heater.fis", "heater.fcl", "heater.fll")]
    rng = np.random.default_rng(3)
    at = {"temp": rng.uniform(0, 40, 500), "rate": rng.uniform(-2, 2, 500)}
    outs = [Engine(s, resolution="exact").evaluate(at)["power"] for s in systems]
    np.testing.assert_allclose(outs[1], outs[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(outs[2], outs[0], rtol=0, atol=1e-12)
    # the same outputs and rules (the ramps of heater.fcl are written as points), the .fll's
    # centroid being fuzzylite's midpoint rule on 1000 cells where the .fcl's is exact
    fll_exact = systems[2].model_copy(update={"settings": systems[2].settings.model_copy(
        update={"resolution": None, "sampling": "linspace"})})
    assert meaning(systems[1])[-3:-1] == meaning(fll_exact)[-3:-1]  # outputs, rules


def test_fis_carries_matlab_semantics() -> None:
    imp = read("heater.fis")
    s = imp.system
    assert s.settings.resolution == 101  # evalfis' numPts default
    assert s.output("power").default == 50  # the middle of [0, 100]: MATLAB's no-rule value
    r = s.rules
    assert isinstance(r[0].antecedent, And) and r[0].weight == 1.0
    assert isinstance(r[2].antecedent, Is) and r[2].weight == 0.8  # '2 0': rate takes no part
    assert r[3].antecedent.operands[1].negated  # '-1' is NOT falling
    assert isinstance(r[4].antecedent, Or)  # connective 2
    # gaussmf [σ c] → gaussian(c, σ); linzmf [a b] → falling ramp(b, a)
    assert s.input("temp").term("hot").params == (40.0, 5.0)
    assert s.input("rate").term("falling").params == (0.5, -1.5)
    assert all(l.severity == NOTE for l in imp.losses)


MATLAB = {  # MATLAB's own formula for each MF, to check the parameter mapping numerically
    "trimf": ([1, 3, 6], lambda x, a, b, c: np.maximum(np.minimum((x - a) / (b - a), (c - x) / (c - b)), 0)),
    "trapmf": ([1, 2, 4, 7], lambda x, a, b, c, d: np.clip(np.minimum((x - a) / (b - a), (d - x) / (d - c)), 0, 1)),
    "gaussmf": ([1.5, 4], lambda x, s, c: np.exp(-(x - c) ** 2 / (2 * s * s))),
    "gauss2mf": ([1, 3, 2, 6], lambda x, s1, c1, s2, c2: np.where(x < c1, np.exp(-(x - c1) ** 2 / (2 * s1 * s1)), 1) * np.where(x > c2, np.exp(-(x - c2) ** 2 / (2 * s2 * s2)), 1)),
    "gbellmf": ([2, 3, 5], lambda x, a, b, c: 1 / (1 + np.abs((x - c) / a) ** (2 * b))),
    "sigmf": ([2, 4], lambda x, a, c: 1 / (1 + np.exp(-a * (x - c)))),
    "dsigmf": ([5, 2, 5, 7], lambda x, a1, c1, a2, c2: 1 / (1 + np.exp(-a1 * (x - c1))) - 1 / (1 + np.exp(-a2 * (x - c2)))),
    "psigmf": ([2, 3, -5, 8], lambda x, a1, c1, a2, c2: 1 / (1 + np.exp(-a1 * (x - c1))) / (1 + np.exp(-a2 * (x - c2)))),
    "smf": ([1, 8], None), "zmf": ([1, 8], None), "pimf": ([1, 4, 5, 9], None),
    "linsmf": ([2, 6], lambda x, a, b: np.clip((x - a) / (b - a), 0, 1)),
    "linzmf": ([2, 6], lambda x, a, b: np.clip((b - x) / (b - a), 0, 1)),
}


def _smf(x, a, b):
    t = np.clip((x - a) / (b - a), 0, 1)
    return np.where(t <= 0.5, 2 * t * t, 1 - 2 * (1 - t) ** 2)


MATLAB["smf"] = (MATLAB["smf"][0], _smf)
MATLAB["zmf"] = (MATLAB["zmf"][0], lambda x, a, b: 1 - _smf(x, a, b))
MATLAB["pimf"] = (MATLAB["pimf"][0], lambda x, a, b, c, d: _smf(x, a, b) * (1 - _smf(x, c, d)))


@pytest.mark.parametrize("mf", MATLAB)
def test_every_matlab_membership_function(mf: str) -> None:
    params, formula = MATLAB[mf]
    text = (f"[System]\nName='m'\nType='mamdani'\nNumInputs=1\nNumOutputs=1\nNumRules=1\n"
            f"[Input1]\nName='x'\nRange=[0 10]\nNumMFs=1\nMF1='t':'{mf}',"
            f"[{' '.join(map(str, params))}]\n"
            "[Output1]\nName='y'\nRange=[0 1]\nNumMFs=1\nMF1='o':'trimf',[0 0.5 1]\n"
            "[Rules]\n1, 1 (1) : 1\n")
    s = fis.loads(text).system
    t = s.input("x").term("t")
    x = np.linspace(0, 10, 1001)
    np.testing.assert_allclose(evaluate(t.shape, t.params, x), formula(x, *params), atol=1e-12)
    again = fis.loads(fis.dumps(s).text).system
    assert again.input("x").term("t") == t  # and it is written back as the same MF


def test_fis_sugeno() -> None:
    text = ("[System]\nName='sg'\nType='sugeno'\nNumInputs=2\nNumOutputs=1\nNumRules=2\n"
            "AndMethod='prod'\nOrMethod='probor'\nImpMethod='prod'\nAggMethod='sum'\n"
            "DefuzzMethod='wtaver'\n"
            "[Input1]\nName='a'\nRange=[0 1]\nNumMFs=1\nMF1='lo':'trimf',[0 0 1]\n"
            "[Input2]\nName='b'\nRange=[0 1]\nNumMFs=1\nMF1='lo':'trimf',[0 0 1]\n"
            "[Output1]\nName='z'\nRange=[-10 10]\nNumMFs=2\nMF1='c':'constant',[3]\n"
            "MF2='l':'linear',[1 2 0.5]\n[Rules]\n1 1, 1 (1) : 1\n1 0, 2 (0.5) : 1\n")
    s = fis.loads(text).system
    assert s.output("z").is_sugeno and s.settings.defuzzifier == "weighted_average"
    assert s.output("z").default == 0
    a, b = 0.25, 0.5
    w1, w2 = (1 - a) * (1 - b), 0.5 * (1 - a)
    z = (w1 * 3 + w2 * (a + 2 * b + 0.5)) / (w1 + w2)
    assert s.evaluate({"a": a, "b": b})["z"] == pytest.approx(z, abs=1e-12)
    assert fis.loads(fis.dumps(s).text).system == s


FIS_HEAD = ("[System]\nName='e'\nType='mamdani'\nNumInputs=1\nNumOutputs=1\nNumRules=1\n"
            "[Input1]\nName='x'\nRange=[0 1]\nNumMFs=1\nMF1='a':'trimf',[0 0.5 1]\n"
            "[Output1]\nName='y'\nRange=[0 1]\nNumMFs=1\nMF1='b':'trimf',[0 0.5 1]\n[Rules]\n")


@pytest.mark.parametrize("text, kind, line, col, words", [
    (FIS_HEAD.replace("Range=[0 1]", "Range=[1 0]", 1), FuzzyValueError, 9, 7, "low < high"),
    (FIS_HEAD.replace("'trimf',[0 0.5 1]", "'trimf',[0 1]", 1), FuzzyValueError, 11, 5, "3 parameters"),
    (FIS_HEAD.replace("'trimf'", "'foomf'", 1), UnsupportedError, 11, 5, "foomf"),
    (FIS_HEAD + "2, 1 (1) : 1\n", FuzzyValueError, 18, 1, "out of range"),
    (FIS_HEAD + "1, -1 (1) : 1\n", UnsupportedError, 18, 4, "negative output"),
    (FIS_HEAD + "1, 1 (1.5) : 1\n", FuzzyValueError, 18, 7, "weight"),
    (FIS_HEAD + "1, 1 (1) : 3\n", FuzzyValueError, 18, 12, "connective"),
    (FIS_HEAD + "1 1, 1 (1) : 1\n", FuzzyValueError, 18, 1, "antecedent"),
    (FIS_HEAD.replace("NumMFs=1\nMF1='a'", "NumMFs=2\nMF1='a'", 1) + "1, 1 (1) : 1\n",
     FuzzyValueError, 10, 8, "NumMFs=2"),
    (FIS_HEAD.replace("AndMethod", "x") .replace("NumRules=1", "NumRules=1\nAndMethod='myand'", 1)
     + "1, 1 (1) : 1\n", UnsupportedError, 7, 11, "custom MATLAB function"),
    ("Name='x'\n", FuzzySyntaxError, 1, 1, "section header"),
])
def test_fis_errors_are_located(text: str, kind: type, line: int, col: int, words: str) -> None:
    with pytest.raises(kind) as info:
        fis.loads(text, "bad.fis")
    err = info.value
    assert (err.line, err.column) == (line, col), err.render()
    assert words in err.message
    assert err.render().startswith(f"bad.fis:{line}:{col}:")


# --- FCL -----------------------------------------------------------------------------------------


def test_fcl_fuzzylite_dialect() -> None:
    imp = read("generated_style.fcl")
    s = imp.system
    assert s.name == "pendulum_demo"  # 'pendulum-demo' made an identifier, reported
    assert any(l.severity == NOTE and "renamed" in l.message for l in imp.losses)
    assert any(l.severity == LOST and "nan" in l.message for l in imp.losses)
    assert s.rules[2].antecedent.operands[1].hedges == ("very",)
    assert s.input("angle").term("small").shape == "bell"


@pytest.mark.parametrize("text, line, col, words", [
    ("FUNCTION_BLOCK f\nVAR_INPUT x : REAL; END_VAR\nFUZZIFY y\nEND_FUZZIFY\n", 3, 9, "not declared"),
    ("FUNCTION_BLOCK f\nVAR_INPUT x : REAL END_VAR\n", 2, 20, "expected ';'"),
    ("FUNCTION_BLOCK f\nVAR_INPUT x : REAL; END_VAR\nFUZZIFY x\n  TERM a := blob 1 2;\n", 4, 13, "blob"),
    ("FUNCTION_BLOCK f\nVAR_INPUT x : REAL; END_VAR\nVAR_OUTPUT y : REAL; END_VAR\n"
     "FUZZIFY x\n RANGE := (0 .. 1);\n TERM a := trian 0 0.5 1;\nEND_FUZZIFY\n"
     "DEFUZZIFY y\n RANGE := (0 .. 1);\n TERM b := trian 0 0.5 1;\n METHOD : COG;\nEND_DEFUZZIFY\n"
     "RULEBLOCK r\n RULE 1 : IF x IS c THEN y IS b;\nEND_RULEBLOCK\nEND_FUNCTION_BLOCK\n",
     14, 19, "no term 'c'"),
    ("FUNCTION_BLOCK f\n(* never closed\n", 2, 1, "comment"),
])
def test_fcl_errors_are_located(text: str, line: int, col: int, words: str) -> None:
    with pytest.raises(FuzzyError) as info:
        fcl.loads(text, "bad.fcl")
    err = info.value
    assert (err.line, err.column) == (line, col), err.render()
    assert words in err.message


# --- FLL -----------------------------------------------------------------------------------------


def test_fll_reads_back_the_exporters_conventions() -> None:
    """fll.to_fll writes lock-range with a '# fuzzydsl: out_of_range error' comment, singletons
    as 'Rectangle v v' and an exact centroid as Centroid 1000 marked '# fuzzydsl: exact
    centroid' (fuzzylite reads the midpoint rule): all come back."""
    from fuzzydsl.loading import loads

    s = loads("system s { out_of_range = error }\ninput x [0, 1] { a = singleton(0.5) b = ramp(0, 1) }\n"
              "output y [0, 1] default 0 { c = triangle(0, 0.5, 1) }\n"
              "rules { if x is a then y is c\n if x is b then y is c }\n")
    back = fll.loads(fll.dumps(s).text).system
    assert back.input("x").out_of_range == "error"
    assert back.input("x").term("a").shape == "singleton"
    assert back.output("y").resolution is None and back.settings.resolution is None
    assert back.settings.sampling == "linspace"  # nothing sampled: the default stays


@pytest.mark.parametrize("body, line, col, words", [
    ("InputVariable: x\n  range: 0 1\n  term: a Wavy 0.5 0.2\n", 3, 11, "Wavy"),
    ("InputVariable: x\n  range: 0 1\n  term: a Triangle 0 0.5 1 0.5\n", 3, 28, "height 0.5"),
    ("InputVariable: x\n  range: 0 1\n  term: a Triangle 0 0.5 1\n"
     "OutputVariable: y\n  range: 0 1\n  defuzzifier: Centroid\n  aggregation: Maximum\n"
     "  term: b Triangle 0 0.5 1\nRuleBlock: r\n  implication: Minimum\n"
     "  rule: if x is a then y is any b\n", 11, 29, "'any' on a consequent"),
    ("InputVariable: x\n  range: 0 1\n  term: a Triangle 0 0.5 1\n"
     "OutputVariable: y\n  range: 0 1\n  defuzzifier: Centroid\n  aggregation: Maximum\n"
     "  term: b Triangle 0 0.5 1\nRuleBlock: r\n  implication: Minimum\n"
     "  rule: if x is q then y is b\n", 11, 17, "no term 'q'"),
    ("InputVariable: x\n  range: 0 1\n  colour: red\n", 3, 3, "unknown key"),
])
def test_fll_errors_are_located(body: str, line: int, col: int, words: str) -> None:
    with pytest.raises(FuzzyError) as info:
        fll.loads("Engine: e\n" + body, "bad.fll")
    err = info.value
    assert (err.line, err.column) == (line + 1, col), err.render()
    assert words in err.message
