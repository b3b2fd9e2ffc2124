"""Just enough evaluation for the checks: memberships, hedges, norms and rule firing strengths.

The reference engine (``fuzzydsl.engine``) owns the semantics of a whole inference and gives the
firing strengths on sample points of the whole input space (FZ220). Some checks need an
antecedent's activation over *some* inputs only (FZ404 evaluates the propositions on one input
on that input's grid), which the engine does not offer; they use ``activation`` here, built from
the same norms and hedges (``fuzzydsl.norms``). A test checks the two agree.
"""

from __future__ import annotations

from typing import Callable, Mapping, Sequence, cast

import numpy as np

from .. import norms
from .. import formula
from ..membership import SHAPES
from ..model import And, Expression, Is, Not, Rule, System, Term, Variable

Array = np.ndarray
Norm = Callable[[Array, Array], Array]


TNORMS: dict[str, Norm] = norms.TNORMS
SNORMS: dict[str, Norm] = norms.SNORMS
HEDGES: dict[str, Callable[[Array], Array]] = norms.HEDGES


def mu(term: Term, x: Array) -> Array:
    """μ of one term at the points x."""
    return SHAPES[term.shape].evaluate(np.asarray(x, dtype=float), *term.params)


def grid(var: Variable, n: int = 2001) -> Array:
    """A dense grid of the universe: n even steps, every breakpoint of every term that lies in the
    range, and the midpoint of every pair of neighbours (so that a gap narrower than one step
    between two breakpoints still has a point in it)."""
    lo, hi = var.low, var.high
    pts = [np.linspace(lo, hi, n)]
    for t in var.terms:
        if t.is_sugeno:
            continue
        p = np.asarray(t.params, dtype=float)
        if t.shape == "function":  # its steps, found by sampling (a formula has no parameters)
            root = t.formula_tree
            p = np.asarray(formula.steps(lambda v: mu(t, v), lo, hi) if formula.may_jump(root)
                           else [], dtype=float)
        if t.shape == "points":
            p = p[0::2]
        extra = [p]
        if t.shape in ("cosine", "bell", "spike") and len(p) >= 2:
            extra.append(np.array([p[0] - p[1], p[0] - p[1] / 2, p[0] + p[1] / 2, p[0] + p[1]]))
        for e in extra:
            pts.append(e[(e >= lo) & (e <= hi)])
    x = np.unique(np.concatenate(pts))
    mids = (x[:-1] + x[1:]) / 2.0
    return np.unique(np.concatenate([x, mids]))


def memberships(var: Variable, x: Array) -> Array:
    """(terms × points) memberships of every term of ``var``."""
    if not var.terms:  # an input without terms: read by linear outputs, tested by no rule
        return np.zeros((0, len(x)))
    return np.vstack([mu(t, x) for t in var.terms])


def proposition(system: System, p: Is, values: Mapping[str, Array]) -> Array:
    var = system.variables[p.variable]
    if p.variable not in values and var.kind == "output":
        # what earlier rules concluded about an output is not known without inference: taken as
        # able to hold fully (coverage may then be overestimated, never a rule declared dead)
        return np.ones(np.broadcast_shapes(*(np.shape(v) for v in values.values())) or ())
    if not var.enabled:
        return np.zeros(np.shape(values[p.variable]))
    m = mu(var.term(p.term), values[p.variable])
    for h in reversed(p.hedges):  # the hedge written last applies first (innermost)
        m = HEDGES[h](m)
    return 1.0 - m if p.negated else m


#: a proposition (variable, term, hedges, negated) -> its degrees at one set of points
Cache = dict[tuple[str, str, tuple[str, ...], bool], Array]


def activation(system: System, expr: Expression, values: Mapping[str, Array],
               cache: Cache | None = None, ops: tuple[str, str] | None = None) -> Array:
    """The antecedent's degree at the points ``values`` (one array per input it mentions).
    ``cache`` (a dict kept by the caller for one set of points) reuses each proposition's degrees
    across rules."""
    if isinstance(expr, Is):
        if cache is None:
            return proposition(system, expr, values)
        key = (expr.variable, expr.term, expr.hedges, expr.negated)
        if key not in cache:
            cache[key] = proposition(system, expr, values)
        return cache[key]
    if isinstance(expr, Not):
        return cast(Array, 1.0 - activation(system, expr.operand, values, cache, ops))
    and_, or_ = ops if ops is not None else (system.settings.and_, system.settings.or_)
    norm = TNORMS[and_] if isinstance(expr, And) else SNORMS[or_]
    parts = [activation(system, op, values, cache, ops) for op in expr.operands]
    return np.asarray(norms.fold(norm, parts))


def firing(system: System, rule: Rule, values: Mapping[str, Array],
           cache: Cache | None = None) -> Array:
    """The rule's firing strength: weight × activation of its antecedent, with its block's
    operators; 0 where its block is disabled or its activation's threshold refuses it."""
    block = system.block(rule.block)
    and_, or_, _ = system.block_ops(rule.block)
    d = rule.weight * np.asarray(activation(system, rule.antecedent, values, cache, (and_, or_)),
                                 dtype=float)
    out: Array = d
    if not block.enabled:
        out = np.zeros_like(d)
    elif block.activation in ("first", "last") and block.threshold:
        out = np.where(d >= block.threshold, d, 0.0)
    elif block.activation == "threshold":
        import operator
        compare = {"<": operator.lt, "<=": operator.le, "==": operator.eq, "!=": operator.ne,
                   ">=": operator.ge, ">": operator.gt}[block.comparison or ">"]
        out = np.where(compare(d, block.threshold or 0.0), d, 0.0)
    return out


def variables_of(expr: Expression) -> set[str]:
    if isinstance(expr, Is):
        return {expr.variable}
    if isinstance(expr, Not):
        return variables_of(expr.operand)
    out: set[str] = set()
    for op in expr.operands:
        out |= variables_of(op)
    return out


def peak(term: Term, x: Array) -> float:
    """The middle of the term's core (where μ is largest) on the grid x: a point where the term
    holds as much as it ever does in the universe."""
    m = np.nan_to_num(mu(term, x), nan=-1.0)  # a NaN degree is no peak
    start, stop = runs(m >= m.max() - 1e-12)[0]  # never empty: the maximum is on the grid
    return float(x[(start + stop - 1) // 2])


def peaks(var: Variable, x: Array) -> list[float]:
    return [peak(t, x) for t in var.terms]


def fmt_point(point: Mapping[str, float]) -> str:
    return ", ".join(f"{k}={v:.4g}" for k, v in point.items())


def fmt_num(v: float) -> str:
    return f"{v:.4g}"


def runs(mask: Array) -> list[tuple[int, int]]:
    """[start, stop) index pairs of the runs of True in a boolean array."""
    m = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    d = np.diff(m.astype(int))
    return list(zip(np.flatnonzero(d == 1).tolist(), np.flatnonzero(d == -1).tolist()))


def seq(values: Sequence[str]) -> str:
    values = list(values)
    if len(values) <= 2:
        return " and ".join(values)
    return ", ".join(values[:-1]) + " and " + values[-1]
