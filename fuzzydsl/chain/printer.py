"""A chain → ``.fz`` text: its imports, its own systems (``fuzzydsl.printer``'s text of each),
then the chain block: inputs, connections, outputs. ``loads(to_fz(c), c.path) == c``."""

from __future__ import annotations

from .. import printer
from ..text.transform import ChainSyntax
from .model import Chain, Port

__all__ = ["chain_header", "statement_line", "to_fz"]

INDENT = printer.INDENT


def chain_header(name: str, doc: str | None) -> str:
    return f"chain {name}" + (f" {printer.quote(doc)}" if doc is not None else "") + " {"


def import_line(path: str, alias: str) -> str:
    return f"import {printer.quote(path)} as {alias}"


def _port(p: Port | ChainSyntax) -> str:
    if isinstance(p, ChainSyntax):
        return f"{p.data['system']}.{p.data['variable']}"
    return str(p)


def statement_line(st: ChainSyntax) -> str:
    """One statement of a chain block as parsed (``fuzzyc fmt`` keeps the author's order)."""
    d = st.data
    if st.kind == "input":
        return f"input {d['name']} -> " + ", ".join(_port(t) for t in d["targets"])
    if st.kind == "link":
        return f"{_port(d['source'])} -> " + ", ".join(_port(t) for t in d["targets"])
    return f"{_port(d['source'])} -> output {d['name']}"


def to_fz(chain: Chain) -> str:
    blocks: list[str] = []
    imports = [import_line(m.imported.path, m.name) for m in chain.members if m.imported]
    if imports:
        blocks.append("\n".join(imports) + "\n")
    for m in chain.members:
        if m.imported is None:
            blocks.append(printer.to_fz(m.system))
    lines = [chain_header(chain.name, chain.doc)]
    lines += [f"{INDENT}input {i.name} -> " + ", ".join(map(str, i.targets)) for i in chain.inputs]
    lines += [f"{INDENT}{link.source} -> " + ", ".join(map(str, link.targets))
              for link in chain.links]
    lines += [f"{INDENT}{o.source} -> output {o.name}" for o in chain.outputs]
    blocks.append("\n".join(lines + ["}"]) + "\n")
    return "\n".join(blocks)
