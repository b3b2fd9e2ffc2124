"""Damaged .fis / .fcl / .fll files: each either imports into a system whose printed .fz reads
back, or is refused at the place in the imported file that is wrong, never with a traceback.

The reproducers of issue 11 (item 9) first, then properties over arbitrary number tokens put
where the heater fixtures have numbers, checked with the fuzzer's oracle (``file_check``).
"""

from __future__ import annotations

import contextlib
import io
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "fuzz"))

import file_check  # noqa: E402

from fuzzydsl.cli import main  # noqa: E402
from fuzzydsl.errors import FuzzyError  # noqa: E402
from fuzzydsl.interop.formats import FORMATS  # noqa: E402

FIXTURES = Path(__file__).with_name("fixtures")
HEATER = {f: (FIXTURES / f"heater.{f}").read_text(encoding="utf-8") for f in ("fis", "fcl", "fll")}


def refusal(fmt: str, text: str) -> FuzzyError:
    with pytest.raises(FuzzyError) as info:
        FORMATS["." + fmt].load(text, f"in.{fmt}")
    err = info.value
    assert file_check.located_problem(err, f"in.{fmt}", text) is None, err.render()
    return err


def at(text: str, err: FuzzyError) -> str:
    """The text under the error's caret."""
    line = text.splitlines()[err.line - 1]
    return line[err.column - 1:]


# --- the reproducers ---------------------------------------------------------------------------


@pytest.mark.parametrize("value", ["1e309", "inf", "nan", "-1", "2.5", "1_0", "٣", "0x2"])
def test_fis_counts_are_whole_numbers(value: str) -> None:
    # was OverflowError / ValueError in fis._int for 1e309, inf, nan
    text = HEATER["fis"].replace("NumInputs=2", f"NumInputs={value}")
    err = refusal("fis", text)
    assert err.line == 7 and at(text, err).startswith(value)


@pytest.mark.parametrize("index", ["inf", "nan", "1e400", "-1e400", "x", "1.5"])
def test_fis_rule_indices(index: str) -> None:
    text = HEATER["fis"].replace("2 0, 2 (0.8) : 1", f"2 {index}, 2 (0.8) : 1")
    err = refusal("fis", text)
    assert at(text, err).startswith(index), err.render()


@pytest.mark.parametrize("number", ["1e309", "-1e309", "inf", "nan", "Infinity"])
def test_non_finite_parameters_are_refused_where_written(number: str) -> None:
    # was ValueError in printer.number: the importer let inf into the model
    cases = {"fis": ("[5 40]", f"[5 {number}]"), "fll": ("Gaussian 40.000", f"Gaussian {number}"),
             "fcl": None}
    for fmt, edit in cases.items():
        if edit is None:
            continue
        text = HEATER[fmt].replace(*edit)
        err = refusal(fmt, text)
        assert "finite" in err.message, err.render()
        assert number in text.splitlines()[err.line - 1]


def test_fll_resolution_and_duplicate_variables() -> None:
    text = HEATER["fll"].replace("defuzzifier: Centroid", "defuzzifier: Centroid inf")
    err = refusal("fll", text)  # was OverflowError
    assert at(text, err) == "inf"
    # a second variable of the same name: was KeyError in _settings
    dup = HEATER["fll"].replace("InputVariable: rate", "InputVariable: power")
    dup = dup.replace("rate is", "power is")
    err = refusal("fll", dup)
    assert "twice" in err.message and at(dup, err).startswith("power")


def test_a_system_the_fz_reader_would_refuse_is_refused_in_the_imported_file() -> None:
    # a term whose peak lies outside the range: the .fz reader refuses it (FZ301), so convert
    # used to write a .fz that did not read back (FuzzyValueError on the written file)
    text = HEATER["fis"].replace("MF3='hot':'gaussmf',[5 40]", "MF3='hot':'gaussmf',[1 60]")
    err = refusal("fis", text)
    assert "FZ301" in err.message and "MF3='hot'" in text.splitlines()[err.line - 1]


def test_fcl_positions_follow_the_rendered_lines() -> None:
    # CR-only line ends: the FCL tokenizer counted only \n, so the caret was off. U+2028 and
    # form feed end no line (docs/language.md, "Lines, whitespace and strings"): the error is on
    # line 1 and refusal() checks that its caret and source line agree with the message
    for end, multiline in (("\r", True), ("\r\n", True), ("\u2028", False), ("\x0c", False)):
        text = HEATER["fcl"].replace("\n", end).replace("TERM cold", "TERM 3cold", 1)
        err = refusal("fcl", text)
        assert (err.line > 1) == multiline, err.render()
    # an error at the end of the file lies on its last line
    text = HEATER["fcl"].rstrip().rsplit("END_FUNCTION_BLOCK", 1)[0] + "\n"
    err = refusal("fcl", text)
    assert err.line <= len(text.splitlines())


@pytest.mark.parametrize("fmt", ["fis", "fcl", "fll"])
def test_convert_refuses_in_one_located_message(fmt: str, tmp_path: Path) -> None:
    bad = HEATER[fmt].replace("40", "1e999", 1)
    src, out = tmp_path / f"bad.{fmt}", tmp_path / "out.fz"
    src.write_text(bad, encoding="utf-8")
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        rc = main(["convert", str(src), str(out)])
    message = err.getvalue()
    assert rc == 1 and not out.exists(), message
    assert message.startswith(f"{src}:") and "internal error" not in message
    assert "^" in message and "1e999" in message


# --- properties --------------------------------------------------------------------------------

NUMBER_SLOTS = {"fis": ["0 0 10 18", "12 20 28", "(0.8)", "Range=[0 40]", "NumMFs=3"],
                "fcl": [], "fll": ["0.000 0.000 10.000", "40.000 5.000", "default: 50.000"]}
tokens = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(min_value=-10**30, max_value=10**30).map(str),
    st.sampled_from(["1e309", "-0", "nan", "inf", "", "1e", "--1", "1e-400", "9" * 400]),
    st.text(alphabet="0123456789.eE+-_xnaif ", max_size=12))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(fmt=st.sampled_from(["fis", "fll", "fcl"]), slot=st.integers(0, 10), token=tokens,
       data=st.data())
def test_any_number_token_imports_or_is_refused_where_it_is(fmt: str, slot: int, token: str,
                                                            data: st.DataObject,
                                                            tmp_path_factory) -> None:
    text = HEATER[fmt]
    slots = NUMBER_SLOTS[fmt]
    if slots:
        old = slots[slot % len(slots)]
        pieces = old.split(" ")
        k = data.draw(st.integers(0, len(pieces) - 1))
        new = " ".join(token if i == k else p for i, p in enumerate(pieces))
        text = text.replace(old, new, 1)
    else:  # .fcl: any number of the file
        import re

        nums = list(re.finditer(r"\d+(\.\d+)?", text))
        m = nums[slot % len(nums)]
        text = text[:m.start()] + token + text[m.end():]
    folder = tmp_path_factory.mktemp("p")
    failure = file_check.check_text(fmt, folder / f"case.{fmt}", text.encode("utf-8"))
    assert failure is None, failure.detail


def test_fll_without_an_engine_line_and_with_an_empty_rule() -> None:
    # found by the 100,000-file run: no 'Engine:' line gave a pydantic ValidationError (a
    # span of the wrong type), an empty 'rule:' a caret past the end of its line
    body = HEATER["fll"].split("\n", 2)[2]  # drop the comment and 'Engine: heater'
    imported = FORMATS[".fll"].load(body, "in.fll")
    assert imported.system.name == "engine"
    empty = HEATER["fll"].replace("rule: if temp is cold and rate is falling then power is full",
                                  "rule: ", 1)
    assert empty != HEATER["fll"]
    err = refusal("fll", empty)
    assert "end of rule" in err.message
