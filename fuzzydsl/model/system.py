"""The system: its settings, variables and rules, validated as a whole; and the hook through
which ``System.evaluate`` reaches an engine without this layer importing one.

The engine layer (``fuzzydsl.engine``) registers its factory with ``provide_engine`` when it is
imported, and ``fuzzydsl`` imports it; the model only knows the ``Evaluator`` protocol. The
arrows stay text → model → IR → engine: nothing here imports the IR or the engine.
"""

from __future__ import annotations

from functools import cached_property
from typing import Any, Callable, Literal, Protocol, Union, overload

import numpy as np
from numpy.typing import NDArray
from pydantic import Field, model_validator

from .. import formula as formulas
from ..errors import FuzzyNameError, FuzzyValueError, did_you_mean
from ..evaluation import Evaluation, Inputs
from ..membership import SHAPES
from ..type2.fou import system_obstacle
from .base import (AGGREGATIONS, DEFUZZIFIERS, HEDGES, MAMDANI_DEFUZZIFIERS, NO_SPAN, SNORMS,
                   SUGENO_DEFUZZIFIERS, TNORMS, TYPE_REDUCTIONS, Frozen, Metadata, Name, Span, SpanMap,
                   check_resolution)
from .base import CONSEQUENT_HEDGES
from .rules import Rule, RuleBlock, Table, propositions
from .variables import Variable

#: points as rows, inputs as columns (MATLAB's ``evalfis``)
Matrix = Union[NDArray[Any], list[Any], tuple[Any, ...]]
#: Implications and aggregations whose aggregate of polylines is again a polyline (exact centroid).
EXACT_IMPLICATIONS = ("min", "prod")
EXACT_AGGREGATIONS = ("max", "sum")


class Evaluator(Protocol):
    """What evaluates a system (``fuzzydsl.engine.Engine``; its ``backend="c"`` form too)."""

    @property
    def input_names(self) -> tuple[str, ...]: ...

    @property
    def output_names(self) -> tuple[str, ...]: ...

    @overload
    def evaluate(self, inputs: Inputs, *, firing: bool = False) -> Evaluation: ...

    @overload
    def evaluate(self, inputs: Matrix, *, firing: Literal[False] = False
                 ) -> NDArray[np.float64]: ...

    def firing(self, inputs: Inputs) -> NDArray[np.float64]: ...


#: (system, backend) → its evaluator; set by the engine layer (``provide_engine``).
EngineFactory = Callable[["System", str], Evaluator]
_engine_factory: list[EngineFactory] = []


def provide_engine(factory: EngineFactory) -> None:
    """Register what builds a system's evaluator (called once, by ``fuzzydsl.engine``)."""
    _engine_factory[:] = [factory]


def _build(system: "System", backend: str) -> Evaluator:
    if not _engine_factory:  # only when the model is used without the package's __init__
        raise RuntimeError("no engine registered: import fuzzydsl (or fuzzydsl.engine) first")
    return _engine_factory[0](system, backend)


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
    type_reduction: str = "karnik_mendel"  # interval type-2 systems only (fuzzydsl.type2)
    # where a sampled output is sampled: N points with both ends (MATLAB's) or the midpoints of
    # N equal cells (fuzzylite's)
    sampling: Literal["linspace", "midpoint"] = "linspace"
    spans: Any = Field(default_factory=SpanMap)  # where each setting was written (a SpanMap)

    @model_validator(mode="after")
    def _check(self) -> "Settings":
        if not isinstance(self.spans, SpanMap):
            object.__setattr__(self, "spans", SpanMap(self.spans or {}))
        for key, allowed in (("and_", TNORMS), ("or_", SNORMS), ("implication", TNORMS),
                             ("aggregation", AGGREGATIONS), ("defuzzifier", DEFUZZIFIERS),
                             ("type_reduction", TYPE_REDUCTIONS)):
            value = getattr(self, key)
            if value not in allowed:
                name = key.rstrip("_")
                raise FuzzyValueError(
                    f"unknown {name} operator '{value}'; expected one of {', '.join(allowed)}",
                    self.spans.get(name, NO_SPAN), hint=did_you_mean(value, allowed))
        check_resolution(self.resolution, self.spans.get("resolution", NO_SPAN))
        return self


class Findings(Metadata, tuple[Any, ...]):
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
    # rule blocks (fuzzylite's RuleBlocks); empty: one block with the system's operators
    blocks: tuple[RuleBlock, ...] = ()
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
        type2 = system_obstacle(self)
        if type2 is not None:
            raise FuzzyValueError(*type2)
        self._check_blocks()
        return self

    def _check_blocks(self) -> None:
        n = max(1, len(self.blocks))
        for rule in self.rules:
            if not 0 <= rule.block < n:
                raise FuzzyValueError(f"rule names block {rule.block}, but the system has {n}",
                                      rule.span)

    def block(self, index: int) -> RuleBlock:
        """Block ``index`` (the implicit plain block when the system declares none)."""
        return self.blocks[index] if self.blocks else RuleBlock()

    def block_ops(self, index: int) -> tuple[str, str, str]:
        """(and, or, implication) of a block, the system's where the block does not say."""
        b, s = self.block(index), self.settings
        return (b.and_ or s.and_, b.or_ or s.or_, b.implication or s.implication)

    @property
    def sequential(self) -> str | None:
        """Why this system needs fuzzylite's rule-by-rule evaluation (blocks with their own
        operators or activation, disabled parts, rules testing outputs, consequent hedges,
        Tsukamoto, locked outputs, formulas reading outputs), or None: the plain one-pass semantics apply."""
        if any(not b.is_plain for b in self.blocks):
            return "rule blocks with their own operators, activation or enabled flag"
        if any(not v.enabled for v in self.inputs + self.outputs):
            return "disabled variables"
        outs = {o.name for o in self.outputs}
        for r in self.rules:
            if any(p.variable in outs for p in propositions(r.antecedent)):
                return "rules that test an output"
            if any(c.hedges for c in r.consequents):
                return "hedges on consequents"
        if any(o.is_tsukamoto for o in self.outputs):
            return "Tsukamoto outputs"
        if any(o.lock_previous or o.lock_range for o in self.outputs):
            return "outputs with lock_previous or lock_range"
        if self.formula_outputs:
            return "Takagi-Sugeno formulas that read outputs"
        return None

    @property
    def stateful(self) -> bool:
        """An output holds its previous value: evaluation depends on the points before."""
        return any(o.lock_previous for o in self.outputs)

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

    # -- evaluation: the model handed down the pipeline (model → IR → engine), via the hook --

    @overload
    def evaluate(self, inputs: Inputs, *, firing: bool = False) -> Evaluation: ...

    @overload
    def evaluate(self, inputs: Matrix, *, firing: Literal[False] = False
                 ) -> NDArray[np.float64]: ...

    def evaluate(self, inputs: Inputs | Matrix, *, firing: bool = False
                 ) -> Evaluation | NDArray[np.float64]:
        """Evaluate the system at one point or a batch (see ``fuzzydsl.engine.Engine.evaluate``):
        output name → float (all-scalar inputs) or array (the inputs' broadcast shape); an
        (N, M) array of points (MATLAB's ``evalfis``) gives an (N, K) array."""
        engine: Any = self.engine  # either overload, as the caller chose
        result: Evaluation | NDArray[np.float64] = engine.evaluate(inputs, firing=firing)
        return result

    @cached_property
    def engine(self) -> Evaluator:
        """The reference engine for this system, built once on first use."""
        return _build(self, "numpy")

    def compile(self, backend: Literal["c"] = "c") -> Evaluator:
        """An evaluator of this system by another backend: ``"c"``, the generated C compiled
        once with the system C compiler (``fuzzydsl.compile.native``), checked by the engine."""
        return _build(self, backend)

    # -- validation --

    def _check_output(self, out: Variable) -> None:
        defuzz = self.defuzzifier_of(out)
        if not out.is_sugeno and not out.is_tsukamoto and defuzz not in MAMDANI_DEFUZZIFIERS:
            raise FuzzyValueError(
                f"defuzzifier '{defuzz}' is for Takagi-Sugeno outputs, but output '{out.name}' is "
                f"Mamdani; use one of {', '.join(MAMDANI_DEFUZZIFIERS)}",
                self.settings.spans.get("defuzzifier", out.span),
                hint=f"or give '{out.name}' its own: output {out.name} [...] defuzzifier centroid")
        if self.resolution_of(out) == "exact":
            # the same rule as the lowering's, so `check` refuses exactly what `eval` and
            # `compile` would
            why = exact_obstacle(self, out)
            if why is not None:
                span = (self.settings.spans.get("resolution", out.span) if out.resolution is None
                        else out.span)
                raise FuzzyValueError(f"resolution = exact is impossible for output "
                                      f"'{out.name}': {why}", span,
                                      hint="give a number of samples, e.g. resolution = 101")
        for t in out.terms:
            if t.shape == "function" and t.is_sugeno:  # z of the inputs (fuzzydsl/formula.py)
                self._check_z_formula(out, t)
            if t.shape == "linear" and len(t.params) != len(self.inputs) + 1:
                raise FuzzyValueError(
                    f"linear term '{t.name}' needs {len(self.inputs) + 1} coefficients (one per "
                    f"input: {', '.join(v.name for v in self.inputs)}; then the constant), got "
                    f"{len(t.params)}", t.span)

    def _check_z_formula(self, out: Variable, t: Any) -> None:
        """A Takagi-Sugeno formula reads the inputs and the outputs declared before ``out``:
        fuzzylite defuzzifies the outputs in declaration order, so those values are known."""
        index = [o.name for o in self.outputs].index(out.name)
        before = [o.name for o in self.outputs[:index]]
        later = {o.name for o in self.outputs[index:]}
        for ref in formulas.walk(t.formula_tree):
            if isinstance(ref, formulas.Ref) and ref.name in later:
                whose = ("its own output" if ref.name == out.name
                         else f"output '{ref.name}', declared after '{out.name}'")
                # fuzzylite would read the value left from the point before: a hidden state
                raise FuzzyNameError(
                    f"the formula of '{out.name}'.{t.name} reads {whose}: the outputs are "
                    f"computed in declaration order, so a formula can read only the inputs and "
                    f"the outputs declared before its own", ref.span,
                    hint=(f"declare '{ref.name}' before '{out.name}'" if ref.name != out.name
                          else None))
        names = [v.name for v in self.inputs] + before
        formulas.check(t.formula_tree, names,
                       f"a Takagi-Sugeno function term of '{out.name}' reads the inputs "
                       f"({', '.join(v.name for v in self.inputs)})"
                       + (f" and the outputs declared before it ({', '.join(before)})"
                          if before else ""))

    @property
    def formula_outputs(self) -> bool:
        """Some Takagi-Sugeno formula reads an output (one declared before its own)."""
        outs = {o.name for o in self.outputs}
        return any(t.shape == "function" and t.is_sugeno and t.formula_names & outs
                   for o in self.outputs for t in o.terms)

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
            # a rule may test an output: its degree is what earlier rules concluded (fuzzylite)
            var = (self.variables[p.variable] if p.variable in self.variables
                   else self._variable(p.variable, p.variable_span, "input"))
            self._term(var, p.term, p.term_span)
            for h in p.hedges:
                if h not in HEDGES:
                    raise FuzzyNameError(f"unknown hedge '{h}'", p.span,
                                         hint=did_you_mean(h, HEDGES))
        for c in rule.consequents:
            var = self._variable(c.variable, c.variable_span, "output")
            self._term(var, c.term, c.term_span)
            for h in c.hedges:
                if h not in CONSEQUENT_HEDGES:
                    raise FuzzyNameError(f"'{h}' cannot modify a consequent", c.span,
                                         hint=f"consequent hedges are {', '.join(CONSEQUENT_HEDGES)}")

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


def exact_obstacle(system: System, out: Variable) -> str | None:
    """Why the centroid of ``out`` cannot be computed in closed form, or None when it can.

    Exact needs: a Mamdani output with the centroid defuzzifier, every term piecewise-linear, the
    implication min or prod (clipped or scaled polylines stay polylines) and the aggregation max
    or sum (their upper envelope / sum stays a polyline; probor and the others make curves).
    """
    if out.is_sugeno or out.is_tsukamoto:
        return None  # weighted average/sum are exact by construction
    defuzz = system.defuzzifier_of(out)
    if defuzz != "centroid":
        return f"the {defuzz} defuzzifier is computed on samples; only centroid has an exact form"
    smooth = [t.name for t in out.terms if not SHAPES[t.shape].piecewise_linear]
    if smooth:
        return (f"term{'s' if len(smooth) > 1 else ''} {', '.join(smooth)} of '{out.name}' "
                "are not piecewise-linear")
    s = system.settings
    if s.implication not in EXACT_IMPLICATIONS:
        return f"implication '{s.implication}' is not min or prod"
    if s.aggregation not in EXACT_AGGREGATIONS:
        return f"aggregation '{s.aggregation}' is not max or sum"
    return None
