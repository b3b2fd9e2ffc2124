"""Multilinear interpolation of a lookup table: vectorised over blocks of points, and a pure-Python
path for one point of scalars (a simulator's control step)."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .lut_table import LookupTable

CHUNK = 8192  # points per interpolation block: every temporary stays in the L2 cache

Array = np.ndarray

# --- interpolation -------------------------------------------------------------------------------


class Interpolator:
    """Multilinear interpolation on a rectilinear grid, vectorised over blocks of CHUNK points.

    Per input, the cell i and the position t ∈ [0, 1] in it: on a uniform axis
    u = (x − low)·(n − 1)/(high − low), i = ⌊u⌋, t = u − i (arithmetic); on a non-uniform one
    i = searchsorted(nodes, x, "right") − 1, t = (x − nodes[i])·w[i] (w: the inverse cell
    widths). For one and two inputs the table is turned into per-cell polynomial coefficients
    once (bilinear: f = a + t·(b + d·s) + c·s), padded with a degenerate cell after the last node
    so that the top of the range (i = n − 1, t = 0) needs no special case: four gathers and six
    array operations per output. Three inputs and more gather the 2^d corners of each cell and
    reduce them one axis at a time.
    """

    def __init__(self, values: Array, axes: Sequence[Array], uniform: Sequence[bool]) -> None:
        self.size = values.shape[:-1]
        self.d = len(self.size)
        self.n_out = values.shape[-1]
        self.uniform = list(uniform)
        self.nodes = [np.asarray(a, dtype=np.float64) for a in axes]
        self.low = [float(a[0]) for a in axes]
        self.inv = [(len(a) - 1) / (float(a[-1]) - float(a[0])) for a in axes]
        # inverse cell widths, with a 0 for the degenerate cell after the last node
        self.winv = [np.concatenate([1.0 / np.diff(a), [0.0]]) for a in self.nodes]
        if self.d <= 2:
            self.coef = self._coefficients(values)
        else:
            self.flat = [np.ascontiguousarray(values[..., k]).reshape(-1) for k in range(self.n_out)]
            strides = np.cumprod((1,) + tuple(self.size[::-1]))[:-1][::-1]
            self.strides = [int(s) for s in strides]
            corners = np.array(np.meshgrid(*([[0, 1]] * self.d), indexing="ij")).reshape(self.d, -1)
            self.offsets = (np.asarray(self.strides)[:, None] * corners).sum(axis=0).astype(np.intp)
            self.block = max(512, CHUNK // (1 << (self.d - 2)))

    def _coefficients(self, values: Array) -> list[list[Array]]:
        V = values
        if self.d == 1:
            V = V[:, None, :]  # a second axis of one node: the bilinear code with s = 0
        Vp = np.concatenate([V, V[-1:]], axis=0)
        Vp = np.concatenate([Vp, Vp[:, -1:]], axis=1)
        f00, f10, f01, f11 = Vp[:-1, :-1], Vp[1:, :-1], Vp[:-1, 1:], Vp[1:, 1:]
        parts = (f00, f10 - f00, f01 - f00, f11 - f10 - f01 + f00)
        self.ny = V.shape[1]
        return [[np.ascontiguousarray(p[..., k]).reshape(-1) for p in parts]
                for k in range(self.n_out)]

    def __call__(self, X: Array) -> Array:
        n = X.shape[1]
        out = np.empty((self.n_out, n))
        block = CHUNK if self.d <= 2 else self.block
        for s in range(0, n, block):
            e = min(n, s + block)
            if self.d <= 2:
                self._bilinear(X[:, s:e], out[:, s:e])
            else:
                self._multilinear(X[:, s:e], out[:, s:e])
        return out

    def _cell(self, x: Array, i: int, top: int) -> tuple[Array, Array]:
        """(cell, t) of the coordinates x on input i, the cell at most ``top`` (n − 1: the
        degenerate cell with t = 0 at the top node; n − 2: the last cell with t = 1)."""
        if self.uniform[i]:
            u = np.subtract(x, self.low[i])
            u *= self.inv[i]
            np.clip(u, 0.0, self.size[i] - 1, out=u)  # inputs are clamped; this guards rounding
            c = u.astype(np.intp)
            if top < self.size[i] - 1:
                np.minimum(c, top, out=c)
            u -= c
            return c, u
        nodes = self.nodes[i]
        c = np.searchsorted(nodes, x, side="right")
        c -= 1
        np.clip(c, 0, top, out=c)
        t = np.subtract(x, np.take(nodes, c))
        t *= np.take(self.winv[i], c)
        return c, t

    def _bilinear(self, X: Array, out: Array) -> None:
        i, t = self._cell(X[0], 0, self.size[0] - 1)
        if self.d == 2:
            j, s = self._cell(X[1], 1, self.size[1] - 1)
            i *= self.ny
            i += j
        else:
            s = np.zeros_like(t)
        tmp = np.empty_like(t)
        for k, (a, b, c, d) in enumerate(self.coef):
            o = out[k]
            np.take(d, i, out=o)
            o *= s
            np.take(b, i, out=tmp)
            o += tmp
            o *= t
            np.take(c, i, out=tmp)
            tmp *= s
            o += tmp
            np.take(a, i, out=tmp)
            o += tmp

    def _multilinear(self, X: Array, out: Array) -> None:
        n = X.shape[1]
        base = np.zeros(n, dtype=np.intp)
        ts = []
        for i in range(self.d):
            c, u = self._cell(X[i], i, self.size[i] - 2)  # the top node: last cell with t = 1
            c *= self.strides[i]
            base += c
            ts.append(u)
        idx = base[None, :] + self.offsets[:, None]  # (2^d, n)
        for k in range(self.n_out):
            v = np.take(self.flat[k], idx)
            for i in range(self.d):  # corners are ordered with axis 0 slowest: halve from it
                half = v.shape[0] // 2
                lo, hi = v[:half], v[half:]
                hi -= lo
                hi *= ts[i]
                lo += hi
                v = lo
            out[k] = v[0]


class ScalarPath:
    """``evaluate`` for one point given as Python (or numpy) scalars, in pure Python: bisect on
    the node lists, the 2^d corners read through a memoryview, the same lerp tree as the
    vectorised code (first input first). A simulator's control step calls the table once per
    step, where the array machinery costs tens of microseconds. Anything unusual (missing or
    unknown names, NaN, non-numbers, rejected out-of-range input) returns None and goes the
    array way, which raises the engine's errors."""

    def __init__(self, table: LookupTable) -> None:
        self.names = table.input_names
        self.outs = table.output_names
        self.d = len(self.names)
        self.K = len(self.outs)
        self.lo = [float(v) for v in table.low]
        self.hi = [float(v) for v in table.high]
        self.clamp = [bool(c) for c in table.clamp]
        self.n = list(table.size)
        self.uniform = list(table.uniform)
        self.inv = [(n - 1) / (h - l) for n, l, h in zip(self.n, self.lo, self.hi)]
        self.nodes = [a.tolist() for a in table.axes]
        self.winv = [(1.0 / np.diff(a)).tolist() for a in table.axes]
        strides = [self.K] * self.d
        for i in range(self.d - 2, -1, -1):
            strides[i] = strides[i + 1] * self.n[i + 1]
        self.strides = strides
        self.offsets = [sum(((c >> (self.d - 1 - i)) & 1) * strides[i] for i in range(self.d))
                        for c in range(1 << self.d)]
        self.mv = memoryview(table.values.reshape(-1))  # type: ignore[arg-type]  # numpy's buffer
        self.warn = table.warns

    def __call__(self, inputs: Any) -> dict[str, float] | None:
        from bisect import bisect_right

        if type(inputs) is not dict or len(inputs) != self.d:
            return None
        base = 0
        ts: list[float] = []
        for i, name in enumerate(self.names):
            v = inputs.get(name)
            if type(v) is not float:
                if isinstance(v, (int, np.floating, np.integer)) and not isinstance(v, bool):
                    try:
                        v = float(v)
                    except OverflowError:  # an int beyond the float range: refused there
                        return None
                else:
                    return None
            if not (self.lo[i] <= v <= self.hi[i]):
                if v != v or not self.clamp[i] or self.warn[i]:
                    return None  # the general path raises or warns
                v = self.lo[i] if v < self.lo[i] else self.hi[i]
            top = self.n[i] - 2
            if self.uniform[i]:
                u = (v - self.lo[i]) * self.inv[i]
                c = int(u)
                if c > top:
                    c = top
                t = u - c
            else:
                c = bisect_right(self.nodes[i], v) - 1
                if c > top:
                    c = top
                t = (v - self.nodes[i][c]) * self.winv[i][c]
            base += c * self.strides[i]
            ts.append(t)
        mv = self.mv
        res: dict[str, float] = {}
        for k, name in enumerate(self.outs):
            at = base + k
            vals: list[float] = [mv[at + off] for off in self.offsets]
            for t in ts:
                half = len(vals) // 2
                vals = [a + (b - a) * t for a, b in zip(vals[:half], vals[half:])]
            res[name] = vals[0]
        return res

