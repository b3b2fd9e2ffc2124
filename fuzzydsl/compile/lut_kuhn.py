"""Simplex (Kuhn) interpolation on a rectilinear grid, with cells mirrored about the centre of
each interval between an input's breakpoints.

A cell of the grid is cut into d! simplices by the order of its local coordinates
(u_σ1 ≥ … ≥ u_σd); the value at a point is f(v0) + Σ_k u_σk (f(v_k) − f(v_{k−1})), where v0 is
the corner at u = 0 and v_k steps one node along σk: d + 1 table reads instead of 2^d.

Why mirrored. Inside an interval between two breakpoints of an input's piecewise-linear terms,
every membership of that input is t or 1 − t (up to scale) of the interval's local coordinate
t, so the firing strength of an and/or rule (min/max of memberships) creases where two inputs'
degrees are equal: on t_i = t_j or t_i = 1 − t_j (equal-width terms, as in a partition), or at
t_i = ½. With cells flipped (u = 1 − t) in the lower half of each interval and kept in the upper
half, every simplex edge runs along (±1, ±1, …) from the interval's centre, so both families of
creases, and the half-way planes, are simplex faces when each interval holds an even number of
cells: the interpolant of such strengths is then exact (up to rounding). Where the terms have
other widths or curved shapes it is an ordinary piecewise-linear interpolant (measured, not
assumed: ``fuzzydsl.compile.lut_firing``).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .lut_grid import breakpoints

Array = np.ndarray


def firing_nodes(var: object, sub: int = 2, smooth_nodes: int = 17) -> Array:
    """The nodes of one input for a firing table: its range ends and term breakpoints, each
    interval between them where some term changes cut into ``sub`` equal cells (an interval
    where every term is constant keeps one cell); an input without breakpoints (smooth terms
    only) gets ``smooth_nodes`` uniform nodes."""
    from .lut_grid import _flat

    lo, hi = float(var.low), float(var.high)  # type: ignore[attr-defined]
    pts, all_pl = breakpoints(var)
    if len(pts) == 0 and not all_pl:
        return np.linspace(lo, hi, smooth_nodes)
    edges = np.unique(np.concatenate([[lo], pts, [hi]]))
    parts = []
    for a, b in zip(edges[:-1], edges[1:]):
        k = 1 if all_pl and _flat(var, a, b) else sub
        parts.append(np.linspace(a, b, k + 1)[:-1])
    nodes = np.concatenate(parts + [[hi]])
    nodes[0], nodes[-1] = lo, hi
    unique: Array = np.unique(nodes)  # cells a few ulps wide round onto each other
    return unique


def flips(var: object, nodes: Array) -> Array:
    """Per cell of ``nodes``: mirror it (True) when it lies in the lower half of the interval
    between breakpoints (or range ends) that holds it (module docstring)."""
    lo, hi = float(nodes[0]), float(nodes[-1])
    pts, _ = breakpoints(var)
    edges = np.unique(np.concatenate([[lo], np.asarray(pts, dtype=float), [hi]]))
    mid = nodes[:-1] + (nodes[1:] - nodes[:-1]) / 2
    j = np.clip(np.searchsorted(edges, mid, side="right") - 1, 0, len(edges) - 2)
    centre = edges[j] + (edges[j + 1] - edges[j]) / 2
    flip: Array = mid < centre
    return flip


class Kuhn:
    """Vectorised simplex interpolation of ``values`` (*size, K) on the given axes and flips."""

    def __init__(self, values: Array, axes: Sequence[Array], flip: Sequence[Array]) -> None:
        self.size = values.shape[:-1]
        self.d = len(self.size)
        self.K = values.shape[-1]
        self.flat = np.ascontiguousarray(values.reshape(int(np.prod(self.size)), self.K))
        self.axes = [np.asarray(a, dtype=np.float64) for a in axes]
        self.flip = [np.asarray(f, dtype=bool) for f in flip]
        self.winv = [1.0 / np.diff(a) for a in self.axes]
        self.strides = [int(np.prod(self.size[i + 1:], dtype=np.int64)) for i in range(self.d)]

    def __call__(self, X: Array) -> Array:
        """(K, N) at the points X (d, N), each within its axis' range."""
        d, n = self.d, X.shape[1]
        base = np.zeros(n, dtype=np.intp)
        U = np.empty((d, n))
        step = np.empty((d, n), dtype=np.intp)
        for i in range(d):
            a = self.axes[i]
            c = np.searchsorted(a, X[i], side="right") - 1
            np.clip(c, 0, len(a) - 2, out=c)
            t = (X[i] - a[c]) * self.winv[i][c]
            np.clip(t, 0.0, 1.0, out=t)
            f = self.flip[i][c]
            U[i] = np.where(f, 1.0 - t, t)
            base += (c + f) * self.strides[i]
            step[i] = np.where(f, -self.strides[i], self.strides[i])
        order = np.argsort(-U, axis=0, kind="stable")  # the simplex: u in decreasing order
        cols = np.arange(n)
        idx = base
        prev = self.flat[idx]  # (N, K)
        out = prev.copy()
        for k in range(d):
            ax = order[k]
            idx = idx + step[ax, cols]
            cur = self.flat[idx]
            out += U[ax, cols][:, None] * (cur - prev)
            prev = cur
        result: Array = out.T
        return result
