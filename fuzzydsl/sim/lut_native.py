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


class LutT(ctypes.Structure):
    """``lut_t`` of step_kernel.c."""

    _fields_ = [(n, ctypes.c_int64) for n in ("d", "n_out", "cells", "ny")] + [
        (n, ctypes.c_void_p) for n in ("uni", "size", "node_at", "strides", "offsets", "low", "inv", "nodes",
                                       "winv", "coef", "flat", "lo", "hi", "nb", "bucket_at", "buckets", "binv")]


class TableKernel:
    """``(d, n)`` clamped points → ``(n_out, n)`` values, by the C; ``struct`` for other C code."""

    def __init__(self, lib: ctypes.CDLL, it: Interpolator, table: LookupTable) -> None:
        self.fn = lib.fz_lut_eval
        self.d, self.n_out = it.d, it.n_out
        arrays: dict[str, npt.NDArray[Any]] = {
            "uni": i64(it.uniform), "size": i64(it.size),
            "node_at": i64(np.concatenate([[0], np.cumsum([len(a) for a in it.nodes])[:-1]])),
            "low": f64(it.low), "inv": f64(it.inv), "nodes": f64(np.concatenate(it.nodes)),
            "winv": f64(np.concatenate(it.winv)), "lo": f64(table.low), "hi": f64(table.high)}
        # bucket index of each input (see lut_t): 8 buckets per node; bucket b starts the count
        # one bucket early, so rounding in the bucket of x cannot overshoot searchsorted
        nb = [8 * len(a) for a in it.nodes]
        buckets = [np.searchsorted(a, float(a[0]) + (np.arange(m) - 1.0) * ((float(a[-1]) - float(a[0])) / m), "right")
                   for a, m in zip(it.nodes, nb)]
        arrays.update(nb=i64(nb), bucket_at=i64(np.concatenate([[0], np.cumsum(nb)[:-1]])),
                      buckets=i64(np.concatenate(buckets)),
                      binv=f64([m / (float(a[-1]) - float(a[0])) for a, m in zip(it.nodes, nb)]))
        if it.d <= 2:
            arrays["coef"] = f64(np.stack([np.stack(parts) for parts in it.coef]))  # (n_out, 4, cells)
            cells, ny = int(arrays["coef"].shape[2]), int(it.ny)
            arrays.update(flat=f64([0.0]), strides=i64([0]), offsets=i64([0]))
        else:
            arrays["flat"] = f64(np.stack(it.flat))  # (n_out, cells)
            cells, ny = int(arrays["flat"].shape[1]), 0
            arrays.update(coef=f64([0.0]), strides=i64(it.strides), offsets=i64(it.offsets))
        self._keep = arrays  # the struct points into these
        self.struct = LutT(it.d, it.n_out, cells, ny, *(arrays[f[0]].ctypes.data for f in LutT._fields_[4:]))
        self.ref = ctypes.byref(self.struct)

    def __call__(self, X: FloatArray) -> FloatArray:
        X = np.ascontiguousarray(X, dtype=np.float64)
        n = int(X.shape[1])
        out = np.empty((self.n_out, n))
        self.fn(n, self.ref, X.ctypes.data, out.ctypes.data)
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
        kern = TableKernel(lib, it, table)
    _KERNELS[id(table)] = (table, kern)
    return kern
