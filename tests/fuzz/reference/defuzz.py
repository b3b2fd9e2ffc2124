"""Defuzzification on exact Fractions: the exact centroid of a piecewise-linear aggregate, the
sampled defuzzifiers on a given grid, and the Takagi-Sugeno weighted average / sum.

Exact centroid (``exact_area_moment``): the aggregate μ(y) = S_r I(w_r, μ_{t_r}(y)) with I min or
prod and S max or sum, every μ_t piecewise-linear. Cut [lo, hi] at every breakpoint of every term,
then, inside each cut, where a clipped line meets its level (I = min) and where any two rules'
lines cross (S = max): between consecutive cuts the aggregate is then one straight line. Its
values at the two ends of a cut come from two interior samples (one-sided limits, so vertical
sides need no care), and the trapezoid rule gives ∫μ and ∫yμ exactly on each cut.

Sampled (``sampled``): docs' and MATLAB's discrete sums on the grid x_k (both ends included):
centroid Σμx/Σμ; bisector the first x_k whose running sum reaches half the total; mom the mean of
the x_k where μ is maximal; som / lom the smallest / largest such x_k.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Callable, Sequence

from .numbers import ZERO, Margin, tame

Line = tuple[Fraction, Fraction]  # y = a + b·x


def _line_on(f: Callable[[Fraction], Fraction], lo: Fraction, hi: Fraction) -> Line:
    """The straight line f follows on the open interval (lo, hi), from two interior samples."""
    p, r = lo + (hi - lo) / 3, lo + 2 * (hi - lo) / 3
    fp, fr = f(p), f(r)
    b = (fr - fp) / (r - p)
    return fp - b * p, b


def _crossing(l1: Line, l2: Line, lo: Fraction, hi: Fraction) -> Fraction | None:
    (a1, b1), (a2, b2) = l1, l2
    if b1 == b2:
        return None
    x = (a2 - a1) / (b1 - b2)
    return x if lo < x < hi else None


def exact_area_moment(lo: Fraction, hi: Fraction, cuts: Sequence[Fraction],
                      rules: Sequence[tuple[Fraction, Callable[[Fraction], Fraction]]],
                      implication: str, aggregation: str) -> tuple[Fraction, Fraction]:
    """(∫μ, ∫yμ) over [lo, hi]; ``rules`` are (firing w, term μ), ``cuts`` the terms'
    breakpoints (any, they are clipped to the range)."""
    base = sorted({lo, hi} | {c for c in cuts if lo < c < hi})
    area = moment = ZERO
    for u0, u1 in zip(base[:-1], base[1:]):
        lines = [(w, _line_on(mu, u0, u1)) for w, mu in rules]
        pts = {u0, u1}
        if implication == "min":
            for w, (a, b) in lines:
                if b != 0:
                    x = (w - a) / b
                    if u0 < x < u1:
                        pts.add(x)
        if aggregation == "max":
            sub = sorted(pts)
            for s0, s1 in zip(sub[:-1], sub[1:]):
                pieces = [_line_on(lambda y, w=w, l=l: _implied(w, l, y, implication), s0, s1)
                          for w, l in lines]
                for i in range(len(pieces)):
                    for j in range(i + 1, len(pieces)):
                        x = _crossing(pieces[i], pieces[j], s0, s1)
                        if x is not None:
                            pts.add(x)
        sub = sorted(pts)
        for s0, s1 in zip(sub[:-1], sub[1:]):
            agg = lambda y: _aggregate([_implied(w, l, y, implication) for w, l in lines],  # noqa: E731
                                       aggregation)
            a, b = _line_on(agg, s0, s1)
            y0, y1 = a + b * s0, a + b * s1
            h = s1 - s0
            area += h * (y0 + y1) / 2
            moment += h / 6 * (y0 * (2 * s0 + s1) + y1 * (s0 + 2 * s1))
    return area, moment


def _implied(w: Fraction, line: Line, y: Fraction, implication: str) -> Fraction:
    v = line[0] + line[1] * y
    return min(w, v) if implication == "min" else w * v


def _aggregate(values: list[Fraction], aggregation: str) -> Fraction:
    if not values:
        return ZERO
    return max(values) if aggregation == "max" else sum(values, ZERO)


def sampled(name: str, xs: Sequence[Fraction], mu: Sequence[Fraction],
            margin: Margin | None = None) -> Fraction | None:
    """The sampled defuzzifier ``name``; None when the aggregate is zero everywhere."""
    if name == "bisector_closest":
        # fuzzylite's: the mean of the x_k whose running sum is closest to half the total
        total = sum(mu, ZERO)
        if total == 0:
            return None
        run, dist = ZERO, []
        for m in mu:
            run += m
            dist.append(abs(run / total - Fraction(1, 2)))
        best = min(dist)
        at = [x for d, x in zip(dist, xs) if d == best]
        return sum(at, ZERO) / len(at)
    if name in ("centroid", "bisector"):
        total = ZERO
        for m in mu:
            total = tame(total + m)
        if total == 0:
            return None
        if name == "centroid":
            num = ZERO
            for m, x in zip(mu, xs):
                num = tame(num + m * x)
            return num / total
        half = total / 2
        run = ZERO
        for k, m in enumerate(mu):
            run = tame(run + m)
            if margin is not None:
                if run == half and k < len(mu) - 1:
                    margin.tie()
                margin.see((run - half) / total)
            if run >= half:
                return xs[k]
        raise AssertionError("the running sum always reaches half the total")
    top = max(mu)
    if top == 0:
        return None
    if margin is not None:
        below = [m for m in mu if m < top]
        if below:
            margin.see((top - max(below)) / top)
    at = [x for m, x in zip(mu, xs) if m == top]
    if name == "mom":
        return sum(at, ZERO) / len(at)
    if name == "som":
        return at[0]
    if name == "lom":
        return at[-1]
    raise ValueError(f"unknown defuzzifier {name!r}")
