"""FCL text -> tokens (names, numbers, symbols; comments kept aside for the description), and the
cursor the reader walks them with."""

from __future__ import annotations

import re
from dataclasses import dataclass

from ...errors import FuzzySyntaxError
from ...model import Span
from ..common import Positions

_TOKEN = re.compile(r"""
    (?P<ws>\s+)
  | (?P<comment>\(\*.*?\*\)|/\*.*?\*/|//[^\n\r\x0b\x0c\x1c-\x1e\x85\u2028\u2029]*)
  | (?P<number>[+-]?(?:\d+(?:\.\d+)?|\.\d+)(?:[eE][+-]?\d+)?(?![A-Za-z_]))
  | (?P<name>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<sym>:=|\.\.|[:;(),|])
""", re.VERBOSE | re.DOTALL)
_BLOCK_NAME = re.compile(r"[ \t]*([^\s(/]+)")


@dataclass
class Token:
    kind: str  # number, name, sym, eof
    text: str
    span: Span

    @property
    def upper(self) -> str:
        return self.text.upper()


def tokenize(text: str, comments: list[Token] | None = None) -> list[Token]:
    out: list[Token] = []
    where = Positions(text)
    pos = 0
    while pos < len(text):
        if out and out[-1].upper == "FUNCTION_BLOCK" and text[pos] in " \t" \
                and where.at(pos)[0] == out[-1].span.line:
            # fuzzylite writes block names such as Sugeno-Tip-Calculator: the rest of the line
            m = _BLOCK_NAME.match(text, pos)
            if m:
                out.append(Token("name", m.group(1), where.span(m.start(1), m.end(1))))
                pos = m.end()
                continue
        m = _TOKEN.match(text, pos)
        if m and m.lastgroup == "sym" and text.startswith(("(*", "/*"), pos):
            m = None  # an opening comment whose closing never comes
        if not m:
            ch = text[pos]
            if text.startswith("(*", pos) or text.startswith("/*", pos):
                raise FuzzySyntaxError("a comment is never closed", where.span(pos, pos + 2))
            raise FuzzySyntaxError(f"unexpected character {ch!r}", where.span(pos, pos + 1))
        kind = m.lastgroup or ""
        if kind not in ("ws", "comment"):
            out.append(Token(kind, m.group(), where.span(pos, m.end())))
        elif kind == "comment" and comments is not None:
            comments.append(Token(kind, m.group(), where.span(pos, m.end())))
        pos = m.end()
    out.append(Token("eof", "", where.span(pos, pos + 1)))
    return out




class Cursor:
    """A position in the token list, with the expect/accept helpers the reader uses."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.comments: list[Token] = []
        self.toks = tokenize(text, self.comments)
        self.i = 0

    @property
    def tok(self) -> Token:
        return self.toks[self.i]

    def next(self) -> Token:
        t = self.toks[self.i]
        if t.kind != "eof":
            self.i += 1
        return t

    def at(self, *words: str) -> bool:
        return self.tok.kind == "name" and self.tok.upper in words

    def expect_word(self, *words: str) -> Token:
        if not self.at(*words):
            raise self.error(" or ".join(repr(w) for w in words))
        return self.next()

    def expect_sym(self, sym: str) -> Token:
        if not (self.tok.kind == "sym" and self.tok.text == sym):
            raise self.error(f"'{sym}'")
        return self.next()

    def accept_sym(self, sym: str) -> bool:
        if self.tok.kind == "sym" and self.tok.text == sym:
            self.next()
            return True
        return False

    def expect_name(self, what: str = "a name") -> Token:
        if self.tok.kind != "name":
            raise self.error(what)
        return self.next()

    def number(self, what: str = "a number") -> tuple[float, Span]:
        t = self.tok
        if t.kind == "number" or (t.kind == "name" and t.text.lower() in ("nan", "inf")):
            self.next()
            return float(t.text), t.span
        raise self.error(what)

    def error(self, expected: str) -> FuzzySyntaxError:
        t = self.tok
        found = "the end of the file" if t.kind == "eof" else f"'{t.text}'"
        return FuzzySyntaxError(f"expected {expected}, found {found}", t.span)
