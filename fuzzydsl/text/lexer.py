"""The grammar and the token stream: Lark's LALR parser of ``grammar.lark``, the post-lexer that
makes a table's lines its rows, the characters no file may hold and the line ends Lark counts."""

from __future__ import annotations

import re
from functools import lru_cache
from pathlib import Path
from typing import Any, Iterator

from lark import Lark, Token

from ..errors import FuzzySyntaxError, FuzzyValueError, line_column
from ..model import MAX_NESTING, Span, span_of

GRAMMAR = Path(__file__).parents[1] / "grammar.lark"


KEYWORDS = {"system", "input", "output", "unit", "default", "rules", "if", "then", "is", "and",
            "or", "not", "weight", "with", "table", "when"}


class TablePostLexer:
    """Passes newlines to the parser only inside a table body, where a line is a row, and
    refuses parentheses nested deeper than MAX_NESTING.

    Runs of newlines become one; a newline right after the opening brace or right before the
    closing one is dropped, so the grammar reads ``{ header (NEWLINE row)* }``.
    """

    always_accept = ("_NEWLINE",)

    def process(self, stream: Iterator[Token]) -> Iterator[Token]:
        armed = False  # saw 'table', waiting for its '{'
        in_table = False
        pending: Token | None = None
        just_opened = False
        parens = 0
        for tok in stream:
            if tok.type == "LPAR":  # redundant parentheses leave no trace in the tree: count here
                parens += 1
                if parens > MAX_NESTING:
                    raise FuzzyValueError(f"parentheses nest deeper than the limit of "
                                          f"{MAX_NESTING}", token_span(tok))
            elif tok.type == "RPAR":
                parens -= 1
            if tok.type == "_NEWLINE":
                if in_table and not just_opened:
                    pending = pending or tok
                continue
            if in_table:
                if tok.type == "RBRACE":
                    in_table = False
                    pending = None
                elif pending is not None:
                    yield pending
                    pending = None
                just_opened = False
            elif tok.type == "TABLE":
                armed = True
            elif armed and tok.type == "LBRACE":
                armed, in_table, just_opened = False, True, True
            yield tok


@lru_cache(maxsize=1)
def lark_parser() -> Lark:
    """The LALR parser of ``grammar.lark`` (built once)."""
    return Lark(GRAMMAR.read_text(encoding="utf-8"), parser="lalr", lexer="contextual",
                postlex=TablePostLexer(), propagate_positions=True, maybe_placeholders=True)


def token_span(item: Any) -> Span:
    """The model span of a token, a tree's meta or anything with Lark positions."""
    return span_of(Span.of(item))


#: Characters refused anywhere in a file, even in comments and strings: NUL (a binary file),
#: lone surrogates (not Unicode scalar values: no UTF-8, no C string can hold them) and the
#: Unicode line breaks that some editors show as a new line and others (and LSP) do not, so that
#: line numbers would disagree (``errors.LINE_END``; docs/language.md, "Lines and whitespace").
UNSAFE_CHARACTERS = re.compile("[\x00\x85\u2028\u2029\ud800-\udfff]")
_UNSAFE_NAMES = {"\x00": "a NUL byte (U+0000): is it a binary file?",
                 "\x85": "NEXT LINE (U+0085), a line break to some editors but not to others",
                 "\u2028": "LINE SEPARATOR (U+2028), a line break to some editors but not to others",
                 "\u2029": "PARAGRAPH SEPARATOR (U+2029), a line break to some editors but not to "
                 "others"}


def check_characters(text: str) -> None:
    m = UNSAFE_CHARACTERS.search(text)
    if m is None:
        return
    ch = m.group()
    line, col = line_column(text, m.start())
    what = _UNSAFE_NAMES.get(ch) or f"U+{ord(ch):04X}, a lone surrogate (not a Unicode character)"
    hint = "end lines with \\n, \\r\\n or \\r" if ch in "\x85\u2028\u2029" else None
    raise FuzzySyntaxError(f"the file contains {what}", Span(line, col, line, col + 1,
                                                             m.start(), m.start() + 1), hint=hint)


def lexable(text: str) -> str:
    """The text with every line end (\\r\\n, \\r, \\n) made a \\n, offsets unchanged: Lark
    counts lines by \\n only, so its line:col then agree with ``errors.line_column``."""
    return text.replace("\r\n", " \n").replace("\r", "\n")
