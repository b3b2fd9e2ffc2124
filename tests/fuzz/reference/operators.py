"""T-norms, s-norms, the unbounded ``sum``, hedges and ``not``, on exact Fractions.

Definitions as docs/language.md names them (fuzzylite's formulas). The conventions at their
singular points, which the docs do not spell out, are fuzzylite's: Hamacher product 0 when
a + b = 0; Hamacher sum 1 when a·b = 1; the drastic norms test max = 1 / min = 0 exactly; the
nilpotent norms compare a + b with 1 exactly (strictly: min when a + b > 1, max when a + b < 1).
In exact arithmetic every norm maps [0, 1]² into [0, 1].
"""

from __future__ import annotations

from fractions import Fraction
from typing import Callable

from .numbers import HALF, ONE, ZERO, Margin, sqrt

Norm = Callable[[Fraction, Fraction, "Margin | None"], Fraction]


def _see(m: Margin | None, d: Fraction) -> None:
    if m is not None:
        m.see(d, norm=True)


def _threshold(m: Margin | None, a: Fraction, b: Fraction) -> None:
    """The nilpotent norms' a + b against 1: an exact tie, or how near one."""
    if m is None:
        return
    if a + b == 1 and a not in (0, 1):
        m.tie(norm=True)
    else:
        m.see(a + b - 1, norm=True)


def t_min(a: Fraction, b: Fraction, m: Margin | None = None) -> Fraction:
    return min(a, b)


def t_prod(a: Fraction, b: Fraction, m: Margin | None = None) -> Fraction:
    return a * b


def t_bounded_difference(a: Fraction, b: Fraction, m: Margin | None = None) -> Fraction:
    return max(ZERO, a + b - 1)


def t_drastic_product(a: Fraction, b: Fraction, m: Margin | None = None) -> Fraction:
    _see(m, max(a, b) - 1)
    return min(a, b) if max(a, b) == 1 else ZERO


def t_einstein_product(a: Fraction, b: Fraction, m: Margin | None = None) -> Fraction:
    return a * b / (2 - (a + b - a * b))


def t_hamacher_product(a: Fraction, b: Fraction, m: Margin | None = None) -> Fraction:
    if a + b == 0:
        return ZERO
    return a * b / (a + b - a * b)


def t_nilpotent_minimum(a: Fraction, b: Fraction, m: Margin | None = None) -> Fraction:
    _threshold(m, a, b)
    return min(a, b) if a + b > 1 else ZERO


def s_max(a: Fraction, b: Fraction, m: Margin | None = None) -> Fraction:
    return max(a, b)


def s_probor(a: Fraction, b: Fraction, m: Margin | None = None) -> Fraction:
    return a + b - a * b


def s_bounded_sum(a: Fraction, b: Fraction, m: Margin | None = None) -> Fraction:
    return min(ONE, a + b)


def s_drastic_sum(a: Fraction, b: Fraction, m: Margin | None = None) -> Fraction:
    _see(m, min(a, b))
    return max(a, b) if min(a, b) == 0 else ONE


def s_einstein_sum(a: Fraction, b: Fraction, m: Margin | None = None) -> Fraction:
    return (a + b) / (1 + a * b)


def s_hamacher_sum(a: Fraction, b: Fraction, m: Margin | None = None) -> Fraction:
    if a * b == 1:
        return ONE
    return (a + b - 2 * a * b) / (1 - a * b)


def s_nilpotent_maximum(a: Fraction, b: Fraction, m: Margin | None = None) -> Fraction:
    _threshold(m, a, b)
    return max(a, b) if a + b < 1 else ONE


def s_sum(a: Fraction, b: Fraction, m: Margin | None = None) -> Fraction:
    return a + b


def s_normalized_sum(a: Fraction, b: Fraction, m: Margin | None = None) -> Fraction:
    """(a + b) / max(1, a + b) (fuzzylite's NormalizedSum)."""
    total = a + b
    _threshold(m, a, b)
    return total / max(ONE, total)


TNORMS: dict[str, Norm] = {
    "min": t_min, "prod": t_prod, "bounded_difference": t_bounded_difference,
    "drastic_product": t_drastic_product, "einstein_product": t_einstein_product,
    "hamacher_product": t_hamacher_product, "nilpotent_minimum": t_nilpotent_minimum,
}
SNORMS: dict[str, Norm] = {
    "max": s_max, "probor": s_probor, "bounded_sum": s_bounded_sum, "drastic_sum": s_drastic_sum,
    "einstein_sum": s_einstein_sum, "hamacher_sum": s_hamacher_sum,
    "nilpotent_maximum": s_nilpotent_maximum, "normalized_sum": s_normalized_sum,
}
AGGREGATIONS: dict[str, Norm] = {**SNORMS, "sum": s_sum}


def hedge(name: str, x: Fraction, m: Margin | None = None) -> Fraction:
    """very x², somewhat √x, extremely / seldom (fuzzylite's piecewise forms), any 1."""
    if name == "very":
        return x * x
    if name == "somewhat":
        return sqrt(x)
    if name == "extremely":
        return 2 * x * x if x <= HALF else 1 - 2 * (1 - x) * (1 - x)
    if name == "seldom":
        return sqrt(x / 2) if x <= HALF else 1 - sqrt((1 - x) / 2)
    if name == "any":
        return ONE
    if name == "not":  # on a consequent: the complement of the rule's degree
        return ONE - x
    raise ValueError(f"unknown hedge {name!r}")


def complement(x: Fraction) -> Fraction:
    return ONE - x
