"""Exact decisions for the sampled defuzzifiers that compare samples: mom, som, lom (which samples
equal the maximum) and bisector (where the running sum reaches half).

The aggregate μ_k = S_r I(w_r, μ_{t_r}(x_k)) is computed in doubles, and a comparison between two
samples can be decided by rounding: ``0.97 ⊕ 1e-16`` (algebraic sum) rounds to 0.97, so a plateau
that is higher by 4e-18 ties with a lower one and mom averages both (issue 11: mom −14 against
24 in the exact value). Where the doubles leave the decision close (several samples within a few
roundings of the maximum, or a running sum within rounding of half), the samples concerned are
evaluated again in rational arithmetic from the same doubles (the firing strengths and the term
samples), and the decision is taken on the exact values. The result is then what the language's
definition gives for those degrees; it costs a Fraction evaluation only at such points.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any, Callable

import numpy as np
from numpy.typing import NDArray

Array = NDArray[Any]
F = Fraction
ZERO, ONE = F(0), F(1)
#: relative closeness (per rule, plus a margin) below which the doubles cannot decide
CLOSE = 2.0 ** -46
SUBNORMAL = 2.0 ** -1074  # the spacing of the subnormal doubles (absolute, per rounding)


def _hamacher_t(a: F, b: F) -> F:
    s = a + b
    return ZERO if s == 0 else a * b / (s - a * b)


def _hamacher_s(a: F, b: F) -> F:
    ab = a * b
    return ONE if ab == 1 else (a + b - 2 * ab) / (1 - ab)


TNORMS: dict[str, Callable[[F, F], F]] = {
    "min": min,
    "prod": lambda a, b: a * b,
    "bounded_difference": lambda a, b: max(ZERO, a + b - 1),
    "drastic_product": lambda a, b: min(a, b) if max(a, b) == 1 else ZERO,
    "einstein_product": lambda a, b: a * b / (2 - (a + b - a * b)),
    "hamacher_product": _hamacher_t,
    "nilpotent_minimum": lambda a, b: min(a, b) if a + b > 1 else ZERO,
}
AGGREGATIONS: dict[str, Callable[[F, F], F]] = {
    "max": max,
    "probor": lambda a, b: a + b - a * b,
    "bounded_sum": lambda a, b: min(ONE, a + b),
    "drastic_sum": lambda a, b: max(a, b) if min(a, b) == 0 else ONE,
    "einstein_sum": lambda a, b: (a + b) / (1 + a * b),
    "hamacher_sum": _hamacher_s,
    "nilpotent_maximum": lambda a, b: max(a, b) if a + b < 1 else ONE,
    "sum": lambda a, b: a + b,
}


def applies(defuzzifier: str, implication: str, aggregation: str) -> bool:
    """Whether the doubles can mislead the decision: min and max are exact, so with min–max
    the double aggregate is the exact one. (The bisector's running sum is not, but min–max is
    what rule bases on robots use and the generated C must agree with the engine there bit for
    bit: its half is decided on the doubles' cumulative sum, as the C's.)"""
    if defuzzifier not in ("mom", "som", "lom", "bisector"):
        return False
    if implication not in TNORMS or aggregation not in AGGREGATIONS:
        return False  # a norm this module does not know: the double decision stands
    return (implication, aggregation) != ("min", "max")


def _trapezoid(x: F, a: F, b: F, c: F, d: F) -> F:
    if b <= x <= c:
        return ONE
    if x <= a or x >= d:
        return ZERO
    return (x - a) / (b - a) if x < b else (d - x) / (d - c)


def _ramp(x: F, start: F, end: F) -> F:
    if start == end:
        return ZERO
    t = (x - start) / (end - start)
    return min(max(t, ZERO), ONE)


#: exact definitions of the piecewise-linear shapes (params as Fractions); the others keep the
#: engine's samples
LINEAR: dict[str, Callable[..., F]] = {
    "trapezoid": _trapezoid,
    "triangle": lambda x, a, b, c: _trapezoid(x, a, b, b, c),
    "ramp": _ramp,
    "rectangle": lambda x, s, e: ONE if s <= x <= e else ZERO,
}


class Exact:
    """Rational re-evaluation of one output's sampled aggregate at chosen samples."""

    def __init__(self, x: Array, samples: Array, shapes: list[tuple[str, tuple[float, ...]]],
                 rules: Array, rule_terms: Array, implication: str, aggregation: str,
                 defuzzifier: str) -> None:
        self.x = x
        self.samples = samples  # (T, R) term samples (doubles)
        self.shapes = shapes
        self._degree: dict[tuple[int, int], float] = {}
        self.rules = [int(r) for r in rules]
        self.terms = [int(t) for t in rule_terms]
        self.imp = TNORMS[implication]
        self.agg = AGGREGATIONS[aggregation]
        self.how = defuzzifier
        self.close = CLOSE * (len(self.rules) + 4)
        self.floor = SUBNORMAL * (len(self.rules) + 4)

    def _values(self, w: list[F], ks: Array) -> list[F]:
        """Exact μ at the samples ks for the rules' exact strengths w (0 where none fired)."""
        cache: dict[tuple[float, ...], F] = {}
        out = []
        live = [(wr, t) for wr, t in zip(w, self.terms) if wr > 0]
        for k in ks:
            key = tuple(self.degree(t, int(k)) for _, t in live)
            got = cache.get(key)
            if got is None:
                acc: F | None = None
                for (wr, _), m in zip(live, key):
                    v = self.imp(wr, F(m))
                    acc = v if acc is None else self.agg(acc, v)
                got = ZERO if acc is None else acc
                cache[key] = got
            out.append(got)
        return out

    def degree(self, t: int, k: int) -> float:
        """Term t's degree at sample k, the exact value rounded once to a double (the engine's
        (x − a)/(b − a) rounds b − a first and can be an ulp off, which decides a tie)."""
        got = self._degree.get((t, k))
        if got is None:
            shape, params = self.shapes[t]
            fn = LINEAR.get(shape)
            got = (float(self.samples[t, k]) if fn is None
                   else float(fn(F(float(self.x[k])), *(F(p) for p in params))))
            self._degree[(t, k)] = got
        return got

    def refine(self, firing: Array, mu: Array, value: Array, ok: Array) -> None:
        """Overwrite value[j] where the double decision on mu[:, j] was close; firing holds
        the rules' strengths of the same points (n_rules, N), mu the aggregate (R, N)."""
        if not ok.any():
            return
        if self.how == "bisector":
            self._bisector(firing, mu, value, ok)
            return
        top = np.max(mu, axis=0)
        # relative slack for the roundings, and absolute slack for subnormals (which have none)
        near = mu >= (top * (1.0 - self.close) - self.floor)[None, :]
        for j in np.flatnonzero(ok & (np.count_nonzero(near, axis=0) >= 2)):
            ks = np.flatnonzero(near[:, j])
            w = [F(float(firing[r, j])) for r in self.rules]
            vals = self._values(w, ks)
            best = max(vals)
            at = ks[[v == best for v in vals]]
            if self.how == "mom":
                value[j] = float(np.sum(self.x[at])) / len(at)
            elif self.how == "som":
                value[j] = self.x[at[0]]
            else:
                value[j] = self.x[at[-1]]

    def _bisector(self, firing: Array, mu: Array, value: Array, ok: Array) -> None:
        cs = np.cumsum(mu, axis=0)
        total = cs[-1]
        slack = total * (self.close * mu.shape[0]) + self.floor * mu.shape[0]
        gap = np.abs(cs - 0.5 * total)
        for j in np.flatnonzero(ok & np.any(gap <= slack[None, :], axis=0)):
            w = [F(float(firing[r, j])) for r in self.rules]
            vals = self._values(w, np.arange(mu.shape[0]))
            whole = sum(vals, ZERO)
            run = ZERO
            for k, v in enumerate(vals):
                run += v
                if 2 * run >= whole:
                    value[j] = self.x[k]
                    break
