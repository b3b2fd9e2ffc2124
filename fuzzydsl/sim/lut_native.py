"""A lookup table's interpolation on a batch in C (``fz_lut_eval`` of ``step_kernel.c``).

The table's own :class:`~fuzzydsl.compile.lut_interp.Interpolator` arrays (bilinear coefficients,
or values and corner offsets for three inputs and more), packed once per table, and the same
cell search and operation order, so the floats are the table's (``tests/sim/test_step_kernel.py``).
Any table this does not recognise (another interpolator, more than eight inputs) gets None and
goes the table's own way.
"""

from __future__ import annotations

import ctypes
from typing import Any

import numpy as np
import numpy.typing as npt

from ..compile.lut import LookupTable
from ..compile.lut_interp import Interpolator
from . import step_native

FloatArray = npt.NDArray[np.float64]


def i64(v: Any) -> npt.NDArray[np.int64]:
    return np.ascontiguousarray(v, dtype=np.int64)


def f64(v: Any) -> FloatArray:
    return np.ascontiguousarray(v, dtype=np.float64)


class TableKernel:
    """``(d, n)`` clamped points → ``(n_out, n)`` values, by the C."""

    def __init__(self, lib: ctypes.CDLL, it: Interpolator) -> None:
        self.fn = lib.fz_lut_eval
        self.d, self.n_out = it.d, it.n_out
        self.uni, self.size = i64(it.uniform), i64(it.size)
        self.low, self.inv = f64(it.low), f64(it.inv)
        self.nodes = f64(np.concatenate(it.nodes))
        self.winv = f64(np.concatenate(it.winv))
        self.node_at = i64(np.concatenate([[0], np.cumsum([len(a) for a in it.nodes])[:-1]]))
        if it.d <= 2:
            self.coef = f64(np.stack([np.stack(parts) for parts in it.coef]))  # (n_out, 4, cells)
            self.cells, self.ny = int(self.coef.shape[2]), int(it.ny)
            self.flat, self.strides, self.offsets = f64([0.0]), i64([0]), i64([0])
        else:
            self.coef, self.ny = f64([0.0]), 0
            self.flat = f64(np.stack(it.flat))  # (n_out, cells)
            self.cells = int(self.flat.shape[1])
            self.strides, self.offsets = i64(it.strides), i64(it.offsets)
        self._keep = [self.uni, self.size, self.low, self.inv, self.nodes, self.winv, self.node_at, self.coef,
                      self.flat, self.strides, self.offsets]
        self._args = [a.ctypes.data for a in self._keep]

    def __call__(self, X: FloatArray) -> FloatArray:
        X = np.ascontiguousarray(X, dtype=np.float64)
        n = int(X.shape[1])
        out = np.empty((self.n_out, n))
        a = self._args
        self.fn(n, self.d, self.n_out, X.ctypes.data, out.ctypes.data, a[0], a[2], a[3], a[1], a[4], a[5], a[6],
                a[7], self.cells, self.ny, a[8], a[9], a[10])
        return out


_KERNELS: dict[int, tuple[Any, TableKernel | None]] = {}


def table_kernel(table: LookupTable) -> TableKernel | None:
    """The C interpolation of ``table`` (cached per table), or None (no C, or a table form it
    does not know)."""
    hit = _KERNELS.get(id(table))
    if hit is not None and hit[0] is table:
        return hit[1]
    lib = step_native.load()
    it = getattr(table, "_interp", None)
    kern = None
    if lib is not None and type(it) is Interpolator and 1 <= it.d <= 8:
        kern = TableKernel(lib, it)
    _KERNELS[id(table)] = (table, kern)
    return kern
