"""Distinct bad inputs: each must fail with the right kind of error at the right line and column,
and render as ``path:line:col: message`` with the source line and a caret under the culprit.

The building blocks below have a fixed number of lines, so each expected position can be
counted by eye: SYS is lines 1-3, X is lines 4-7, Y (an output) lines 8-11, a rules block opens
on line 12 and its first rule is line 13.
"""

from __future__ import annotations

import pytest

from fuzzydsl import FuzzyError, FuzzyNameError, FuzzySyntaxError, FuzzyValueError, loads

KINDS = {"syntax": FuzzySyntaxError, "name": FuzzyNameError, "value": FuzzyValueError}

SYS = "system s {\n  and = min\n}\n"
X = "input x [0, 1] {\n  lo = triangle(0, 0, 1)\n  hi = triangle(0, 1, 1)\n}\n"
Z = X.replace("input x", "input z")
Y = "output y [0, 1] default 0 {\n  lo = triangle(0, 0, 1)\n  hi = triangle(0, 1, 1)\n}\n"


def rules(body: str) -> str:
    return SYS + X + Y + "rules {\n" + body + "\n}\n"


def table(body: str, head: str = "table x \\ z -> y") -> str:
    """SYS, X, Z (lines 8-11), Y (12-15), rules on 16, `table ...` on 17, its header 18, rows 19..."""
    return SYS + X + Z + Y + "rules {\n  " + head + " {\n" + body + "  }\n}\n"


CASES = [
    # name, text, kind, line, column, a word the message must contain
    ("misspelt keyword", SYS + "inptu x [0, 1] { a = triangle(0, 0.5, 1) }\n",
     "syntax", 4, 1, "did you mean 'input'"),
    ("unknown term in a rule", rules("  if x is lw then y is hi"), "name", 13, 11, "no term 'lw'"),
    ("misspelt variable", rules("  if xx is lo then y is hi"), "name", 13, 6, "did you mean 'x'"),
    ("misspelt output term", rules("  if x is lo then y is hgh"), "name", 13, 24, "no term 'hgh'"),
    ("unclosed brace", SYS + "input x [0, 1] {\n  lo = triangle(0, 0, 1)\n", "syntax", 5, 25,
     "never closed"),
    ("bad number", SYS + "input x [0, 1.2.3] { a = triangle(0, 0.5, 1) }\n", "syntax", 4, 16,
     "'.3'"),
    ("unordered triangle", SYS + "input x [0, 1] {\n  a = triangle(0, 1, 0.5)\n}\n" + Y,
     "value", 5, 7, "a <= b <= c"),
    ("duplicate term", SYS + "input x [0, 1] {\n  a = triangle(0, 0.5, 1)\n  a = ramp(0, 1)\n}\n"
     + Y, "name", 6, 3, "duplicate term 'a'"),
    ("table row of wrong width", table("        lo  hi\n    lo  lo  hi  lo\n    hi  hi  hi\n"),
     "value", 19, 17, "3 cells but the header has 2"),
    ("cell naming an unknown term", table("        lo  hi\n    lo  lo  hx\n    hi  hi  hi\n"),
     "name", 19, 13, "no term 'hx'"),
    ("empty file", "", "syntax", 1, 1, "empty file"),
    ("only comments", "# nothing\n# here\n", "syntax", 1, 1, "empty file"),
    ("binary garbage", "\x00\x01\x02garbage", "syntax", 1, 1, "binary"),
    ("range low >= high", SYS + "input x [1, 0] { a = triangle(0, 0.5, 1) }\n" + Y, "value", 4, 10,
     "low < high"),
    ("misspelt shape", SYS + "input x [0, 1] { a = triangel(0, 0.5, 1) }\n" + Y, "name", 4, 22,
     "did you mean 'triangle'"),
    ("too few parameters", SYS + "input x [0, 1] { a = triangle(0, 0.5) }\n" + Y, "value", 4, 22,
     "takes 3 parameters"),
    ("weight above 1", rules("  if x is lo then y is hi weight 1.5"), "value", 13, 34, "[0, 1]"),
    ("misspelt setting", "system s {\n  andd = min\n}\n" + X + Y, "name", 2, 3,
     "did you mean 'and'"),
    ("unknown operator", "system s {\n  and = minn\n}\n" + X + Y, "value", 2, 9,
     "did you mean 'min'"),
    ("duplicate variable", SYS + X + X + Y, "name", 8, 7, "duplicate variable 'x'"),
    ("input used twice in a table", table("        lo  hi\n    lo  lo  hi\n    hi  hi  hi\n",
                                          head="table x \\ x -> y"), "name", 17, 13, "twice"),
    ("table header naming an unknown term",
     table("        lo  high\n    lo  lo  hi\n    hi  hi  hi\n"), "name", 18, 13,
     "did you mean 'hi'"),
    ("cell with two values for one output",
     table("        lo  hi\n    lo  lo/hi  hi\n    hi  hi  hi\n"), "value", 19, 9, "1 output (y)"),
    ("missing then", rules("  if x is lo y is hi"), "syntax", 13, 16, "'then'"),
    ("output tested with a term it lacks", rules("  if y is nope then y is hi"), "name", 13, 11,
     "has no term 'nope'"),
    ("input in a consequent", rules("  if x is lo then x is hi"), "name", 13, 19, "is an input"),
    ("misspelt hedge", rules("  if x is verry lo then y is hi"), "name", 13, 11,
     "did you mean 'very'"),
    ("default outside the range",
     SYS + X + "output y [0, 1] default 2 {\n  lo = triangle(0, 0, 1)\n}\n", "value", 8, 25,
     "outside its range"),
    ("no system block", X + Y, "syntax", 1, 1, "no 'system' block"),
    ("two system blocks", SYS + SYS + X + Y, "name", 4, 1, "second 'system'"),
    ("no output", SYS + X, "value", 1, 8, "no output"),
    ("stray character", SYS + "input x [0, 1] { a = triangle(0, 0.5, 1) } $\n" + Y, "syntax", 4,
     44, "'$'"),
    ("zero sigma", SYS + "input x [0, 1] { a = gaussian(0.5, 0) }\n" + Y, "value", 4, 22,
     "sigma must be > 0"),
    ("duplicate table row", table("        lo  hi\n    lo  lo  hi\n    lo  hi  hi\n"), "name", 20, 5,
     "twice"),
    ("output assigned twice", rules("  if x is lo then y is hi, y is lo"), "name", 13, 28,
     "assigned twice"),
    ("two names without partition", SYS + "input x [0, 1] { a b = triangle(0, 0.5, 1) }\n" + Y,
     "value", 4, 18, "partition"),
    ("partition of an unsupported shape", SYS + "input x [0, 1] { a b = partition(sigmoid) }\n"
     + Y, "value", 4, 34, "cannot make 'sigmoid'"),
    ("Sugeno term on an input", SYS + "input x [0, 1] { a = constant(1) }\n" + Y, "value", 4, 22,
     "Takagi-Sugeno"),
    ("linear term of wrong arity",
     SYS + X + "output y [0, 1] { a = linear(1, 2, 3) }\nrules { if x is lo then y is a }\n",
     "value", 8, 23, "needs 2 coefficients"),
    ("mixed Sugeno and Mamdani terms",
     SYS + X + "output y [0, 1] { a = constant(1)\n b = triangle(0, 0.5, 1) }\n", "value", 9, 6,
     "mixes"),
    ("resolution below 2", "system s {\n  resolution = 1\n}\n" + X + Y, "value", 2, 16,
     "at least 2"),
    ("keyword as a name", SYS + "input if [0, 1] { a = triangle(0, 0.5, 1) }\n" + Y, "syntax", 4, 7,
     "expected a name"),
    ("unclosed parenthesis", rules("  if (x is lo then y is hi"), "syntax", 13, 15, "')'"),
    ("unterminated string", 'system s "doc {\n}\n' + X + Y, "syntax", 1, 10, "never closed"),
    ("default on an input", SYS + "input x [0, 1] default 0 { a = triangle(0, 0.5, 1) }\n" + Y,
     "name", 4, 24, "only outputs"),
    ("misspelt output option",
     SYS + X + "output y [0, 1] defuzifier centroid { a = triangle(0, 0.5, 1) }\n", "name", 8, 17,
     "did you mean 'defuzzifier'"),
    ("unordered trapezoid", SYS + "input x [0, 1] { a = trapezoid(0, 0.6, 0.5, 1) }\n" + Y, "value",
     4, 22, "a <= b <= c <= d"),
    ("not a number where a number belongs", SYS + "input x [0, one] { a = ramp(0, 1) }\n" + Y,
     "syntax", 4, 13, "a number"),
]


def test_there_are_at_least_thirty_distinct_cases() -> None:
    assert len({name for name, *_ in CASES}) == len(CASES) >= 30


@pytest.mark.parametrize("name, text, kind, line, column, needle", CASES,
                         ids=[c[0] for c in CASES])
def test_bad_input(name: str, text: str, kind: str, line: int, column: int, needle: str) -> None:
    with pytest.raises(FuzzyError) as info:
        loads(text, "bad.fz")
    err = info.value
    assert isinstance(err, KINDS[kind]), f"{name}: got {type(err).__name__}: {err}"
    assert (err.line, err.column) == (line, column), err.render()
    assert needle in str(err), err.render()
    rendered = err.render()
    assert rendered.startswith(f"bad.fz:{line}:{column}: ")
    assert "Traceback" not in rendered


def test_caret_sits_under_the_culprit() -> None:
    text = rules("  if x is lw then y is hi")
    with pytest.raises(FuzzyError) as info:
        loads(text, "r.fz")
    _, source, caret = info.value.render().splitlines()
    assert source.strip() == "if x is lw then y is hi"
    start = caret.index("^")
    assert source[start:start + caret.count("^")] == "lw"


def test_errors_carry_a_span_of_the_whole_token() -> None:
    with pytest.raises(FuzzyError) as info:
        loads(rules("  if x is lo then y is hgh"))
    span = info.value.span
    assert (span.line, span.column, span.end_line, span.end_column) == (13, 24, 13, 27)
