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
#: every double is an integer multiple of 2^-1074, so sums of doubles are exact in integers
FIXED_ONE = 1 << 1074
#: the aggregations whose exact value of doubles is a (bounded) sum of doubles
FIXED_SUMS = ("sum", "bounded_sum")
#: (point index, rules) → those rules' strengths there in rationals, or None
#: (``engine.exact_firing``)
Strengths = Callable[[int, list[int]], "list[F] | None"]


def _per_column(keys: Array, value: Callable[[Array], Any]) -> list[Any]:
    """value(column) for every column of keys (L, K), computed once per distinct column."""
    done: dict[bytes, Any] = {}
    out: list[Any] = []
    for col in np.ascontiguousarray(keys.T):
        key = col.tobytes()
        got = done.get(key)
        if got is None:
            got = done[key] = value(col)
        out.append(got)
    return out


def _above_one(total: Array, terms: int) -> Array:
    """Where a double sum of ``terms`` values in [0, 1] is provably ≥ 1 in exact arithmetic:
    the double sum is within ``terms`` ulps of the exact one, so this far above 1 the bounded
    sum is exactly 1."""
    return np.asarray(total * (1.0 - (terms + 1) * 2.0 ** -52) >= 1.0)


def _fixed(v: float) -> int:
    """v as an integer count of 2^-1074 (exact: a double's denominator is a power of two)."""
    n, d = v.as_integer_ratio()
    return n * (FIXED_ONE // d)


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
    """Rational re-evaluation of one output's sampled aggregate at chosen samples.

    The cost is bounded by what distinct values there are to decide, not by the samples: the
    exact μ of a sample depends only on the multiset of its implied values I(w_r, μ_t(x)), since
    every aggregation is a t-conorm (commutative, associative, S(a, 0) = a). So the samples of a
    point are grouped by that key and each distinct key is evaluated once, and a point whose
    samples near the maximum all share one key ties exactly, as its doubles say. With ``min``
    implication the implied value min(w, μ) is itself a double (min is exact), so the samples
    of a clipped plateau share one key. I(w, 0) = 0, I(w, 1) = w and I(1, μ) = μ hold for every
    t-norm and 1 absorbs every aggregation but ``sum``, which spares most rational arithmetic."""

    def __init__(self, x: Array, samples: Array, shapes: list[tuple[str, tuple[float, ...]]],
                 rules: Array, rule_terms: Array, implication: str, aggregation: str,
                 defuzzifier: str) -> None:
        self.x = x
        self.samples = samples  # (T, R) term samples (doubles)
        self.shapes = shapes
        # exact degrees rounded once to doubles, filled on demand (NaN: not computed yet)
        self.exact_degrees = np.full(samples.shape, np.nan)
        self.rules = np.asarray(rules, dtype=np.intp)
        self.terms = np.asarray(rule_terms, dtype=np.intp)
        self.implication = implication
        self.imp = TNORMS[implication]
        self.agg = AGGREGATIONS[aggregation]
        self.how = defuzzifier
        self.close = CLOSE * (len(self.rules) + 4)
        self.floor = SUBNORMAL * (len(self.rules) + 4)
        self._pairs = implication != "min"  # a key holds the degrees, not implied values
        self._absorbs = aggregation != "sum"  # S(1, a) = 1
        # min implication and a (bounded) sum: integers at 2^-1074 instead of Fractions
        self._fixed = not self._pairs and aggregation in FIXED_SUMS
        self._bounded = self._fixed and aggregation == "bounded_sum"  # of min(w, μ) values

    def degrees(self, terms: Array, ks: Array) -> Array:
        """(len(terms), len(ks)): the terms' degrees at the samples ks, each the exact value
        rounded once to a double (the engine's (x − a)/(b − a) rounds b − a first and can be
        an ulp off, which decides a tie)."""
        block: Array = self.exact_degrees[np.ix_(terms, ks)]
        for i, k in zip(*np.nonzero(np.isnan(block))):
            t, kk = int(terms[i]), int(ks[k])
            shape, params = self.shapes[t]
            fn = LINEAR.get(shape)
            got = (float(self.samples[t, kk]) if fn is None
                   else float(fn(F(float(self.x[kk])), *(F(p) for p in params))))
            self.exact_degrees[t, kk] = block[i, k] = got
        return block

    def _values(self, w: Array, ks: Array, skip_ties: bool = True,
                strengths: list[F] | None = None) -> list[Any] | None:
        """Exact μ at the samples ks for the rules' strengths w (doubles, 0 where none fired);
        with ``skip_ties``, None when every sample has the same key, so that they tie exactly
        and the doubles' decision (which then sees equal doubles too) stands. ``strengths``: the
        same rules' strengths in rationals (``engine.exact_firing``); where one differs from
        its double, the samples are evaluated from them instead."""
        if strengths is not None and any(F(d) != e for d, e in zip(w.tolist(), strengths)):
            return self._from_strengths(strengths, ks)
        live = np.flatnonzero(w > 0)
        if not len(live):
            return None if skip_ties else [0] * len(ks)
        wl = w[live]
        m = self.degrees(self.terms[live], ks)  # (L, K)
        if self._pairs:
            keys = m  # the strengths are the same for every sample of the point
        else:
            keys = np.sort(np.minimum(wl[:, None], m), axis=0)  # the multiset of min(w, μ)
            if self._bounded:
                # one key for all the samples whose bounded sum is exactly 1
                keys[:, _above_one(keys.sum(axis=0), len(live))] = 1.0
        if skip_ties and (keys == keys[:, :1]).all():
            return None
        # Fractions, or integers at 2^-1074 (FIXED_SUMS)
        return _per_column(keys, lambda col: self._exact(wl, col))

    def _from_strengths(self, exact: list[F], ks: Array) -> list[F]:
        """Exact μ at the samples ks from exact strengths: S_r I(w_r, μ_{t_r}(x_k)) folded in
        rationals, with the term degrees of ``degrees`` (each distinct column of them once)."""
        live = [(e, int(t)) for e, t in zip(exact, self.terms.tolist()) if e > 0]
        if not live:
            return [ZERO] * len(ks)
        m = self.degrees(np.array([t for _, t in live], dtype=np.intp), ks)  # (L, K)
        return _per_column(m, lambda col: self._from_column(live, col))

    def _from_column(self, live: list[tuple[F, int]], col: Array) -> F:
        acc = ZERO
        for (e, _), mr in zip(live, col.tolist()):
            if mr == 0.0:
                continue  # I(w, 0) = 0 and S(a, 0) = a
            v = self.imp(e, F(mr))
            acc = v if acc == 0 else self.agg(acc, v)
        return acc

    def _exact(self, wl: Array, col: Array) -> F | int:
        """The exact aggregate of one key: the implied values of the live rules folded by the
        aggregation (in any order: it is a t-conorm), stopping at 1, which absorbs."""
        if self._fixed:
            total = sum(_fixed(v) for v in col.tolist() if v != 0.0)
            return min(total, FIXED_ONE) if self._bounded else total
        acc = ZERO
        for wr, mr in zip(wl.tolist(), col.tolist()):
            if self._pairs:
                if mr == 0.0:
                    continue  # I(w, 0) = 0 for every t-norm, and S(a, 0) = a
                v = F(wr) if mr == 1.0 else F(mr) if wr == 1.0 else self.imp(F(wr), F(mr))
            elif mr == 0.0:
                continue
            else:
                v = F(mr)  # min(w, μ), already the exact implied value
            acc = v if acc == 0 else self.agg(acc, v)
            if self._absorbs and acc == 1:
                break
        return acc

    def _settled(self, firing: Array, near: Array) -> Array:
        """(N,): the points whose samples near the maximum provably tie, decided for the whole
        block in numpy: every live rule's key entry is the same at all of them (so the keys
        are), or, for a bounded sum, every one of them is a sum far enough above 1."""
        rows = np.flatnonzero(near.any(axis=1))
        inside = near[rows]  # (K, N)
        degrees = self.degrees(np.arange(len(self.shapes)), rows)  # (T, K)
        same = np.ones(near.shape[1], dtype=bool)
        total = np.zeros(inside.shape) if self._bounded else None
        for r, t in zip(self.rules.tolist(), self.terms.tolist()):
            w = firing[r]
            v = (np.broadcast_to(degrees[t][:, None], inside.shape) if self._pairs
                 else np.minimum(w[None, :], degrees[t][:, None]))
            high = np.where(inside, v, -np.inf).max(axis=0)
            low = np.where(inside, v, np.inf).min(axis=0)
            same &= (high == low) | (w <= 0)
            if total is not None:
                total += v
        if total is not None:
            same |= np.all(_above_one(total, len(self.rules)) | ~inside, axis=0)
        return same

    def refine(self, firing: Array, mu: Array, value: Array, ok: Array,
               strengths: Strengths | None = None) -> None:
        """Overwrite value[j] where the double decision on mu[:, j] was close; firing holds
        the rules' strengths of the same points (n_rules, N), mu the aggregate (R, N);
        ``strengths(j)``: point j's strengths of all rules in rationals, or None."""
        if not ok.any():
            return
        if self.how == "bisector":
            self._bisector(firing, mu, value, ok, strengths)
            return
        top = np.max(mu, axis=0)
        # relative slack for the roundings, and absolute slack for subnormals (which have none)
        near = mu >= (top * (1.0 - self.close) - self.floor)[None, :]
        todo = np.flatnonzero(ok & (np.count_nonzero(near, axis=0) >= 2))
        if len(todo):
            todo = todo[~self._settled(firing[:, todo], near[:, todo])]
        for j in todo:
            ks = np.flatnonzero(near[:, j])
            vals = self._values(firing[self.rules, j], ks, strengths=self._own(strengths, int(j)))
            if vals is None:
                continue
            best = max(vals)
            at = ks[[v == best for v in vals]]
            if self.how == "mom":
                value[j] = float(np.sum(self.x[at])) / len(at)
            elif self.how == "som":
                value[j] = self.x[at[0]]
            else:
                value[j] = self.x[at[-1]]

    def _own(self, strengths: Strengths | None, j: int) -> list[F] | None:
        """This output's rules' exact strengths at point j, or None."""
        return None if strengths is None else strengths(j, self.rules.tolist())

    def _bisector(self, firing: Array, mu: Array, value: Array, ok: Array,
                  strengths: Strengths | None) -> None:
        cs = np.cumsum(mu, axis=0)
        total = cs[-1]
        slack = total * (self.close * mu.shape[0]) + self.floor * mu.shape[0]
        gap = np.abs(cs - 0.5 * total)
        for j in np.flatnonzero(ok & np.any(gap <= slack[None, :], axis=0)):
            vals = self._values(firing[self.rules, j], np.arange(mu.shape[0]), skip_ties=False,
                                strengths=self._own(strengths, int(j)))
            assert vals is not None
            whole: Any = sum(vals[1:], vals[0])  # Fractions or integers, as _exact gives
            run: Any = 0 * vals[0]
            for k, v in enumerate(vals):
                run += v
                if 2 * run >= whole:
                    value[j] = self.x[k]
                    break
