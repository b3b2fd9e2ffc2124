"""Scratch buffers and the batch-independent sums every defuzzifier shares."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

Array = NDArray[Any]


def level_scale(h: Array) -> Array:
    """(N,) powers of two that bring each column's largest level of h (k, N) into [½, 1) (at
    most 2¹⁰⁰⁰: a subnormal level stays below ½)."""
    top = np.max(h, axis=0) if h.shape[0] else np.zeros(h.shape[1])
    _, e = np.frexp(np.where(top > 0, top, 1.0))
    return np.ldexp(1.0, np.minimum(-e, 1000))


def rowsum(a: Array) -> Array:
    """The sum over the first axis, row after row in order: unlike ``sum``, whose order (pairwise
    or not) depends on the memory layout, hence on the number of points, the result for one
    point does not depend on the batch it is in."""
    if a[0].size == 1:  # a column: reduce would sum it pairwise; two columns sum row by row
        a = np.repeat(a, 2, axis=-1)
        column: Array = np.add.reduce(a, axis=0)[..., :1]
        return column
    result: Array = np.add.reduce(a, axis=0)
    return result


class Workspace:
    """Scratch arrays reused from one block of points to the next.

    Allocating a fresh (rows × points) temporary per block costs more than the arithmetic done in
    it: blocks of ~1 MB come straight from mmap, and every first touch of a page faults. The
    engine keeps one workspace per thread, so engines stay safe to share between threads.
    """

    def __init__(self) -> None:
        self._buffers: dict[tuple[int, str, tuple[int, ...], type], Array] = {}

    def __len__(self) -> int:
        return len(self._buffers)

    def __call__(self, owner: object, name: str, shape: tuple[int, ...],
                 dtype: type = float) -> Array:
        key = (id(owner), name, tuple(shape), dtype)
        buf = self._buffers.get(key)
        if buf is None:
            buf = self._buffers[key] = np.empty(shape, dtype=dtype)
        return buf
