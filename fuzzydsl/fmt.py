"""The formatter: one canonical layout for a ``.fz`` file that keeps every comment.

How it works:

1. ``loads`` the text: a file that does not parse is refused with the parser's located error.
2. Parse it again with a second Lark instance on the same grammar that keeps every token
   (``keep_all_tokens``) and hands over the comments (``lexer_callbacks``). The tree gives the
   statements — a block's opening line, a setting, a term definition, a rule, a table's header
   row and each row, a closing brace — each with the tokens it owns; the model gives each its
   canonical text (the printer's functions, so ``fmt`` and ``to_fz`` agree).
3. Attach each comment to a statement by position. A comment with code before it on its line is
   an end-of-line comment of the statement that owns that code; it stays at the end of that
   statement's line (a statement written over several lines becomes one line: only its last
   end-of-line comment can stay at the end; the others move just above it). A comment alone on
   its line belongs to the statement that follows it (before a closing brace: at the indentation
   of the block's body; after the last statement: at the end of the file).
4. Emit the statements with their comments, keeping one blank line wherever the author left one
   or more between statements (never right after ``{`` or right before ``}``); settings are sorted
   into the canonical order (unless a setting carries a comment: comments never change order).
5. Check that the output means the same (``loads(out) == loads(text)``) and refuse otherwise.

The result is idempotent: ``format_text(format_text(x)) == format_text(x)``.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

from lark import Lark, Token, Tree

from . import printer
from .atomic import write_text
from .errors import FuzzyError, Span, split_lines
from .model import System
from .parser import read_text
from .text.lexer import GRAMMAR, TablePostLexer, lexable
from .parser import parse as _parse_model

__all__ = ["format_text", "format_file", "FormatError", "comments_of"]

INDENT = printer.INDENT
SETTING_RANK = {key: i for i, (key, _) in enumerate(printer.SETTING_ORDER)}


class FormatError(FuzzyError):
    """The formatter would change what the file means (a bug in fmt: the file is left alone)."""

    kind = "format"


@dataclass
class Item:
    """One output line: a statement, its source tokens and the comments attached to it."""

    text: str
    depth: int
    tokens: list[Token]
    kind: str = "stmt"  # "open", "close" or "stmt"
    sort_key: int | None = None  # settings: their place in the canonical order
    comments: list[tuple[Token, bool]] = field(default_factory=list)  # (comment, end-of-line?)

    @property
    def start_line(self) -> int:
        return _at(self.tokens[0].line)

    @property
    def end_line(self) -> int:
        return _at(self.tokens[-1].end_line)


def _at(position: int | None) -> int:
    """A token's line or offset: Lark sets them all when it lexes (they are optional only for
    tokens made by hand, which this module never sees)."""
    assert position is not None
    return position


# --- parsing with comments --------------------------------------------------------------------


class _Comments:
    """Collects comment tokens for one parse (Lark calls it from the lexer)."""

    def __init__(self) -> None:
        self.tokens: list[Token] = []

    def __call__(self, tok: Token) -> Token:
        self.tokens.append(tok)
        return tok


_COLLECTOR = _Comments()


@lru_cache(maxsize=1)
def _lark() -> Lark:
    return Lark(GRAMMAR.read_text(encoding="utf-8"), parser="lalr", lexer="contextual",
                postlex=TablePostLexer(), propagate_positions=True, maybe_placeholders=True,
                keep_all_tokens=True, lexer_callbacks={"COMMENT": _COLLECTOR})


def _parse(text: str) -> tuple[Tree[Token], list[Token]]:
    _COLLECTOR.tokens = []
    tree = _lark().parse(lexable(text))  # \r\n and \r read as \n, offsets unchanged
    comments, _COLLECTOR.tokens = _COLLECTOR.tokens, []
    return tree, comments


def comments_of(text: str) -> list[str]:
    """Every comment of a file, in order, as written (without trailing blanks).

    A scanner that knows only strings and ``#``: outside a string, ``#`` always starts a comment
    (no other token may contain one), so this agrees with the lexer and costs no parse.
    """
    text = lexable(text)
    found, i, n = [], 0, len(text)
    while i < n:
        ch = text[i]
        if ch == '"':
            i += 1
            while i < n and text[i] not in '"\n':
                i += 2 if text[i] == "\\" else 1
        elif ch == "#":
            end = text.find("\n", i)
            end = n if end < 0 else end
            found.append(text[i:end].rstrip())
            i = end
        i += 1
    return found


def _tokens(node: Any) -> list[Token]:
    if isinstance(node, Token):
        return [node] if node.type != "_NEWLINE" else []
    if node is None:
        return []
    out: list[Token] = []
    for child in node.children:
        out.extend(_tokens(child))
    return out


# --- the tree as a list of statements ---------------------------------------------------------


class _Layout:
    """Walks the keep-all-tokens tree alongside the model and makes the items."""

    def __init__(self, system: System) -> None:
        self.model = system
        self.items: list[Item] = []
        self.free_rules = iter(r for r in system.rules if r.cell is None)
        self.tables = iter(system.tables)
        self.sections = 0  # rules sections seen: the i-th is rule block i when there are blocks

    def add(self, text: str, depth: int, tokens: list[Token], kind: str = "stmt",
            sort_key: int | None = None) -> None:
        self.items.append(Item(text, depth, tokens, kind, sort_key))

    def split_block(self, node: Tree[Token]) -> tuple[list[Any], list[Any], Token]:
        """(children before '{', children inside, the '}' token)."""
        kids = node.children
        lb = next(i for i, c in enumerate(kids) if isinstance(c, Token) and c.type == "LBRACE")
        rb = max(i for i, c in enumerate(kids) if isinstance(c, Token) and c.type == "RBRACE")
        close = kids[rb]
        assert isinstance(close, Token)
        return kids[: lb + 1], kids[lb + 1: rb], close

    def walk(self, tree: Tree[Token]) -> list[Item]:
        for node in tree.children:  # the top-level blocks: system, input/output, rules
            assert isinstance(node, Tree)
            getattr(self, node.data)(node)
        return self.items

    def system(self, node: Tree[Token]) -> None:
        head, body, close = self.split_block(node)
        self.add(printer.system_header(self.model), 0, _tokens_of(head), "open")
        settings = self.model.settings
        for s in body:
            key = str(s.children[0].children[0]).lower()
            self.add(INDENT + printer.setting_line(key, settings), 1, _tokens(s),
                     sort_key=SETTING_RANK[key])
        self.add("}", 0, [close], "close")

    def variable(self, node: Tree[Token]) -> None:
        head, body, close = self.split_block(node)
        var = self.model.variables[str(node.children[1])]
        self.add(printer.variable_header(var), 0, _tokens_of(head), "open")
        terms = iter(var.terms)
        defs = []
        for td in body:
            n = sum(1 for c in td.children if isinstance(c, Token) and c.type == "NAME")
            defs.append(printer.term_def([next(terms) for _ in range(n)]))
        for td, line in zip(body, printer.align_terms(defs)):
            self.add(INDENT + line, 1, _tokens(td))
        self.add("}", 0, [close], "close")

    def rules(self, node: Tree[Token]) -> None:
        head, body, close = self.split_block(node)
        name = next((c for c in head if isinstance(c, Token) and c.type == "NAME"), None)
        self.add("rules" + (f" {name}" if name is not None else "") + " {", 0, _tokens_of(head),
                 "open")
        block = self.model.block(self.sections)
        self.sections += 1
        for entry in body:
            if entry.data == "rule":
                self.add(INDENT + printer.rule_line(next(self.free_rules)), 1, _tokens(entry))
            elif entry.data == "setting":
                key = str(entry.children[0].children[0]).lower()
                self.add(INDENT + printer.block_setting_line(key, block), 1, _tokens(entry),
                         sort_key=printer.BLOCK_ORDER.index(key))
            else:
                self.table(entry)
        self.add("}", 0, [close], "close")

    def table(self, node: Tree[Token]) -> None:
        head, body, close = self.split_block(node)
        table = next(self.tables)
        self.add(INDENT + printer.table_header(table), 1, _tokens_of(head), "open")
        grid = iter(printer.table_grid(table))
        for part in body:
            if isinstance(part, Tree):  # the header, then the rows
                self.add(INDENT * 2 + next(grid), 2, _tokens(part))
        self.add(INDENT + "}", 1, [close], "close")


def _tokens_of(children: list[Any]) -> list[Token]:
    out: list[Token] = []
    for c in children:
        out.extend(_tokens(c))
    return out


# --- comments and blank lines -----------------------------------------------------------------


def _attach(items: list[Item], comments: list[Token]) -> list[tuple[Token, bool]]:
    """Give each comment to its statement (see module doc); returns the file's trailing comments."""
    owners: list[tuple[int, int, int]] = []  # (start_pos, end_pos, item index), in source order
    for i, item in enumerate(items):
        for tok in item.tokens:
            owners.append((_at(tok.start_pos), _at(tok.end_pos), i))
    owners.sort()
    starts = [o[0] for o in owners]
    trailer: list[tuple[Token, bool]] = []
    for c in comments:
        k = bisect.bisect_left(starts, _at(c.start_pos))
        before = owners[k - 1] if k > 0 else None
        before_tok = None
        if before is not None:
            before_tok = next(t for t in items[before[2]].tokens if t.start_pos == before[0])
        if before is not None and before_tok is not None and before_tok.end_line == c.line:
            items[before[2]].comments.append((c, True))
        elif k < len(owners):
            items[owners[k][2]].comments.append((c, False))
        else:
            trailer.append((c, False))
    return trailer


def _blank_lines(text: str) -> set[int]:
    return {i + 1 for i, line in enumerate(split_lines(text)) if not line.strip()}


def _has_blank(blanks: set[int], after: int, before: int) -> bool:
    return any(after < n < before for n in blanks) if before - after > 1 else False


def _emit(items: list[Item], trailer: list[tuple[Token, bool]], text: str) -> str:
    blanks = _blank_lines(text)
    out: list[str] = []
    state = {"last": 0, "opened": False, "sorted": False}  # last source line, after '{', settings

    def push(line: str, src_line: int, end_line: int, blank_ok: bool) -> None:
        if (blank_ok and out and not state["opened"] and not state["sorted"]
                and src_line > state["last"] and _has_blank(blanks, state["last"], src_line)):
            out.append("")
        out.append(line)
        state["last"] = max(state["last"], end_line)
        state["opened"] = False

    for item in items:
        # a closing brace's comments sit at the indentation of the block's body
        indent = INDENT * (item.depth + (1 if item.kind == "close" else 0))
        leading = [c for c, _ in item.comments]
        trailing = leading.pop() if item.comments and item.comments[-1][1] else None
        for c in leading:
            push(indent + str(c).rstrip(), _at(c.line), _at(c.line), True)
        if item.kind == "close":
            state["sorted"] = False
        line = INDENT * item.depth + item.text.lstrip() if item.kind == "close" else item.text
        if trailing is not None:
            line += "  " + str(trailing).rstrip()
        push(line, item.start_line, item.end_line, item.kind != "close")
        if item.kind == "open":
            state["opened"] = True
            state["sorted"] = item.text.startswith("system ")
    for c, _ in trailer:
        push(str(c).rstrip(), _at(c.line), _at(c.line), True)
    return "\n".join(out) + "\n"


def _sort_settings(items: list[Item]) -> list[Item]:
    """Settings in the canonical order, unless one carries a comment.

    Comments keep their order in the file (a reader follows them top to bottom), so a block whose
    settings carry comments keeps the author's order of settings.
    """
    out: list[Item] = []
    run: list[Item] = []
    for item in items + [Item("", 0, [], "end")]:
        if item.sort_key is not None:
            run.append(item)
            continue
        if not any(i.comments for i in run):
            run.sort(key=lambda i: _at(i.sort_key))
        out.extend(run)
        run = []
        if item.kind != "end":
            out.append(item)
    return out


def _merge_empty_blocks(items: list[Item]) -> list[Item]:
    """``system s {`` + ``}`` with nothing between (and no comment in the way) → ``system s {}``."""
    out: list[Item] = []
    for item in items:
        prev = out[-1] if out else None
        if (item.kind == "close" and prev is not None and prev.kind == "open"
                and not any(c for c in item.comments if not c[1])
                and not (prev.comments and prev.comments[-1][1])):
            merged = Item(prev.text + "}", prev.depth, prev.tokens + item.tokens, "stmt")
            merged.comments = prev.comments + item.comments
            out[-1] = merged
            continue
        out.append(item)
    return out


def loads(text: str, path: str | None = None) -> System:
    """The model, structurally validated only: the linter's findings (a contradiction, ...) are
    no reason to refuse formatting a file."""
    return _parse_model(text, path)


# --- entry points -----------------------------------------------------------------------------


def format_text(text: str, path: str | None = None) -> str:
    """The canonical layout of ``text``; raises the parser's FuzzyError if it does not parse."""
    before = loads(text, path)
    tree, comments = _parse(text)
    items = _Layout(before).walk(tree)
    trailer = _attach(items, comments)
    items = _merge_empty_blocks(_sort_settings(items))
    out = _emit(items, trailer, text)
    try:
        after = loads(out, path)
    except FuzzyError as err:
        raise FormatError(f"fmt made text that does not parse ({err.message}); the file is left "
                          "as it is (please report this)", Span(1, 1, 1, 2), path=path) from None
    if after != before:
        raise FormatError("fmt would change what the file means; the file is left as it is "
                          "(please report this)", Span(1, 1, 1, 2), path=path)
    if [str(c).rstrip() for c in comments] != comments_of(out):
        raise FormatError("fmt would lose or reorder a comment; the file is left as it is "
                          "(please report this)", Span(1, 1, 1, 2), path=path)
    return out


def format_file(path: str | Path, *, write: bool = True) -> tuple[str, str]:
    """(old text, new text) of a file, written back atomically when it changes and ``write``."""
    text = read_text(path)
    new = format_text(text, str(path))
    if write and new != text:
        write_text(path, new, keep_mode=True)
    return text, new


