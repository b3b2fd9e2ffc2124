"""The connections of a chain, checked: every name known, outputs feed inputs, every system input
fed exactly once, units that agree, no cycle. Each violation is a located ``FuzzyError`` at the
statement that causes it; the checked chain comes with the order its systems are evaluated in."""

from __future__ import annotations

from typing import Any

from ..errors import FuzzyNameError, FuzzyValueError, did_you_mean
from ..model import Span, Variable
from ..text.transform import ChainSyntax
from .model import Chain, ChainInput, ChainOutput, Link, Member, Port

__all__ = ["build"]


def build(block: ChainSyntax, members: tuple[Member, ...], path: str | None) -> Chain:
    """The ``Chain`` of a parsed ``chain`` block over its member systems."""
    data = block.data
    systems = {m.name: m.system for m in members}
    inputs: list[ChainInput] = []
    links: list[Link] = []
    outputs: list[ChainOutput] = []
    names: dict[str, Span] = {}
    fed: dict[tuple[str, str], str] = {}  # (system, input) → what feeds it, for messages

    def port(syntax: ChainSyntax, kind: str) -> Port:
        p = Port(**syntax.data, span=syntax.span)
        _known(p, kind, systems)
        return p

    def feed(target: Port, by: str) -> None:
        key = (target.system, target.variable)
        if key in fed:
            raise FuzzyNameError(f"input {target} is fed twice: by {fed[key]} and by {by}",
                                 target.span, hint="an input takes one value; remove one of the "
                                 "connections")
        fed[key] = by

    def claim(name: str, span: Span, what: str) -> None:
        if name in names:
            raise FuzzyNameError(f"'{name}' names two inputs or outputs of the chain (first at "
                                 f"line {names[name].line}); this {what} needs another name",
                                 span)
        names[name] = span

    for st in data["statements"]:
        if st.kind == "input":
            claim(st.data["name"], st.data["name_span"], "input")
            targets = tuple(port(t, "input") for t in st.data["targets"])
            for t in targets:
                feed(t, f"chain input {st.data['name']}")
            _same_units([(str(t), _var(systems, t), t.span) for t in targets])
            inputs.append(ChainInput(name=st.data["name"], targets=targets, span=st.span,
                                     name_span=st.data["name_span"]))
        elif st.kind == "link":
            source = port(st.data["source"], "output")
            targets = tuple(port(t, "input") for t in st.data["targets"])
            for t in targets:
                feed(t, str(source))
                _same_units([(str(source), _var(systems, source), source.span),
                             (str(t), _var(systems, t), t.span)])
            links.append(Link(source=source, targets=targets, span=st.span))
        else:
            claim(st.data["name"], st.data["name_span"], "output")
            source = port(st.data["source"], "output")
            outputs.append(ChainOutput(name=st.data["name"], source=source, span=st.span,
                                       name_span=st.data["name_span"]))
    for m in members:
        for v in m.system.inputs:
            if (m.name, v.name) not in fed:
                raise FuzzyNameError(
                    f"input {m.name}.{v.name} is fed by nothing: connect an output to it or "
                    "make it an input of the chain", data["name_span"],
                    hint=f"input {v.name} -> {m.name}.{v.name}")
    if not outputs:
        raise FuzzyNameError(f"chain '{data['name']}' has no output", data["name_span"],
                             hint="name the result: SYSTEM.OUTPUT -> output NAME")
    order = _order(members, links)
    return Chain(name=data["name"], doc=data["doc"], members=members, inputs=tuple(inputs),
                 links=tuple(links), outputs=tuple(outputs), order=order, path=path,
                 span=block.span, name_span=data["name_span"])


def _known(p: Port, kind: str, systems: dict[str, Any]) -> None:
    """The port names a member system and one of its variables of the right kind."""
    if p.system not in systems:
        raise FuzzyNameError(f"no system '{p.system}' in this chain", p.system_span,
                             hint=did_you_mean(p.system, systems)
                             or f"its systems are {', '.join(systems) or 'none'}")
    system = systems[p.system]
    variables = system.variables
    if p.variable not in variables:
        wanted = [v.name for v in (system.inputs if kind == "input" else system.outputs)]
        raise FuzzyNameError(f"system '{p.system}' has no {kind} '{p.variable}'",
                             p.variable_span, hint=did_you_mean(p.variable, wanted)
                             or f"its {kind}s are {', '.join(wanted) or 'none'}")
    actual = variables[p.variable].kind
    if actual != kind:
        flow = ("a connection goes from an output (left of ->) to inputs (right of ->)"
                if kind == "input" else "only an output can feed inputs or leave the chain")
        raise FuzzyNameError(f"{p} is an {actual}, not an {kind}", p.span, hint=flow)


def _var(systems: dict[str, Any], p: Port) -> Variable:
    var: Variable = systems[p.system].variables[p.variable]
    return var


def _same_units(ends: list[tuple[str, Variable, Span]]) -> None:
    """Connected variables that both state a unit must state the same one."""
    first = next(((n, v) for n, v, _ in ends if v.unit), None)
    if first is None:
        return
    for name, var, span in ends:
        if var.unit and var.unit != first[1].unit:
            raise FuzzyValueError(f"unit mismatch: {first[0]} is in {first[1].unit}, {name} in "
                                  f"{var.unit}", span, hint="connect variables of one unit "
                                  "(convert in a system of its own if needed)")


def _order(members: tuple[Member, ...], links: list[Link]) -> tuple[str, ...]:
    """Members in evaluation order (each after those feeding it; ties in file order), or a
    located error at a connection of the first cycle found."""
    after: dict[str, list[tuple[str, Link]]] = {m.name: [] for m in members}
    need = {m.name: 0 for m in members}
    for link in links:
        for t in link.targets:
            after[link.source.system].append((t.system, link))
            need[t.system] += 1
    order: list[str] = []
    ready = [m.name for m in members if need[m.name] == 0]
    while ready:
        name = ready.pop(0)
        order.append(name)
        for nxt, _ in after[name]:
            need[nxt] -= 1
            if need[nxt] == 0:
                ready.append(nxt)
    if len(order) == len(members):
        return tuple(order)
    left = {m.name for m in members} - set(order)
    cycle, link = _cycle(left, links)
    raise FuzzyValueError(f"the chain has a cycle: {' -> '.join(cycle)}; a chain is evaluated "
                          "once per call, so no system may feed itself, even through others",
                          link.span, hint="break the loop (a value from the last step is the "
                          "caller's: make it a chain input)")


def _cycle(left: set[str], links: list[Link]) -> tuple[list[str], Link]:
    """One cycle among the members the topological sort left over, and its last-written link. Each of
    them has a feeding member among them, so walking back along feeding links must repeat."""
    feeders: dict[str, list[tuple[str, Link]]] = {n: [] for n in left}
    for link in links:
        for t in link.targets:
            if t.system in left and link.source.system in left:
                feeders[t.system].append((link.source.system, link))
    node = min(left)
    seen: dict[str, int] = {}
    back: list[tuple[str, Link]] = []
    while node not in seen:
        seen[node] = len(back)
        prev, link = feeders[node][0]
        back.append((prev, link))
        node = prev
    loop = back[seen[node]:]  # node <- p1 <- p2 ... <- node
    names = [node] + [p for p, _ in loop]
    names.reverse()  # in the direction the values flow
    # the connection written last closes the loop, as the reader meets it
    return names, max((link for _, link in loop), key=lambda k: (k.span.line, k.span.column))
