"""The validated, immutable model of a fuzzy system: what a ``.fz`` file means.

Every model carries the ``Span`` it came from so that any later stage (linter, compiler, language
server) can point back at the text. Spans are metadata, not meaning: two models that differ only in
where they were written compare equal (see ``Span.__eq__`` below), which is what the formatter and
the format converters need to prove they preserve meaning.

Validators sit next to what they check and raise ``FuzzyValueError`` / ``FuzzyNameError`` with the
offending span; the loader adds the file path and text.
"""

from __future__ import annotations

from functools import cached_property
from typing import Annotated, Any, Iterator, Literal, Mapping, Union

from pydantic import BaseModel, ConfigDict, Field, model_validator

from . import errors
from .errors import FuzzyNameError, FuzzyValueError, did_you_mean
from .membership import MATLAB_ALIASES, SHAPES


class Span(errors.Span):
    """A source span that never affects equality (see module docstring)."""

    __repr__ = errors.Span.__repr__

    def __eq__(self, other: object) -> bool:
        return isinstance(other, errors.Span)

    def __hash__(self) -> int:
        return 0


def span_of(s: errors.Span | None) -> Span:
    if s is None:
        return Span(1, 1, 1, 2)
    return Span(s.line, s.column, s.end_line, s.end_column, s.start, s.end)


NO_SPAN = Span(1, 1, 1, 2)

# --- limits: what every command can handle, checked when a model is built ------------------------

#: Largest magnitude of any number in a system. Ranges, centroids (Σ x·μ) and the exact centroid's
#: polynomial terms (x²) must stay finite in double precision, with room for the sums.
MAX_MAGNITUDE = 1e100
#: Deepest nesting of an antecedent (`not`, `and`/`or`, parentheses): every stage walks
#: expressions recursively, and Python's stack is about a thousand frames.
MAX_NESTING = 64
#: Most samples of an output's universe: the engine holds points × resolution degrees.
MAX_RESOLUTION = 100_001
#: Narrowest range relative to its magnitude: below this the samples of a universe repeat.
MIN_RELATIVE_WIDTH = 1e-9


def check_resolution(value: object, span: "errors.Span") -> None:
    if isinstance(value, int) and not isinstance(value, bool):
        if value < 2:
            raise FuzzyValueError(f"resolution must be at least 2; got {value}", span)
        if value > MAX_RESOLUTION:
            raise FuzzyValueError(f"resolution {value} is above the limit of {MAX_RESOLUTION} "
                                  "samples", span, hint="use resolution = exact for a closed "
                                  "form, or fewer samples")


# --- vocabulary: canonical names and the aliases users may write ------------------------------

TNORMS = ("min", "prod", "bounded_difference", "drastic_product", "einstein_product",
          "hamacher_product", "nilpotent_minimum")
SNORMS = ("max", "probor", "bounded_sum", "drastic_sum", "einstein_sum", "hamacher_sum",
          "nilpotent_maximum")
AGGREGATIONS = SNORMS + ("sum",)
MAMDANI_DEFUZZIFIERS = ("centroid", "bisector", "mom", "som", "lom")
SUGENO_DEFUZZIFIERS = ("weighted_average", "weighted_sum")
DEFUZZIFIERS = MAMDANI_DEFUZZIFIERS + SUGENO_DEFUZZIFIERS
OUT_OF_RANGE = ("clamp", "error")
HEDGES = ("very", "somewhat", "extremely", "seldom", "any")

ALIASES = {
    "minimum": "min", "product": "prod", "algebraic_product": "prod", "lukasiewicz": "bounded_difference",
    "drastic": "drastic_product", "einstein": "einstein_product", "hamacher": "hamacher_product",
    "maximum": "max", "probabilistic_sum": "probor", "algebraic_sum": "probor",
    "mean_of_maximum": "mom", "smallest_of_maximum": "som", "largest_of_maximum": "lom",
    "wtaver": "weighted_average", "wtsum": "weighted_sum",
}


def canonical(word: str) -> str:
    w = word.lower()
    return ALIASES.get(w, w)


class Metadata:
    """A mixin for containers that describe the text, not the meaning (like ``Span``): any two
    compare equal, so they never make two models unequal."""

    _container: type = object  # what it compares equal to: any dict, any tuple, ...

    def __eq__(self, other: object) -> bool:
        return isinstance(other, self._container)

    def __ne__(self, other: object) -> bool:
        return not self == other

    def __hash__(self) -> int:
        return 0


class SpanMap(Metadata, dict):  # type: ignore[misc]
    """Where each setting was written."""

    _container = dict


class Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", arbitrary_types_allowed=True)


class Name(Frozen):
    """A name as written, with where it was written."""

    value: str
    span: Span = NO_SPAN


# --- variables and terms ----------------------------------------------------------------------


class Term(Frozen):
    """A linguistic term: ``NB = triangle(-1, -0.667, -0.333)``."""

    name: str
    shape: str
    params: tuple[float, ...]
    span: Span = NO_SPAN
    name_span: Span = NO_SPAN
    partition: str | None = None  # e.g. "triangle" when made by partition(triangle)

    @model_validator(mode="after")
    def _check(self) -> "Term":
        shape = SHAPES.get(self.shape)
        if shape is None:
            hint = did_you_mean(self.shape, [*SHAPES, *MATLAB_ALIASES])  # MATLAB names too
            raise FuzzyNameError(f"unknown membership function '{self.shape}'", self.span, hint=hint)
        if not shape.variadic and len(self.params) != len(shape.params):
            raise FuzzyValueError(
                f"{self.shape}({', '.join(shape.params)}) takes {len(shape.params)} parameters, "
                f"got {len(self.params)}", self.span)
        msg = shape.check(self.params)
        if msg:
            raise FuzzyValueError(f"term '{self.name}': {self.shape}: {msg}", self.span)
        return self

    @property
    def is_sugeno(self) -> bool:
        return SHAPES[self.shape].sugeno


class Variable(Frozen):
    """An input or output linguistic variable with its universe [low, high]."""

    kind: Literal["input", "output"]
    name: str
    low: float
    high: float
    terms: tuple[Term, ...]
    doc: str | None = None  # the optional quoted description after the name
    unit: str | None = None
    default: float | None = None  # outputs: the value when no rule fires
    default_span: Span = NO_SPAN
    defuzzifier: str | None = None  # outputs: overrides the system's
    resolution: int | Literal["exact"] | None = None  # outputs: overrides the system's
    out_of_range: Literal["clamp", "error"] | None = None  # inputs: overrides the system's
    span: Span = NO_SPAN
    name_span: Span = NO_SPAN
    range_span: Span = NO_SPAN

    @model_validator(mode="after")
    def _check(self) -> "Variable":
        if not self.low < self.high:
            raise FuzzyValueError(
                f"range of '{self.name}' must have low < high; got [{self.low:g}, {self.high:g}]",
                self.range_span)
        self._check_limits()
        seen: dict[str, Term] = {}
        for t in self.terms:
            if t.name in seen:
                raise FuzzyNameError(f"duplicate term '{t.name}' in '{self.name}'", t.name_span,
                                     hint=f"first defined at line {seen[t.name].name_span.line}")
            seen[t.name] = t
        if not self.terms:
            raise FuzzyValueError(f"'{self.name}' has no terms", self.name_span)
        if self.kind == "input":
            for t in self.terms:
                if t.is_sugeno:
                    raise FuzzyValueError(
                        f"'{t.shape}' is a Takagi-Sugeno output term; input '{self.name}' needs a "
                        "membership function", t.span)
        else:
            kinds = {t.is_sugeno for t in self.terms}
            if len(kinds) > 1:
                raise FuzzyValueError(
                    f"output '{self.name}' mixes Takagi-Sugeno terms (constant, linear) with "
                    "membership functions", self.terms[-1].span)
            if self.default is not None and not self.low <= self.default <= self.high:
                raise FuzzyValueError(
                    f"default {self.default:g} of '{self.name}' lies outside its range "
                    f"[{self.low:g}, {self.high:g}]", self.default_span)
            if self.defuzzifier is not None:
                allowed = SUGENO_DEFUZZIFIERS if self.is_sugeno else MAMDANI_DEFUZZIFIERS
                if self.defuzzifier not in allowed:
                    kind = "Takagi-Sugeno" if self.is_sugeno else "Mamdani"
                    raise FuzzyValueError(
                        f"defuzzifier '{self.defuzzifier}' does not apply to {kind} output "
                        f"'{self.name}'; use one of {', '.join(allowed)}", self.span)
        return self

    def _check_limits(self) -> None:
        """The range and every parameter within ±MAX_MAGNITUDE, and a range wide enough to
        sample (the parser checks each number it reads; this catches models built in code)."""
        numbers = [self.low, self.high] + [p for t in self.terms for p in t.params]
        if any(not abs(x) <= MAX_MAGNITUDE for x in numbers):  # also NaN
            raise FuzzyValueError(f"'{self.name}': numbers must be finite and lie within "
                                  f"±{MAX_MAGNITUDE:g}", self.range_span)
        width = self.high - self.low
        if width < MIN_RELATIVE_WIDTH * max(abs(self.low), abs(self.high)):
            raise FuzzyValueError(
                f"range of '{self.name}' is too narrow for its magnitude: the width "
                f"{width:g} must be at least {MIN_RELATIVE_WIDTH:g} of the larger end", self.range_span)
        if self.resolution is not None:
            check_resolution(self.resolution, self.span)

    @property
    def is_sugeno(self) -> bool:
        return self.kind == "output" and self.terms[0].is_sugeno

    def term(self, name: str) -> Term:
        for t in self.terms:
            if t.name == name:
                return t
        raise KeyError(name)

    @property
    def term_names(self) -> tuple[str, ...]:
        return tuple(t.name for t in self.terms)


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
    variable: str
    term: str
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
                           span=cell.span, cell=TableCell(table=index, row=row.term.value,
                                                          column=col.value))


# --- the system -------------------------------------------------------------------------------


class Settings(Frozen):
    """The ``system { ... }`` operators. Names are canonical (see ALIASES)."""

    and_: str = "min"
    or_: str = "max"
    implication: str = "min"
    aggregation: str = "max"
    defuzzifier: str = "centroid"
    resolution: int | Literal["exact"] | None = None  # None: exact where possible, else 101
    out_of_range: Literal["clamp", "error"] = "clamp"
    spans: Any = Field(default_factory=SpanMap)  # where each setting was written (a SpanMap)

    @model_validator(mode="after")
    def _check(self) -> "Settings":
        if not isinstance(self.spans, SpanMap):
            object.__setattr__(self, "spans", SpanMap(self.spans or {}))
        for key, allowed in (("and_", TNORMS), ("or_", SNORMS), ("implication", TNORMS),
                             ("aggregation", AGGREGATIONS), ("defuzzifier", DEFUZZIFIERS)):
            value = getattr(self, key)
            if value not in allowed:
                name = key.rstrip("_")
                raise FuzzyValueError(
                    f"unknown {name} operator '{value}'; expected one of {', '.join(allowed)}",
                    self.spans.get(name, NO_SPAN), hint=did_you_mean(value, allowed))
        check_resolution(self.resolution, self.spans.get("resolution", NO_SPAN))
        return self


class Findings(Metadata, tuple):  # type: ignore[misc]
    """The linter's warnings attached to a loaded system."""

    _container = tuple


class System(Frozen):
    name: str
    doc: str | None = None
    settings: Settings = Settings()
    inputs: tuple[Variable, ...]
    outputs: tuple[Variable, ...]
    rules: tuple[Rule, ...]
    tables: tuple[Table, ...] = ()
    path: str | None = Field(default=None, exclude=True, repr=False)
    span: Span = NO_SPAN
    name_span: Span = NO_SPAN
    # Warnings of `fuzzyc lint` found when the system was loaded (fuzzydsl.lint.validate).
    diagnostics: Any = Field(default=Findings(), exclude=True, repr=False)

    @model_validator(mode="after")
    def _check(self) -> "System":
        seen: dict[str, Variable] = {}
        for v in self.inputs + self.outputs:
            if v.name in seen:
                raise FuzzyNameError(f"duplicate variable '{v.name}'", v.name_span,
                                     hint=f"first defined at line {seen[v.name].name_span.line}")
            seen[v.name] = v
        if not self.outputs:
            raise FuzzyValueError(f"system '{self.name}' declares no output", self.name_span)
        for out in self.outputs:
            self._check_output(out)
        for i, table in enumerate(self.tables):
            self._check_table(i, table)
        for rule in self.rules:
            self._check_rule(rule)
        return self

    # -- equality: what the system means, not where it was read from --

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, System):
            return NotImplemented
        return all(getattr(self, f) == getattr(other, f) for f in _MEANING)

    def __hash__(self) -> int:
        return hash(tuple(getattr(self, f) for f in _MEANING))

    # -- helpers used by the validators and by every later stage --

    @property
    def variables(self) -> dict[str, Variable]:
        return {v.name: v for v in self.inputs + self.outputs}

    def input(self, name: str) -> Variable:
        return next(v for v in self.inputs if v.name == name)

    def output(self, name: str) -> Variable:
        return next(v for v in self.outputs if v.name == name)

    def defuzzifier_of(self, out: Variable) -> str:
        if out.defuzzifier:
            return out.defuzzifier
        if out.is_sugeno:
            return (self.settings.defuzzifier if self.settings.defuzzifier in SUGENO_DEFUZZIFIERS
                    else "weighted_average")
        return self.settings.defuzzifier

    def resolution_of(self, out: Variable) -> int | Literal["exact"] | None:
        return out.resolution if out.resolution is not None else self.settings.resolution

    def summary(self) -> str:
        ins = ", ".join(v.name for v in self.inputs)
        outs = ", ".join(v.name for v in self.outputs)
        free = sum(1 for r in self.rules if r.cell is None)
        parts = []
        if self.tables:
            cells = len(self.rules) - free
            parts.append(f"{len(self.tables)} table{'s' if len(self.tables) != 1 else ''}, "
                         f"{cells} cell{'s' if cells != 1 else ''}")
        if free:
            parts.append(f"{free} free-form")
        detail = f" ({'; '.join(parts)})" if parts else ""
        def count(n: int, word: str) -> str:
            return f"{n} {word}{'s' if n != 1 else ''}"

        return (f"system {self.name}: {count(len(self.inputs), 'input')} ({ins}), "
                f"{count(len(self.outputs), 'output')} ({outs}), "
                f"{count(len(self.rules), 'rule')}{detail}")

    def __repr__(self) -> str:
        return f"<{self.summary()}>"

    def _repr_pretty_(self, printer: Any, cycle: bool) -> None:  # IPython / Jupyter
        printer.text(str(self))

    def __str__(self) -> str:
        lines = [f"System {self.name!r}" + (f" — {self.doc}" if self.doc else "")]
        s = self.settings
        lines.append(f"  and={s.and_} or={s.or_} implication={s.implication} "
                     f"aggregation={s.aggregation} defuzzifier={s.defuzzifier}"
                     + (f" resolution={s.resolution}" if s.resolution is not None else ""))
        for v in self.inputs + self.outputs:
            unit = f" {v.unit}" if v.unit else ""
            extra = f" default {v.default:g}" if v.default is not None else ""
            lines.append(f"  {v.kind} {v.name} [{v.low:g}, {v.high:g}]{unit}{extra}: "
                         + ", ".join(t.name for t in v.terms))
        lines.append(f"  {len(self.rules)} rule{'s' if len(self.rules) != 1 else ''}")
        return "\n".join(lines)

    # -- evaluation: a convenience that hands the model down the pipeline (model → IR → engine) --

    def evaluate(self, inputs: Mapping[str, Any], **options: Any) -> dict[str, Any]:
        """Evaluate the system at one point or a batch (see ``fuzzydsl.engine.Engine.evaluate``)."""
        return self.engine.evaluate(inputs, **options)

    @cached_property
    def engine(self) -> Any:
        """The reference engine for this system, built once on first use."""
        from .engine import Engine

        return Engine(self)

    # -- validation --

    def _check_output(self, out: Variable) -> None:
        defuzz = self.defuzzifier_of(out)
        if not out.is_sugeno and defuzz not in MAMDANI_DEFUZZIFIERS:
            raise FuzzyValueError(
                f"defuzzifier '{defuzz}' is for Takagi-Sugeno outputs, but output '{out.name}' is "
                f"Mamdani; use one of {', '.join(MAMDANI_DEFUZZIFIERS)}",
                self.settings.spans.get("defuzzifier", out.span),
                hint=f"or give '{out.name}' its own: output {out.name} [...] defuzzifier centroid")
        if self.resolution_of(out) == "exact":
            # The lowering decides what has a closed form; asking it here makes `check` refuse
            # exactly what `eval` and `compile` would (imported late: ir builds on this module).
            from .ir import exact_obstacle

            why = exact_obstacle(self, out)
            if why is not None:
                span = (self.settings.spans.get("resolution", out.span) if out.resolution is None
                        else out.span)
                raise FuzzyValueError(f"resolution = exact is impossible for output "
                                      f"'{out.name}': {why}", span,
                                      hint="give a number of samples, e.g. resolution = 101")
        for t in out.terms:
            if t.shape == "linear" and len(t.params) != len(self.inputs) + 1:
                raise FuzzyValueError(
                    f"linear term '{t.name}' needs {len(self.inputs) + 1} coefficients (one per "
                    f"input: {', '.join(v.name for v in self.inputs)}; then the constant), got "
                    f"{len(t.params)}", t.span)

    def _variable(self, name: Name | str, span: Span, kind: str) -> Variable:
        value = name.value if isinstance(name, Name) else name
        pool = self.inputs if kind == "input" else self.outputs
        for v in pool:
            if v.name == value:
                return v
        other = self.outputs if kind == "input" else self.inputs
        if any(v.name == value for v in other):
            what = ("an output; rules can only test inputs" if kind == "input"
                    else "an input; rules can only conclude outputs")
            raise FuzzyNameError(f"'{value}' is {what}", span)
        raise FuzzyNameError(f"unknown {kind} variable '{value}'", span,
                             hint=did_you_mean(value, [v.name for v in pool]))

    @staticmethod
    def _term(var: Variable, term: str, span: Span) -> None:
        if term not in var.term_names:
            raise FuzzyNameError(f"'{var.name}' has no term '{term}'", span,
                                 hint=did_you_mean(term, var.term_names)
                                 or f"its terms are {', '.join(var.term_names)}")

    def _check_rule(self, rule: Rule) -> None:
        if rule.cell is not None:
            return  # table cells were checked with their table, where the spans are exact
        for p in propositions(rule.antecedent):
            var = self._variable(p.variable, p.variable_span, "input")
            self._term(var, p.term, p.term_span)
            for h in p.hedges:
                if h not in HEDGES:
                    raise FuzzyNameError(f"unknown hedge '{h}'", p.span,
                                         hint=did_you_mean(h, HEDGES))
        for c in rule.consequents:
            var = self._variable(c.variable, c.variable_span, "output")
            self._term(var, c.term, c.term_span)

    def _check_table(self, index: int, table: Table) -> None:
        row_var = self._variable(table.row_variable, table.row_variable.span, "input")
        col_var = self._variable(table.column_variable, table.column_variable.span, "input")
        used = [table.row_variable, table.column_variable]
        if table.when_variable is not None and table.when_term is not None:
            when_var = self._variable(table.when_variable, table.when_variable.span, "input")
            self._term(when_var, table.when_term.value, table.when_term.span)
            used.append(table.when_variable)
        names: set[str] = set()
        for n in used:
            if n.value in names:
                raise FuzzyNameError(f"input '{n.value}' is used twice in one table", n.span)
            names.add(n.value)
        outs = [self._variable(o, o.span, "output") for o in table.outputs]
        if len({o.name for o in outs}) != len(outs):
            dup = next(o for o in table.outputs if [x.value for x in table.outputs].count(o.value) > 1)
            raise FuzzyNameError(f"output '{dup.value}' is listed twice in one table", dup.span)
        self._check_labels(table.header, col_var, "column")
        self._check_labels([r.term for r in table.rows], row_var, "row")
        for row in table.rows:
            if len(row.cells) != len(table.header):
                at = row.cells[len(table.header)].span if len(row.cells) > len(table.header) else row.span
                raise FuzzyValueError(
                    f"row '{row.term.value}' has {len(row.cells)} cells but the header has "
                    f"{len(table.header)} columns", at)
            for cell in row.cells:
                if cell.empty and len(cell.values) == 1:
                    continue
                if len(cell.values) != len(outs):
                    raise FuzzyValueError(
                        f"cell has {len(cell.values)} values but the table has {len(outs)} "
                        f"output{'s' if len(outs) != 1 else ''} "
                        f"({' / '.join(o.name for o in outs)})", cell.span)
                spans = cell.value_spans or (cell.span,) * len(cell.values)
                for out, value, at in zip(outs, cell.values, spans):
                    if value is not None:
                        self._term(out, value, at)

    def _check_labels(self, labels: list[Name] | tuple[Name, ...], var: Variable, what: str) -> None:
        seen: set[str] = set()
        for lab in labels:
            self._term(var, lab.value, lab.span)
            if lab.value in seen:
                raise FuzzyNameError(f"{what} '{lab.value}' appears twice in the table", lab.span)
            seen.add(lab.value)


#: The fields that make up a system's meaning: all but the file it was read from (spans and
#: findings already compare equal whatever they hold).
_MEANING = tuple(f for f in System.model_fields if f != "path")
