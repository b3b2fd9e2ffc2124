"""What evaluate accepts: a mapping or an N×M array (evalfis's form); what it refuses (anything
that is not a real number, with one message naming the input); when it warns (clamping an input
that did not say out_of_range clamp)."""

from __future__ import annotations

import datetime
import decimal
import fractions
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import fuzzydsl
from fuzzydsl.compile import compile_lut

ROOT = Path(__file__).resolve().parents[1]
TEXT = """system t {{ and = min or = max implication = min aggregation = max defuzzifier = centroid {extra} }}
input e [-1, 1] {e_opt} {{ N Z P = partition(triangle) }}
input f [0, 2] out_of_range clamp {{ lo hi = partition(triangle) }}
output y [0, 1] default 0.5 {{ a b c = partition(triangle) }}
output z [-1, 1] default 0 {{ n p = partition(triangle) }}
rules {{
    if e is N then y is a, z is n
    if e is P and f is hi then y is c, z is p
    if e is Z or f is lo then y is b
}}
"""


def system(extra: str = "", e_opt: str = "") -> fuzzydsl.System:
    return fuzzydsl.loads(TEXT.format(extra=extra, e_opt=e_opt))


S = system()
TABLE = compile_lut(S, grid=11)
points = hnp.arrays(np.float64, st.tuples(st.integers(1, 12), st.just(2)),
                    elements=st.floats(-1, 1, allow_nan=False))


@settings(max_examples=60, deadline=None)
@given(points)
def test_an_n_by_m_array_is_the_mapping_of_its_columns(X: np.ndarray) -> None:
    got = S.evaluate(X)
    want = S.evaluate({"e": X[:, 0], "f": X[:, 1]})
    assert got.shape == (X.shape[0], 2)  # one column per output, in declaration order
    np.testing.assert_array_equal(got[:, 0], want["y"])
    np.testing.assert_array_equal(got[:, 1], want["z"])
    # a 1-D array is one point: the mapping of its numbers
    for x in X:
        one = S.evaluate(list(x))
        want1 = S.evaluate({"e": float(x[0]), "f": float(x[1])})
        assert one.shape == (2,)
        np.testing.assert_array_equal(one, [want1["y"], want1["z"]])


def test_the_lookup_table_takes_the_same_array() -> None:
    table = compile_lut(S, grid=11)
    X = np.array([[0.3, 0.2], [-0.7, 1.9], [1.0, 0.0]])
    assert table.evaluate(X).shape == (3, 2)
    np.testing.assert_array_equal(table.evaluate(X)[:, 1], table.evaluate(
        {"e": X[:, 0], "f": X[:, 1]})["z"])


@pytest.mark.parametrize("bad", [np.zeros((3, 3)), np.zeros((2, 1)), np.zeros(3), np.zeros((2, 2, 2))],
                         ids=lambda a: str(a.shape))
def test_an_array_of_the_wrong_shape_says_what_shape_is_expected(bad: np.ndarray) -> None:
    with pytest.raises(fuzzydsl.FuzzyValueError, match=r"one column per input \(e, f: 2\)"):
        S.evaluate(bad)


@pytest.mark.parametrize("value, words", [
    (10 ** 400, "integer of 401 digits"),
    (-(10 ** 309), "integer of 310 digits"),
    (1 + 2j, "complex"),
    (np.complex128(1), "complex"),
    ("0.3", "string"),
    (b"0.3", "bytes"),
    (datetime.datetime(2020, 1, 1), "datetime"),
    (np.datetime64("2020-01-01"), "date/time"),
    (True, "bool"),
    (np.array([True, False]), "bool"),
    (None, "None"),
    ([0.1, "x"], "str"),
    ([0.1, 10 ** 400], "index 1"),
    (np.array([1 + 1j, 2]), "complex"),
], ids=repr)
def test_a_value_that_is_not_a_real_number_is_refused_naming_the_input(value: object,
                                                                         words: str) -> None:
    for evaluator in (S, TABLE):  # the engine and the lookup table refuse alike
        for form in ({"e": value, "f": 0.5}, {"e": 0.5, "f": value}):
            name = "e" if form["e"] is value else "f"
            with pytest.raises(fuzzydsl.FuzzyValueError) as err:
                evaluator.evaluate(form)
            msg = err.value.message
            assert f"input '{name}' must be a real number" in msg and words in msg, msg
            assert "\n" not in msg


@pytest.mark.parametrize("value", [3, np.int64(-2), np.float32(0.25), fractions.Fraction(1, 3),
                                   decimal.Decimal("0.5"), [0.1, 0.2], np.arange(3)], ids=repr)
def test_real_numbers_of_any_type_are_read(value: object) -> None:
    got = S.evaluate({"e": value, "f": 0.5})
    want = S.evaluate({"e": np.asarray(value, dtype=float), "f": 0.5})
    np.testing.assert_array_equal(np.asarray(got["y"]), np.asarray(want["y"]))


def _caught(fn) -> list[warnings.WarningMessage]:
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        fn()
    return [x for x in w if issubclass(x.category, fuzzydsl.FuzzyRangeWarning)]


@settings(max_examples=40, deadline=None)
@given(hnp.arrays(np.float64, st.integers(1, 30), elements=st.floats(-5, 5, allow_nan=False)),
       hnp.arrays(np.float64, st.integers(1, 1), elements=st.floats(-5, 5, allow_nan=False)))
def test_clamping_warns_once_per_call_and_only_for_inputs_that_did_not_ask_for_it(
        e: np.ndarray, f: np.ndarray) -> None:
    out_e = int(np.sum((e < -1) | (e > 1)))
    caught = _caught(lambda: S.evaluate({"e": e, "f": f}))
    assert len(caught) == (1 if out_e else 0)  # f says out_of_range clamp: never a warning
    if out_e:
        msg = str(caught[0].message)
        assert "input 'e'" in msg and "'f'" not in msg
        assert (f"({out_e} values)" in msg) == (out_e > 1)
        assert caught[0].filename == __file__  # points at the caller, not into fuzzydsl
    # the clamped value is what the rules saw
    np.testing.assert_array_equal(S.evaluate({"e": e, "f": f})["y"],
                                  S.evaluate({"e": np.clip(e, -1, 1), "f": f})["y"])


def test_one_warning_for_several_inputs_and_none_when_the_file_says_clamp() -> None:
    loose = system(e_opt="")
    both = fuzzydsl.loads(TEXT.format(extra="", e_opt="").replace(" out_of_range clamp", ""))
    caught = _caught(lambda: both.evaluate({"e": 7.0, "f": -3.0}))
    assert len(caught) == 1 and "'e' = 7" in str(caught[0].message) and "'f' = -3" in str(
        caught[0].message)
    assert len(_caught(lambda: loose.evaluate({"e": 7.0, "f": 0.5}))) == 1
    assert not _caught(lambda: system(e_opt="out_of_range clamp").evaluate({"e": 7.0, "f": 9.0}))
    assert not _caught(lambda: system(extra="out_of_range = clamp").evaluate({"e": 7.0, "f": 9.0}))
    assert not _caught(lambda: loose.evaluate({"e": 1.0, "f": 0.0}))  # the edges are inside
    with pytest.raises(fuzzydsl.FuzzyValueError, match="outside its range"):
        system(e_opt="out_of_range error").evaluate({"e": 7.0, "f": 0.5})
    table = compile_lut(loose, grid=11)  # the table warns like the engine
    assert len(_caught(lambda: table.evaluate({"e": 7.0, "f": 0.5}))) == 1
    assert not _caught(lambda: table.evaluate({"e": 0.5, "f": 7.0}))


def test_the_paper_rule_bases_say_clamp_so_the_simulator_is_quiet() -> None:
    for name in ("fuzzy_pi", "angular_pi", "avoidance"):
        s = fuzzydsl.load(ROOT / "rules" / f"{name}.fz")
        far = {v.name: v.high + 10 for v in s.inputs}
        assert not _caught(lambda: s.evaluate(far))


def test_eval_firing_says_which_input_was_clamped(tmp_path: Path) -> None:
    f = tmp_path / "t.fz"
    f.write_text(TEXT.format(extra="", e_opt=""), encoding="utf-8")
    done = subprocess.run([sys.executable, "-m", "fuzzydsl.cli", "eval", str(f), "e=3", "f=-1",
                           "--firing"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "input e = 3 is outside [-1, 1]: clamped to 1" in done.stdout
    assert "input f = -1 is outside [0, 2]: clamped to 0" in done.stdout
    # rules count from 1: at e = 1, f = 0 only 'if e is Z or f is lo' (the third) fires
    assert "1 of 3 rules fired" in done.stdout and "rule   3" in done.stdout
    # the CLI shows the warning as one line of its own, not Python's file:line form
    assert done.stderr.count("fuzzyc: warning: input 'e' = 3") == 1 and "inputs.py" not in done.stderr
