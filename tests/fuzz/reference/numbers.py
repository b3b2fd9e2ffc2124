"""Exact numbers for the reference: every value is a ``Fraction``.

Doubles (parameters, inputs, the sample grid) convert exactly. Transcendental functions (exp, cos,
a square root that is not rational, a power with a non-integer exponent) are computed by mpmath at
``BITS`` bits and the result, itself a binary fraction, is kept exactly: one rounding of ~1e-90
relative per transcendental call, far below any tolerance of the checks, and the same input always
gives the same output (so ties stay ties).

``Margin`` records how close the evaluation came to a decision the definitions make by comparison
(a branch of a norm, a hedge or a shape, the maximum of the samples, the bisector's half): a
difference between the engine and the reference at a point whose margin is tiny is a tie decided
by rounding, not a wrong formula, and the report says so (the check still fails).
"""

from __future__ import annotations

import math
from fractions import Fraction

import mpmath

BITS = 300
_CTX = mpmath.MPContext()
_CTX.prec = BITS

ZERO = Fraction(0)
ONE = Fraction(1)
HALF = Fraction(1, 2)


def q(x: float | int | Fraction) -> Fraction:
    """The exact value of a double (or int, or Fraction)."""
    if isinstance(x, Fraction):
        return x
    if isinstance(x, int):
        return Fraction(x)
    if not math.isfinite(x):
        raise ValueError(f"not finite: {x!r}")
    return Fraction(x)


def _mp(x: Fraction) -> object:
    return _CTX.mpf(x.numerator) / x.denominator


def _back(v: object) -> Fraction:
    """The exact value of an mpf: (-1)^sign · man · 2^exp (``man_exp`` drops the sign)."""
    sign, man, exp, _ = _CTX.mpf(v)._mpf_  # type: ignore[attr-defined]
    man, exp = (-1) ** sign * int(man), int(exp)
    return Fraction(man * 2 ** exp) if exp >= 0 else Fraction(man, 2 ** -exp)


UNDERFLOW = Fraction(-745)  # e^x is below the smallest subnormal double: 0 in any double engine


def exp(x: Fraction) -> Fraction:
    """e^x, flushed to 0 where no double can hold it (a documented choice: mathematically a
    gaussian tail never reaches 0, but neither the engine nor C can represent 1e-400)."""
    if x == 0:
        return ONE
    if x < UNDERFLOW:
        return ZERO
    if x > 745:
        raise OverflowError("exp overflow: use the form with a negative exponent")
    return _back(_CTX.exp(_mp(x)))


def sqrt(x: Fraction) -> Fraction:
    if x < 0:
        raise ValueError("sqrt of a negative number")
    n, d = math.isqrt(x.numerator), math.isqrt(x.denominator)
    if n * n == x.numerator and d * d == x.denominator:
        return Fraction(n, d)
    return _back(_CTX.sqrt(_mp(x)))


def cos_2pi(x: Fraction) -> Fraction:
    """cos(2πx), exact at the multiples of 1/4 (where it is 0 or ±1)."""
    r = x - math.floor(x)
    exact = {Fraction(0): ONE, Fraction(1, 4): ZERO, Fraction(1, 2): -ONE, Fraction(3, 4): ZERO}
    if r in exact:
        return exact[r]
    return _back(_CTX.cos(2 * _CTX.pi * _mp(r)))


def power(x: Fraction, e: Fraction) -> Fraction:
    """x ** e for x >= 0."""
    if x == 0:
        return ZERO if e > 0 else ONE
    if e.denominator == 1:
        return x ** int(e)
    if e.denominator == 2:
        return sqrt(x ** e.numerator) if e > 0 else ONE / sqrt(x ** -e.numerator)
    return _back(_CTX.power(_mp(x), _mp(e)))


TAME_BITS = 640  # a value whose denominator is this much longer than its magnitude needs ...
KEEP_BITS = 512  # ... is rounded to this many significant bits (relative 1e-154)


def tame(x: Fraction) -> Fraction:
    """Bound the size of a value: chains of rational norms (Einstein, Hamacher) and sums of
    samples with unrelated denominators otherwise grow without bound. The rounding, relative
    2^-512, is invisible to every check, keeps tiny values such as 1e-300 · μ nonzero, and equal
    inputs still give equal outputs.

    The bound is on precision, not size: 1e-300 alone has a 1,000-bit denominator, and a bound
    on the denominator rounded every running sum of such samples, so that 49 equal samples no
    longer summed to exactly half of 98 (engine-153: a bisector tie the reference itself broke
    at 2^-511). A value is rounded only where its denominator is ``TAME_BITS`` longer than its
    magnitude needs; sums of equal rounded values then stay exact."""
    if x == 0:
        return x
    den_bits = x.denominator.bit_length()
    magnitude = den_bits - abs(x.numerator).bit_length()  # about −log2 |x|
    if den_bits <= TAME_BITS + max(0, magnitude):
        return x
    shift = max(0, magnitude + KEEP_BITS)
    return Fraction(round(x * (1 << shift)), 1 << shift)


class Margin:
    """How close an evaluation came to the decisions that rounding can flip.

    Only comparisons of computed degrees count (a drastic norm's max = 1, a nilpotent norm's
    a + b = 1, the samples' maximum, the bisector's half); comparisons of an input with a
    parameter are exact in doubles too and are not recorded. ``near`` is the smallest nonzero
    relative difference seen; ``ties`` counts comparisons that were exactly equal in exact
    arithmetic where rounding could tip them (a + b = 1 with neither 0 nor 1; a running sum equal
    to half the total).
    """

    def __init__(self) -> None:
        self.near: float | None = None
        self.ties = 0
        self.near_norm: float | None = None  # the same, for the norms alone (firing strengths)
        self.ties_norm = 0

    def see(self, diff: Fraction, norm: bool = False) -> None:
        if diff == 0:
            return
        d = abs(float(diff))  # diagnostic only: a float is plenty
        if self.near is None or d < self.near:
            self.near = d
        if norm and (self.near_norm is None or d < self.near_norm):
            self.near_norm = d

    def tie(self, norm: bool = False) -> None:
        self.ties += 1
        self.ties_norm += norm
