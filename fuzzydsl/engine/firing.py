"""Inputs to firing strengths: each input's membership rows, then every rule's antecedent.

``InputPlan`` turns one input's points into rows of degrees (its terms, every hedged/negated
literal the rules use, a row of ones and a row of zeros: the identities of and / or).
``RuleFiring`` gathers those rows for the and/or-of-literal rules (one numpy pass per input for
all of them) and interprets the postfix program of the general ones.
"""

from __future__ import annotations

from typing import Any, Callable, Union

import numpy as np
from numpy.typing import NDArray

from .. import norms
from ..defuzz import Workspace
from ..ir import AND, IR, MODIFIERS, OP_AND, OP_LOAD, OP_NOT, OR, PROGRAM
from ..membership import evaluate as membership
from ..membership import sides

Array = NDArray[Any]
TRAPEZOIDS = ("triangle", "trapezoid")
#: norms that have an in-place numpy ufunc (the hot path runs them with ``out=``)
UFUNCS: dict[Callable[..., Any], np.ufunc] = {norms.t_min: np.minimum, norms.t_prod: np.multiply,
                                              norms.s_max: np.maximum}


def as_trapezoid(shape: str, p: tuple[float, ...]) -> tuple[float, float, float, float]:
    return (p[0], p[1], p[1], p[2]) if shape == "triangle" else (p[0], p[1], p[2], p[3])


class InputPlan:
    """How one input becomes rows of membership degrees: its terms, then every hedged/negated
    literal the rules use, then a row of ones and a row of zeros (the identities of and / or)."""

    def __init__(self, ir: IR, i: int) -> None:
        v = ir.inputs[i]
        self.var = v
        self.n_terms = v.n_terms
        self.trap = [t for t in range(v.n_terms) if v.shape(t) in TRAPEZOIDS]
        self.other = [t for t in range(v.n_terms) if v.shape(t) not in TRAPEZOIDS]
        #: (a, b, c, d) of each trapezoid-like term, for the one-point path
        self.trap_params = [as_trapezoid(v.shape(t), v.term_params(t)) for t in self.trap]
        #: (A, WA, D, WD) of each (``membership.sides``): μ = clip(min((x−A)/WA, (D−x)/WD), 0, 1)
        self.trap_sides = [sides(*p) for p in self.trap_params]
        if self.trap:
            A, WA, D, WD = np.array(self.trap_sides).T
            self.A, self.WA = A[:, None], WA[:, None]
            self.D, self.WD = D[:, None], WD[:, None]
        self.trap_prefix = self.trap == list(range(len(self.trap)))
        self.derived: dict[tuple[int, int], int] = {}
        used = {(int(t), int(ch)) for t, ch in zip(ir.terms[:, i], ir.chains[:, i]) if t >= 0}
        for r in range(ir.n_rules):
            for op, inp, t, ch in ir.rule_program(r):
                if op == OP_LOAD and inp == i:
                    used.add((int(t), int(ch)))
        for t, ch in sorted(used):
            if ch:
                self.derived[(t, ch)] = v.n_terms + len(self.derived)
        self.chains = {ch: [MODIFIERS[k] for k in ir.chain_table[ch] if k] for _, ch in used}
        self.one = v.n_terms + len(self.derived)
        self.zero = self.one + 1
        self.n_rows = self.zero + 1

    def _trapezoids(self, x: Array, out: Array, ws: Workspace) -> None:
        """out (k, N) = the trapezoid terms' degrees, clip(min((x − A)/WA, (D − x)/WD), 0, 1): the
        formula of ``membership.trapezoid`` (bit for bit), exactly 0 outside the support and 1 on
        the plateau."""
        down = ws(self, "down", out.shape)
        with np.errstate(over="ignore"):  # a vertical side divides by a subnormal: ±inf is fine
            np.subtract(x, self.A, out=out)
            np.divide(out, self.WA, out=out)
            np.subtract(self.D, x, out=down)
            np.divide(down, self.WD, out=down)
        np.minimum(out, down, out=out)
        np.maximum(out, 0.0, out=out)  # = np.clip(out, 0, 1) (no NaN here), without its
        np.minimum(out, 1.0, out=out)  # wrapper's overhead

    def row(self, t: int, ch: int) -> int:
        return t if ch == 0 else self.derived[(t, ch)]

    def rows(self, x: Array, ws: Workspace) -> Array:
        """(n_rows, N) degrees for the points x (N,)."""
        n = x.shape[0]
        out = ws(self, "rows", (self.n_rows, n))
        if self.trap:
            k = len(self.trap)
            up = out[:k] if self.trap_prefix else ws(self, "up", (k, n))
            self._trapezoids(x, up, ws)
            if not self.trap_prefix:
                out[self.trap] = up
        for t in self.other:
            out[t] = membership(self.var.shape(t), self.var.term_params(t), x)
        for (t, ch), k in self.derived.items():
            out[k] = norms.hedge_chain(out[t], self.chains[ch])
        out[self.one] = 1.0
        out[self.zero] = 0.0
        return out


NormOp = Union[np.ufunc, norms.Norm]
#: (rule indices, [(input, rows to gather)], norm, covers every rule, is the t-norm)
Group = tuple[NDArray[np.intp], list[tuple[int, NDArray[np.intp]]], NormOp, bool, bool]


class RuleFiring:
    """(n_rules, N) firing strengths (weights applied) from the inputs' points."""

    def __init__(self, ir: IR) -> None:
        self.ir = ir
        self.inputs = [InputPlan(ir, i) for i in range(ir.n_inputs)]
        self.weights = None if np.all(ir.weights == 1.0) else ir.weights[:, None]
        # rows of each input's degree table that each and/or rule reads (ones/zeros = not tested)
        self.groups: list[Group] = []
        for kind, tnorm in ((AND, True), (OR, False)):
            idx = np.nonzero(ir.kind == kind)[0].astype(np.intp)
            if len(idx) == 0:
                continue
            gathers = []
            for i, plan in enumerate(self.inputs):
                col = ir.terms[idx, i]
                if np.all(col < 0):
                    continue  # this input is tested by none of these rules
                ident = plan.one if tnorm else plan.zero
                rows = [plan.row(int(t), int(c)) if t >= 0 else ident
                        for t, c in zip(col, ir.chains[idx, i])]
                gathers.append((i, np.array(rows, dtype=np.intp)))
            fn = norms.TNORMS[ir.and_] if tnorm else norms.SNORMS[ir.or_]
            norm: NormOp = UFUNCS.get(fn, fn)  # min/max/prod run in place on the hot path
            self.groups.append((idx, gathers, norm, len(idx) == ir.n_rules, tnorm))
        self.programs = [r for r in range(ir.n_rules) if ir.kind[r] == PROGRAM]

    def __call__(self, X: Array, ws: Workspace) -> Array:
        n = X.shape[1]
        rows = [plan.rows(X[i], ws) for i, plan in enumerate(self.inputs)]
        w: Array | None = None
        for k, (idx, gathers, norm, everything, tnorm) in enumerate(self.groups):
            shape = (len(idx), n)
            acc = ws(self, f"acc{k}", shape)
            if gathers:
                np.take(rows[gathers[0][0]], gathers[0][1], axis=0, out=acc, mode="clip")
                tmp = ws(self, "tmp", shape)
                for i, g in gathers[1:]:
                    np.take(rows[i], g, axis=0, out=tmp, mode="clip")
                    if isinstance(norm, np.ufunc):
                        norm(acc, tmp, out=acc)
                    else:
                        acc[...] = norm(acc, tmp)
            else:
                acc[...] = 1.0 if tnorm else 0.0
            if everything:
                w = acc
            else:
                if w is None:
                    w = ws(self, "w", (self.ir.n_rules, n))
                    w[...] = 0.0
                w[idx] = acc
        if w is None:
            w = ws(self, "w", (self.ir.n_rules, n))
            w[...] = 0.0
        for r in self.programs:
            w[r] = self._run_program(r, rows, n)
        if self.weights is not None:
            w *= self.weights
        return norms.flush(w)

    def _run_program(self, r: int, rows: list[Array], n: int) -> Array:
        """Interpret rule r's postfix program (general and/or/not antecedents)."""
        stack: list[Array] = []
        tnorm, snorm = norms.TNORMS[self.ir.and_], norms.SNORMS[self.ir.or_]
        for op, a, b, c in self.ir.rule_program(r):
            if op == OP_LOAD:
                stack.append(rows[a][self.inputs[a].row(int(b), int(c))])
            elif op == OP_NOT:
                stack.append(norms.complement(stack.pop()))
            else:
                args = stack[-a:]
                del stack[-a:]
                stack.append(norms.fold(tnorm if op == OP_AND else snorm, args))
        return stack[0] if stack else np.zeros(n)
