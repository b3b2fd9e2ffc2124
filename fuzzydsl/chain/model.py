"""The model of a chain: member systems (written in the file or imported), the chain's own inputs
and outputs, and the connections from a system's output to other systems' inputs.

Like the system model, it is frozen pydantic and spans never affect equality, so two chains that
mean the same compare equal whatever their layout (``fuzzyc fmt`` relies on it). What the
connections must satisfy (every name known, every input fed exactly once, units agreeing, no
cycle) is checked where the chain is built (``fuzzydsl.chain.check``); an instance of ``Chain``
has passed those checks, and ``order`` is the order its systems are evaluated in.
"""

from __future__ import annotations

from functools import cached_property

from ..model import NO_SPAN, Span, System, Variable
from ..model.base import Frozen


class Port(Frozen):
    """``system.variable``: one input or output of a member system, as written."""

    system: str
    variable: str
    span: Span = NO_SPAN
    system_span: Span = NO_SPAN
    variable_span: Span = NO_SPAN

    def __str__(self) -> str:
        return f"{self.system}.{self.variable}"


class ChainInput(Frozen):
    """``input e -> nav.e, blend.e``: a value from outside fed to one or more system inputs."""

    name: str
    targets: tuple[Port, ...]
    span: Span = NO_SPAN
    name_span: Span = NO_SPAN


class Link(Frozen):
    """``nav.w -> blend.w_nav``: a system's output fed to other systems' inputs."""

    source: Port
    targets: tuple[Port, ...]
    span: Span = NO_SPAN


class ChainOutput(Frozen):
    """``blend.w -> output w``: a system's output that leaves the chain."""

    name: str
    source: Port
    span: Span = NO_SPAN
    name_span: Span = NO_SPAN


class Import(Frozen):
    """``import "tuner.fz" as tuner``: ``path`` as written (relative to the importing file)."""

    path: str
    alias: str
    resolved: str
    span: Span = NO_SPAN
    path_span: Span = NO_SPAN
    alias_span: Span = NO_SPAN


class Member(Frozen):
    """A system of the chain under its chain-local name (the alias of an import, else the name
    of its ``system`` block)."""

    name: str
    system: System
    imported: Import | None = None


class Chain(Frozen):
    """A validated chain (see the module docstring)."""

    name: str
    doc: str | None = None
    members: tuple[Member, ...]
    inputs: tuple[ChainInput, ...]
    links: tuple[Link, ...]
    outputs: tuple[ChainOutput, ...]
    order: tuple[str, ...]  # member names, each after every member that feeds it
    path: str | None = None
    span: Span = NO_SPAN
    name_span: Span = NO_SPAN

    @cached_property
    def systems(self) -> dict[str, System]:
        return {m.name: m.system for m in self.members}

    def variable(self, port: Port) -> Variable:
        return self.systems[port.system].variables[port.variable]

    @cached_property
    def input_variables(self) -> dict[str, Variable]:
        """Each chain input as the variable of its first target (its range and unit)."""
        return {i.name: self.variable(i.targets[0]) for i in self.inputs}

    @cached_property
    def output_variables(self) -> dict[str, Variable]:
        return {o.name: self.variable(o.source) for o in self.outputs}

    @property
    def input_names(self) -> tuple[str, ...]:
        return tuple(i.name for i in self.inputs)

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(o.name for o in self.outputs)

    def summary(self) -> str:
        links = sum(len(link.targets) for link in self.links)
        return (f"chain {self.name}: {len(self.members)} systems "
                f"({', '.join(self.order)}), {len(self.inputs)} inputs, "
                f"{len(self.outputs)} outputs, {links} connection{'s' if links != 1 else ''}")
