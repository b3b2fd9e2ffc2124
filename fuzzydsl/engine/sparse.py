"""The firing strengths of a rule grid over partition-like inputs, from the few rules that can fire.

Where every term of an input is a trapezoid (or triangle) and, sorted by their left feet A,
term p + 2 starts no earlier than term p ends (D_p ≤ A_{p+2}), at most two terms of that input
are positive at any x: with j = #{p : A_p < x}, a term p ≥ j has x ≤ A_p and one p ≤ j − 3 has
D_p ≤ A_{p+2} ≤ A_{j−1} < x, so only p = j − 2 and j − 1 can be (``membership.sides``: the
degree is exactly 0 outside (A, D)). If every rule is an ``and`` of plain terms (no hedges, no
``not``) of every input, at most one rule per combination of terms, weight 1, and the t-norm
is min or prod (T(0, a) = 0 exactly), then only the 2^M rules of those candidate terms can fire.

``SparseFiring`` computes the degrees of the two candidate terms of each input with the same
formula and operations as ``InputPlan`` (so the same doubles), the candidate rules' strengths by
the t-norm folded over the inputs in order (as ``RuleFiring``), and from them each max output's
per-term levels (max is exact): the same values the dense path gives, up to the sign of a zero,
at a fraction of the work (4 rules of Table 1's 49). ``dense`` gives the (n_rules, N) strengths
for the consumers that need them all.
"""

from __future__ import annotations

from bisect import bisect_left
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import norms
from ..defuzz import Workspace
from ..ir import AND, IR
from .firing import InputPlan

Array = NDArray[Any]
MAX_INPUTS = 4  # 2^M candidate rules per point: beyond that the dense path is as good
MAX_TABLE = 1 << 20  # entries of the (terms + 2)^M rule lookup table
SPARSE_CHUNK = 8192  # points per block on this path (its arrays have 2^M or n_terms rows)
NULL = 2  # two null terms (degree exactly 0) before each input's sorted terms


@lru_cache(maxsize=16)
def _arange(n: int) -> Array:
    """0 … n − 1 (read-only, shared): the column of each point in a flattened (rows, n) array."""
    a = np.arange(n, dtype=np.intp)
    a.setflags(write=False)
    return a


def _input_order(plan: InputPlan) -> Array | None:
    """The input's terms sorted by their left foot A, or None where a point can have more than
    two positive terms (or a term is not a trapezoid)."""
    if plan.other or plan.n_terms == 0:
        return None
    A = np.array([s[0] for s in plan.trap_sides])
    D = np.array([s[2] for s in plan.trap_sides])
    order = np.argsort(A, kind="stable")
    A, D = A[order], D[order]
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(D))):
        return None
    if len(order) > 2 and not np.all(D[:-2] <= A[2:]):
        return None
    return np.asarray(order, dtype=np.intp)


class FootCounter:
    """#{p : A_p < x} for sorted feet A, by a grid of cells instead of a binary search (numpy's
    ``searchsorted`` costs ~10 compares' time a point).

    cell(x) = clip(⌊(x − A_0)·K/span⌋, 0, K − 1) is monotone in x (every step of it is), so a
    foot whose cell is below x's is < x and one whose cell is above is > x: the count is the
    feet of the cells below (``before``) plus a comparison with each foot in x's own cell (the
    ``slots``, +inf where a cell has fewer). Exact for any K; K ≈ 4 per foot keeps the slots
    few (feet an ulp apart, a shoulder and its neighbour, share one)."""

    MAX_SLOTS = 4

    def __init__(self, feet: Array) -> None:
        self.feet = feet
        span = float(feet[-1] - feet[0])
        k = 4 * len(feet)
        # one cell where the feet are (nearly) one point: K/span would overflow
        self.k = k if span > 0 and np.isfinite(span) and np.isfinite(k / span) else 1
        self.origin = float(feet[0])
        self.scale = self.k / span if self.k > 1 else 0.0
        cells = self._cells(feet)
        per = np.bincount(cells, minlength=self.k)
        self.before = np.concatenate([[0], np.cumsum(per)[:-1]]).astype(np.intp)
        n_slots = int(per.max())
        self.slots = [np.full(self.k, np.inf) for _ in range(n_slots)]
        for c in range(self.k):
            for s, a in enumerate(feet[cells == c]):
                self.slots[s][c] = a
        self.search = n_slots > self.MAX_SLOTS  # many equal feet: the binary search

    def _cells(self, x: Array) -> Array:
        if self.k == 1:
            return np.zeros(x.shape, dtype=np.intp)
        with np.errstate(over="ignore"):  # ±inf far away: clipped to the end cells, never NaN
            u = np.subtract(x, self.origin)
            u *= self.scale
        np.floor(u, out=u)
        np.clip(u, 0.0, self.k - 1, out=u)
        return u.astype(np.intp)

    def __call__(self, x: Array, out: Array, ws: Workspace) -> None:
        """out (intp, like x) = #{p : A_p < x}."""
        if self.search:
            out[...] = np.searchsorted(self.feet, x, side="left")
            return
        cell = self._cells(x)
        np.take(self.before, cell, out=out, mode="clip")
        tmp = ws(self, "slot", x.shape)
        for slot in self.slots:
            np.take(slot, cell, out=tmp, mode="clip")
            out += tmp < x


class SparseFiring:
    """Candidate rules and their strengths (see the module docstring); build with ``build``."""

    def __init__(self, ir: IR, inputs: list[InputPlan], orders: list[Array]) -> None:
        self.ir = ir
        self.n_rules = ir.n_rules
        self.prod = ir.and_ == "prod"
        # per input: A, WA, D, WD over the extended index (2 null terms, then sorted terms); a
        # null term has A = +inf, D = −inf: its degree is clip(−inf, 0, 1) = 0
        self.sorted_feet: list[Array] = []
        strides = []
        stride = 1
        for plan, order in reversed(list(zip(inputs, orders))):
            strides.append(stride)
            stride *= len(order) + NULL
        strides.reverse()
        self.strides = strides
        sides = []
        for i, (plan, order) in enumerate(zip(inputs, orders)):
            s = np.array(plan.trap_sides)[order]  # (T, 4)
            null = np.array([[np.inf, 1.0, -np.inf, 1.0]] * NULL)
            sides.append(np.concatenate([null, s]))
            self.sorted_feet.append(s[:, 0].copy())
        # all inputs' extended tables end to end: input i's index e is at offset[i] + e
        self.offset = np.cumsum([0] + [len(t) for t in sides[:-1]]).astype(np.intp)[:, None, None]
        A, WA, D, WD = np.concatenate(sides).T
        self.A, self.WA, self.D, self.WD = (np.ascontiguousarray(a) for a in (A, WA, D, WD))
        # rule of each combination of extended term indices; n_rules (a dummy) where none
        table = np.full(stride, ir.n_rules, dtype=np.intp)
        pos = [np.empty(len(o), dtype=np.intp) for o in orders]
        for p, o in zip(pos, orders):
            p[o] = np.arange(len(o)) + NULL  # term → extended index
        for r in range(ir.n_rules):
            key = sum(int(pos[i][ir.terms[r, i]]) * strides[i] for i in range(ir.n_inputs))
            table[key] = r
        self.table = table
        self.n_candidates = 2 ** ir.n_inputs
        # the same tables as Python floats and ints, for one point (``point``)
        self.feet_py = [f.tolist() for f in self.sorted_feet]
        offs = self.offset[:, 0, 0].tolist()
        self.sides_py = [[(float(self.A[o + e]), float(self.WA[o + e]), float(self.D[o + e]),
                           float(self.WD[o + e])) for e in range(len(f) + NULL)]
                         for o, f in zip(offs, self.sorted_feet)]
        self.table_py = table.tolist()
        self.counters = [FootCounter(feet) for feet in self.sorted_feet]

    @classmethod
    def build(cls, ir: IR, inputs: list[InputPlan]) -> "SparseFiring | None":
        """The sparse firing of this rule base, or None where it does not apply."""
        if ir.n_rules == 0 or ir.n_inputs == 0 or ir.n_inputs > MAX_INPUTS:
            return None
        if ir.and_ not in ("min", "prod") or not np.all(ir.kind == AND):
            return None
        if not np.all(ir.weights == 1.0) or np.any(ir.terms < 0) or np.any(ir.chains != 0):
            return None
        if len({tuple(row) for row in ir.terms.tolist()}) != ir.n_rules:
            return None  # two rules on one combination of terms
        orders = []
        for plan in inputs:
            order = _input_order(plan)
            if order is None:
                return None
            orders.append(order)
        size = 1
        for o in orders:
            size *= len(o) + NULL
        if size > MAX_TABLE:
            return None
        return cls(ir, inputs, orders)

    def __call__(self, X: Array, ws: Workspace) -> tuple[Array, Array]:
        """(rules (C, N) intp, strengths (C, N)) of the C = 2^M candidate rules of each point
        (index ``n_rules``, a dummy, where a combination has no rule: its strength is 0), in the
        order of the combinations (input 0's candidate varies slowest)."""
        n = X.shape[1]
        m = len(self.sorted_feet)
        idx = ws(self, "idx", (m, 2, n), np.intp)
        for i, count in enumerate(self.counters):
            # #{A < x} = j: the candidates are the sorted positions j − 2, j − 1, whose
            # extended indices (NULL null terms first) are j and j + 1
            count(X[i], idx[i, 0], ws)
            np.add(idx[i, 0], 1, out=idx[i, 1])
        flat = ws(self, "flat", (m, 2, n), np.intp)
        np.add(idx, self.offset, out=flat)
        x = X[:, None, :]
        # the formula of InputPlan._trapezoids, operation for operation, for all candidates
        deg = ws(self, "deg", (m, 2, n))
        down = ws(self, "down", (m, 2, n))
        tmp = ws(self, "tmp", (m, 2, n))
        with np.errstate(over="ignore", invalid="ignore"):
            np.subtract(x, self.A.take(flat, out=tmp, mode="clip"), out=deg)
            np.divide(deg, self.WA.take(flat, out=tmp, mode="clip"), out=deg)
            np.subtract(self.D.take(flat, out=tmp, mode="clip"), x, out=down)
            np.divide(down, self.WD.take(flat, out=tmp, mode="clip"), out=down)
        np.minimum(deg, down, out=deg)
        np.maximum(deg, 0.0, out=deg)
        np.minimum(deg, 1.0, out=deg)
        # the t-norm folded over the inputs in order (as RuleFiring), every combination at once
        norm = np.multiply if self.prod else np.minimum
        w = deg[0]
        key = idx[0] * self.strides[0]
        for i in range(1, m):
            w = norm(w[:, None, :], deg[i][None, :, :]).reshape(-1, n)
            key = (key[:, None, :] + idx[i][None, :, :] * self.strides[i]).reshape(-1, n)
        rules = self.table.take(key, mode="clip")
        return rules, norms.flush(np.ascontiguousarray(w))

    def point(self, x: list[float]) -> list[tuple[int, float]]:
        """(rule, strength) of the candidate rules at one point, in plain floats: the same
        operations as ``__call__`` (and ``point._rows``), so the same doubles."""
        cands: list[tuple[int, float]] = [(0, 1.0)]
        prod = self.prod
        for i, xi in enumerate(x):
            j = bisect_left(self.feet_py[i], xi)  # #{A < x}
            sides = self.sides_py[i]
            stride = self.strides[i]
            both = []
            for e in (j, j + 1):
                A, WA, D, WD = sides[e]
                up = (xi - A) / WA
                down = (D - xi) / WD
                mu = up if up <= down else down
                both.append((e * stride, 0.0 if mu <= 0.0 else (1.0 if mu >= 1.0 else mu)))
            if i == 0:
                cands = both
                continue
            cands = [(k + ke, (w * d if prod else (w if w <= d else d)))
                     for k, w in cands for ke, d in both]
        table, tiny = self.table_py, norms.TINY
        return [(table[k], w if w >= tiny else 0.0) for k, w in cands]

    def dense(self, rules: Array, w: Array, ws: Workspace) -> Array:
        """(n_rules, N): every rule's strength, 0 where it is no candidate."""
        n = w.shape[1]
        full = ws(self, "full", (self.n_rules + 1, n))
        full[...] = 0.0
        flat = full.reshape(-1)
        ar = _arange(n)
        at = ws(self, "at", (n,), np.intp)
        for c in range(w.shape[0]):
            np.multiply(rules[c], n, out=at)
            at += ar
            flat[at] = w[c]  # distinct rules per point (dummies hold 0): no collision matters
        return full[:self.n_rules]


class SparseLevels:
    """One max output's per-term levels from the candidate rules: h_t = max of the strengths of
    the candidates concluding t (the dense ``OutputPlan.levels``, exactly: max is exact and the
    other rules' strengths are 0)."""

    def __init__(self, ir: IR, o: int, n_terms: int) -> None:
        terms = np.asarray(ir.consequents[:, o], dtype=np.intp)
        self.n_terms = n_terms
        # term of each rule (and of the dummy): n_terms, a row that is dropped, where none
        self.term_of = np.append(np.where(terms >= 0, terms, n_terms), n_terms).astype(np.intp)
        self.term_of_py: list[int] = self.term_of.tolist()

    def point(self, cands: list[tuple[int, float]]) -> list[float]:
        """The levels at one point from ``SparseFiring.point``'s candidates."""
        h = [0.0] * (self.n_terms + 1)
        term_of = self.term_of_py
        for r, w in cands:
            t = term_of[r]
            if w > h[t]:
                h[t] = w
        del h[-1]
        return h

    def __call__(self, rules: Array, w: Array, ws: Workspace) -> Array:
        n = w.shape[1]
        h = ws(self, "h", (self.n_terms + 1, n))
        h[...] = 0.0
        at = ws(self, "at", w.shape, np.intp)
        np.take(self.term_of, rules, out=at, mode="clip")
        at *= n
        at += _arange(n)
        # unbuffered: two candidates concluding one term are maxed one after the other
        np.maximum.at(h.reshape(-1), at.reshape(-1), w.reshape(-1))
        return h[:self.n_terms]
