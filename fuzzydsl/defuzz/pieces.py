"""The output terms cut into pieces on which each is one straight line, and the closed-form
band integral over such a piece (``Layer.band``) that the exact centroids are sums of."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from numpy.typing import NDArray

from ..membership import evaluate as membership
from .workspace import Workspace, rowsum

Array = NDArray[Any]

_BIG = 1e300  # stands in for 1/0 where a slope is zero (see Layer.band)


class Pieces:
    """The output terms cut into pieces on which every term is one straight line.

    ``edges`` are the sorted breakpoints: every vertex of every term inside [lo, hi], plus (with
    ``split_crossings``) every point where two terms' lines cross, so that on each piece the
    terms keep one order from top to bottom. ``y0, y1`` (n_terms, n_pieces) are each term's line
    at the left and right end of each piece (one-sided limits, so vertical edges are fine).
    """

    def __init__(self, shapes: Sequence[tuple[str, tuple[float, ...]]],
                 vertices: Sequence[Array], lo: float, hi: float, split_crossings: bool) -> None:
        xs = np.concatenate([np.asarray(v, dtype=float) for v in vertices] + [np.array([lo, hi])])
        self.shapes = shapes
        eps = SNAP * (hi - lo)
        edges = _snap(np.clip(xs, lo, hi), eps)
        y0, y1 = self._lines(edges)
        if split_crossings:
            extra = []
            for j in range(len(edges) - 1):
                d0 = y0[:, j][:, None] - y0[:, j][None, :]
                d1 = y1[:, j][:, None] - y1[:, j][None, :]
                s, t = np.nonzero(np.triu(d0 * d1 < 0, 1))
                u = d0[s, t] / (d0[s, t] - d1[s, t])
                extra.extend(edges[j] + u * (edges[j + 1] - edges[j]))
            if extra:
                edges = _snap(np.concatenate([edges, extra]), eps)
                y0, y1 = self._lines(edges)
        self.edges, self.y0, self.y1 = edges, y0, y1
        self.x0, self.w = edges[:-1], np.diff(edges)

    def _lines(self, edges: Array) -> tuple[Array, Array]:
        # A term is linear on each piece, so two interior samples give its line exactly; sampling
        # inside keeps away from the vertices, where a vertical edge has two values.
        a, b = edges[:-1], edges[1:]
        p, q = a + (b - a) / 3.0, a + 2.0 * (b - a) / 3.0
        y0 = np.empty((len(self.shapes), len(a)))
        y1 = np.empty_like(y0)
        for t, (shape, params) in enumerate(self.shapes):
            mp, mq = membership(shape, params, p), membership(shape, params, q)
            y0[t] = np.clip(2.0 * mp - mq, 0.0, 1.0)
            y1[t] = np.clip(2.0 * mq - mp, 0.0, 1.0)
        return y0, y1


SNAP = 1e-12  # breakpoints closer than this fraction of the range are one breakpoint


def _snap(xs: Array, eps: float) -> Array:
    """Sorted unique breakpoints, merging those within eps of the previous one.

    Partitions computed in floating point put "the same" vertex at −5.6e-17 in one term and 0 in
    the next; without merging, such slivers double the number of pieces (and so the work per
    point) for a contribution of order 1e-17.
    """
    xs = np.unique(xs)
    keep = np.concatenate([[True], np.diff(xs) > eps])
    out = xs[keep]
    out[-1] = xs[-1]  # keep the universe end exact
    result: Array = out
    return result


class Layer:
    """One line per piece (a rank of ``ExactMaxMin``, or the (rule, piece) slots of ``ExactSum``)
    with what ``band`` needs, precomputed.

    A line runs from its top q (at x_top) down to its bottom p over a piece of width w; with s the
    fraction from the top end (0) to the bottom end (1) it is l(s) = q − (q − p)s. The band of it
    between the levels lo ≤ hi, v(s) = clamp(l(s) − lo, 0, hi − lo), is hi − lo up to
    sb = clamp((q − hi)/(q − p)), then linear from gb = clamp(q − lo, 0, hi − lo) at sb to
    ga = clamp(p − lo, 0, hi − lo) at sa = clamp((q − lo)/(q − p)), and 0 beyond:

        ∫v ds  = sb·(hi − lo) + (sa − sb)(gb + ga)/2
        ∫s v ds = (hi − lo)·sb²/2 + (sa − sb)(gb(2sb + sa) + ga(sb + 2sa))/6

    a sum of non-negative terms each proportional to the band's height: no F(0) − F(h)
    difference, so a weak rule's area keeps its relative accuracy (the C backend's ``fz_band``).
    """

    def __init__(self, term: Array, y0: Array, y1: Array, x0: Array, w: Array, mid: float) -> None:
        self.term = term.astype(np.intp)
        up = y1 > y0
        self.q = np.maximum(y0, y1)[:, None]
        self.p = np.minimum(y0, y1)[:, None]
        delta = (self.q - self.p)[:, 0]
        self.inv = np.where(delta > 0, 1.0 / np.where(delta > 0, delta, 1.0), _BIG)[:, None]
        xh = np.where(up, x0 + w, x0) - mid  # the top end, about the universe middle (precision)
        self.w = w[:, None]
        self.wxh = (w * xh)[:, None]
        self.wsw = (w * np.where(up, -w, w))[:, None]  # s runs towards the bottom end

    def band(self, lo: Array, hi: Array, ws: "Workspace | None" = None,
             scale: Array | None = None) -> tuple[Array, Array]:
        """Σ over pieces of ∫ v dx and ∫ (x − mid) v dx (see the class docstring); lo, hi of
        shape (n_pieces, N). ``scale`` (N,) multiplies the heights (a power of two: exact), for
        levels so small that the products would lose precision in subnormals.

        The sums over pieces add the rows in order, so a point's result does not depend on how
        many other points are in the batch."""
        ws = Workspace() if ws is None else ws
        shape = lo.shape
        hgt = np.subtract(hi, lo, out=ws(self, "hgt", shape))
        sb = np.subtract(self.q, hi, out=ws(self, "sb", shape))
        sb *= self.inv
        np.maximum(sb, 0.0, out=sb)
        np.minimum(sb, 1.0, out=sb)
        sa = np.subtract(self.q, lo, out=ws(self, "sa", shape))
        gb = np.minimum(np.maximum(sa, 0.0, out=ws(self, "gb", shape)), hgt, out=ws(self, "gb", shape))
        sa *= self.inv
        np.maximum(sa, 0.0, out=sa)
        np.minimum(sa, 1.0, out=sa)
        ga = np.subtract(self.p, lo, out=ws(self, "ga", shape))
        np.maximum(ga, 0.0, out=ga)
        np.minimum(ga, hgt, out=ga)
        if scale is not None:
            hgt *= scale
            gb *= scale
            ga *= scale
        d = np.subtract(sa, sb, out=ws(self, "d", shape))
        t = ws(self, "t", shape)
        A = ws(self, "A", shape)
        np.add(gb, ga, out=A)
        A *= d
        A *= 0.5
        np.multiply(sb, hgt, out=t)
        A += t  # ∫v ds
        M = ws(self, "M", shape)
        np.multiply(sb, 2.0, out=M)
        M += sa
        M *= gb  # gb(2sb + sa)
        np.multiply(sa, 2.0, out=t)
        t += sb
        t *= ga  # ga(sb + 2sa)
        M += t
        M *= d
        M *= 1.0 / 6.0
        np.multiply(sb, sb, out=t)
        t *= hgt
        t *= 0.5
        M += t  # ∫s v ds
        np.multiply(M, self.wsw, out=M)
        np.multiply(A, self.wxh, out=t)
        M += t
        A *= self.w
        return rowsum(A), rowsum(M)
