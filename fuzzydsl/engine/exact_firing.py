"""The rules' strengths at one point in rational arithmetic, for the sampled near-ties that
``defuzz.ties`` re-decides.

The engine's strengths are doubles, and a tie can hinge on their rounding: 1 ulp above a
triangle's peak the degree (c − x)/(c − b) is 1 − 7e-17, which rounds to 1.0, and then
w₁ ⊕ w₂ = 1 ties with w₁ alone where the exact values do not (issue 11, ``engine-35``: mom 15
where the definition gives 24). Where ``ties`` re-decides a point, it takes the strengths from
here instead: every rule's program evaluated in Fractions from the same input doubles. A literal
whose shape or hedge is not rational (gaussian, bell, the square roots of ``somewhat``/``seldom``)
keeps the engine's double degree, so a rule is exact as far as its parts are. The degrees
themselves are the exact values rounded once to doubles, as the reference evaluator defines them
(tests/fuzz/reference/evaluate.py, item 6).
"""

from __future__ import annotations

from fractions import Fraction
from functools import cached_property
from typing import Callable, Sequence

import numpy as np

from .. import norms
from ..defuzz.ties import AGGREGATIONS, LINEAR, TNORMS
from ..ir import IR, OP_AND, OP_LOAD, OP_NOT
from ..membership import evaluate as membership

F = Fraction
TINY = F(norms.TINY)  # a strength below it does not fire (norms.flush)
ZERO, ONE = F(0), F(1)
RATIONAL_HEDGES = ("very", "extremely", "any", "not")


def _ratio(x: float, a: float, b: float) -> float:
    """(x − a)/(b − a) of three doubles, correctly rounded: doubles are integers over powers of
    two, so over the largest denominator the quotient is one of integers, which Python divides
    with correct rounding (no Fraction needed)."""
    (nx, dx), (na, da), (nb, db) = x.as_integer_ratio(), a.as_integer_ratio(), b.as_integer_ratio()
    d = max(dx, da, db)
    xa = nx * (d // dx) - na * (d // da)
    return xa / (nb * (d // db) - na * (d // da))


def _trapezoid(x: float, a: float, b: float, c: float, d: float) -> float:
    if b <= x <= c:
        return 1.0
    if x <= a or x >= d:
        return 0.0
    return _ratio(x, a, b) if x < b else _ratio(x, d, c)


def _ramp(x: float, start: float, end: float) -> float:
    return 0.0 if start == end else min(max(_ratio(x, start, end), 0.0), 1.0)


def _spline(x: F, a: F, b: F, rising: bool) -> F:
    """MATLAB's smf (rising) / zmf on [a, b]: 2t² up to the middle, 1 − 2u² after, each written
    out (zmf is not 1 − smf, whose tail rounds away)."""
    if x <= a:
        return ZERO if rising else ONE
    if x >= b:
        return ONE if rising else ZERO
    t, u = (x - a) / (b - a), (b - x) / (b - a)
    first = x <= (a + b) / 2
    low, high = 2 * t * t, 2 * u * u
    if rising:
        return low if first else ONE - high
    return ONE - low if first else high


def _rational(fn: Callable[..., F]) -> Callable[..., float]:
    """A shape defined in rationals, correctly rounded to a double."""
    return lambda x, *p: float(fn(F(x), *(F(v) for v in p)))


#: the shapes whose degree has a rational definition, correctly rounded: the piecewise-linear
#: ones (``defuzz.ties.LINEAR``'s definitions, in integers) and the quadratic splines
ROUNDED: dict[str, Callable[..., float]] = {
    "trapezoid": _trapezoid,
    "triangle": lambda x, a, b, c: _trapezoid(x, a, b, b, c),
    "ramp": _ramp,
    "rectangle": lambda x, s, e: 1.0 if s <= x <= e else 0.0,
    "s_shape": _rational(lambda x, a, b: _spline(x, a, b, True)),
    "z_shape": _rational(lambda x, a, b: _spline(x, a, b, False)),
    "pi_shape": _rational(lambda x, a, b, c, d: _spline(x, a, b, True) * _spline(x, c, d, False)),
}
assert set(LINEAR) <= set(ROUNDED)


def _hedge(v: F, name: str) -> F:
    if name == "not":
        return ONE - v
    if name == "any":
        return ONE
    if name == "very":
        return v * v
    # extremely: 2v² up to ½, 1 − 2(1 − v)² above (norms.h_extremely)
    return 2 * v * v if v <= F(1, 2) else ONE - 2 * (ONE - v) * (ONE - v)


class ExactStrengths:
    """``strengths(x, rules)``: the rules' strengths as Fractions at the point x (n_inputs
    doubles), weights applied; None for a system whose and/or norm has no rational definition
    here."""

    def __init__(self, ir: IR) -> None:
        self.ir = ir
        self.tnorm: Callable[[F, F], F] | None = TNORMS.get(ir.and_)
        self.snorm: Callable[[F, F], F] | None = AGGREGATIONS.get(ir.or_)
        self.weights = [F(float(w)) for w in ir.weights]

    @cached_property
    def programs(self) -> list[list[list[int]]]:
        """Every rule's program, made on the first near-tie (most engines never meet one)."""
        return [self.ir.rule_program(r).tolist() for r in range(self.ir.n_rules)]

    def _literal(self, x: float, i: int, t: int, ch: int) -> F:
        """A literal's degree: the term's degree correctly rounded to a double (the best a
        double can hold, and the reference's definition: the engine's quotient of two rounded
        differences can be an ulp off), then its hedges and ``not`` in rationals."""
        var = self.ir.inputs[i]
        shape, params = var.shape(t), var.term_params(t)
        chain = self.ir.chain(ch)
        rounded = ROUNDED.get(shape)
        base = (rounded(x, *params) if rounded is not None
                else float(membership(shape, params, np.array([x]))[0]))
        if not chain:
            return F(base)
        if any(h not in RATIONAL_HEDGES for h in chain):
            # a square root: the engine's own double for the hedged literal
            return F(float(norms.hedge_chain(np.array([base]), chain)[0]))
        v = F(base)
        for h in chain:
            v = _hedge(v, h)
        return v

    def __call__(self, x: Sequence[float], rules: Sequence[int] | None = None) -> list[F] | None:
        """The strengths of ``rules`` (all by default), in that order."""
        tnorm, snorm = self.tnorm, self.snorm
        if tnorm is None or snorm is None:
            return None
        out: list[F] = []
        for r in range(len(self.programs)) if rules is None else rules:
            stack: list[F] = []
            for op, a, b, c in self.programs[r]:
                if op == OP_LOAD:
                    stack.append(self._literal(float(x[a]), a, b, c))
                elif op == OP_NOT:
                    stack.append(ONE - stack.pop())
                else:
                    args = stack[-a:]
                    del stack[-a:]
                    norm = tnorm if op == OP_AND else snorm
                    acc = args[0]
                    for v in args[1:]:
                        acc = norm(acc, v)
                    stack.append(acc)
            w = self.weights[r] * (stack[0] if stack else F(0))
            out.append(w if w >= TINY else F(0))  # norms.flush: no subnormal strength fires
        return out

