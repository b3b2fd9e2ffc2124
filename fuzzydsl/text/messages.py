"""Lark's syntax errors -> one located message that says what was expected, in the user's words."""

from __future__ import annotations

import re

from lark import Lark
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken
from lark.lexer import PatternStr

from ..errors import FuzzySyntaxError, did_you_mean, line_column, split_lines
from ..model import Span
from .lexer import KEYWORDS, lark_parser
from .lexer import token_span as _span  # the name the rest of the parser knows it by


def _display(parser: Lark, terminal: str) -> str:
    """How to show an expected terminal to a user: the keyword itself, or what it stands for."""
    friendly = {"NAME": "a name", "NUMBER": "a number", "F_NUMBER": "a number",
                "STRING": "a quoted string",
                "UNIT": "a unit", "_NEWLINE": "the end of the line", "$END": "the end of the file"}
    if terminal in friendly:
        return friendly[terminal]
    try:
        pattern = parser.get_terminal(terminal).pattern
    except KeyError:
        return terminal
    if isinstance(pattern, PatternStr):
        return f"'{pattern.value}'"
    word = re.match(r"\(?(\w+)", pattern.value)  # keywords are /word\b/i or /(word|other)\b/i
    return f"'{word.group(1)}'" if word else terminal


def _expected(parser: Lark, names: set[str]) -> list[str]:
    order = sorted(names, key=lambda n: (n in ("NAME", "NUMBER", "F_NUMBER", "STRING", "UNIT",
                                                     "$END"), n))
    return [_display(parser, n) for n in order]


def _join_words(words: list[str]) -> str:
    words = list(dict.fromkeys(words))
    if len(words) <= 1:
        return "".join(words)
    return ", ".join(words[:-1]) + " or " + words[-1]


# A file that never says 'chain' or 'import' is one system: its messages do not offer them.
_CHAINED = re.compile(r"^[ \t]*(?:chain|import)\b", re.IGNORECASE | re.MULTILINE)


def syntax_error(exc: UnexpectedInput, text: str) -> FuzzySyntaxError:
    parser = lark_parser()
    if _CHAINED.search(text) is None:
        hidden = {"CHAIN", "IMPORT"}
        if isinstance(exc, UnexpectedToken) or isinstance(exc, UnexpectedEOF):
            exc.expected = set(exc.expected) - hidden
        elif isinstance(exc, UnexpectedCharacters) and exc.allowed:
            exc.allowed = set(exc.allowed) - hidden
    if isinstance(exc, UnexpectedEOF) or (isinstance(exc, UnexpectedToken)
                                          and exc.token.type == "$END"):
        expected = _expected(parser, set(exc.expected))
        lines = split_lines(text) or [""]  # at the end of the last line, not after its line end
        line, col = len(lines), len(lines[-1]) + 1
        hint = "an opening brace is never closed" if "'}'" in expected else None
        return FuzzySyntaxError(f"unexpected end of file; expected {_join_words(expected)}",
                                Span(line, col, line, col + 1), hint=hint)
    if isinstance(exc, UnexpectedCharacters):
        pos = exc.pos_in_stream if exc.pos_in_stream is not None else len(text)  # always set
        ch = text[pos] if pos < len(text) else ""
        shown = repr(ch) if not ch.isprintable() or ch in "'\"" else f"'{ch}'"
        allowed = _expected(parser, set(exc.allowed or ()) - {"_NEWLINE"})
        msg = f"unexpected character {shown}"
        if allowed:
            msg += f"; expected {_join_words(allowed)}"
        hint = "a string is never closed on its line" if ch == '"' else None
        return FuzzySyntaxError(msg, Span(exc.line, exc.column, exc.line, exc.column + 1,
                                          pos, pos + 1), hint=hint)
    assert isinstance(exc, UnexpectedToken)
    tok = exc.token
    expected_set = set(exc.expected) - {"_NEWLINE"} if tok.type != "_NEWLINE" else set(exc.expected)
    expected = _expected(parser, expected_set)
    found = "the end of the line" if tok.type == "_NEWLINE" else f"'{tok}'"
    hint = None
    keywords = [e.strip("'") for e in expected if e.startswith("'") and e.strip("'").isalpha()]
    if tok.type == "NAME" and keywords:
        hint = did_you_mean(str(tok), keywords)
    if tok.type == "NAME" and str(tok).lower() in KEYWORDS and hint is None:
        hint = f"'{tok}' is a keyword and cannot be used as a name here"
    if tok.type == "IS" and "'then'" in expected:
        hint = "is a 'then' missing before this?"
    if tok.type == "_NEWLINE" and "'/'" in expected or (tok.type == "RBRACE" and "the end of the line" in expected):
        hint = hint or "a table row ends early"
    span = _span(tok)
    if tok.type == "_NEWLINE":  # the line's end: where its \r\n, \r or \n starts
        at = tok.start_pos - 1 if tok.start_pos > 0 and text[tok.start_pos - 1] == "\r" \
            else tok.start_pos
        line, col = line_column(text, at)
        span = Span(line, col, line, col + 1, at, at + 1)
    return FuzzySyntaxError(f"unexpected {found}; expected {_join_words(expected)}", span,
                            hint=hint)
