"""\\n, \\r\\n and \\r end lines everywhere: parser, error line:col and caret, fmt, language server.

The property: a text means the same, and fails at the same line:col with the same message and
the same shown line, whichever of the three line ends it uses (any mix of them too). Checked on
the rule files, on generated files and on broken variants of both; the language server's
positions are compared with the parser's on the same spans.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzzydsl.errors import FuzzyError, line_column, split_lines
from fuzzydsl.fmt import format_text
from fuzzydsl.lsp.analysis import LineIndex, analyse
from fuzzydsl.loading import loads

ROOT = Path(__file__).resolve().parent.parent
FILES = sorted((ROOT / "rules").glob("*.fz")) + sorted((ROOT / "tests" / "systems").glob("*.fz"))
SOURCES = [p.read_text(encoding="utf-8") for p in FILES]


def with_ends(text: str, ends: list[str]) -> str:
    """``text`` with its k-th \\n replaced by ends[k % len(ends)] (a \\n right after a \\r
    stays a \\r: the two would be one \\r\\n line end)."""
    parts = text.split("\n")
    out: list[str] = []
    for k, p in enumerate(parts[:-1]):
        end = ends[k % len(ends)]
        if end.startswith("\n") and not p and out and out[-1].endswith("\r"):
            end = "\r"
        out.append(p + end)
    return "".join(out) + parts[-1]


def outcome(text: str) -> tuple:
    try:
        return ("ok", loads(text, "t.fz"))
    except FuzzyError as err:
        return ("error", err.span.line, err.span.column, err.message, err.source_line())


ENDS = st.lists(st.sampled_from(["\n", "\r\n", "\r"]), min_size=1, max_size=4)


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
@pytest.mark.parametrize("end", ["\r\n", "\r"])
def test_rule_files_mean_the_same_with_any_line_end(path: Path, end: str) -> None:
    text = path.read_text(encoding="utf-8")
    other = text.replace("\n", end)
    assert loads(other) == loads(text)
    assert format_text(other) == format_text(text)  # fmt writes \n whatever it read


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(source=st.sampled_from(range(len(SOURCES))), ends=ENDS, at=st.integers(min_value=0),
       cut=st.integers(0, 30), piece=st.sampled_from(["", "}", "{", "(", "is", "then", "#", '"',
                                                       "\n", "1e999", "x", "\t", "\f", "\v"]))
def test_errors_are_placed_the_same_whatever_the_line_ends(source: int, ends: list[str], at: int,
                                                           cut: int, piece: str) -> None:
    text = SOURCES[source]
    at %= len(text) + 1
    text = text[:at] + piece + text[at + cut:]
    assert outcome(with_ends(text, ends)) == outcome(text)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10**6), ends=ENDS)
def test_generated_files_mean_the_same_whatever_the_line_ends(seed: int, ends: list[str]) -> None:
    from tests.test_printer import random_systems

    text = random_systems(1, seed=seed)[0]
    other = with_ends(text, ends)
    assert loads(other, validate=False) == loads(text, validate=False)


@settings(max_examples=150, deadline=None)
@given(text=st.lists(st.sampled_from(list("ab #\"\t\f\v\n\r") + ["\r\n", "😀", "é"]),
                     max_size=40).map("".join), data=st.data())
def test_line_column_agrees_with_the_language_server(text: str, data: st.DataObject) -> None:
    """errors.line_column and the LSP LineIndex count lines and columns the same way, and both
    agree with an independent count by regular expression."""
    offset = data.draw(st.integers(0, len(text)))
    line, col = line_column(text, offset)
    ends = [m.end() for m in re.finditer(r"\r\n|\r|\n", text) if m.end() <= offset]
    inside = [m.start() for m in re.finditer(r"\r\n", text) if m.start() < offset < m.end()]
    at = inside[0] if inside else offset  # inside a \r\n: the end of its line
    assert line == len(ends) + 1 and col == at - (ends[-1] if ends else 0) + 1
    index = LineIndex(text)
    lsp_line, lsp_col = index.position(offset)
    assert lsp_line == line - 1
    prefix = split_lines(text + "x")[line - 1][:col - 1]
    assert lsp_col == len(prefix.encode("utf-16-le")) // 2
    assert index.offset(lsp_line, lsp_col) == at


def test_a_cr_only_file_with_comments_is_read_line_by_line() -> None:
    text = ("system s { }\r# a comment\rinput x [0, 1] { lo = triangle(0, 0, 1) }\r"
            "output y [0, 1] { a = triangle(0, 0, 1) }\rrules { if x is lo then y is b }\r")
    with pytest.raises(FuzzyError) as info:
        loads(text, "cr.fz")
    err = info.value
    assert (err.line, err.column) == (5, 30)
    assert err.render().split("\n")[1:] == ["    rules { if x is lo then y is b }",
                                           "    " + " " * 29 + "^"]
    a = analyse(text, "cr.fz")
    f = next(f for f in a.findings if f.severity == "error")
    assert a.lines.position(f.start) == (4, 29)


@pytest.mark.parametrize("char,name", [("\u2028", "LINE SEPARATOR"), ("\x85", "NEXT LINE"),
                                       ("\u2029", "PARAGRAPH SEPARATOR")])
def test_unicode_line_breaks_are_refused_where_they_are(char: str, name: str) -> None:
    """Editors disagree on them (LSP does not count them), so line numbers would disagree too."""
    text = "system s { }\n# note" + char + "input x [0, 1] { lo = triangle(0, 0, 1) }\n"
    with pytest.raises(FuzzyError) as info:
        loads(text)
    assert name in info.value.message
    assert (info.value.line, info.value.column) == (2, 7)


def test_form_feed_and_vertical_tab_are_spaces() -> None:
    text = ("system s {\f}\vinput x [0, 1] { lo = triangle(0, 0, 1) }\n\f"
            "output y [0, 1] { a = triangle(0, 0, 1) }\nrules { if x is lo\vthen y is a }\n")
    plain = text.replace("\f", " ").replace("\v", " ")
    assert loads(text) == loads(plain)
    with pytest.raises(FuzzyError) as info:
        loads(text.replace("then y is a", "then y is b"))
    assert (info.value.line, info.value.column) == (3, 30)  # \f and \v end no line
    shown = info.value.render().split("\n")
    assert shown[2].index("^") == shown[1].index("b")


@pytest.mark.parametrize("end", ["\n", "\r\n", "\r"])
def test_an_error_at_a_line_end_points_at_the_end_of_the_line(end: str) -> None:
    """A table row that ends early is reported where its line ends, not after a \\r."""
    text = end.join(["system s { }", "input a [0, 1] { lo = triangle(0, 0, 1) }",
                     "input b [0, 1] { lo = triangle(0, 0, 1) }",
                     "output y [0, 1] { n = triangle(0, 0, 1) }",
                     "rules { table a \\ b -> y { lo", " lo", " lo n", "} }", ""])
    with pytest.raises(FuzzyError) as info:
        loads(text)
    assert (info.value.line, info.value.column) == (6, 4)
    assert info.value.render().split("\n")[1:] == ["     lo", "       ^"]


@settings(max_examples=60, deadline=None)
@given(source=st.sampled_from(range(len(SOURCES))), data=st.data())
def test_completion_is_the_same_whatever_the_line_ends(source: int, data: st.DataObject) -> None:
    """\\r is as long as \\n, so the same offset is the same place in both texts."""
    from fuzzydsl.lsp.complete import complete

    text = SOURCES[source]
    k = data.draw(st.integers(0, len(text)))
    system = loads(text, validate=False)
    labels = [i.label for i in complete(text[:k], system)]
    assert [i.label for i in complete(text.replace("\n", "\r")[:k], system)] == labels
