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
    """Prefix sums of one batch: the numerator and denominator of either end at any k."""

    def __init__(self, x: Array, lo: Array, hi: Array) -> None:
        n = lo.shape[1]
        x = np.broadcast_to(x, lo.shape)
        self.x = x
        delta = hi - lo
        zero = np.zeros((1, n))
        self.px_delta = np.concatenate([zero, np.cumsum(x * delta, axis=0)])  # (R + 1, N)
        self.p_delta = np.concatenate([zero, np.cumsum(delta, axis=0)])
        self.x_lo, self.s_lo = np.sum(x * lo, axis=0), np.sum(lo, axis=0)
        self.x_hi, self.s_hi = np.sum(x * hi, axis=0), np.sum(hi, axis=0)
        self.cols = np.arange(n)
        self.R = lo.shape[0]

    def left(self, k: NDArray[np.intp]) -> Array:
        """Σxw/Σw with hi on the k leftmost points, lo on the rest (+inf where Σw = 0)."""
        num = self.x_lo + self.px_delta[k, self.cols]
        den = self.s_lo + self.p_delta[k, self.cols]
        return _ratio(num, den, np.inf)

    def right(self, k: NDArray[np.intp]) -> Array:
        """Σxw/Σw with lo on the k leftmost points, hi on the rest (−inf where Σw = 0)."""
        num = self.x_hi - self.px_delta[k, self.cols]
        den = self.s_hi - self.p_delta[k, self.cols]
        return _ratio(num, den, -np.inf)

    def below(self, y: Array) -> NDArray[np.intp]:
        """How many points lie at or left of y, per column (where the switch goes)."""
        return np.asarray(np.sum(self.x <= y, axis=0), dtype=np.intp)

    def point(self, k: NDArray[np.intp]) -> Array:
        """x of the (k+1)-th point per column (+inf past the last)."""
        inside = k < self.R
        xs = self.x[np.minimum(k, self.R - 1), self.cols]
        return np.where(inside, xs, np.inf)


def _ratio(num: Array, den: Array, empty: float) -> Array:
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(den > 0, num / np.where(den > 0, den, 1.0), empty)


def _fixed_point(s: Sums, k: NDArray[np.intp], side: Callable[[NDArray[np.intp]], Array]) -> Array:
    """Iterate k ← (points at or left of y(k)) until it stops moving (at most R + 1 steps:
    the sequence of centroids is monotone, Mendel 2001)."""
    y = side(k)
    for _ in range(s.R + 2):
        k_new = s.below(y)
        y_new = side(k_new)
        # a switch that leaves no weight (a lone point exactly at y given its lower degree 0)
        # is no candidate: the centroid is where it was
        moved = (k_new != k) & (np.isfinite(y_new) | ~np.isfinite(y))
        if not moved.any():
            break
        k = np.where(moved, k_new, k)
        y = np.where(moved, y_new, y)
    return y


def karnik_mendel(s: Sums, lo: Array, hi: Array) -> tuple[Array, Array]:
    theta = 0.5 * (lo + hi)
    start = _ratio(np.sum(s.x * theta, axis=0), np.sum(theta, axis=0), np.inf)
    k = s.below(start)
    return _fixed_point(s, k, s.left), _fixed_point(s, k, s.right)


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
        going &= s.point(k) < y
        if not going.any():
            break
        y_new = side(k + going)
        going &= np.isfinite(y_new) | ~np.isfinite(y)  # no step onto a switch with no weight
        k = k + going
        y = np.where(going, y_new, y)
    return y


def _walk_down(s: Sums) -> Array:
    n = s.cols.shape[0]
    k = np.full(n, s.R, dtype=np.intp)
    y = s.right(k)
    going = np.ones(n, dtype=bool)
    for _ in range(s.R):
        going &= (k > 0) & (s.x[np.maximum(k - 1, 0), s.cols] > y)
        if not going.any():
            break
        y_new = s.right(k - going)
        going &= np.isfinite(y_new) | ~np.isfinite(y)
        k = k - going
        y = np.where(going, y_new, y)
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
    return np.where(ok, yl, np.nan), np.where(ok, yr, np.nan), ok


def reduce_unsorted(z: Array, lo: Array, hi: Array, method: str = "karnik_mendel"
                    ) -> tuple[Array, Array, NDArray[np.bool_]]:
    """``reduce`` for points that differ per column and are not sorted (Sugeno rule outputs)."""
    order = np.argsort(z, axis=0, kind="stable")
    return reduce(np.take_along_axis(z, order, axis=0), np.take_along_axis(lo, order, axis=0),
                  np.take_along_axis(hi, order, axis=0), method)
