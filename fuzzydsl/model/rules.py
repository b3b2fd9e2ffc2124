"""Rules: antecedent expressions (``is``, ``not``, ``and``, ``or``), consequents, and the tables
that expand into one rule per cell."""

from __future__ import annotations

from typing import Annotated, Any, Iterator, Literal, Union

from pydantic import Field, model_validator

from ..errors import FuzzyNameError, FuzzyValueError
from .base import ACTIVATIONS, COMPARISONS, NO_SPAN, SNORMS, TNORMS, Frozen, Name, Span, SpanMap


# --- rules ------------------------------------------------------------------------------------


class Is(Frozen):
    """``variable is [not] [hedge ...] term``; hedges apply innermost-last as written."""

    kind: Literal["is"] = "is"
    variable: str
    term: str
    hedges: tuple[str, ...] = ()
    negated: bool = False
    span: Span = NO_SPAN
    variable_span: Span = NO_SPAN
    term_span: Span = NO_SPAN


class Not(Frozen):
    kind: Literal["not"] = "not"
    operand: "Expression"
    span: Span = NO_SPAN


class And(Frozen):
    kind: Literal["and"] = "and"
    operands: tuple["Expression", ...]
    span: Span = NO_SPAN


class Or(Frozen):
    kind: Literal["or"] = "or"
    operands: tuple["Expression", ...]
    span: Span = NO_SPAN


Expression = Annotated[Union[Is, Not, And, Or], Field(discriminator="kind")]


def propositions(expr: Expression) -> Iterator[Is]:
    """Every ``variable is term`` leaf of an antecedent, left to right."""
    if isinstance(expr, Is):
        yield expr
    elif isinstance(expr, Not):
        yield from propositions(expr.operand)
    else:
        for op in expr.operands:
            yield from propositions(op)


class Consequent(Frozen):
    """``output is [hedge ...] term``: the hedges modify the rule's activation degree, innermost
    (the last written) first, as fuzzylite does."""

    variable: str
    term: str
    hedges: tuple[str, ...] = ()
    span: Span = NO_SPAN
    variable_span: Span = NO_SPAN
    term_span: Span = NO_SPAN


class TableCell(Frozen):
    """Where a rule came from when a table made it."""

    table: int  # index into System.tables
    row: str
    column: str


class Rule(Frozen):
    antecedent: Expression
    consequents: tuple[Consequent, ...]
    weight: float = 1.0
    span: Span = NO_SPAN
    weight_span: Span = NO_SPAN
    cell: TableCell | None = None
    block: int = 0  # index into System.blocks (0 also when the system declares none)

    @model_validator(mode="after")
    def _check(self) -> "Rule":
        if not 0.0 <= self.weight <= 1.0:
            raise FuzzyValueError(f"rule weight must lie in [0, 1]; got {self.weight:g}",
                                  self.weight_span)
        seen: set[str] = set()
        for c in self.consequents:
            if c.variable in seen:
                raise FuzzyNameError(f"output '{c.variable}' is assigned twice in one rule",
                                     c.variable_span)
            seen.add(c.variable)
        return self


class Cell(Frozen):
    """One table cell: a term per output (None for a '-' slot); all None means no rule."""

    values: tuple[str | None, ...]
    span: Span = NO_SPAN
    value_spans: tuple[Span, ...] = ()  # one per value, for errors that point at one slot

    @property
    def empty(self) -> bool:
        return all(v is None for v in self.values)


class TableRow(Frozen):
    term: Name
    cells: tuple[Cell, ...]
    span: Span = NO_SPAN


class Table(Frozen):
    """``table row \\ column [when var is term] -> out1 / out2 { header; rows }``."""

    row_variable: Name
    column_variable: Name
    when_variable: Name | None = None
    when_term: Name | None = None
    outputs: tuple[Name, ...]
    header: tuple[Name, ...]
    rows: tuple[TableRow, ...]
    span: Span = NO_SPAN
    block: int = 0  # the rule block its cells belong to

    def cell_rules(self, index: int) -> Iterator[Rule]:
        """One rule per non-empty cell: if row is R and column is C [and when is W] then ..."""
        for row in self.rows:
            for col, cell in zip(self.header, row.cells):
                if cell.empty:
                    continue
                props: list[Is] = [
                    Is(variable=self.row_variable.value, term=row.term.value, span=row.term.span,
                       variable_span=self.row_variable.span, term_span=row.term.span),
                    Is(variable=self.column_variable.value, term=col.value, span=col.span,
                       variable_span=self.column_variable.span, term_span=col.span),
                ]
                if self.when_variable is not None and self.when_term is not None:
                    props.append(Is(variable=self.when_variable.value, term=self.when_term.value,
                                    span=self.when_term.span, variable_span=self.when_variable.span,
                                    term_span=self.when_term.span))
                spans = cell.value_spans or (cell.span,) * len(cell.values)
                cons = tuple(
                    Consequent(variable=out.value, term=v, span=at, variable_span=out.span,
                               term_span=at)
                    for out, v, at in zip(self.outputs, cell.values, spans) if v is not None)
                yield Rule(antecedent=And(operands=tuple(props), span=cell.span), consequents=cons,
                           span=cell.span, block=self.block, cell=TableCell(table=index, row=row.term.value,
                                                          column=col.value))



class RuleBlock(Frozen):
    """``rules name { and = prod  activation = highest(2)  enabled = false ... }``: a group of
    rules with its own operators (None: the system's) and activation method (fuzzylite's
    RuleBlock). Blocks run in order; a rule testing an output sees what earlier rules concluded."""

    name: str | None = None
    enabled: bool = True
    and_: str | None = None
    or_: str | None = None
    implication: str | None = None
    activation: str = "general"
    rules: int | None = None  # first/last/highest/lowest: how many rules at most (default 1)
    threshold: float | None = None  # first/last: the least degree; threshold: the value compared
    comparison: str | None = None  # threshold: how the degree is compared with the threshold
    span: Span = NO_SPAN
    spans: Any = None  # where each setting was written (a SpanMap)

    @model_validator(mode="after")
    def _check(self) -> "RuleBlock":
        if not isinstance(self.spans, SpanMap):
            object.__setattr__(self, "spans", SpanMap(self.spans or {}))
        at = self.spans.get
        for key, allowed in (("and_", TNORMS), ("or_", SNORMS), ("implication", TNORMS)):
            value = getattr(self, key)
            if value is not None and value not in allowed:
                name = key.rstrip("_")
                raise FuzzyValueError(f"unknown {name} operator '{value}'; expected one of "
                                      f"{', '.join(allowed)}", at(name, self.span))
        if self.activation not in ACTIVATIONS:
            raise FuzzyValueError(f"unknown activation '{self.activation}'; expected one of "
                                  f"{', '.join(ACTIVATIONS)}", at("activation", self.span))
        where = at("activation", self.span)
        counted = ("first", "last", "highest", "lowest")
        if self.rules is not None and (self.activation not in counted or self.rules < 1):
            raise FuzzyValueError(f"activation {self.activation} takes no number of rules"
                                  if self.activation not in counted else
                                  f"activation {self.activation} needs at least 1 rule; got "
                                  f"{self.rules}", where)
        if self.threshold is not None:
            if self.activation not in ("first", "last", "threshold"):
                raise FuzzyValueError(f"activation {self.activation} takes no threshold", where)
            if not 0.0 <= self.threshold <= 1.0:
                raise FuzzyValueError(f"the threshold must lie in [0, 1]; got "
                                      f"{self.threshold:g}", where)
        if self.comparison is not None:
            if self.activation != "threshold":
                raise FuzzyValueError(f"activation {self.activation} takes no comparison", where)
            if self.comparison not in COMPARISONS:
                raise FuzzyValueError(f"unknown comparison '{self.comparison}'; expected one of "
                                      f"{' '.join(COMPARISONS)}", where)
        return self

    @property
    def is_plain(self) -> bool:
        """Enabled, general, with the system's operators: what a system without blocks means."""
        return (self.enabled and self.activation == "general" and self.and_ is None
                and self.or_ is None and self.implication is None)
