"""Text → model: the one entry point of the text stage (``parse``), and ``read_text``.

Lark parses ``grammar.lark`` (``text/lexer.py``), a Transformer builds the pydantic model
(``text/transform.py``; ``text/partition.py`` spaces a ``partition(...)``'s terms). Every error
that reaches the user is a ``FuzzyError`` with the file, line, column and span; Lark's exceptions
are translated once, into messages that say what was expected (``text/messages.py``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from lark import Token, Tree
from lark.exceptions import UnexpectedInput, VisitError

from .errors import (FuzzyError, FuzzyFileError, FuzzyNameError, FuzzySyntaxError, FuzzyValueError,
                     line_column, split_lines)
from .model import MAX_NESTING, Rule, Span, System, Table, Variable
from .text.lexer import check_characters, lark_parser, lexable
from .text.lexer import token_span as _span
from .text.messages import syntax_error
from .text.transform import ChainSyntax, ToModel


def parse(text: str, path: str | None = None) -> System:
    """Parse ``.fz`` text into a structurally valid System; raise a located FuzzyError on failure.

    Only parsing and the model's own checks: the linter's load-time validation (a contradiction,
    a term outside its range) and reading other formats by extension are ``fuzzydsl.loading``'s
    job (``fuzzydsl.load``/``fuzzydsl.loads``), so this module never imports the linter.
    """
    try:
        return _loads(text, path)
    except FuzzyError as err:
        raise err.located(path, text) from None


def _loads(text: str, path: str | None) -> System:
    return assemble(parse_items(text), path)


def parse_items(text: str) -> list[Any]:
    """The file's top-level items in order (system heads as dicts, Variables, rule blocks as
    lists, ``ChainSyntax`` for imports and chains), unlocated: ``fuzzydsl.chain`` splits a chain
    file into its systems with it."""
    check_characters(text)
    if all(not l.strip() or l.lstrip().startswith("#") for l in split_lines(text)):
        raise FuzzySyntaxError("empty file: expected a 'system' block", Span(1, 1, 1, 2))
    try:
        tree = lark_parser().parse(lexable(text))
    except UnexpectedInput as exc:
        raise syntax_error(exc, text) from None
    _check_nesting(tree)
    try:
        items = ToModel().transform(tree)
    except VisitError as exc:
        if isinstance(exc.orig_exc, FuzzyError):
            raise exc.orig_exc from None
        raise
    children: list[Any] = items.children
    return children


_EXPRESSION_NODES = frozenset({"negation", "and_expr", "or_expr", "proposition"})


def _check_nesting(tree: Tree[Token]) -> None:
    """Refuse antecedents nested deeper than MAX_NESTING before anything recurses into them
    (Lark's transformer, pydantic, the engine and the printer all do); walked with a stack."""
    stack: list[tuple[Any, int]] = [(tree, 0)]
    while stack:
        node, depth = stack.pop()
        if not isinstance(node, Tree):
            continue
        if node.data in _EXPRESSION_NODES:
            depth += 1
            if depth > MAX_NESTING:
                first = node
                while isinstance(first, Tree):  # its first token (Tree.scan_values recurses)
                    first = first.children[0]
                raise FuzzyValueError(f"this rule nests deeper than the limit of {MAX_NESTING} "
                                      "levels of not, and, or and parentheses", _span(first),
                                      hint="split it into several rules")
        stack.extend((child, depth) for child in node.children)


def assemble(items: list[Any], path: str | None) -> System:
    """One system from its items (``parse_items``); a chain's import or block is refused."""
    chained = next((i for i in items if isinstance(i, ChainSyntax)), None)
    if chained is not None:
        raise FuzzyNameError(f"this file connects systems (its '{chained.kind}' here): it is a "
                             "chain, not one system", chained.span,
                             hint="load it with fuzzydsl.chain.load; fuzzyc check, lint, eval, "
                             "compile and fmt take it as it is")
    systems = [i for i in items if isinstance(i, dict)]
    if not systems:
        raise FuzzySyntaxError("no 'system' block: a .fz file starts with 'system NAME { ... }'",
                               Span(1, 1, 1, 2))
    if len(systems) > 1:
        raise FuzzyNameError("a file holds one system; this is a second 'system' block",
                             systems[1]["span"])
    head = systems[0]
    variables = [i for i in items if isinstance(i, Variable)]
    rules: list[Rule] = []
    tables: list[Table] = []
    sections = [i for i in items if isinstance(i, tuple)]
    # sections with settings make rule blocks: then every section is one
    blocks = [b for b, _, _ in sections] if any(has for _, has, _ in sections) else []
    for index, (_, _, entries) in enumerate(sections):
        at = index if blocks else 0
        for entry in entries:
            if isinstance(entry, Table):
                entry = entry.model_copy(update={"block": at})
                tables.append(entry)
                rules.extend(entry.cell_rules(len(tables) - 1))
            else:
                rules.append(entry.model_copy(update={"block": at}) if at else entry)
    return System(inputs=tuple(v for v in variables if v.kind == "input"),
                  outputs=tuple(v for v in variables if v.kind == "output"),
                  rules=tuple(rules), tables=tuple(tables), blocks=tuple(blocks), path=path, **head)


def read_text(path: str | Path) -> str:
    """A file's text, or a FuzzyFileError that says in one line why it cannot be read."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except FileNotFoundError:
        raise FuzzyFileError("no such file", path=str(path)) from None
    except IsADirectoryError:
        raise FuzzyFileError("is a directory, not a .fz file", path=str(path)) from None
    except PermissionError:
        raise FuzzyFileError("permission denied", path=str(path)) from None
    except OSError as exc:
        raise FuzzyFileError(f"cannot read: {exc.strerror or exc}", path=str(path)) from None
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        text = data.decode("utf-8", errors="replace")
        line, col = line_column(text, len(data[: exc.start].decode("utf-8", errors="replace")))
        raise FuzzySyntaxError(f"byte 0x{data[exc.start]:02x} is not UTF-8 text: is it a binary "
                               "file?", Span(line, col, line, col + 1), path=str(path),
                               text=text) from None

