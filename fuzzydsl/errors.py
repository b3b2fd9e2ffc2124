"""User-facing errors: one type per kind, each carrying where in which file it happened.

Every error renders as ``path:line:col: message`` followed by the offending source line and a
caret under the span, the way compilers print them. Errors raised deep inside the model know only
their span; the loader fills in the path and text (``located``) before they reach the user.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from typing import Iterable

#: What ends a line, everywhere (parser, caret, formatter, language server): exactly what LSP
#: counts. Python's ``str.splitlines`` also splits at \v, \f, \x1c-\x1e, U+0085, U+2028 and
#: U+2029, which editors do not agree on; the parser refuses the last three (see
#: ``text.lexer.UNSAFE_CHARACTERS``) and reads \v and \f as spaces, so never use ``splitlines`` on
#: source text.
LINE_END = re.compile(r"\r\n|\r|\n")


def split_lines(text: str) -> list[str]:
    """The lines of ``text`` without their ends (a final line end adds no empty line)."""
    lines = LINE_END.split(text)
    if len(lines) > 1 and lines[-1] == "":
        lines.pop()
    return lines


def shown_line(line: str) -> str:
    """A source line as printed above a caret: one column per character (a tab, form feed or
    vertical tab shows as one space), so the caret lands under the reported column."""
    return line.expandtabs(1).replace("\f", " ").replace("\v", " ")


def line_column(text: str, offset: int) -> tuple[int, int]:
    """1-based (line, column in characters) of a character offset (one between the \\r and the
    \\n of a \\r\\n is the end of its line, as for LSP)."""
    offset = max(0, min(offset, len(text)))
    line, start = 1, 0
    for m in LINE_END.finditer(text):
        if m.end() <= offset:
            line, start = line + 1, m.end()
            continue
        offset = min(offset, m.start())
        break
    return line, offset - start + 1


@dataclass(frozen=True)
class Span:
    """A region of source text. Lines and columns are 1-based; ``end_column`` is exclusive."""

    line: int
    column: int
    end_line: int
    end_column: int
    start: int = 0  # character offsets into the text
    end: int = 0

    @classmethod
    def of(cls, item: object) -> "Span":
        """The span of a Lark token or of a tree's ``meta``."""
        return cls(
            getattr(item, "line", 1) or 1,
            getattr(item, "column", 1) or 1,
            getattr(item, "end_line", None) or getattr(item, "line", 1) or 1,
            getattr(item, "end_column", None) or (getattr(item, "column", 1) or 1) + 1,
            getattr(item, "start_pos", 0) or 0,
            getattr(item, "end_pos", 0) or 0,
        )

    def __str__(self) -> str:
        return f"{self.line}:{self.column}"

    def __repr__(self) -> str:
        return f"Span({self.line}:{self.column}-{self.end_line}:{self.end_column})"


UNKNOWN_SPAN = Span(1, 1, 1, 2)


class FuzzyError(Exception):
    """Base of every user error. ``str(err)`` is the one-line ``path:line:col: message``."""

    kind = "error"

    def __init__(self, message: str, span: Span | None = None, *, path: str | None = None,
                 text: str | None = None, hint: str | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.span = span or UNKNOWN_SPAN
        self.path = path
        self.text = text
        self.hint = hint

    @property
    def line(self) -> int:
        return self.span.line

    @property
    def column(self) -> int:
        return self.span.column

    def located(self, path: str | None, text: str | None) -> "FuzzyError":
        """This error with the file it came from (kept if already set)."""
        if self.path is None:
            self.path = path
        if self.text is None:
            self.text = text
        return self

    def source_line(self) -> str | None:
        if self.text is None:
            return None
        lines = split_lines(self.text)
        if 1 <= self.span.line <= len(lines):
            return lines[self.span.line - 1]
        return None

    def headline(self) -> str:
        where = f"{self.path or '<string>'}:{self.span.line}:{self.span.column}"
        msg = self.message + (f" ({self.hint})" if self.hint else "")
        return f"{where}: {msg}"

    def render(self) -> str:
        """The headline, the source line and a caret under the span."""
        out = [self.headline()]
        src = self.source_line()
        if src is not None:
            shown = shown_line(src)
            width = 1
            if self.span.end_line == self.span.line:
                width = max(1, self.span.end_column - self.span.column)
            width = min(width, max(1, len(shown) - self.span.column + 1))
            out.append(f"    {shown}")
            out.append("    " + " " * (self.span.column - 1) + "^" * width)
        return "\n".join(out)

    def __str__(self) -> str:
        return self.headline()


class FuzzySyntaxError(FuzzyError):
    """The text does not follow the grammar."""

    kind = "syntax"


class FuzzyNameError(FuzzyError):
    """A name that is unknown, duplicated or reserved."""

    kind = "name"


class FuzzyValueError(FuzzyError):
    """A value out of its allowed range or order (range low ≥ high, unordered triangle, ...)."""

    kind = "value"


class FuzzyFileError(FuzzyError):
    """A file that is missing or unreadable: reported on one line, without a caret."""

    kind = "file"

    def headline(self) -> str:
        return f"{self.path}: {self.message}"

    def render(self) -> str:
        return self.headline()


def did_you_mean(word: str, candidates: Iterable[str]) -> str | None:
    """'did you mean X?' for the closest candidate, compared case-insensitively."""
    cands = list(dict.fromkeys(candidates))
    by_lower = {c.lower(): c for c in cands}
    match = difflib.get_close_matches(word.lower(), list(by_lower), n=1, cutoff=0.6)
    if match:
        return f"did you mean '{by_lower[match[0]]}'?"
    return None
