"""What the centroid's tables (``exact``) and the Sugeno tables (``sugeno``) share: the bound
record of an output and the input terms' polylines."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...membership import SHAPES


@dataclass(frozen=True)
class OutputBound:
    """|code_fixed − code_engine| ≤ constant + per_area / area (output codes)."""

    name: str
    constant: float
    per_area: float
    e_h: float
    e_a: float

    def codes(self, area: float) -> float:
        return float("inf") if area <= 0 else self.constant + self.per_area / area


def input_polyline(shape: str, params: tuple[float, ...], low: float,
                    high: float) -> tuple[np.ndarray, np.ndarray]:
    poly = SHAPES[shape].polyline
    assert poly is not None  # refuse.exact_refusal let only piecewise-linear shapes through
    xs, ys = (np.asarray(a, dtype=float) for a in poly(params, low, high))
    # a vertical edge at the universe's end: only the inner value is ever reached
    if len(xs) > 1 and xs[0] == xs[1]:
        xs, ys = xs[1:], ys[1:]
    if len(xs) > 1 and xs[-1] == xs[-2]:
        xs, ys = xs[:-1], ys[:-1]
    return xs, ys
