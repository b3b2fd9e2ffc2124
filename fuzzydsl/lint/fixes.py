"""Quick fixes for lint findings: text edits that ``fuzzyc lint --fix`` applies and the language
server offers as code actions (one implementation for both).

Every fix keeps what the rule base computes and every comment of the file:

* FZ505 (output without a default): ``default <middle of the range>``, the value the engine
  already falls back to, written out;
* FZ212 (a table without a row, column or layer for a term): the missing row, column or layer
  with ``-`` cells (no rule is added);
* a table row with too few cells (a parse error): the missing cells as ``-``.

``noqa`` (mark a finding deliberate) is offered by the language server only; ``--fix`` never
silences a finding. Edits are character offsets into the text, end exclusive.
"""

from __future__ import annotations

import bisect
import re
from dataclasses import dataclass
from typing import Any, Iterable, Iterator

from .. import printer
from ..errors import LINE_END, FuzzyError, Span
from ..model import System, Table


@dataclass(frozen=True)
class Edit:
    start: int
    end: int
    text: str


@dataclass(frozen=True)
class Fix:
    title: str
    edits: tuple[Edit, ...]
    code: str = ""


class Source:
    """Offsets of 1-based spans and lines in one text; lines end at \\n, \\r\\n or \\r
    (``errors.LINE_END``), as the parser and the language server count them."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.starts = [0]
        self.ends: list[int] = []  # where each line's text ends (before its line end)
        for m in LINE_END.finditer(text):
            self.ends.append(m.start())
            self.starts.append(m.end())
        self.ends.append(len(text))
        first = LINE_END.search(text)
        # the document's own line end, for the text that fixes insert
        self.newline = first.group() if first else "\n"

    def span_offsets(self, span: Span) -> tuple[int, int]:
        """(start, end) offsets of a 1-based span (end exclusive), clamped to the text."""

        def at(line: int, col: int) -> int:
            if line - 1 >= len(self.starts):
                return len(self.text)
            k = max(line - 1, 0)
            return min(self.starts[k] + max(col - 1, 0), self.ends[k])

        start = at(span.line, span.column)
        return start, max(start, at(span.end_line, span.end_column))

    def line_of(self, offset: int) -> int:
        """0-based line of an offset."""
        return bisect.bisect_right(self.starts, max(0, min(offset, len(self.text)))) - 1

    def line_text(self, line0: int) -> str:
        return self.text[self.starts[line0]:self.ends[line0]]


# --- fixes of one finding ------------------------------------------------------------------------

_SHORT_ROW = re.compile(r"row '(\w+)' has (\d+) cells but the header has (\d+) columns")
_MISSING = re.compile(r"has no (row|column|table) for (\w+) is (\w+)")
_UNIT = re.compile(r'[ \t]+unit[ \t]+(?:"(?:[^"\\]|\\.)*"|[^\s{]+)', re.IGNORECASE)


def for_error(text: str, err: FuzzyError) -> list[Fix]:
    """A table row with too few cells: add the missing cells as '-'."""
    m = _SHORT_ROW.search(err.message)
    if not m or int(m.group(2)) >= int(m.group(3)):
        return []
    k = int(m.group(3)) - int(m.group(2))
    _, end = Source(text).span_offsets(err.span)
    return [Fix(f"Add {k} missing cell{'s' if k > 1 else ''} as '-' to row '{m.group(1)}'",
                (Edit(end, end, "  -" * k),), "FZ103")]


def for_diagnostic(text: str, system: System | None, d: Any) -> list[Fix]:
    """The fixes of one lint diagnostic (none for most codes)."""
    if system is None:
        return []
    src = Source(text)
    start, _ = src.span_offsets(d.span)
    return [Fix(f.title, f.edits, d.code) for f in _fixes(src, system, d, start)]


def _fixes(src: Source, system: System, d: Any, start: int) -> Iterator[Fix]:
    if d.code == "FZ505":
        var = next((v for v in system.outputs if src.span_offsets(v.name_span)[0] == start),
                   None)
        if var is not None:
            value = printer.number((var.low + var.high) / 2)  # the fallback it has today
            _, at = src.span_offsets(var.range_span)  # the range's numbers; then its ']'
            at = src.text.find("]", at) + 1 or at
            unit = _UNIT.match(src.text, at)  # after the unit, where the formatter puts it
            at = unit.end() if unit else at
            yield Fix(f"Add 'default {value}' to output '{var.name}'",
                      (Edit(at, at, f" default {value}"),))
    elif d.code == "FZ212":
        m = _MISSING.search(d.message)
        table = _table_at(src, system, start)
        if m is None or table is None:
            return
        what, term = m.group(1), m.group(3)
        if what == "row":
            yield _add_row(src, table, term)
        elif what == "column":
            yield _add_column(src, table, term)
        else:
            fix = _add_layer(src, system, table, term)
            if fix is not None:
                yield fix


def noqa(text: str, code: str, offset: int) -> Fix | None:
    """Mark a finding as deliberate: ``# noqa: CODE`` at the end of its line (if it has no
    comment yet)."""
    src = Source(text)
    line0 = src.line_of(offset)
    line = src.line_text(line0)
    if "#" in line:
        return None
    end = src.starts[line0] + len(line.rstrip("\r"))
    return Fix(f"Mark as deliberate: add '# noqa: {code}' to the line",
               (Edit(end, end, f"  # noqa: {code} <reason>"),), code)


def _table_at(src: Source, system: System, offset: int) -> Table | None:
    for t in system.tables:
        s, e = src.span_offsets(t.span)
        if s <= offset < e:
            return t
    return None


def _add_row(src: Source, table: Table, term: str) -> Fix:
    _, end = src.span_offsets(table.span)
    brace = src.text.rfind("}", 0, end)
    line_start = src.starts[src.line_of(brace)]
    last = table.rows[-1] if table.rows else None
    ref = last.term.span if last is not None else table.header[0].span
    row = " " * (ref.column - 1) + term
    for head in table.header:  # each '-' under its column's name, as the formatter aligns them
        row += " " * max(2, head.span.column - 1 - len(row)) + "-"
    if src.text[line_start:brace].strip() == "":
        edit = Edit(line_start, line_start, row + src.newline)
    else:
        edit = Edit(brace, brace, src.newline + row + src.newline)
    return Fix(f"Add the row '{term}' with '-' cells", (edit,))


def _add_column(src: Source, table: Table, term: str) -> Fix:
    at = src.span_offsets(table.header[-1].span)[1]
    edits = [Edit(at, at, "  " + term)]
    for row in table.rows:
        at = src.span_offsets(row.cells[-1].span)[1] if row.cells else \
            src.span_offsets(row.term.span)[1]
        edits.append(Edit(at, at, "  -"))
    return Fix(f"Add the column '{term}' with '-' cells", tuple(edits))


def _add_layer(src: Source, system: System, table: Table, term: str) -> Fix | None:
    """A stack of tables without a layer for ``when X is term``: add it after the last one."""
    from ..model import Cell, Name, TableRow

    stack = [t for t in system.tables
             if t.when_variable is not None and table.when_variable is not None
             and t.when_variable.value == table.when_variable.value
             and t.row_variable.value == table.row_variable.value
             and t.column_variable.value == table.column_variable.value]
    if not stack or table.when_variable is None:
        return None
    last = max(stack, key=lambda t: src.span_offsets(t.span)[1])
    empty = last.model_copy(update={
        "when_term": Name(value=term),
        "rows": tuple(TableRow(term=r.term, cells=tuple(Cell(values=(None,)) for _ in r.cells))
                      for r in last.rows)})
    _, end = src.span_offsets(last.span)
    indent = " " * (last.span.column - 1)
    body = src.newline.join((indent + line) if line else line
                            for line in printer.table_lines(empty))
    return Fix(f"Add the table for {table.when_variable.value} is {term} with '-' cells",
               (Edit(end, end, src.newline * 2 + body),))


# --- applying fixes ------------------------------------------------------------------------------


def apply(text: str, fixes: Iterable[Fix]) -> tuple[str, list[Fix]]:
    """Apply the fixes whose edits overlap no earlier fix's; returns the text and those applied.
    Edits at one offset keep the order of their fixes."""
    taken: list[tuple[int, int]] = []
    chosen: list[Fix] = []
    for fix in fixes:
        spans = [(e.start, e.end) for e in fix.edits]
        if any(s < te and ts < e or (s == e and ts <= s < te) for s, e in spans
               for ts, te in taken):
            continue
        taken.extend(spans)
        chosen.append(fix)
    edits = sorted(((e, i, k) for i, f in enumerate(chosen) for k, e in enumerate(f.edits)),
                   key=lambda t: (t[0].start, t[1], t[2]))
    out, pos = [], 0
    for e, _, _ in edits:
        out.append(text[pos:e.start])
        out.append(e.text)
        pos = e.end
    out.append(text[pos:])
    return "".join(out), chosen


@dataclass(frozen=True)
class FixResult:
    text: str
    applied: tuple[Fix, ...]


MAX_PASSES = 100  # one fix per pass: more than any real file needs


def fix_text(text: str, path: str | None = None, *, config: Any = None) -> FixResult:
    """Apply every available fix to a source text, one per pass (two fixes of one table — a row
    and a column — each assume the other is not there), re-linting after each, until none is
    left; a fix whose result would not parse is skipped (so a fix never breaks a file)."""
    from . import lint_text, parse

    applied: list[Fix] = []
    seen: set[tuple[str, str]] = set()
    for _ in range(MAX_PASSES):
        try:
            system: System | None = parse(text, path)
            error: FuzzyError | None = None
        except FuzzyError as err:
            system, error = None, err
        fixes = for_error(text, error) if error is not None else [
            f for d in lint_text(text, path, config=config)
            for f in for_diagnostic(text, system, d)]
        fixes = [f for f in fixes if (f.code, f.title) not in seen]
        if not fixes:
            break
        fix = fixes[0]
        seen.add((fix.code, fix.title))
        new, _ = apply(text, [fix])
        try:
            parse(new, path)
        except FuzzyError:
            if error is None:
                continue  # the file parsed before: this fix would break it; try the next
        applied.append(fix)
        text = new
    return FixResult(text, tuple(applied))
