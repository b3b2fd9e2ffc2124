"""One point in plain Python floats: the batch path's formulas without numpy's per-call cost.

A single ``evaluate`` of a small system is a few hundred arithmetic operations; done as numpy
calls on one-element arrays it costs ~1 µs a call, so the one-point path does the same
operations on floats, in the same order, giving the same doubles as the batch path: the
trapezoid formula of ``membership.trapezoid``, min/max/prod folded over the same operands
(identities included), the per-term max (or sum) of the rules' strengths, the inclusion–exclusion
centroid's rows (``ExactPairwise.point``) and the Takagi-Sugeno sums. Whatever it does not cover
(other norms, general antecedents, sampled outputs, other exact forms, very weak levels) it hands
to the batch plans with a one-column array, so the results are the engine's either way.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
from numpy.typing import NDArray

from .. import norms
from ..defuzz import Workspace
from ..defuzz.pairwise import ExactPairwise
from ..ir import IR
from ..membership import evaluate as membership
from .firing import InputPlan, RuleFiring
from .outputs import TINY_AREA, OutputPlan

Array = NDArray[Any]


class PointPlan:
    """The one-point path of an engine, or ``build`` returns None where it does not apply."""

    def __init__(self, ir: IR, firing: RuleFiring, outputs: list[OutputPlan]) -> None:
        self.inputs = firing.inputs
        self.n_rules = ir.n_rules
        self.weights = None if firing.weights is None else firing.weights[:, 0].copy()
        # the batch's groups on 1-D rows: (rule indices, [(input, rows)], norm, covers all)
        self.groups = [(idx, gathers, norm, everything, tnorm)
                       for idx, gathers, norm, everything, tnorm in firing.groups]
        self.outputs = outputs
        self.fast = [_fast_kind(o) for o in outputs]

    @staticmethod
    def build(ir: IR, firing: RuleFiring, outputs: list[OutputPlan]) -> "PointPlan | None":
        if firing.programs:
            return None  # general antecedents: the batch plans on one column
        return PointPlan(ir, firing, outputs)

    def firing(self, x: list[float]) -> Array:
        """Every rule's strength (n_rules,) at the point x (one float per input, checked and
        clamped): the degrees in floats, then the batch's gathers and norms on 1-D arrays."""
        rows = [np.array(_rows(plan, xi)) for plan, xi in zip(self.inputs, x)]
        w: Array | None = None
        for idx, gathers, norm, everything, tnorm in self.groups:
            if gathers:
                acc = rows[gathers[0][0]][gathers[0][1]]
                for i, g in gathers[1:]:
                    if isinstance(norm, np.ufunc):
                        norm(acc, rows[i][g], out=acc)
                    else:
                        acc = norm(acc, rows[i][g])
            else:
                acc = np.full(len(idx), 1.0 if tnorm else 0.0)
            if everything:
                w = acc
            else:
                if w is None:
                    w = np.zeros(self.n_rules)
                w[idx] = acc
        if w is None:
            w = np.zeros(self.n_rules)
        if self.weights is not None:
            w *= self.weights
        return norms.flush(w)

    def levels(self, plan: OutputPlan, w: Array, how: np.ufunc) -> list[float]:
        """Per term, the max (or sum) of the strengths of the rules concluding it (the batch's
        ``levels`` for a few points: one reduceat over the rules sorted by term)."""
        h = np.zeros(plan.n_terms)
        if len(plan.rules_sorted):
            h[plan.present] = how.reduceat(w[plan.rules_sorted], plan.starts)
        levels: list[float] = h.tolist()
        return levels

    def output(self, o: int, w: Array, x: list[float], column: Callable[[], Array],
               X: Array, ws: Workspace) -> tuple[float, bool]:
        """(value, fired) of output o; ``column()`` the strengths as a column, for the batch
        plans."""
        plan, kind = self.outputs[o], self.fast[o]
        if kind == "sugeno":
            return _sugeno(plan, self.levels(plan, w, np.add), x)
        if kind == "pairwise":
            h = self.levels(plan, w, np.maximum)
            form: ExactPairwise = plan.exact_form
            area, moment = form.point(h)
            if not (area > 0 and any(v > 0 for v in h)):
                return 0.0, False
            if area >= TINY_AREA:
                return plan.mid + moment / area, True
            # levels so weak that the area is tiny: the batch plan rescales them
        v, ok = plan.evaluate(column(), X, ws, own=True)
        return float(v[0]), bool(ok[0])


def _fast_kind(plan: OutputPlan) -> str:
    if plan.sugeno:
        return "sugeno"
    if plan.exact and isinstance(plan.exact_form, ExactPairwise):
        return "pairwise"
    return "batch"


def _rows(plan: InputPlan, x: float) -> list[float]:
    """``InputPlan.rows`` at one point."""
    out = [0.0] * plan.n_rows
    for t, (A, WA, D, WD) in zip(plan.trap, plan.trap_sides):
        up = (x - A) / WA
        down = (D - x) / WD
        mu = up if up <= down else down
        out[t] = 0.0 if mu <= 0.0 else (1.0 if mu >= 1.0 else mu)
    if plan.other or plan.derived:
        col = np.array([x])
        for t in plan.other:
            out[t] = float(membership(plan.var.shape(t), plan.var.term_params(t), col)[0])
        for (t, ch), k in plan.derived.items():
            out[k] = float(norms.hedge_chain(np.array([out[t]]), plan.chains[ch])[0])
    out[plan.one] = 1.0
    return out


def _sugeno(plan: OutputPlan, W: list[float], x: list[float]) -> tuple[float, bool]:
    """weighted_average / weighted_sum of the per-term summed strengths W at the point x."""
    den = 0.0
    num = 0.0
    zf = dict(plan.z_formulas)
    for t, wt in enumerate(W):
        z = 0.0  # as coef @ X + const: the products in input order, then the constant
        for c, xi in zip(plan.coef[t].tolist(), x):
            z += c * xi
        z += float(plan.const[t, 0])
        if t in zf:  # a function term: its formula at the point
            z = float(plan.z_of(zf[t], np.asarray(x, dtype=float)[:, None])[0])
        den += wt
        num += wt * z
    if plan.out.defuzzifier == "weighted_sum":
        return num, den > 0
    if den > 0:
        return num / den, True
    return 0.0, False


__all__ = ["PointPlan"]
