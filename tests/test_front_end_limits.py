"""Whatever `fuzzyc check` accepts, every command handles; what no command can handle is refused at
load time, located, with the limit in the message (issue 11, items 9, 11 and 12).

Each reproducer of the issue is here as written; around it, property tests probe the limits from
both sides with values the test did not choose.
"""

from __future__ import annotations

import subprocess
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzydsl.errors import FuzzyError
from fuzzydsl.model import MAX_MAGNITUDE, MAX_NESTING, MAX_RESOLUTION
from fuzzydsl.loading import loads

HEAD = "system s { %s }\n"
X = "input x [0, 1] { lo = triangle(0, 0, 1) hi = triangle(0, 1, 1) }\n"
Y = "output y [0, 1] { a = triangle(0, 0, 1) b = triangle(0, 1, 1) }\n"


def system(settings: str = "", rule: str = "x is lo", x: str = X, y: str = Y) -> str:
    return HEAD % settings + x + y + f"rules {{ if {rule} then y is a }}\n"


def refused(text: str) -> FuzzyError:
    with pytest.raises(FuzzyError) as info:
        loads(text, "t.fz")
    err = info.value
    lines = err.render().split("\n")
    assert len(lines) == 3 and lines[2].strip().startswith("^"), err.render()
    assert lines[1] == "    " + text.split("\n")[err.line - 1]
    return err


def evaluates(text: str) -> None:
    s = loads(text)
    s.evaluate({v.name: (v.low + v.high) / 2 for v in s.inputs})


# --- item 9: strings ------------------------------------------------------------------------


def test_a_bad_escape_is_a_located_syntax_error() -> None:
    err = refused('system u"\\u"{}\n')
    assert (err.line, err.column) == (1, 9) and "bad escape" in err.message


@pytest.mark.parametrize("escape", ["\\uD800", "\\uDFFF", "\\udbff", "\\U0000DC00", "\\x00", "\\x85",
                                    "\\u2028", "\\u2029"])
def test_a_string_that_no_backend_can_write_is_refused(escape: str) -> None:
    text = system(x=f'input x [0, 1] unit "m{escape}" {{ lo = triangle(0, 0, 1) }}\n')
    err = refused(text)
    assert err.line == 2 and err.column == 21 and "U+" in err.message


@settings(max_examples=60, deadline=None)
@given(st.text(st.characters(blacklist_categories=("Cs",), blacklist_characters='"\\\n\r\x00'
                             "\x85\u2028\u2029"), max_size=12))
def test_any_other_unit_string_loads_prints_back_and_survives_the_c_generator(unit: str) -> None:
    from fuzzydsl.compile.c import generate_c
    from fuzzydsl.printer import to_fz

    s = loads(system(x=f'input x [0, 1] unit "{unit}" {{ lo = triangle(0, 0, 1) }}\n'))
    assert s.inputs[0].unit == unit
    assert loads(to_fz(s)) == s
    generate_c(s)


def test_a_lone_surrogate_in_the_text_itself_is_refused() -> None:
    err = refused(system().replace("# ", "") + "# \ud800\n")
    assert err.line == 5 and "surrogate" in err.message


def test_the_lint_peak_of_a_term_survives_a_huge_output_range() -> None:
    """The issue's IndexError in lint/evaluate.py `peak`: now the range is refused, and up to
    the limit lint still works."""
    text = ("system s { }\ninput e [-1, 1] { B = trapezoid(0, 1, 1, 1) } "
            "output u [1, 1e308] { N Z P = partition() }\n")
    assert "±1e+100" in refused(text).message
    from fuzzydsl.lint import lint_text

    at_limit = text.replace("1e308", "1e100") + "rules { if e is B then u is N }\n"
    assert any(d.code == "FZ201" for d in lint_text(at_limit))


# --- item 11: resolution = exact ------------------------------------------------------------


@pytest.mark.parametrize("settings,y", [
    ("resolution = exact defuzzifier = bisector", Y),
    ("resolution = exact defuzzifier = mom", Y),
    ("resolution = exact", "output y [0, 1] { a = gaussian(0.5, 0.1) }\n"),
    ("resolution = exact aggregation = probor", Y),
    ("", "output y [0, 1] resolution exact defuzzifier lom { a = triangle(0, 0, 1) }\n"),
])
def test_check_refuses_an_exact_resolution_that_eval_would(settings: str, y: str) -> None:
    text = system(settings, y=y)
    err = refused(text)
    assert "resolution = exact is impossible" in err.message
    assert text.split("\n")[err.line - 1][err.column - 1:].startswith(("exact", "output"))


def test_check_and_eval_agree_on_exact(tmp_path) -> None:
    """The same file: `check` exits 1 with the located message `eval` used to give."""
    path = tmp_path / "e.fz"
    path.write_text(system("resolution = exact defuzzifier = bisector"), encoding="utf-8")
    for cmd in (["check", str(path)], ["eval", str(path), "x=0.5"]):
        r = subprocess.run([sys.executable, "-m", "fuzzydsl.cli", *cmd], capture_output=True,
                           text=True)
        assert r.returncode == 1 and f"{path}:1:25:" in r.stderr and "Traceback" not in r.stderr


# --- item 12: limits ------------------------------------------------------------------------


def test_a_sugeno_defuzzifier_on_a_mamdani_output_is_refused_at_the_setting() -> None:
    err = refused(system("defuzzifier = weighted_average"))
    assert (err.line, err.column) == (1, 26) and "Mamdani" in err.message


def test_the_system_defuzzifier_may_be_sugeno_when_every_output_is() -> None:
    y = "output y [0, 1] { a = constant(0.2) b = constant(0.9) }\n"
    evaluates(system("defuzzifier = weighted_sum", y=y))


@settings(max_examples=30, deadline=None)
@given(depth=st.integers(1, 3 * MAX_NESTING), kind=st.sampled_from(["not", "paren", "and"]))
def test_nesting_up_to_the_limit_evaluates_and_beyond_it_is_refused(depth: int, kind: str) -> None:
    if kind == "not":
        rule = "not " * (depth - 1) + "x is lo"
    elif kind == "paren":
        rule = "(" * depth + "x is lo" + ")" * depth
    else:
        rule = "x is lo"
        for _ in range(depth - 1):
            rule = f"(x is hi and {rule})"
    text = system(rule=rule)
    if depth <= MAX_NESTING:
        evaluates(text)
    else:
        err = refused(text)
        assert f"limit of {MAX_NESTING}" in err.message and err.line == 4


def test_500_chained_nots_is_refused_not_a_recursion_error() -> None:
    err = refused(system(rule="not " * 500 + "x is lo"))
    assert err.column == 12 + 4 * MAX_NESTING  # the 65th level: a `not` (the proposition is one)


@settings(max_examples=40, deadline=None)
@given(st.floats(min_value=-1e300, max_value=1e300))
def test_numbers_beyond_the_magnitude_limit_are_refused(x: float) -> None:
    lo = min(x, -1.0)
    text = system(x=f"input x [{lo!r}, 1] {{ lo = triangle({lo!r}, {lo!r}, 1) }}\n")
    if abs(lo) > MAX_MAGNITUDE:
        err = refused(text)
        assert err.line == 2 and err.column == 10 and "1e+100" in err.message
    else:
        evaluates(text)


def test_the_issue_s_wide_range_is_refused() -> None:
    err = refused(system(x="input x [-1e308, 1e308] { lo = triangle(-1, 0, 1) }\n"))
    assert (err.line, err.column) == (2, 10)


@pytest.mark.parametrize("value", ["99999999999999999999", "1000000000", str(MAX_RESOLUTION + 1)])
def test_a_resolution_above_the_limit_is_refused_with_the_limit(value: str) -> None:
    err = refused(system(f"resolution = {value}"))
    assert f"resolution {value} is above the limit of {MAX_RESOLUTION}" in err.message
    assert (err.line, err.column) == (1, 25)


def test_the_largest_resolution_evaluates() -> None:
    evaluates(system(f"resolution = {MAX_RESOLUTION}"))


def test_a_range_too_narrow_for_its_magnitude_is_refused() -> None:
    err = refused(system(x="input x [1e6, 1000000.0000001] { lo = triangle(1e6, 1000000.00000005, 1000000.0000001) }\n"))
    assert "too narrow" in err.message


def test_models_built_in_code_meet_the_same_limits() -> None:
    from fuzzydsl.model import Term, Variable

    with pytest.raises(FuzzyError):
        Variable(kind="input", name="x", low=-1e300, high=1e300,
                 terms=(Term(name="a", shape="triangle", params=(-1.0, 0.0, 1.0)),))
    with pytest.raises(FuzzyError):
        Variable(kind="output", name="y", low=0.0, high=1.0, resolution=10**9,
                 terms=(Term(name="a", shape="triangle", params=(0.0, 0.5, 1.0)),))
