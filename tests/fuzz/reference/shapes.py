"""Membership functions, written from docs/language.md's table (fuzzylite's / MATLAB's formulas),
each on exact ``Fraction`` arguments.

Conventions the table leaves open, decided here the way the language's own engine and fuzzylite
do (and listed in the fuzzer's report):
- a vertical side (triangle a = b or b = c, trapezoid a = b or c = d) takes the value of the
  plateau: μ(b) = 1 always;
- rectangle is closed: 1 on [start, end];
- ``points`` with repeated x (a vertical segment): μ there is the last y listed at that x (the
  value after the jump, read left to right); beyond the first / last x, the first / last y;
- ``gaussian2``: left gaussian only for x < mean1, right gaussian only for x > mean2, product of
  the two factors (so when mean1 > mean2 both apply between them);
- ``cosine`` is 0 outside [center − width/2, center + width/2] (closed);
- ``singleton`` is 1 only at exactly ``value``.
- ``arc``, ``binary``, ``concave``, ``semi_ellipse``: fuzzylite 8's formulas as its Arc, Binary,
  Concave and SemiEllipse write them (r² − (x − c)² under the root, not the engine's factored
  forms), with height 1: arc is 0 before ``start``, 1 beyond ``end`` (either direction); binary
  is closed at ``start``; concave is 1 at and beyond ``end``; semi_ellipse is closed.

``breakpoints`` lists, for piecewise-linear shapes, the x where the slope may change: between
consecutive breakpoints each of these shapes is one straight line.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Callable, Sequence

from .numbers import HALF, ONE, ZERO, cos_2pi, exp, power, sqrt

Params = Sequence[Fraction]


def triangle(x: Fraction, p: Params) -> Fraction:
    a, b, c = p
    if x == b:
        return ONE
    if a < x < b:
        return (x - a) / (b - a)
    if b < x < c:
        return (c - x) / (c - b)
    return ZERO


def trapezoid(x: Fraction, p: Params) -> Fraction:
    a, b, c, d = p
    if b <= x <= c:
        return ONE
    if a < x < b:
        return (x - a) / (b - a)
    if c < x < d:
        return (d - x) / (d - c)
    return ZERO


def rectangle(x: Fraction, p: Params) -> Fraction:
    s, e = p
    return ONE if s <= x <= e else ZERO


def ramp(x: Fraction, p: Params) -> Fraction:
    s, e = p
    t = (x - s) / (e - s)
    return min(max(t, ZERO), ONE)


def points(x: Fraction, p: Params) -> Fraction:
    xs, ys = list(p[0::2]), list(p[1::2])
    at = [i for i, xv in enumerate(xs) if xv == x]
    if at:
        return ys[at[-1]]
    if x < xs[0]:
        return ys[0]
    if x > xs[-1]:
        return ys[-1]
    for i in range(len(xs) - 1):
        if xs[i] < x < xs[i + 1]:
            return ys[i] + (ys[i + 1] - ys[i]) * (x - xs[i]) / (xs[i + 1] - xs[i])
    raise AssertionError("unreachable")


def _gauss(x: Fraction, mean: Fraction, sigma: Fraction) -> Fraction:
    return exp(-((x - mean) ** 2) / (2 * sigma * sigma))


def gaussian(x: Fraction, p: Params) -> Fraction:
    return _gauss(x, p[0], p[1])


def gaussian2(x: Fraction, p: Params) -> Fraction:
    m1, s1, m2, s2 = p
    left = _gauss(x, m1, s1) if x < m1 else ONE
    right = _gauss(x, m2, s2) if x > m2 else ONE
    return left * right


def bell(x: Fraction, p: Params) -> Fraction:
    c, w, s = p
    return ONE / (ONE + power(abs((x - c) / w), 2 * s))


def _sig(x: Fraction, inflection: Fraction, slope: Fraction) -> Fraction:
    """1 / (1 + e^(−t)), t = slope·(x − inflection); written with e^(−|t|) only (no overflow)."""
    t = slope * (x - inflection)
    if t >= 0:
        return ONE / (ONE + exp(-t))
    e = exp(t)
    return e / (ONE + e)


def sigmoid(x: Fraction, p: Params) -> Fraction:
    return _sig(x, p[0], p[1])


def sigmoid_difference(x: Fraction, p: Params) -> Fraction:
    left, rising, falling, right = p
    return abs(_sig(x, left, rising) - _sig(x, right, falling))


def sigmoid_product(x: Fraction, p: Params) -> Fraction:
    left, rising, falling, right = p
    return _sig(x, left, rising) * _sig(x, right, falling)


def _smf(x: Fraction, a: Fraction, b: Fraction) -> Fraction:
    """MATLAB smf: 0 up to a, 2((x−a)/(b−a))² to the middle, 1 − 2((x−b)/(b−a))² to b, then 1."""
    mid = (a + b) / 2
    if x <= a:
        return ZERO
    if x <= mid:
        return 2 * ((x - a) / (b - a)) ** 2
    if x <= b:
        return ONE - 2 * ((x - b) / (b - a)) ** 2
    return ONE


def _zmf(x: Fraction, a: Fraction, b: Fraction) -> Fraction:
    """MATLAB zmf, written out (not as 1 − smf, which loses the tail in floating point)."""
    mid = (a + b) / 2
    if x <= a:
        return ONE
    if x <= mid:
        return ONE - 2 * ((x - a) / (b - a)) ** 2
    if x <= b:
        return 2 * ((x - b) / (b - a)) ** 2
    return ZERO


def s_shape(x: Fraction, p: Params) -> Fraction:
    return _smf(x, p[0], p[1])


def z_shape(x: Fraction, p: Params) -> Fraction:
    return _zmf(x, p[0], p[1])


def pi_shape(x: Fraction, p: Params) -> Fraction:
    return _smf(x, p[0], p[1]) * _zmf(x, p[2], p[3])


def cosine(x: Fraction, p: Params) -> Fraction:
    c, w = p
    if abs(x - c) > w / 2:
        return ZERO
    return HALF * (ONE + cos_2pi((x - c) / w))


def spike(x: Fraction, p: Params) -> Fraction:
    c, w = p
    return exp(-abs(10 * (x - c) / w))


def singleton(x: Fraction, p: Params) -> Fraction:
    return ONE if x == p[0] else ZERO


def arc(x: Fraction, p: Params) -> Fraction:
    s, e = p
    r = e - s
    c = s + r
    if (s < e and s <= x <= c) or (s > e and c <= x <= s):
        return sqrt(r * r - (x - c) ** 2) / abs(r)
    return ONE if (s > e and x < e) or (s < e and x > e) else ZERO


def binary(x: Fraction, p: Params) -> Fraction:
    s, d = p
    return ONE if (d > s and x >= s) or (d < s and x <= s) else ZERO


def concave(x: Fraction, p: Params) -> Fraction:
    i, e = p
    if i <= e and x < e:
        return (e - i) / (2 * e - i - x)
    if i >= e and x > e:
        return (i - e) / (i - 2 * e + x)
    return ONE


def semi_ellipse(x: Fraction, p: Params) -> Fraction:
    s, e = min(p), max(p)
    r = (e - s) / 2
    c = s + r
    if s <= x <= e:
        return sqrt(r * r - (x - c) ** 2) / r
    return ZERO


Shape = Callable[[Fraction, Params], Fraction]

SHAPES: dict[str, Shape] = {
    "triangle": triangle, "trapezoid": trapezoid, "rectangle": rectangle, "ramp": ramp,
    "points": points, "gaussian": gaussian, "gaussian2": gaussian2, "bell": bell,
    "sigmoid": sigmoid, "sigmoid_difference": sigmoid_difference,
    "sigmoid_product": sigmoid_product, "s_shape": s_shape, "z_shape": z_shape,
    "pi_shape": pi_shape, "cosine": cosine, "spike": spike, "singleton": singleton,
    "arc": arc, "binary": binary, "concave": concave, "semi_ellipse": semi_ellipse,
}

PIECEWISE_LINEAR = ("triangle", "trapezoid", "rectangle", "ramp", "points", "binary")


def breakpoints(shape: str, p: Params) -> list[Fraction]:
    """Where a piecewise-linear shape may bend or jump."""
    if shape == "points":
        return list(p[0::2])
    if shape == "binary":
        return [p[0]]
    if shape in PIECEWISE_LINEAR:
        return list(p)
    raise ValueError(f"{shape} is not piecewise-linear")


def mu(shape: str, p: Params, x: Fraction) -> Fraction:
    return SHAPES[shape](x, p)
