"""The exact max-min centroid where at most two output terms overlap (a partition, say), by
inclusion–exclusion: a handful of polynomial evaluations per point instead of a band per piece.

Where at every x at most two terms are positive, the aggregate of clipped terms
c_t = min(h_t, μ_t) is max_t c_t = Σ_t c_t − Σ_{a<b} min(c_a, c_b), and
min(c_a, c_b) = min(min(h_a, h_b), min(μ_a, μ_b)). So ∫μ and ∫(x − mid)μ are signed sums of
G_f(g) = ∫ min(g, f(x)) dx and H_f(g) = ∫ (x − mid) min(g, f(x)) dx over the functions f = μ_t
(at level h_t) and f = min(μ_a, μ_b) (at level min(h_a, h_b)).

For a piecewise-linear f with vertex heights Y_0 = 0 < Y_1 < … < Y_K, dG/dg = |{f > g}| and
dH/dg = ∫_{f > g} (x − mid) dx are polynomials of degree 1 and 2 in g between two heights, so

    G(g) = Σ_k a1_k c_k + a2_k c_k²,   H(g) = Σ_k m1_k c_k + m2_k c_k² + m3_k c_k³,
    c_k = clamp(g − Y_k, 0, Y_{k+1} − Y_k)

each term the integral over one height band (no F(g) − F(0) difference: a weak level keeps its
relative accuracy). The coefficients come from the pieces: a piece whose line stays above the
band counts whole; one that crosses it contributes the part above g, an interval of length
L = w(q − g)/(q − p) at its top end (q the higher end, p the lower).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from .pieces import Pieces
from .workspace import Workspace, rowsum

Array = NDArray[Any]


def applies(pieces: Pieces, terms: Array) -> bool:
    """True when at most two of ``terms`` are positive on any piece."""
    y0, y1 = pieces.y0[terms], pieces.y1[terms]
    active = (np.maximum(y0, y1) > 0) & (pieces.w > 0)
    return bool(active.sum(axis=0).max(initial=0) <= 2)


class ExactPairwise:
    """Exact ∫μ and ∫(x − mid)μ of max_t min(h_t, μ_t(x)) where at most two terms overlap
    (``applies``); the same contract as ``ExactMaxMin``."""

    needs = "max"

    def __init__(self, pieces: Pieces, mid: float, terms: Array) -> None:
        keep = pieces.w > 0
        y0, y1 = pieces.y0[:, keep], pieces.y1[:, keep]
        x0, w = pieces.x0[keep], pieces.w[keep]
        active = np.maximum(y0, y1) > 0
        ids = [int(t) for t in terms]
        # the functions: each term alone (+), then each overlapping pair's minimum (−); on a
        # piece two lines do not cross (the pieces are split at crossings), so min is linear
        funcs: list[tuple[int, list[int], Array, Array]] = []
        for t in ids:
            funcs.append((1, [t], y0[t], y1[t]))
        for i, a in enumerate(ids):
            for b in ids[i + 1:]:
                both = active[a] & active[b]
                if both.any():
                    funcs.append((-1, [a, b], np.where(both, np.minimum(y0[a], y0[b]), 0.0),
                                  np.where(both, np.minimum(y1[a], y1[b]), 0.0)))
        rows: list[tuple[int, int, float, float, float, float, float, float, float]] = []
        self.first: list[int] = []  # level row of each function: h[first] (min with h[second])
        self.second: list[int] = []
        for f, (sign, ts, f0, f1) in enumerate(funcs):
            self.first.append(ts[0])
            self.second.append(ts[-1])
            for row in _bands(f0, f1, x0, w, mid):
                rows.append((f, sign, *row))
        self.n_funcs = len(funcs)
        self.pairs = [f for f, (_, ts, _, _) in enumerate(funcs) if len(ts) == 2]
        n_single = len(ids)
        self.single_terms = np.array(ids, dtype=np.intp)
        self.pair_a = np.array([funcs[f][1][0] for f in self.pairs], dtype=np.intp)
        self.pair_b = np.array([funcs[f][1][1] for f in self.pairs], dtype=np.intp)
        arr = np.array([r[2:] for r in rows], dtype=float).reshape(-1, 7)
        signs = np.array([r[1] for r in rows], dtype=float)
        self.func = np.array([r[0] for r in rows], dtype=np.intp)
        self.lo = arr[:, 0:1].copy()
        self.height = arr[:, 1:2].copy()
        self.a1, self.a2 = (signs * arr[:, 2])[:, None], (signs * arr[:, 3])[:, None]
        self.m1, self.m2 = (signs * arr[:, 4])[:, None], (signs * arr[:, 5])[:, None]
        self.m3 = (signs * arr[:, 6])[:, None]
        self.n_single = n_single
        self.mid = mid
        #: the same rows as plain floats, for the one-point path (``point``)
        self.rows_py = [(int(f), float(lo), float(hgt), float(a1), float(a2), float(m1),
                         float(m2), float(m3)) for f, lo, hgt, a1, a2, m1, m2, m3 in
                        zip(self.func, self.lo[:, 0], self.height[:, 0], self.a1[:, 0],
                            self.a2[:, 0], self.m1[:, 0], self.m2[:, 0], self.m3[:, 0])]
        self.funcs_py = [(self.first[f], self.second[f]) for f in range(self.n_funcs)]
        # one band per function, each from height 0 (a partition of triangles: every term and
        # every overlap is one rise and one fall): c is built in place from the levels, with no
        # gathers and no "− 0" (``_clipped``), the same doubles as the general gathers
        self.one_band = bool(len(self.func) == self.n_funcs
                             and np.array_equal(self.func, np.arange(self.n_funcs))
                             and np.all(self.lo == 0.0))
        self.singles = _as_slice(self.single_terms)
        self.slice_a, self.slice_b = _as_slice(self.pair_a), _as_slice(self.pair_b)

    def _clipped(self, h: Array, c: Array) -> None:
        """c (n_funcs, N) = clamp(g − lo, 0, height) where lo = 0 throughout (``one_band``):
        max(g, 0) is max(g − 0, 0) bit for bit (g − 0 = g, a −0 included), then min with the
        height; the singles are h's rows, the pairs' g = min(h_a, h_b) (slices where the rows
        are contiguous ranges, as in a partition)."""
        k = self.n_single
        singles = h[self.singles] if self.singles is not None else h.take(self.single_terms,
                                                                           axis=0)
        np.maximum(singles, 0.0, out=c[:k])
        if len(self.pairs):
            a = h[self.slice_a] if self.slice_a is not None else h.take(self.pair_a, axis=0)
            b = h[self.slice_b] if self.slice_b is not None else h.take(self.pair_b, axis=0)
            np.minimum(a, b, out=c[k:])
            np.maximum(c[k:], 0.0, out=c[k:])
        np.minimum(c, self.height, out=c)

    def area_moment(self, h: Array, ws: Workspace | None = None,
                    scale: Array | None = None) -> tuple[Array, Array]:
        """(∫μ, ∫(x − mid)μ) for levels h (n_terms, N). ``scale`` is not supported (the form is
        not linear in the levels): the engine takes the layered form for such weak points."""
        assert scale is None
        n = h.shape[1]
        ws = Workspace() if ws is None else ws
        if len(self.func) == 0:
            return np.zeros(n), np.zeros(n)
        shape = (len(self.func), n)
        c = ws(self, "c", shape)
        if self.one_band:
            self._clipped(h, c)
        else:
            g = ws(self, "g", (self.n_funcs, n))
            np.take(h, self.single_terms, axis=0, out=g[:self.n_single], mode="clip")
            if len(self.pairs):
                tmp = ws(self, "gb", (len(self.pairs), n))
                np.take(h, self.pair_a, axis=0, out=g[self.n_single:], mode="clip")
                np.take(h, self.pair_b, axis=0, out=tmp, mode="clip")
                np.minimum(g[self.n_single:], tmp, out=g[self.n_single:])
            np.take(g, self.func, axis=0, out=c, mode="clip")
            c -= self.lo
            np.maximum(c, 0.0, out=c)
            np.minimum(c, self.height, out=c)
        t = ws(self, "t", shape)
        np.multiply(c, self.a2, out=t)  # c (a1 + a2 c)
        t += self.a1
        t *= c
        area = rowsum(t)
        np.multiply(c, self.m3, out=t)  # c (m1 + c (m2 + m3 c))
        t += self.m2
        t *= c
        t += self.m1
        t *= c
        return area, rowsum(t)

    def point(self, h: list[float]) -> tuple[float, float]:
        """``area_moment`` of one point, levels as floats, in plain Python: the same operations
        in the same order (so the same doubles) without numpy's per-call overhead."""
        g = [h[a] if h[a] <= h[b] else h[b] for a, b in self.funcs_py]
        area = 0.0
        moment = 0.0
        for f, lo, hgt, a1, a2, m1, m2, m3 in self.rows_py:
            c = g[f] - lo
            c = 0.0 if c < 0.0 else (hgt if c > hgt else c)
            area += (c * a2 + a1) * c
            moment += (((c * m3 + m2) * c + m1) * c)
        return area, moment


def _as_slice(idx: Array) -> slice | None:
    """The slice that selects the rows idx (a contiguous increasing range), else None."""
    if len(idx) == 0 or not np.array_equal(idx, np.arange(idx[0], idx[0] + len(idx))):
        return None
    return slice(int(idx[0]), int(idx[0]) + len(idx))


def _bands(f0: Array, f1: Array, x0: Array, w: Array, mid: float
           ) -> list[tuple[float, float, float, float, float, float, float]]:
    """(Y_k, Y_{k+1} − Y_k, a1, a2, m1, m2, m3) of each height band of the polyline given by
    its values f0, f1 at the ends of the pieces (x0, x0 + w); see the module docstring."""
    f0, f1, x0, w = _merge_collinear(f0, f1, x0, w)
    q = np.maximum(f0, f1)
    p = np.minimum(f0, f1)
    on = q > 0
    q, p, f0, f1, x0, w = q[on], p[on], f0[on], f1[on], x0[on], w[on]
    heights = _snap_heights(np.concatenate([[0.0], p, q]))
    # each end height is one of the band edges (snapped): compare with the snapped value
    p = heights[np.argmin(np.abs(p[:, None] - heights[None, :]), axis=1)] if len(p) else p
    q = heights[np.argmin(np.abs(q[:, None] - heights[None, :]), axis=1)] if len(q) else q
    rising = f1 > f0
    xt = np.where(rising, x0 + w, x0) - mid  # the top end, about the middle
    sigma = np.where(rising, -1.0, 1.0)  # the part above g runs from the top end inwards
    xc = x0 + 0.5 * w - mid
    out = []
    for lo, hi in zip(heights[:-1], heights[1:]):
        full = p >= hi
        part = (p <= lo) & (q >= hi) & (q > p)
        a1 = float(np.sum(w[full]))
        m1 = float(np.sum(w[full] * xc[full]))
        a2 = m2 = m3 = 0.0
        if part.any():
            wq, lam = w[part], w[part] / (q[part] - p[part])
            L = lam * (q[part] - lo)  # the length above the band's bottom
            s, x = sigma[part], xt[part]
            a1 += float(np.sum(L))
            a2 = float(np.sum(-lam / 2.0))
            m1 += float(np.sum(x * L + s * L * L / 2.0))
            m2 = float(np.sum(-x * lam / 2.0 - s * L * lam / 2.0))
            m3 = float(np.sum(s * lam * lam / 6.0))
            del wq
        out.append((float(lo), float(hi - lo), a1, a2, m1, m2, m3))
    return out


HEIGHT_SNAP = 1e-13  # vertex heights closer than this are one height (degrees lie in [0, 1])


def _snap_heights(ys: Array) -> Array:
    ys = np.unique(ys)
    keep = np.concatenate([[True], np.diff(ys) > HEIGHT_SNAP])
    snapped: Array = ys[keep]
    return snapped


def _merge_collinear(f0: Array, f1: Array, x0: Array, w: Array
                     ) -> tuple[Array, Array, Array, Array]:
    """Consecutive pieces on which the polyline is one straight line, as one piece: the pieces
    are cut at every term's vertices and crossings, most of which are not vertices of this
    function, and each would add a band of heights."""
    out: list[list[float]] = []
    for a0, a1, x, d in zip(f0.tolist(), f1.tolist(), x0.tolist(), w.tolist()):
        if out:
            b0, b1, bx, bd = out[-1]
            joined = abs(bx + bd - x) <= 1e-12 * max(1.0, abs(x)) and abs(b1 - a0) <= HEIGHT_SNAP
            # the line through the merged ends passes through the shared vertex
            mid = b0 + (a1 - b0) * bd / (bd + d) if bd + d > 0 else b1
            if joined and abs(mid - b1) <= HEIGHT_SNAP:
                out[-1] = [b0, a1, bx, bd + d]
                continue
        out.append([a0, a1, x, d])
    arr = np.array(out, dtype=float).reshape(-1, 4)
    return arr[:, 0], arr[:, 1], arr[:, 2], arr[:, 3]
