"""Type reduction of interval type-2 sets: the centroid interval [yl, yr].

An interval set on sorted points x_1 ≤ … ≤ x_R with degrees [lo_i, hi_i] has the centroid interval

    yl = min Σ x_i w_i / Σ w_i,   yr = max Σ x_i w_i / Σ w_i   over w_i ∈ [lo_i, hi_i],

reached by a switch point k: yl takes hi on the k leftmost points and lo on the rest, yr lo on the
k leftmost and hi on the rest. The four algorithms MATLAB offers (``TypeReductionMethod``) find
that k differently; on the same samples they give the same numbers (each converges to the exact
discrete optimum), at different costs:

- ``karnik_mendel`` (Karnik & Mendel 2001): start from the average weights, set k where the
  current centroid falls, recompute, until k stops moving.
- ``ekm`` (Wu & Mendel 2009): the same fixed point from the better start k = R/2.4 (left) and
  R/1.7 (right), with the sums updated by the points between the old and new k.
- ``iasc`` (Duran, Bernal & Melgarejo 2008): walk k up from 0, one point at a time, while the
  centroid still moves the right way.
- ``eiasc`` (Wu & Nie 2011): as IASC for yl; for yr walk down from k = R.

Every algorithm runs on N points at once (columns): ``x`` (R, N) or (R, 1), ``lo``/``hi`` (R, N).
The sums of any switch point come from prefix sums, so one step costs O(N).
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


class Sums:
    """Prefix and suffix sums of one batch: the numerator and denominator of either end at any
    switch point k. Both are sums of the points' own products, never a total minus a prefix: a
    tiny degree next to large ones would cancel away (1 + 1e-216 − 1 = 0) and its point, the
    only one with weight at some k, would vanish."""

    def __init__(self, x: Array, lo: Array, hi: Array) -> None:
        n = lo.shape[1]
        x = np.broadcast_to(x, lo.shape)
        self.x = x
        self.pre_xhi, self.pre_hi = _prefix(x * hi), _prefix(hi)
        self.pre_xlo, self.pre_lo = _prefix(x * lo), _prefix(lo)
        self.suf_xhi, self.suf_hi = _suffix(x * hi), _suffix(hi)
        self.suf_xlo, self.suf_lo = _suffix(x * lo), _suffix(lo)
        self.cols = np.arange(n)
        self.R = lo.shape[0]
        #: what rounding can move a centroid by: a few ulps of the largest |x| of the column
        self.tol = 8 * np.finfo(np.float64).eps * np.max(np.abs(x), axis=0)

    def left(self, k: NDArray[np.intp]) -> Array:
        """Σxw/Σw with hi on the k leftmost points, lo on the rest (+inf where Σw = 0)."""
        c = self.cols
        num = self.pre_xhi[k, c] + self.suf_xlo[k, c]
        den = self.pre_hi[k, c] + self.suf_lo[k, c]
        return _ratio(num, den, np.inf)

    def right(self, k: NDArray[np.intp]) -> Array:
        """Σxw/Σw with lo on the k leftmost points, hi on the rest (−inf where Σw = 0)."""
        c = self.cols
        num = self.pre_xlo[k, c] + self.suf_xhi[k, c]
        den = self.pre_lo[k, c] + self.suf_hi[k, c]
        return _ratio(num, den, -np.inf)

    def below(self, y: Array, strict: bool) -> NDArray[np.intp]:
        """How many points lie left of y (``strict``) or at or left of it, per column: where
        the switch goes. A point exactly at y moves neither end in exact arithmetic; both ends
        give it its lower degree, so that a centroid rounded onto a point cannot keep the
        point's upper degree that exact arithmetic would have dropped."""
        below = self.x < y if strict else self.x <= y
        return np.asarray(np.sum(below, axis=0), dtype=np.intp)

    def point(self, k: NDArray[np.intp]) -> Array:
        """x of the (k+1)-th point per column (+inf past the last)."""
        inside = k < self.R
        xs = self.x[np.minimum(k, self.R - 1), self.cols]
        return np.where(inside, xs, np.inf)


def _prefix(a: Array) -> Array:
    """(R + 1, N): row k is the sum of the first k rows."""
    return np.concatenate([np.zeros((1, a.shape[1])), np.cumsum(a, axis=0)])


def _suffix(a: Array) -> Array:
    """(R + 1, N): row k is the sum of the rows from k on (row R: 0)."""
    return np.concatenate([np.cumsum(a[::-1], axis=0)[::-1], np.zeros((1, a.shape[1]))])


def _ratio(num: Array, den: Array, empty: float) -> Array:
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(den > 0, num / np.where(den > 0, den, 1.0), empty)


def _fixed_point(s: Sums, k: NDArray[np.intp], side: Callable[[NDArray[np.intp]], Array]) -> Array:
    """Iterate k ← (points at or left of y(k)) until it stops moving (at most R + 1 steps:
    the sequence of centroids is monotone, Mendel 2001)."""
    strict = side == s.left  # yl: hi strictly left of y; yr: hi strictly right of it
    y = side(k)
    for _ in range(s.R + 2):
        k_new = s.below(y, strict)
        y_new = side(k_new)
        # Each move of k improves the end (Mendel's proof); one that does not is rounding (a
        # centroid rounded onto a point), and a switch that leaves no weight is no candidate:
        # either way the end is where it was.
        better = (y_new < y + s.tol) if strict else (y_new > y - s.tol)
        moved = (k_new != k) & ((np.isfinite(y_new) & better) | ~np.isfinite(y))
        if not moved.any():
            break
        k = np.where(moved, k_new, k)
        y = np.where(moved, y_new, y)
    return y


def karnik_mendel(s: Sums, lo: Array, hi: Array) -> tuple[Array, Array]:
    theta = 0.5 * (lo + hi)
    start = _ratio(np.sum(s.x * theta, axis=0), np.sum(theta, axis=0), np.inf)
    return (_fixed_point(s, s.below(start, True), s.left),
            _fixed_point(s, s.below(start, False), s.right))


def ekm(s: Sums, lo: Array, hi: Array) -> tuple[Array, Array]:
    n = lo.shape[1]
    kl = np.full(n, int(round(s.R / 2.4)), dtype=np.intp)
    kr = np.full(n, int(round(s.R / 1.7)), dtype=np.intp)
    return _fixed_point(s, kl, s.left), _fixed_point(s, kr, s.right)


def iasc(s: Sums, lo: Array, hi: Array) -> tuple[Array, Array]:
    """k walks up from 0: yl while the next point lies left of the centroid (adding its weight
    pulls the centroid down), yr while the next point lies left of it (removing it pushes up)."""
    return _walk_up(s, s.left), _walk_up(s, s.right)


def eiasc(s: Sums, lo: Array, hi: Array) -> tuple[Array, Array]:
    """yl as IASC; yr from k = R down, while the point given back its upper degree lies right
    of the centroid."""
    return _walk_up(s, s.left), _walk_down(s)


def _walk_up(s: Sums, side: Callable[[NDArray[np.intp]], Array]) -> Array:
    n = s.cols.shape[0]
    k = np.zeros(n, dtype=np.intp)
    y = side(k)
    going = np.ones(n, dtype=bool)
    for _ in range(s.R):
        # a tie goes on: the next point at y leaves y where it is in exact arithmetic, and
        # rounding may have put y onto a point it lies strictly beyond
        going &= s.point(k) <= y
        if not going.any():
            break
        y_new = side(k + going)
        # no step onto a switch with no weight, and none that makes the end worse (only
        # rounding can: in exact arithmetic a step taken here never does)
        worse = (y_new > y + s.tol) if side == s.left else (y_new < y - s.tol)
        going &= (np.isfinite(y_new) & ~worse) | ~np.isfinite(y)
        k = k + going
        y = np.where(going, y_new, y)
    return y


def _walk_down(s: Sums) -> Array:
    n = s.cols.shape[0]
    k = np.full(n, s.R, dtype=np.intp)
    y = s.right(k)
    going = np.ones(n, dtype=bool)
    for _ in range(s.R):
        going &= (k > 0) & (s.x[np.maximum(k - 1, 0), s.cols] >= y)
        if not going.any():
            break
        y_new = s.right(k - going)
        going &= (np.isfinite(y_new) & (y_new >= y - s.tol)) | ~np.isfinite(y)
        k = k - going
        y = np.where(going, y_new, y)
    return y


def _settle(s: Sums, lo: Array, hi: Array, y: Array, left: bool) -> Array:
    """The end y of each column moved to the switch point where no neighbouring point lies on
    the wrong side of the centroid, decided by the sign of Σ w_i (x_i − x_j) (= Σw · (y − x_j))
    rather than by comparing x_j with the rounded ratio y: a tiny weight far away (2e-309 at
    x = 1 beside 0.28 at x = −2e-274) is lost in y's rounding but not in that sum, where the
    large term is exactly 0 (x_j − x_j). A method whose rounded centroid stalled one point
    short is moved on; elsewhere y is returned unchanged."""
    R, n = lo.shape
    k = s.below(y, strict=left)
    rows = np.arange(R)[:, None]
    moved = np.zeros(n, dtype=bool)
    for _ in range(R + 2):
        near = rows < k  # the k leftmost points: hi for yl, lo for yr
        w = np.where(near, hi, lo) if left else np.where(near, lo, hi)

        def beyond(j: NDArray[np.intp]) -> Array:
            xj = s.x[np.clip(j, 0, R - 1), s.cols]
            return np.asarray(np.sum(w * (s.x - xj), axis=0))  # Σw · (y − x_j)

        up = (k < R) & (beyond(k) > 0)  # the next point lies left of the centroid
        down = (k > 0) & (beyond(k - 1) < 0) & ~up  # the last point lies right of it
        step = up.astype(np.intp) - down.astype(np.intp)
        if not step.any():
            break
        k = k + step
        moved |= step != 0
    if moved.any():
        settled = s.left(k) if left else s.right(k)
        y = np.where(moved & np.isfinite(settled), settled, y)
    return y


METHODS: dict[str, Callable[[Sums, Array, Array], tuple[Array, Array]]] = {
    "karnik_mendel": karnik_mendel, "ekm": ekm, "iasc": iasc, "eiasc": eiasc,
}


def reduce(x: Array, lo: Array, hi: Array, method: str = "karnik_mendel"
           ) -> tuple[Array, Array, NDArray[np.bool_]]:
    """(yl, yr, ok) of N interval sets: x (R,) or (R, N) sorted ascending along axis 0, lo and
    hi (R, N) with 0 ≤ lo ≤ hi. ``ok`` is False where every upper degree is 0 (no centroid);
    yl and yr are NaN there."""
    x = np.asarray(x, dtype=np.float64)
    if x.ndim == 1:
        x = x[:, None]
    ok = np.any(hi > 0, axis=0)
    s = Sums(x, lo, hi)
    yl, yr = METHODS[method](s, lo, hi)
    yl, yr = _settle(s, lo, hi, yl, True), _settle(s, lo, hi, yr, False)
    return np.where(ok, yl, np.nan), np.where(ok, yr, np.nan), ok


def reduce_unsorted(z: Array, lo: Array, hi: Array, method: str = "karnik_mendel"
                    ) -> tuple[Array, Array, NDArray[np.bool_]]:
    """``reduce`` for points that differ per column and are not sorted (Sugeno rule outputs)."""
    order = np.argsort(z, axis=0, kind="stable")
    return reduce(np.take_along_axis(z, order, axis=0), np.take_along_axis(lo, order, axis=0),
                  np.take_along_axis(hi, order, axis=0), method)
