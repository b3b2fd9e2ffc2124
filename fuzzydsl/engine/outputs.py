"""Firing strengths to one output's values: per-term levels, then the exact centroid, the
sampled aggregate and its defuzzifier, or the Takagi-Sugeno average."""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np
from numpy.typing import NDArray

from .. import defuzz, formula, norms
from ..defuzz import pairwise, ties
from ..ir import IR, OutputIR
from ..membership import evaluate as membership
from .exact_firing import ExactStrengths
from .firing import UFUNCS

Array = NDArray[Any]
CHUNK = 2048  # points per block: keeps every (rows × points) array inside the CPU caches
SAMPLED_BLOCK = 1 << 17  # samples × points per block on the sampled path (~1 MB per buffer)
TINY_AREA = 2.0 ** -800  # exact centroids with a smaller area are recomputed with scaled levels
WEAK_LEVEL = 2.0 ** -900  # sampled points whose levels are all weaker are rescaled (``_weak``)
SMALL = 16  # up to this many points, fewer and larger numpy calls (one-point calls are overhead)


class OutputPlan:
    """Everything precomputed to turn the rules' firing strengths into one output's values."""

    def __init__(self, ir: IR, o: int, out: OutputIR, exact: bool, resolution: int,
                 grid: str, strengths: ExactStrengths | None = None) -> None:
        self.out = out
        #: the rules' strengths in rationals for the near-ties (None: a sequential system's
        #: pseudo-rules, which are not the IR's rules)
        self.strengths = strengths
        self.name = out.name
        terms = ir.consequents[:, o]
        rules = np.nonzero(terms >= 0)[0]
        order = rules[np.argsort(terms[rules], kind="stable")]
        self.rules_sorted = order.astype(np.intp)
        self.rules = rules.astype(np.intp)
        self.rule_terms = terms[rules].astype(np.intp)
        sorted_terms = terms[order]
        self.present = np.unique(sorted_terms).astype(np.intp)  # terms some rule concludes
        self.starts = np.searchsorted(sorted_terms, self.present).astype(np.intp)
        self.n_terms = out.n_terms
        ends = list(self.starts[1:]) + [len(order)]
        self.blocks = [(int(t), int(a), int(b)) for t, a, b in zip(self.present, self.starts, ends)]
        self.all_present = len(self.present) == self.n_terms
        self.sugeno = out.sugeno
        self.exact = exact
        self.mid = 0.5 * (out.low + out.high)
        self.impl = ir.implication
        self.agg = ir.aggregation
        if self.sugeno:
            self.coef = out.coefficients[:, :-1]
            self.const = out.coefficients[:, -1:]
            self.sugeno_defuzz = defuzz.SUGENO[out.defuzzifier]
            # function terms: z is a formula of the inputs by name (fuzzydsl/formula.py); only
            # those some rule concludes, as the C and fuzzylite weigh them (0·NaN is NaN)
            present = set(self.present.tolist())
            self.z_formulas = [(t, formula.lookup(out.term_params(t)[0]).root)
                               for t in range(out.n_terms)
                               if out.shape(t) == "function" and t in present]
            self.input_names = ir.input_names
            return
        shapes = [(out.shape(t), out.term_params(t)) for t in range(out.n_terms)]
        if exact:
            verts = [out.polyline(t)[0] for t in range(out.n_terms)]
            self.exact_form: Any
            self.tiny_form: Any = None  # the form for levels too weak for exact_form's products
            if self.agg == "max":
                split = self.impl == "min"
                pieces = defuzz.Pieces(shapes, verts, out.low, out.high, split_crossings=split)
                layered = (defuzz.ExactMaxMin(pieces, self.mid) if split
                           else defuzz.ExactMaxProd(pieces, self.mid))
                self.exact_form = layered
                if split and pairwise.applies(pieces, self.present):
                    # at most two terms overlap: inclusion–exclusion, a few polynomials a point
                    self.exact_form = pairwise.ExactPairwise(pieces, self.mid, self.present)
                    self.tiny_form = layered
            else:
                pieces = defuzz.Pieces(shapes, verts, out.low, out.high, split_crossings=False)
                self.exact_form = defuzz.ExactSum(pieces, self.mid, self.impl, self.rule_terms)
        else:
            self._init_sampled(shapes, resolution, grid)

    def _init_sampled(self, shapes: list[tuple[str, tuple[float, ...]]], resolution: int,
                      grid: str) -> None:
        """The sample grid, each term's samples as a column and the plan of the aggregation.

        A term is zero outside the samples [a, b) from its first to its last nonzero sample, and
        there I(w, 0) = 0 for every t-norm and S(μ, 0) = μ for every aggregation (exactly, in
        floating point too), so each term/rule only touches its own support."""
        self.x = defuzz.sample_grid(self.out.low, self.out.high, resolution, grid)
        self.samples = np.array([membership(s, p, self.x) for s, p in shapes])  # (T, R)
        self.columns = self.samples[:, :, None]  # (T, R, 1): term t's samples as a column
        self.sampled_defuzz = defuzz.SAMPLED[self.out.defuzzifier]
        # near-ties of mom/som/lom/bisector decided on exact values (``defuzz.ties``)
        self.ties = (ties.Exact(self.x, self.samples, shapes, self.rules, self.rule_terms,
                                self.impl, self.agg, self.out.defuzzifier)
                     if ties.applies(self.out.defuzzifier, self.impl, self.agg) else None)
        self.block = max(1, min(CHUNK, SAMPLED_BLOCK // resolution))
        support: dict[int, tuple[int, int]] = {}  # the terms with a nonzero sample
        for t, row in enumerate(self.samples):
            nz = np.flatnonzero(row)
            if len(nz):
                support[t] = (int(nz[0]), int(nz[-1]) + 1)
        self.ufunc = UFUNCS.get(norms.TNORMS[self.impl])  # min/prod in place, else None
        # scale-free exactly: min (exact) or prod (linear) implication, max or sum aggregation
        self.rescalable = self.impl in ("min", "prod") and self.agg in ("max", "sum")
        # any aggregation is scale-free where a single rule fires: S(0, μ) = μ for all of them
        self.rescalable_one = self.impl in ("min", "prod")
        if self.agg == "max":
            # max_r I(w_r, m) = I(max_r w_r, m) (t-norms are monotone): one pass per term, on
            # its support. The first term to reach a sample writes I there directly; later ones
            # max into it; samples no term reaches are zeroed.
            terms = sorted((support[t][0], int(t)) for t in self.present if t in support)
            covered = np.zeros(resolution, dtype=bool)
            self.steps: list[tuple[int, int, int, bool]] = []  # (term, a, b, direct)
            for a, t in terms:
                b = support[t][1]
                for lo, hi, seen in _runs(covered[a:b]):
                    self.steps.append((t, a + lo, a + hi, not seen))
                covered[a:b] = True
            self.zero_runs = [(lo, hi) for lo, hi, seen in _runs(covered) if not seen]
            self.kind = "max"
            self.present_columns = self.columns[self.present]  # (P, R, 1)
        elif self.agg == "sum" and self.impl == "prod":
            self.samples_t = np.ascontiguousarray(self.samples.T)  # (R, T)
            self.kind = "sum-prod"
        else:
            self.rule_steps = [(int(r), int(t)) + support[int(t)]
                               for r, t in zip(self.rules, self.rule_terms) if int(t) in support]
            self.kind = "rules"

    def levels(self, firing: Array, how: str, ws: defuzz.Workspace) -> Array:
        """(n_terms, N): per term, the max (or sum) of the firing of the rules concluding it."""
        n = firing.shape[1]
        h = ws(self, "h", (self.n_terms, n))
        if len(self.rules_sorted) == 0:
            h[...] = 0.0
            return h
        ufunc = np.maximum if how == "max" else np.add
        src = ws(self, "sorted", (len(self.rules_sorted), n))
        np.take(firing, self.rules_sorted, axis=0, out=src, mode="clip")
        if not self.all_present:
            h[...] = 0.0
        if n <= SMALL:  # one call for all terms: cheaper for a few points
            if self.all_present:
                ufunc.reduceat(src, self.starts, axis=0, out=h)
            else:
                h[self.present] = ufunc.reduceat(src, self.starts, axis=0)
            return h
        # one reduce per term over its contiguous block of rules (ufunc.reduceat along axis 0 is
        # ~10x slower than this loop on large blocks)
        for t, a, b in self.blocks:
            ufunc.reduce(src[a:b], axis=0, out=h[t])
        return h

    def z_of(self, root: formula.Node, X: Array,
             outputs: Mapping[str, Array] | None = None) -> Array:
        """A function term's z at the points X (inputs × points); ``outputs``: the values of
        the outputs computed before this one, at the same points, for a formula that reads them
        (a sequential system's, ``engine/sequential.py``)."""
        values: dict[str, Array] = {name: X[i] for i, name in enumerate(self.input_names)}
        if outputs:
            values.update(outputs)
        return np.broadcast_to(formula.evaluate(root, values), X.shape[1:])

    def evaluate(self, firing: Array, X: Array, ws: defuzz.Workspace,
                 outputs: Mapping[str, Array] | None = None,
                 own: bool = False) -> tuple[Array, Array]:
        """(values, valid) for the N points of a block; valid False where no rule fired.
        ``outputs``: see ``z_of``. ``own``: ``firing`` are the rules' strengths at X, so a
        sampled near-tie may be re-decided on their exact values there (``exact_firing``);
        strengths from elsewhere (a firing table's interpolation) must not be."""
        if self.exact and not self.sugeno:
            form = self.exact_form
            v = (self.levels(firing, form.needs, ws) if form.needs in ("max", "sum")
                 else firing[self.rules])
            return self.exact_of(v, ws)
        if self.sugeno:
            W = self.levels(firing, "sum", ws)
            z = self.coef @ X + self.const
            for t, root in self.z_formulas:
                z[t] = self.z_of(root, X, outputs)
            return self.sugeno_defuzz(W, z)
        return self.sampled(firing, X if own else None, ws)

    def exact_of(self, v: Array, ws: defuzz.Workspace) -> tuple[Array, Array]:
        """(values, valid) of an exact output from what its form reads (``exact_form.needs``:
        the per-term levels, or the rules' strengths)."""
        form = self.exact_form
        area, moment = form.area_moment(v, ws)
        ok = (area > 0) & np.any(v > 0, axis=0)
        tiny = ok & (area < TINY_AREA)
        if tiny.any():
            # levels so weak that the products reach subnormals: again with the heights
            # scaled by a power of two (exact; the centroid does not depend on it)
            cols = np.flatnonzero(tiny)
            vt = np.ascontiguousarray(v[:, cols])
            weak = self.tiny_form or form
            area[cols], moment[cols] = weak.area_moment(vt, None, defuzz.level_scale(vt))
        return self.mid + np.divide(moment, area, out=np.zeros_like(area), where=ok), ok

    def sampled(self, firing: Array, X: Array | None, ws: defuzz.Workspace
                ) -> tuple[Array, Array]:
        """Aggregate on the samples and defuzzify, ``block`` points at a time, in scratch
        buffers of (resolution × block) that stay in cache and are reused between blocks.
        ``X``: the points ``firing`` belongs to, or None where it is not the rules' own."""
        n = firing.shape[1]
        if self.kind == "max":
            v = self.levels(firing, "max", ws)
        elif self.kind == "sum-prod":
            v = self.levels(firing, "sum", ws)
        else:
            v = firing
        if n <= self.block:
            mu = self.aggregate(v, ws)
            value, ok = self.sampled_defuzz(self.x, mu, ws)
            if self.ties is not None:
                self.ties.refine(firing, mu, value, ok, self._at(X))
        else:
            value = ws(self, "value", (n,))
            ok = ws(self, "ok", (n,), bool)
            size = -(-n // -(-n // self.block))  # equal blocks: 2048 → 2 × 1024, not 1297 + 751
            for s in range(0, n, size):
                e = min(n, s + size)
                mu = self.aggregate(v[:, s:e], ws)
                value[s:e], ok[s:e] = self.sampled_defuzz(self.x, mu, ws)
                if self.ties is not None:
                    self.ties.refine(firing[:, s:e], mu, value[s:e], ok[s:e],
                                     self._at(None if X is None else X[:, s:e]))
        own = v[self.rules] if self.kind == "rules" else v  # this output's levels
        if self.rescalable_one and len(own):
            top = np.max(own, axis=0)
            weak = (top > 0) & (top < WEAK_LEVEL)
            if not self.rescalable:
                weak &= np.count_nonzero(own, axis=0) <= 1
            if weak.any():
                cols = np.flatnonzero(weak)
                value[cols], ok[cols] = self._weak(np.ascontiguousarray(v[:, cols]),
                                                   defuzz.level_scale(own[:, cols]),
                                                   firing[:, cols],
                                                   None if X is None else X[:, cols])
        return value, ok

    def _weak(self, v: Array, scale: Array, firing: Array, X: Array | None
              ) -> tuple[Array, Array]:
        """The sampled defuzzifiers of points whose levels are all below ``WEAK_LEVEL``.

        Centroid, bisector and the maxima depend on μ only up to a positive factor, so μ is
        scaled by a power of two (exact) that brings the top level into [½, 1): products and
        sums of subnormal degrees would otherwise round away. With the prod implication the
        levels are scaled before (s·w·μ_t, rounded once, is what w·μ_t was meant to be), with
        min after (min(w, μ_t) is exact, its products and sums are not)."""
        if self.impl == "prod":
            mu = self.aggregate(v * scale, defuzz.Workspace()).copy()
        else:
            mu = self.aggregate(v, defuzz.Workspace()) * scale
        value, ok = self.sampled_defuzz(self.x, mu, defuzz.Workspace())
        if self.ties is not None:
            self.ties.refine(firing, mu, value, ok, self._at(X))
        return value.copy(), ok.copy()

    def _at(self, X: Array | None) -> ties.Strengths | None:
        """Point j of the block X → the rules' exact strengths there (``exact_firing``)."""
        strengths = self.strengths
        if strengths is None or X is None:
            return None
        return lambda j, rules: strengths(X[:, j].tolist(), rules)

    def aggregate(self, v: Array, ws: defuzz.Workspace) -> Array:
        """The sampled aggregate (R, N): S_r I(w_r, μ_{t_r}(x_k)), from the per-term max levels
        (kind "max"), the per-term summed firing ("sum-prod") or the rules' firing ("rules")."""
        n = v.shape[1]
        shape = (self.samples.shape[1], n)
        mu = ws(self, "mu", shape)
        cols = self.columns
        if self.kind == "sum-prod":
            # Σ_r w_r μ_{t_r} = Σ_t (Σ_{r→t} w_r) μ_t: one matrix product
            return np.matmul(self.samples_t, v, out=mu)
        imp, ufunc = norms.TNORMS[self.impl], self.ufunc
        if self.kind == "max" and n <= SMALL:
            # a few points: all terms in one (P, R, N) call, then the max over them
            if len(self.present) == 0:
                mu[...] = 0.0
                return mu
            return np.max(imp(v[self.present][:, None, :], self.present_columns), axis=0, out=mu)
        if self.kind == "max":
            tmp = ws(self, "tmp", shape)
            for a, b in self.zero_runs:
                mu[a:b] = 0.0
            for t, a, b, direct in self.steps:
                if ufunc is not None:
                    if direct:
                        ufunc(cols[t, a:b], v[t], out=mu[a:b])
                    else:
                        ufunc(cols[t, a:b], v[t], out=tmp[a:b])
                        np.maximum(mu[a:b], tmp[a:b], out=mu[a:b])
                elif direct:
                    mu[a:b] = imp(v[t], cols[t, a:b])
                else:
                    np.maximum(mu[a:b], imp(v[t], cols[t, a:b]), out=mu[a:b])
            return mu
        mu[...] = 0.0
        if self.agg == "sum" and ufunc is not None:
            tmp = ws(self, "tmp", shape)
            for r, t, a, b in self.rule_steps:
                ufunc(cols[t, a:b], v[r], out=tmp[a:b])
                np.add(mu[a:b], tmp[a:b], out=mu[a:b])
            return mu
        agg = norms.AGGREGATIONS[self.agg]
        for r, t, a, b in self.rule_steps:
            mu[a:b] = agg(mu[a:b], imp(v[r], cols[t, a:b]))
        return mu


def _runs(flags: Array) -> list[tuple[int, int, bool]]:
    """Maximal runs of equal values: (start, end, value)."""
    if len(flags) == 0:
        return []
    cuts = np.flatnonzero(flags[1:] != flags[:-1]) + 1
    edges = [0, *cuts.tolist(), len(flags)]
    return [(a, b, bool(flags[a])) for a, b in zip(edges[:-1], edges[1:])]
