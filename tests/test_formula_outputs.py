"""Takagi-Sugeno formulas that read the outputs declared before their own (issue 16, fuzzylite's
``Function fabs(outputFx - trueFx)``): the values by hand, fuzzylite's "no value" (NaN) carried
through a formula, held values, the located refusals, and the generated C against the engine on
random systems with such formulas (gcc and clang, -std=c99 -Wall -Wextra -Werror -pedantic)."""

from __future__ import annotations

import random
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import fuzzydsl  # noqa: E402
from fuzzydsl.compile.c import generate_c  # noqa: E402
from fuzzydsl.engine import Engine  # noqa: E402
from fuzzydsl.errors import FuzzyError  # noqa: E402
from tests.compile.test_c_sequential import COMPILERS, _batch, _build, _cname  # noqa: E402

TWO = """system two { defuzzifier = weighted_average }
input u [0, 10] { lo hi = partition(triangle) }
output a [0, 10] { c1 = constant(2)  c2 = linear(0.5, 1) }
output b [-20, 20] default 0 { f = function(a * 2 - u)  g = constant(1) }
rules {
    if u is lo then a is c1, b is f
    if u is hi then a is c2, b is g
}
"""


def _by_hand(u: float) -> tuple[float, float]:
    """TWO at u: lo = 1 - u/10, hi = u/10 (two triangles); a, then b from a."""
    lo, hi = 1 - u / 10, u / 10
    a = (lo * 2 + hi * (0.5 * u + 1)) / (lo + hi)
    b = (lo * (a * 2 - u) + hi * 1) / (lo + hi)
    return a, b


def test_the_second_output_reads_the_first_by_hand() -> None:
    s = fuzzydsl.loads(TWO)
    assert s.sequential == "Takagi-Sugeno formulas that read outputs"
    u = np.array([0.0, 2.5, 5.0, 7.0, 10.0])
    got = s.evaluate({"u": u})
    for k, uk in enumerate(u):
        a, b = _by_hand(float(uk))
        assert abs(got["a"][k] - a) <= 1e-12 and abs(got["b"][k] - b) <= 1e-12, uk
        one = s.evaluate({"u": float(uk)})  # the one-point path
        assert abs(one["a"] - a) <= 1e-12 and abs(one["b"] - b) <= 1e-12, uk
    assert abs(_by_hand(2.5)[1] - 1.46875) <= 1e-15  # 0.75·(2·2.0625 − 2.5) + 0.25


NONE = """system none { defuzzifier = weighted_average }
input u [0, 10] { lo hi = partition(triangle) }
output a [0, 10] {A} { c = constant(4) }
output b [-20, 20] default 7 { f = function({F}) }
rules {
    if u is lo then a is c
    if u is any lo then b is f
}
"""


def _none(a_attrs: str = "", f: str = "a + 1") -> fuzzydsl.System:
    return fuzzydsl.loads(NONE.replace("{A}", a_attrs).replace("{F}", f))


def test_an_output_without_a_value_makes_the_formula_undefined() -> None:
    # u = 10: lo is 0, no rule concludes a and it has no default: fuzzylite's a is nan, so is
    # a + 1, and b takes its default (a fallback); u = 5: a = 4 (lo = 0.5), b = 5
    s = _none()
    got = s.evaluate({"u": np.array([5.0, 10.0])})
    assert list(got["b"]) == [5.0, 7.0] and list(got.fallback["b"]) == [False, True]
    assert list(got["a"]) == [4.0, 5.0] and list(got.fallback["a"]) == [False, True]
    # with a default the formula reads it: 2 + 1
    got = _none("default 2").evaluate({"u": np.array([5.0, 10.0])})
    assert list(got["b"]) == [5.0, 3.0] and list(got.fallback["b"]) == [False, False]
    # a held value is a value: the series 5, 10 holds a = 4 at 10, so b = 5 there too
    held = _none("lock_previous true")
    series = held.engine.evaluate({"u": np.array([10.0, 5.0, 10.0])},
                                  state=held.engine.new_state())
    assert list(series["a"]) == [5.0, 4.0, 4.0]  # nothing to hold at first: the middle
    assert list(series["b"]) == [7.0, 5.0, 5.0]
    assert list(series.fallback["b"]) == [True, False, False]


def test_an_undefined_formula_is_fuzzylites_no_value() -> None:
    # sqrt(a − 5) with a = 4 is NaN where b's rule fires: b has no value there (its default)
    s = _none(f="sqrt(a - 5)")
    got = s.evaluate({"u": np.array([5.0, 0.0])})
    assert list(got["b"]) == [7.0, 7.0] and list(got.fallback["b"]) == [True, True]
    s = _none(f="sqrt(a - 3)")
    assert s.evaluate({"u": 5.0})["b"] == 1.0


@pytest.mark.parametrize("formula, where, what", [
    ("b + 1", "4:45", "reads its own output"),
    ("z * 2", "4:45", "reads output 'z', declared after 'b'"),
    ("w * 2", "4:45", "unknown name 'w'"),
])
def test_an_output_not_yet_computed_is_refused_located(formula: str, where: str,
                                                       what: str) -> None:
    text = NONE.replace("{A}", "").replace("{F}", formula).replace(
        "rules {", "output z [0, 1] { k = constant(1) }\nrules {")
    with pytest.raises(FuzzyError) as err:
        fuzzydsl.loads(text, "s.fz")
    shown = err.value.render()
    assert f"s.fz:{where}:" in shown and what in shown, shown
    assert "^" in shown and "Traceback" not in shown


def test_fll_round_trip_keeps_the_formula() -> None:
    from fuzzydsl.interop.fll import dumps, loads

    s = fuzzydsl.loads(TWO)
    text = dumps(s).text
    assert "Function a * 2 - u" in text, text
    back = loads(text, "two.fll").system
    u = {"u": np.linspace(0, 10, 11)}
    assert np.array_equal(back.evaluate(u)["b"], s.evaluate(u)["b"])


# --- C against the engine, on random systems ---------------------------------------------------

#: formulas of an earlier output o and an input i: sqrt makes NaN where o < c (no value)
FORMULAS = ("{o} * {c} + {i}", "fabs({o} - {i})", "sqrt({o} - {c}) + {i}", "max({o}, {c}) - {i}",
            "{o} * {o} / 10 - {c}")


def _random_system(seed: int) -> str:
    rng = random.Random(seed)
    n_in = rng.choice((1, 2))
    ins = [f"u{i}" for i in range(n_in)]
    lines = ["system r%d { defuzzifier = weighted_average }" % seed]
    for name in ins:
        lines.append(f"input {name} [0, 10] {{ lo mid hi = partition(triangle) }}")
    outs: list[str] = []
    for k in range(rng.choice((2, 3))):
        name = f"y{k}"
        attrs = []
        if rng.random() < 0.5:
            attrs.append(f"default {rng.randint(-3, 3)}")
        if rng.random() < 0.4:
            attrs.append("lock_previous true")
        if rng.random() < 0.3:
            attrs.append("lock_range true")
        terms = [f"c = constant({rng.uniform(-5, 5):.3f})",
                 f"l = linear({', '.join(f'{rng.uniform(-1, 1):.3f}' for _ in ins)}, 1)"]
        for j in range(2 if outs else 0):
            f = rng.choice(FORMULAS).format(o=rng.choice(outs), i=rng.choice(ins),
                                            c=rng.randint(0, 4))
            terms.append(f"f{j} = function({f})")
        lines.append(f"output {name} [-6, 6] {' '.join(attrs)} {{ {'  '.join(terms)} }}")
        outs.append(name)
    rules = []
    for name in outs:
        # some input terms conclude nothing of an output: it has no value there
        for i in ins:
            for t in rng.sample(["lo", "mid", "hi"], rng.choice((1, 2, 3))):
                term = rng.choice(["c", "l"] + [f"f{j}" for j in range(2) if name != "y0"])
                rules.append(f"    if {i} is {t} then {name} is {term}")
    lines += ["rules {", *rules, "}"]
    return "\n".join(lines) + "\n"


@pytest.mark.skipif(not COMPILERS, reason="neither gcc nor clang")
def test_random_systems_with_formulas_of_outputs_match_in_c(tmp_path: Path) -> None:
    fell = undefined = held_none = 0
    for seed in range(12):
        system = fuzzydsl.loads(_random_system(seed))
        assert system.formula_outputs, seed
        read = set().union(*(t.formula_names for o in system.outputs for t in o.terms))
        held_none += any(o.name in read and o.lock_previous and o.default is None
                         for o in system.outputs)
        rng = np.random.default_rng(seed)
        X = rng.uniform(0, 10, (150, len(system.inputs)))
        X[::7] = np.round(X[::7])  # on the peaks: single terms fire, others not
        engine = Engine(system)
        got = engine.evaluate({v.name: X[:, i] for i, v in enumerate(system.inputs)},
                              state=engine.new_state(), firing=True)
        want = np.column_stack([np.asarray(got[o.name], dtype=float) for o in system.outputs])
        assert not np.isnan(want).any(), seed
        fell += sum(int(np.sum(got.fallback[o.name])) for o in system.outputs)
        # y1 without a value although a rule concluding it fired: its formula was undefined
        of_y1 = [r for r, rule in enumerate(system.rules)
                 if any(c.variable == "y1" for c in rule.consequents)]
        undefined += int(np.sum(got.fallback["y1"] & (got.firing[:, of_y1].sum(axis=-1) > 0)))
        files = generate_c(system, float_type="double", mode="exact")
        for cc in COMPILERS:
            lib = _build(files, cc, tmp_path / f"{seed}-{cc}")
            c = _batch(lib, _cname(files), X, len(system.outputs), "double")
            err = np.abs(c - want) / 12.0
            assert err.max() <= 1e-9, (seed, cc, float(err.max()),
                                       np.unravel_index(err.argmax(), err.shape))
    # the no-value paths were taken, and a formula read a held output that starts with none
    assert fell > 0 and undefined > 0 and held_none > 0, (fell, undefined, held_none)


def test_eval_says_the_formula_is_undefined(tmp_path: Path) -> None:
    import subprocess

    path = tmp_path / "n.fz"
    path.write_text(NONE.replace("{A}", "").replace("{F}", "sqrt(a - 5)"), encoding="utf-8")
    r = subprocess.run([sys.executable, "-m", "fuzzydsl.cli", "eval", str(path), "u=5"],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert "b = 7   (their formula is undefined here: its default)" in r.stdout, r.stdout
    assert "a = 4" in r.stdout, r.stdout


def test_completion_in_a_formula_offers_the_outputs_before() -> None:
    from fuzzydsl.lsp.complete import complete

    s = fuzzydsl.loads(TWO)
    at_b = TWO.index("a * 2")
    assert [i.label for i in complete(TWO[:at_b], s) if i.kind == "variable"] == ["x", "u", "a"]
    at_a = TWO.index("c1 = ")
    names = [i.label for i in complete(TWO[:at_a] + "z = function(", s) if i.kind == "variable"]
    assert names == ["x", "u"]  # a's own block: no output comes before it
    text = TWO + "input w [0, 1] { t = function("
    names = [i.label for i in complete(text, s) if i.kind == "variable"]
    assert "a" not in names and "b" not in names  # an input's formula reads no output


def test_a_type2_formula_reading_an_output_is_refused_located() -> None:
    text = TWO.replace("lo hi = partition(triangle)",
                       "lo = triangle(0, 0, 10, lower_scale=0.8)  "
                       "hi = triangle(0, 10, 10, lower_scale=0.8)")
    with pytest.raises(FuzzyError) as err:
        fuzzydsl.loads(text, "t2.fz")
    shown = err.value.render()
    assert "t2.fz:4:45:" in shown and "type-2" in shown and "reads output 'a'" in shown, shown
