"""Exact ∫μ and ∫xμ of piecewise-linear aggregates, per point: max-min, max-prod, sum."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from .pieces import Layer, Pieces
from .workspace import Workspace, rowsum

Array = NDArray[Any]


class ExactMaxMin:
    """Exact ∫μ and ∫xμ of μ(x) = max_t min(h_t, μ_t(x)) (implication min, aggregation max).

    On a piece where the lines are ordered l₁ ≥ l₂ ≥ … ≥ l_A, with M₁ = 0 and
    M_{k+1} = max(M_k, h_k) (the running maximum of the levels in that order),

        μ(x) = Σ_k clamp(l_k − M_k, 0, M_{k+1} − M_k)

    (each term adds what line k shows above everything higher-ranked can reach), so ∫μ and ∫xμ
    are sums of the closed-form bands of ``Layer.band``.
    No sorting per point and no per-point breakpoints: a handful of array operations per piece.
    """

    needs = "max"

    def __init__(self, pieces: Pieces, mid: float) -> None:
        y0, y1 = pieces.y0, pieces.y1
        active = np.maximum(y0, y1) > 0  # (n_terms, n_pieces)
        keep = active.any(axis=0) & (pieces.w > 0)
        y0, y1, active = y0[:, keep], y1[:, keep], active[:, keep]
        x0, w = pieces.x0[keep], pieces.w[keep]
        n_pieces = int(keep.sum())
        # rank the active lines of each piece by their value at the middle, highest first
        score = np.where(active, 0.5 * (y0 + y1), -1.0)
        order = np.argsort(-score, axis=0, kind="stable")
        depth = int(active.sum(axis=0).max()) if n_pieces else 0
        cols = np.arange(n_pieces)
        self.layers: list[Layer] = []
        for k in range(depth):
            t = order[k]
            on = active[t, cols]
            ly0 = np.where(on, y0[t, cols], 0.0)  # padding: a zero line adds nothing
            ly1 = np.where(on, y1[t, cols], 0.0)
            self.layers.append(Layer(t, ly0, ly1, x0, w, mid))
        self.mid = mid

    def area_moment(self, h: Array, ws: Workspace | None = None,
                    scale: Array | None = None) -> tuple[Array, Array]:
        """(∫μ, ∫(x − mid)μ) for levels h (n_terms, N): per rank k the band of line k between
        M_k and M_{k+1} = max(M_k, h_k) (``Layer.band``)."""
        n = h.shape[1]
        if not self.layers:
            return np.zeros(n), np.zeros(n)
        ws = Workspace() if ws is None else ws
        shape = (len(self.layers[0].term), n)
        M = ws(self, "M", shape)
        M[...] = 0.0
        H = ws(self, "H", shape)
        area = np.zeros(n)
        moment = np.zeros(n)
        for layer in self.layers:
            np.take(h, layer.term, axis=0, out=H, mode="clip")
            np.maximum(M, H, out=H)
            f, g = layer.band(M, H, ws, scale)
            area += f
            moment += g
            M, H = H, M
        return area, moment


class ExactMaxProd:
    """Exact ∫μ and ∫xμ of μ(x) = max_t h_t μ_t(x) (implication prod, aggregation max).

    On each piece the scaled lines h_t l_t cross where the levels say, so per point the
    candidate breakpoints are all pairwise crossings (clipped to the piece); the envelope is linear
    between consecutive sorted candidates and is integrated there exactly (trapezoid for ∫μ, the
    linear-moment formula Δ/6·(f₀(2u₀ + u₁) + f₁(u₀ + 2u₁)) for ∫uμ).
    """

    needs = "max"

    def __init__(self, pieces: Pieces, mid: float) -> None:
        y0, y1 = pieces.y0, pieces.y1
        active = np.maximum(y0, y1) > 0
        keep = active.any(axis=0) & (pieces.w > 0)
        y0, y1, active = y0[:, keep], y1[:, keep], active[:, keep]
        self.x0 = (pieces.x0[keep] - mid)[:, None]
        self.w = pieces.w[keep][:, None]
        n_pieces = y0.shape[1]
        depth = int(active.sum(axis=0).max()) if n_pieces else 0
        order = np.argsort(~active, axis=0, kind="stable")[:depth]  # active terms first
        cols = np.arange(n_pieces)
        self.term = order.astype(np.intp)  # (A, n_pieces)
        on = active[order, cols]
        self.a = np.where(on, y0[order, cols], 0.0)[:, :, None]  # line = a + s·u, u ∈ [0, 1]
        self.s = np.where(on, y1[order, cols] - y0[order, cols], 0.0)[:, :, None]
        self.pairs = [(i, j) for i in range(depth) for j in range(i + 1, depth)]

    def area_moment(self, h: Array, ws: Workspace | None = None,
                    scale: Array | None = None) -> tuple[Array, Array]:
        n = h.shape[1]
        if self.term.size == 0:
            return np.zeros(n), np.zeros(n)
        if scale is not None:
            h = h * scale  # the envelope of h_t·l_t is linear in the levels
        H = h[self.term]  # (A, P, N)
        A0, S = H * self.a, H * self.s  # scaled lines: A0 + S·u
        cands = [np.zeros_like(A0[0]), np.ones_like(A0[0])]
        with np.errstate(divide="ignore", invalid="ignore"):
            for i, j in self.pairs:
                u = (A0[j] - A0[i]) / (S[i] - S[j])
                cands.append(np.clip(np.nan_to_num(u, nan=0.0, posinf=0.0, neginf=0.0), 0.0, 1.0))
        U = np.sort(np.stack(cands), axis=0)  # (K, P, N)
        f = (A0[:, None] + S[:, None] * U[None]).max(axis=0)  # envelope at the candidates
        du = np.diff(U, axis=0)
        fa, fb, ua, ub = f[:-1], f[1:], U[:-1], U[1:]
        int_f = rowsum(du * (fa + fb) * 0.5)
        int_uf = rowsum(du / 6.0 * (fa * (2 * ua + ub) + fb * (ua + 2 * ub)))
        area = rowsum(self.w * int_f)
        moment = rowsum(self.w * (self.x0 * int_f + self.w * int_uf))
        return area, moment


class ExactSum:
    """Exact ∫μ and ∫xμ of μ(x) = Σ_r I(w_r, μ_{t_r}(x)) (aggregation sum: MATLAB's unbounded sum).

    The integrals are linear in the rules. Prod implication: Σ_t W_t·(∫μ_t, ∫xμ_t) with W_t the
    summed firing of the rules concluding t. Min implication: ∫ min(w, l), the band of l between 0
    and w (``Layer.band``) per piece of the rule's term, summed over the rules.
    """

    def __init__(self, pieces: Pieces, mid: float, implication: str,
                 rule_terms: Array | None = None) -> None:
        self.implication = implication
        self.needs = "sum" if implication == "prod" else "rules"
        y0, y1, x0, w = pieces.y0, pieces.y1, pieces.x0, pieces.w
        xm = x0 - mid
        # ∫ l and ∫ (x − mid) l over each piece, then per term
        xe = xm + w
        self.area_j = w * (y0 + y1) / 2.0  # (n_terms, n_pieces)
        self.moment_j = w / 6.0 * (y0 * (2 * xm + xe) + y1 * (xm + 2 * xe))
        self.area_t = self.area_j.sum(axis=1)
        self.moment_t = self.moment_j.sum(axis=1)
        if implication != "prod":
            assert rule_terms is not None
            rules: list[int] = []
            pcs: list[int] = []
            for r, t in enumerate(rule_terms):
                js = np.nonzero(np.maximum(y0[t], y1[t]) > 0)[0]
                rules.extend([r] * len(js))
                pcs.extend(js)
            rr, jj = np.array(rules, dtype=np.intp), np.array(pcs, dtype=np.intp)
            tt = np.asarray(rule_terms, dtype=np.intp)[rr] if len(rr) else rr
            self.rule = rr
            self.layer = Layer(tt, y0[tt, jj], y1[tt, jj], x0[jj], w[jj], mid) if len(rr) else None

    def area_moment(self, v: Array, ws: Workspace | None = None,
                    scale: Array | None = None) -> tuple[Array, Array]:
        """v: summed firing per term (prod) or firing per rule of this output (min)."""
        if self.implication == "prod":
            if scale is not None:
                v = v * scale
            # row by row in a fixed order (not a BLAS product): independent of the batch size
            return rowsum(self.area_t[:, None] * v), rowsum(self.moment_t[:, None] * v)
        if self.layer is None:
            return np.zeros(v.shape[1]), np.zeros(v.shape[1])
        hi = v[self.rule]
        return self.layer.band(np.zeros_like(hi), hi, ws, scale)
