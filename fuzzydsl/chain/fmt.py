"""``fuzzyc fmt`` for a chain file: the one-system formatter's layout (``fuzzydsl.fmt``) section
by section, imports and the chain block in canonical form, every comment kept, the statements
of the chain block in the author's order; refused (the file left alone) unless the result
loads to the same chain with the same comments."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from lark import Token, Tree

from .. import fmt
from ..atomic import write_text
from ..errors import FuzzyError, Span
from ..model import System
from ..parser import assemble, parse_items, read_text
from ..text.transform import ChainSyntax
from .load import loads, sections
from .printer import chain_header, import_line, statement_line

__all__ = ["format_chain_text", "format_chain_file"]


class _ChainLayout(fmt._Layout):
    """The formatter's walk with one model per section, plus imports and the chain block."""

    def __init__(self, systems: list[System], syntax: list[ChainSyntax]) -> None:
        # no super().__init__: its one model is set per section (a chain may have none)
        self.items = []
        self.members = iter(systems)
        self.syntax = iter(syntax)

    def system(self, node: Tree[Token]) -> None:
        self.model: System = next(self.members)
        self.sections = 0  # the rule-block counter of fmt._Layout, per system
        self.free_rules = iter(r for r in self.model.rules if r.cell is None)
        self.tables = iter(self.model.tables)
        super().system(node)

    def import_stmt(self, node: Tree[Token]) -> None:
        st = next(self.syntax)
        self.add(import_line(st.data["path"], st.data["alias"]), 0, fmt._tokens(node))

    def chain(self, node: Tree[Token]) -> None:
        st = next(self.syntax)
        head, body, close = self.split_block(node)
        self.add(chain_header(st.data["name"], st.data["doc"]), 0, fmt._tokens_of(head), "open")
        for part, statement in zip((b for b in body if isinstance(b, Tree)),
                                   st.data["statements"]):
            self.add(fmt.INDENT + statement_line(statement), 1, fmt._tokens(part))
        self.add("}", 0, [close], "close")


def format_chain_text(text: str, path: str | None = None) -> str:
    """The canonical layout of a chain file's text (raises its located error if it does not
    load)."""
    before = loads(text, path, validate=False)
    items = parse_items(text)
    parts, _, _ = sections(items)
    systems = [assemble(p, path) for p in parts]
    syntax = [i for i in items if isinstance(i, ChainSyntax)]
    tree, comments = fmt._parse(text)
    layout: Any = _ChainLayout(systems, syntax)
    found = layout.walk(tree)
    trailer = fmt._attach(found, comments)
    found = fmt._merge_empty_blocks(fmt._sort_settings(found))
    out = fmt._emit(found, trailer, text)
    try:
        after = loads(out, path, validate=False)
    except FuzzyError as err:
        raise fmt.FormatError(f"fmt made text that does not load ({err.message}); the file is "
                              "left as it is (please report this)", Span(1, 1, 1, 2),
                              path=path) from None
    if after != before:
        raise fmt.FormatError("fmt would change what the chain means; the file is left as it is "
                              "(please report this)", Span(1, 1, 1, 2), path=path)
    if [str(c).rstrip() for c in comments] != fmt.comments_of(out):
        raise fmt.FormatError("fmt would lose or reorder a comment; the file is left as it is "
                              "(please report this)", Span(1, 1, 1, 2), path=path)
    return out


def format_chain_file(path: str | Path, *, write: bool = True) -> tuple[str, str]:
    text = read_text(path)
    new = format_chain_text(text, str(path))
    if write and new != text:
        write_text(path, new, keep_mode=True)
    return text, new
