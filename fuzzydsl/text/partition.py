"""``partition(shape)``: N evenly spaced terms over a variable's range (a Ruspini partition)."""

from __future__ import annotations

import math
from typing import Any

from ..model import Span, Term

PARTITION_SHAPES = ("triangle", "trapezoid", "gaussian", "cosine")


class PendingTerm:
    """A term of a partition, made concrete once the variable's range is known."""

    def __init__(self, name: str, shape: str, shoulders: bool, span: Span, name_span: Span,
                 index: int, count: int) -> None:
        self.name, self.shape, self.shoulders = name, shape, shoulders
        self.span, self.name_span, self.index, self.count = span, name_span, index, count

    def make(self, lo: float, hi: float) -> Term:
        return Term(name=self.name, span=self.span, name_span=self.name_span,
                    partition=self.shape if self.shoulders else f"{self.shape}, shoulders=false",
                    **partition_term(self.shape, self.index, self.count, lo, hi, self.shoulders))


def partition_term(shape: str, i: int, n: int, lo: float, hi: float,
                   shoulders: bool = True) -> dict[str, Any]:
    """Term i of n evenly spaced terms on [lo, hi].

    Neighbours cross at μ = 0.5 and, for triangle/trapezoid/cosine, sum to 1 everywhere (a Ruspini
    partition). With shoulders the end terms stay at 1 out to the range ends.
    """
    step = (hi - lo) / (n - 1)

    def center(k: int) -> float:
        # lo + (hi - lo)·k/(n − 1), and exactly hi for the last (the product need not round to
        # it): every neighbour then shares its breakpoints exactly, so their degrees sum to 1
        return hi if k == n - 1 else lo + (hi - lo) * k / (n - 1)

    c = center(i)
    first, last = i == 0, i == n - 1
    if shape == "triangle":
        if shoulders and first:
            return {"shape": "trapezoid", "params": (lo, lo, lo, center(1))}
        if shoulders and last:
            return {"shape": "trapezoid", "params": (center(n - 2), hi, hi, hi)}
        return {"shape": "triangle", "params": (center(i - 1), c, center(i + 1))}
    if shape == "trapezoid":
        w = step / 4.0  # plateau half-width: a quarter of the spacing
        a, b, cc, d = c - step + w, c - w, c + w, c + step - w
        if shoulders and first:
            a, b = lo, lo
        if shoulders and last:
            cc, d = hi, hi
        return {"shape": "trapezoid", "params": (a, b, cc, d)}
    if shape == "cosine":
        return {"shape": "cosine", "params": (c, 2.0 * step)}
    # gaussian: σ such that neighbours cross at 0.5
    return {"shape": "gaussian", "params": (c, step / (2.0 * math.sqrt(2.0 * math.log(2.0))))}
