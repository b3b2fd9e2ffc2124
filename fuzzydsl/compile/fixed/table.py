"""The lookup-table fixed-point mode: a ``LookupTable`` (``fuzzydsl.compile.lut``) as codes.

Run time (``templates/fixed_lut.c.j2``): per input, a binary search over the node positions and
the cell fraction as ``(distance · 2^48 / width) >> 32`` (Q16, a precomputed reciprocal); then
per output the 2^n corner codes reduced by one integer lerp per input.

Proven part of the error, in output codes, against the float table interpolated at the same
input value (``LookupTable.evaluate``): 1/2 (node values rounded to codes) plus, per input,
1 (the floor of its lerp) + D_i · e_t / 65536, where D_i is the largest difference of two
neighbouring node codes along that input and e_t the error of the cell fraction in Q16 steps:
1 (its floor) + 1 (kept below 65536) + 1/8 (the reciprocal's rounding) + 65536 / w_min (the nodes
rounded to half a position each, w_min the narrowest cell in positions). The table's own
recorded error against the engine (an estimate, or no bound where an output can jump: see
``fuzzydsl.compile.lut``) comes on top.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..lut import LookupTable
from . import formats as F


def table_context(table: LookupTable) -> tuple[dict[str, Any], list[float]]:
    """The template's data and each output's proven fixed-point error (codes)."""
    ax_p: list[int] = []
    ax_r: list[int] = []
    first = [0]
    narrowest = []
    assert table.axes is not None
    for a, lo, hi in zip(table.axes, table.low, table.high):
        ps = [F.position(float(x), float(lo), float(hi)) for x in a]
        ax_p.extend(ps)
        widths = [q - p for p, q in zip(ps, ps[1:])]
        ax_r.extend([((1 << 48) + w // 2) // w if w > 0 else 0 for w in widths] + [0])
        narrowest.append(min(widths))
        first.append(len(ax_p))
    size = table.size
    strides = [int(np.prod(size[i + 1:])) for i in range(len(size))]
    span = (table.out_high - table.out_low)
    codes = np.rint((table.values - table.out_low) / span * F.CODE_MAX)
    codes = np.clip(codes, 0, F.CODE_MAX).astype(np.int64)
    bounds = []
    for j in range(table.n_outputs):
        c = codes[..., j]
        e = 0.5
        for i in range(len(size)):
            d = float(np.max(np.abs(np.diff(c, axis=i)))) if size[i] > 1 else 0.0
            e_t = 2.125 + F.MU_ONE / max(narrowest[i], 1)
            e += 1.0 + d * e_t / F.MU_ONE
        bounds.append(e)
    ctx = {"ax_p": ax_p, "ax_r": ax_r, "ax_first": first, "strides": strides,
           "table": [int(v) for v in codes.ravel()]}
    return ctx, bounds
