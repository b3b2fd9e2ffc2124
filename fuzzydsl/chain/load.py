"""Reading a chain file: its ``system`` sections, its imports and its ``chain`` block.

A chain file is a ``.fz`` file with a ``chain`` block. Each ``system`` block starts a section:
the inputs, outputs and rules after it, up to the next ``system`` block, are that system's (the
same text as a one-system file). ``import "PATH" as NAME`` brings in a system from another file
of any format ``fuzzydsl.load`` reads (``.fz``, MATLAB ``.fis``, ``.fcl``, ``.fll``), the path
relative to the importing file; imports and the chain block may stand anywhere at the top level.
Every error is located: in this file (an unknown name, a cycle, a missing import) or in the
imported file (its own errors).

A file without ``chain`` or ``import`` is a single system and is read by ``fuzzydsl.load`` as
always; ``is_chain_text`` says which of the two a text is.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from ..errors import FuzzyError, FuzzyNameError, FuzzySyntaxError
from ..loading import load as load_system, validated
from ..model import Span, System, Variable
from ..parser import assemble, parse_items, read_text
from ..text.transform import ChainSyntax
from .check import build
from .model import Chain, Import, Member

__all__ = ["is_chain_text", "is_chain_file", "load", "loads", "sections"]

# Quick look before a full parse: a chain file has a line that starts with 'chain' or 'import'.
_CHAIN_WORD = re.compile(r"^[ \t]*(?:chain|import)\b", re.IGNORECASE | re.MULTILINE)


def is_chain_text(text: str) -> bool:
    """True when ``text`` holds an ``import`` or a ``chain`` block (a text that does not parse
    but looks like one counts as a chain, so its error comes from the chain loader)."""
    if _CHAIN_WORD.search(text) is None:
        return False
    try:
        items = parse_items(text)
    except FuzzyError:
        return True
    return any(isinstance(i, ChainSyntax) for i in items)


def is_chain_file(path: str | Path) -> bool:
    """``is_chain_text`` of a ``.fz`` file's text (other formats hold one system; an unreadable
    file is not a chain: its error comes from the usual loader)."""
    if Path(path).suffix.lower() not in ("", ".fz"):
        return False
    try:
        return is_chain_text(read_text(path))
    except FuzzyError:
        return False


def sections(items: list[Any]) -> tuple[list[list[Any]], list[ChainSyntax], list[ChainSyntax]]:
    """(the items of each system section, the imports, the chain blocks), in file order."""
    parts: list[list[Any]] = []
    imports: list[ChainSyntax] = []
    chains: list[ChainSyntax] = []
    for item in items:
        if isinstance(item, ChainSyntax):
            (imports if item.kind == "import" else chains).append(item)
        elif isinstance(item, dict):  # a system block opens a section
            parts.append([item])
        elif not parts:
            what, span = _describe(item)
            raise FuzzySyntaxError(f"{what} belongs to no system: in a chain file, inputs, "
                                   "outputs and rules follow their 'system' block", span)
        else:
            parts[-1].append(item)
    return parts, imports, chains


def _describe(item: Any) -> tuple[str, Span]:
    if isinstance(item, Variable):
        return f"{item.kind} '{item.name}'", item.name_span
    first = item[0] if item else None
    return "this rules block", getattr(first, "span", Span(1, 1, 1, 2))


def loads(text: str, path: str | None = None, *, validate: bool = True) -> Chain:
    """A chain file's text → a checked ``Chain``; ``validate`` applies each system's load-time
    validation (``fuzzydsl.load``'s), as for a one-system file."""
    try:
        return _loads(text, path, validate)
    except FuzzyError as err:
        raise err.located(path, text) from None


def load(path: str | Path, *, validate: bool = True) -> Chain:
    """Read a chain file (imports resolved relative to it) and check it."""
    return loads(read_text(path), str(path), validate=validate)


def _loads(text: str, path: str | None, validate: bool) -> Chain:
    items = parse_items(text)
    parts, imports, chains = sections(items)
    if not chains:
        where = imports[0].span if imports else Span(1, 1, 1, 2)
        raise FuzzySyntaxError("this file imports systems but has no 'chain' block that "
                               "connects them", where,
                               hint="add chain NAME { input x -> sys.x  sys.y -> output y }")
    if len(chains) > 1:
        raise FuzzyNameError("a file holds one chain; this is a second 'chain' block",
                             chains[1].span)
    members: list[Member] = []
    taken: dict[str, Span] = {}

    def claim(name: str, span: Span) -> None:
        if name in taken:
            raise FuzzyNameError(f"'{name}' names two systems of this chain (first at line "
                                 f"{taken[name].line})", span,
                                 hint="give the import another name: import \"...\" as other")
        taken[name] = span

    for part in parts:
        system = assemble(part, path)
        if validate:
            system = validated(system, text)
        claim(system.name, system.name_span)
        members.append(Member(name=system.name, system=system))
    for imp in imports:
        data = imp.data
        claim(data["alias"], data["alias_span"])
        resolved = _resolve(data["path"], path)
        system = _import(resolved, data["path"], data["path_span"], validate)
        members.append(Member(name=data["alias"], system=system, imported=Import(
            path=data["path"], alias=data["alias"], resolved=resolved, span=imp.span,
            path_span=data["path_span"], alias_span=data["alias_span"])))
    return build(chains[0], tuple(members), path)


def _resolve(written: str, importer: str | None) -> str:
    base = Path(importer).parent if importer else Path(".")
    target = Path(written)
    return str(target if target.is_absolute() else base / target)


def _import(resolved: str, written: str, span: Span, validate: bool) -> System:
    try:
        return load_system(resolved, validate=validate)
    except FuzzyError as err:
        if err.kind == "file":  # missing or unreadable: say so at the import, with a caret
            raise FuzzyNameError(f"cannot import \"{written}\": {err.message}", span,
                                 hint=f"the path is relative to this file: {resolved}") from None
        raise
