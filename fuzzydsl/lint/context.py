"""What several checks need, computed once per system and shared (lazily) between them.

- ``grid(v)`` / ``mu(v)``: a dense grid of each universe and every term's membership on it;
- the *term grid*: every combination of input terms, one axis per input (in declaration order),
  and for each rule the boolean array of the combinations it covers (its antecedent read as a
  crisp formula on term names: ``x is A`` holds of the combination exactly when x's term is A);
- ``gaps``: the combinations some output has no rule for, each attributed to the place a user
  would fix it (a ``-`` cell, a table's missing row or column, a missing table of a stack, or
  nothing in particular).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from itertools import product
from typing import Iterator, Mapping, Protocol, cast

import numpy as np

from ..errors import Span
from ..model import And, Cell, Expression, Is, Not, Rule, System, Table, Variable
from . import evaluate as ev
from .diagnostic import Diagnostic, Related, Severity

TOL = 1e-9
MAX_COMBOS = 1_000_000  # larger term grids are not enumerated (the completeness checks skip)
MAX_POINTS = 20_000  # the FZ220 sample grid is subsampled (seeded) above this


@dataclass(frozen=True)
class Gap:
    """A combination of input terms (one index per input) that ``outputs`` have no rule for."""

    kind: str  # "cell", "row", "column", "when" or "none"
    combo: tuple[int, ...]
    outputs: tuple[str, ...]
    table: int | None = None
    span: Span | None = None


class RuleInfo(Protocol):
    """What ``diag`` needs of a rule code: the registry's ``Check`` is one. The registry is
    handed in by ``lint.lint`` rather than imported, so that the registry may name ``Context``
    (a check is a function of it) without an import circle."""

    @property
    def name(self) -> str: ...

    @property
    def severity(self) -> Severity: ...


class Context:
    def __init__(self, system: System, epsilon: float = 0.5, *,
                 checks: Mapping[str, RuleInfo]) -> None:
        self.system = system
        self.checks = checks
        self.epsilon = float(epsilon)
        # an input without terms is never tested (linear outputs read it): the partition and
        # coverage checks see the inputs that have terms
        self.inputs = tuple(v for v in system.inputs if v.terms)
        self.index = {v.name: i for i, v in enumerate(self.inputs)}
        self._grids: dict[str, np.ndarray] = {}
        self._mus: dict[str, np.ndarray] = {}
        self._peaks: dict[str, list[float]] = {}

    # -- diagnostics --

    def diag(self, code: str, message: str, span: Span, *, witness: Mapping[str, float] | None = None,
             fix: str | None = None, related: tuple[Related, ...] = ()) -> Diagnostic:
        c = self.checks[code]
        w = {k: float(v) for k, v in witness.items()} if witness is not None else None
        return Diagnostic(code=code, severity=c.severity, message=message, span=span,
                          path=self.system.path, witness=w, fix=fix, name=c.name, related=related)

    # -- universes --

    def var(self, name: str) -> Variable:
        return self.system.variables[name]

    def grid(self, name: str) -> np.ndarray:
        if name not in self._grids:
            self._grids[name] = ev.grid(self.var(name))
        return self._grids[name]

    def mu(self, name: str) -> np.ndarray:
        if name not in self._mus:
            self._mus[name] = ev.memberships(self.var(name), self.grid(name))
        return self._mus[name]

    def peaks(self, name: str) -> list[float]:
        if name not in self._peaks:
            self._peaks[name] = ev.peaks(self.var(name), self.grid(name))
        return self._peaks[name]

    def mamdani_variables(self) -> Iterator[Variable]:
        yield from self.inputs
        yield from (v for v in self.system.outputs if not v.is_sugeno)

    # -- the term grid --

    @cached_property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v.terms) for v in self.inputs)

    @cached_property
    def enumerable(self) -> bool:
        return 0 < int(np.prod(self.shape, dtype=float)) <= MAX_COMBOS

    def covers(self, expr: Expression) -> np.ndarray:
        """The combinations (broadcastable to ``shape``) where ``expr`` holds, read crisply."""
        nd = len(self.inputs)
        if isinstance(expr, Is):
            if expr.variable not in self.index:  # an output: what earlier rules concluded
                return np.ones((1,) * nd, dtype=bool)  # unknown here: taken as able to hold
            if not self.inputs[self.index[expr.variable]].enabled:
                return np.zeros((1,) * nd, dtype=bool)  # a disabled input's propositions are 0
            i = self.index[expr.variable]
            var = self.inputs[i]
            arr = np.zeros(len(var.terms), dtype=bool)
            if "any" in expr.hedges:
                arr[:] = True
            else:
                arr[var.term_names.index(expr.term)] = True
            if expr.negated:
                arr = ~arr
            return arr.reshape(tuple(len(var.terms) if j == i else 1 for j in range(nd)))
        if isinstance(expr, Not):
            return ~self.covers(expr.operand)
        parts = [self.covers(op) for op in expr.operands]
        out = parts[0]
        for p in parts[1:]:
            out = (out & p) if isinstance(expr, And) else (out | p)
        return out

    def rule_covers(self, rule: Rule) -> np.ndarray:
        if rule.weight <= 0 or not self.system.block(rule.block).enabled:
            return np.zeros(self.shape, dtype=bool)
        return np.broadcast_to(self.covers(rule.antecedent), self.shape)

    @cached_property
    def uncovered(self) -> dict[str, np.ndarray]:
        """Per output, the combinations of input terms that no rule concluding it covers."""
        out: dict[str, np.ndarray] = {}
        for o in self.system.outputs:
            cov = np.zeros(self.shape, dtype=bool)
            for r in self.system.rules:
                if any(c.variable == o.name for c in r.consequents):
                    cov |= self.rule_covers(r)
            out[o.name] = ~cov
        return out

    def combo_point(self, combo: tuple[int, ...]) -> dict[str, float]:
        """The witness of a combination: every input at the peak of its term."""
        return {v.name: self.peaks(v.name)[k] for v, k in zip(self.inputs, combo)}

    def combo_text(self, combo: tuple[int, ...]) -> str:
        return ", ".join(f"{v.name} is {v.terms[k].name}" for v, k in zip(self.inputs, combo))

    @cached_property
    def gaps(self) -> list[Gap]:
        if not self.enumerable or not self.inputs:
            return []
        missing: dict[tuple[int, ...], list[str]] = {}
        concluded = {c.variable for r in self.system.rules for c in r.consequents}
        for o in self.system.outputs:  # in declaration order, combos in C order
            if o.name not in concluded:
                continue  # FZ503
            for combo in zip(*np.nonzero(self.uncovered[o.name])):
                missing.setdefault(tuple(int(k) for k in combo), []).append(o.name)
        gaps: list[Gap] = []
        for combo in sorted(missing):
            gaps.extend(self._attribute(combo, missing[combo]))
        return gaps

    def _attribute(self, combo: tuple[int, ...], outputs: list[str]) -> Iterator[Gap]:
        """Where to report a combination's missing outputs (see the module docstring)."""
        term = {v.name: v.terms[k].name for v, k in zip(self.inputs, combo)}
        remaining = list(outputs)
        tables = self.system.tables
        for i, t in enumerate(tables):
            outs = [o for o in remaining if o in {n.value for n in t.outputs}]
            if not outs:
                continue
            if t.when_variable is not None and t.when_term is not None:
                if term[t.when_variable.value] != t.when_term.value:
                    continue
            row_term, col_term = term[t.row_variable.value], term[t.column_variable.value]
            rows = {r.term.value: r for r in t.rows}
            header = [h.value for h in t.header]
            if row_term not in rows:
                yield Gap("row", combo, tuple(outs), i, t.row_variable.span)
            elif col_term not in header:
                yield Gap("column", combo, tuple(outs), i, t.column_variable.span)
            else:
                cell = rows[row_term].cells[header.index(col_term)]
                yield Gap("cell", combo, tuple(outs), i, _dash_span(t, cell, outs))
            remaining = [o for o in remaining if o not in outs]
        # a stack of tables (table ... when d is X) that has no table for this combination's X
        for i, t in enumerate(tables):
            if t.when_variable is None or not remaining:
                continue
            outs = [o for o in remaining if o in {n.value for n in t.outputs}]
            if outs:
                yield Gap("when", combo, tuple(outs), i, t.when_variable.span)
                remaining = [o for o in remaining if o not in outs]
        if remaining:
            yield Gap("none", combo, tuple(remaining), None, self.system.name_span)

    # -- sampled firing strengths (FZ220) --

    @cached_property
    def sample_points(self) -> dict[str, np.ndarray]:
        """Term peaks and the midpoints between neighbouring peaks, every input crossed with every
        other (subsampled with a fixed seed above MAX_POINTS points)."""
        axes = []
        for v in self.inputs:
            p = np.unique(np.asarray(self.peaks(v.name)))
            axes.append(np.unique(np.concatenate([p, (p[:-1] + p[1:]) / 2.0])))
        sizes = [len(a) for a in axes]
        total = int(np.prod(sizes, dtype=float)) if axes else 0
        if total == 0:
            return {}
        if total <= MAX_POINTS:
            idx = np.array(list(product(*[range(n) for n in sizes])), dtype=int).reshape(-1, len(axes))
        else:
            rng = np.random.default_rng(0)
            idx = np.column_stack([rng.integers(0, n, MAX_POINTS) for n in sizes])
        return {v.name: axes[j][idx[:, j]] for j, v in enumerate(self.inputs)}

    @cached_property
    def sample_strongest(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Per output concluded by some rule: at each sample point the strongest firing among
        the rules concluding it, and the index of that rule (the first on ties).

        Rules are evaluated one at a time, so memory stays O(points) whatever the number of
        rules (a rules × points matrix took gigabytes on a 100×100 table)."""
        pts = self.sample_points
        n = len(next(iter(pts.values()))) if pts else 0
        # evaluate.firing is the engine's firing (tests/lint/test_evaluate.py) without the
        # defuzzification the engine would do as well, and with propositions shared across rules
        cache: ev.Cache = {}
        out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        for r, rule in enumerate(self.system.rules):
            fire = np.broadcast_to(ev.firing(self.system, rule, pts, cache), (n,))
            for c in rule.consequents:
                if c.variable not in out:
                    out[c.variable] = (fire.copy(), np.full(n, r, dtype=np.intp))
                    continue
                best, who = out[c.variable]
                better = fire > best
                best[better] = fire[better]
                who[better] = r
        return out


def _dash_span(table: Table, cell: Cell, outs: list[str]) -> Span:
    """The '-' slot of the first missing output, or the whole cell when every slot is empty."""
    if cell.empty or len(cell.values) != len(table.outputs) or not cell.value_spans:
        return cell.span
    names = [o.value for o in table.outputs]
    for o in outs:
        k = names.index(o)
        if cell.values[k] is None:
            return cell.value_spans[k]
    return cell.span


#: ``antecedent_key``'s canonical form: nested tuples of names, hedges and flags
AntecedentKey = tuple[object, ...]


def antecedent_key(expr: Expression) -> AntecedentKey:
    """A canonical, hashable form of an antecedent: ``and``/``or`` are flattened and their operands
    sorted, so ``a and b`` and ``b and a`` (or a table cell and the same free-form rule) match."""
    if isinstance(expr, Is):
        return ("is", expr.variable, expr.term, expr.hedges, expr.negated)
    if isinstance(expr, Not):
        return ("not", antecedent_key(expr.operand))
    kind = "and" if isinstance(expr, And) else "or"
    parts: list[AntecedentKey] = []
    for op in expr.operands:
        k = antecedent_key(op)
        if k[0] == kind:  # an and/or key is (kind, the tuple of its operands' keys)
            parts.extend(cast("tuple[AntecedentKey, ...]", k[1]))
        else:
            parts.append(k)
    if len(parts) == 1:
        return parts[0]
    return (kind, tuple(sorted(parts, key=repr)))
