"""T-norms, s-norms, aggregations and hedges: one vectorised function per name the language uses.

Every function takes numpy arrays of membership degrees (broadcastable) and returns a new array.
Definitions follow fuzzylite (and so pyfuzzylite) exactly, including the conventions at the
singular points (Hamacher at a = b = 0, drastic norms at exactly 1 or 0), so that cross-checks
against pyfuzzylite compare like with like. ``sum`` is the unbounded sum MATLAB offers as an
aggregation (an s-norm only in name: it can exceed 1).
"""

from __future__ import annotations

from functools import reduce
from typing import Callable, Iterable, cast

import numpy as np

Array = np.ndarray
Norm = Callable[[Array, Array], Array]
Hedge = Callable[[Array], Array]


# --- t-norms: the fuzzy 'and' (and the implication) ----------------------------------------------


def t_min(a: Array, b: Array) -> Array:
    """min(a, b) (Zadeh, Gödel)."""
    result: Array = np.minimum(a, b)
    return result


def t_prod(a: Array, b: Array) -> Array:
    """a · b (algebraic product)."""
    result: Array = np.multiply(a, b)
    return result


def t_bounded_difference(a: Array, b: Array) -> Array:
    """max(0, a + b − 1) (Łukasiewicz), as max(0, lo − (1 − hi)): one rounding, so a small
    result keeps its relative accuracy (see ``nilpotent_side``)."""
    result: Array = np.maximum(0.0, np.minimum(a, b) - (1.0 - np.maximum(a, b)))
    return result


def t_drastic_product(a: Array, b: Array) -> Array:
    """min(a, b) if max(a, b) = 1, else 0."""
    return np.where(np.maximum(a, b) == 1.0, np.minimum(a, b), 0.0)


def t_einstein_product(a: Array, b: Array) -> Array:
    """a·b / (2 − (a + b − a·b)) (the denominator is in [1, 2]; at most 1, whatever the rounding)."""
    ab = np.multiply(a, b)
    result: Array = np.minimum(ab / (2.0 - (np.add(a, b) - ab)), 1.0)
    return result


def t_hamacher_product(a: Array, b: Array) -> Array:
    """a·b / (a + b − a·b), and 0 when a + b = 0; computed as a·(b / (a + b − a·b)), so that tiny
    degrees do not underflow in a·b, and capped at 1."""
    s = np.add(a, b)
    den = s - np.multiply(a, b)
    with np.errstate(invalid="ignore", divide="ignore"):
        q = np.minimum(np.divide(b, np.where(den > 0.0, den, 1.0)), 1.0)
    return np.where(s > 0.0, np.multiply(a, q), 0.0)


def t_nilpotent_minimum(a: Array, b: Array) -> Array:
    """min(a, b) if a + b > 1, else 0; a + b = 1 is decided by ``nilpotent_side``."""
    return np.where(nilpotent_side(a, b) > 0, np.minimum(a, b), 0.0)


TIE = 2.0 ** -50  # a + b within 4 units in the last place of 1: a tie (``nilpotent_side``)
TIE_FLOOR = 2.0 ** -46  # ... when both degrees are at least this (else compare exactly)


def nilpotent_side(a: Array, b: Array, tie: float = TIE, floor: float = TIE_FLOOR) -> Array:
    """−1, 0 or +1: where a + b lies with respect to 1, for the nilpotent norms' thresholds.

    ``lo − (1 − hi)`` (lo ≤ hi the two degrees) has the sign of a + b − 1 exactly (1 − hi is
    exact for hi ≥ ½, and for hi < ½ the sum is below 1 anyway), so the floating-point sum's
    rounding never decides. Degrees carry rounding errors of their own, so a sum within ``tie``
    (4 ulp of 1) of 1 counts as exactly 1, the definition's tie: nilpotent_minimum gives 0 there,
    nilpotent_maximum 1. Only when both degrees are at least ``floor``: a tiny degree against 1
    (an identity operand, 1 for 'and' and 0 for 'or') is compared exactly, so the norms keep
    T(a, 1) = a and S(a, 0) = a."""
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    d = lo - (1.0 - hi)
    side = np.sign(d)
    return np.where((np.abs(d) <= tie) & (lo >= floor), 0.0, side)


# --- s-norms: the fuzzy 'or' (and the aggregation) -----------------------------------------------


def s_max(a: Array, b: Array) -> Array:
    """max(a, b) (Zadeh, Gödel)."""
    result: Array = np.maximum(a, b)
    return result


def s_probor(a: Array, b: Array) -> Array:
    """a + b − a·b (probabilistic / algebraic sum), capped at 1 against rounding."""
    result: Array = np.minimum(np.add(a, b) - np.multiply(a, b), 1.0)
    return result


def s_bounded_sum(a: Array, b: Array) -> Array:
    """min(1, a + b) (Łukasiewicz)."""
    result: Array = np.minimum(1.0, np.add(a, b))
    return result


def s_drastic_sum(a: Array, b: Array) -> Array:
    """max(a, b) if min(a, b) = 0, else 1."""
    return np.where(np.minimum(a, b) == 0.0, np.maximum(a, b), 1.0)


def s_einstein_sum(a: Array, b: Array) -> Array:
    """(a + b) / (1 + a·b), capped at 1 against rounding."""
    result: Array = np.minimum(np.add(a, b) / (1.0 + np.multiply(a, b)), 1.0)
    return result


def s_hamacher_sum(a: Array, b: Array) -> Array:
    """(a + b − 2·a·b) / (1 − a·b), and 1 when a·b = 1.

    Both numerator and denominator cancel near a = b = 1 (fuzzylite's form gives 2.0 at
    (1 − 1e-16, 1)), so: where a + b ≤ 1, (a(1 − b) + b(1 − a)) / (1 − a·b), a sum of positive
    terms over a denominator ≥ ¾; elsewhere the same value as 1 − hamacher_product(1 − a, 1 − b),
    whose complements are exact there. In [0, 1] either way."""
    small = np.add(a, b) <= 1.0
    ab = np.multiply(a, b)
    direct = (np.multiply(a, 1.0 - b) + np.multiply(b, 1.0 - a)) / (1.0 - np.where(small, ab, 0.0))
    dual = 1.0 - t_hamacher_product(1.0 - np.asarray(a, dtype=float), 1.0 - np.asarray(b, dtype=float))
    return cast(Array, np.clip(np.where(small, direct, dual), 0.0, 1.0))


def s_nilpotent_maximum(a: Array, b: Array) -> Array:
    """max(a, b) if a + b < 1, else 1; a + b = 1 is decided by ``nilpotent_side``."""
    return np.where(nilpotent_side(a, b) < 0, np.maximum(a, b), 1.0)


def s_normalized_sum(a: Array, b: Array) -> Array:
    """(a + b) / max(1, a + b): the sum, divided back into [0, 1] where it passes 1 (fuzzylite's
    NormalizedSum)."""
    total = np.add(a, b)
    result: Array = total / np.maximum(1.0, total)
    return result


def s_sum(a: Array, b: Array) -> Array:
    """a + b, unbounded (MATLAB's 'sum' aggregation; not a true s-norm)."""
    result: Array = np.add(a, b)
    return result


TNORMS: dict[str, Norm] = {
    "min": t_min,
    "prod": t_prod,
    "bounded_difference": t_bounded_difference,
    "drastic_product": t_drastic_product,
    "einstein_product": t_einstein_product,
    "hamacher_product": t_hamacher_product,
    "nilpotent_minimum": t_nilpotent_minimum,
}

SNORMS: dict[str, Norm] = {
    "max": s_max,
    "probor": s_probor,
    "bounded_sum": s_bounded_sum,
    "drastic_sum": s_drastic_sum,
    "einstein_sum": s_einstein_sum,
    "hamacher_sum": s_hamacher_sum,
    "nilpotent_maximum": s_nilpotent_maximum,
    "normalized_sum": s_normalized_sum,
}

AGGREGATIONS: dict[str, Norm] = {**SNORMS, "sum": s_sum}


# --- hedges: modifiers of one membership degree --------------------------------------------------


def h_very(x: Array) -> Array:
    """x² (concentration)."""
    result: Array = np.square(x)
    return result


def h_somewhat(x: Array) -> Array:
    """√x (dilation)."""
    result: Array = np.sqrt(x)
    return result


def h_extremely(x: Array) -> Array:
    """2x² for x ≤ ½, 1 − 2(1 − x)² above (contrast intensification; fuzzylite's 'extremely')."""
    c = 1.0 - x
    return np.where(x <= 0.5, 2.0 * x * x, below_one(1.0 - 2.0 * c * c, c))


def h_seldom(x: Array) -> Array:
    """√(x/2) for x ≤ ½, 1 − √((1 − x)/2) above (contrast diffusion; fuzzylite's 'seldom')."""
    c = 1.0 - x
    with np.errstate(invalid="ignore"):
        return np.where(x <= 0.5, np.sqrt(0.5 * x), below_one(1.0 - np.sqrt(0.5 * c), c))


def h_any(x: Array) -> Array:
    """1 everywhere ('x is any T' always holds)."""
    return np.ones_like(x, dtype=float)


#: the largest double below 1
BELOW_ONE = float(np.nextafter(1.0, 0.0))
#: the smallest normal double: a rule strength below it is 0 (``flush``)
TINY = float(np.finfo(float).tiny)


def flush(w: Array) -> Array:
    """Rule strengths below the smallest normal double set to 0, in place (and returned).

    A strength of 1e-320 is a subnormal with a few significant bits: the products and ratios
    of the output stage (w·μ, Σ w·z / Σ w) lose all their accuracy on it, so an engine that
    let it fire would give an arbitrary value where the definition gives a precise one. The
    language defines such a rule as not fired (docs/language.md), as it already treats a
    gaussian tail beyond the smallest subnormal; every backend applies the same cut."""
    np.putmask(w, w < TINY, 0.0)
    return w


def below_one(v: Array, c: Array) -> Array:
    """v, or the largest double below 1 where v rounded up to 1 though its complement c is
    positive. A degree is 1 only where it is exactly 1: the drastic norms test ``== 1``, and
    ``not s_shape`` one ulp from the foot (1 − 3e-33) would otherwise count as a full 1 and
    fire a drastic product that the definition leaves at 0 (issue 11)."""
    return np.where(c > 0, np.minimum(v, BELOW_ONE), v)


def complement(x: Array) -> Array:
    """1 − x, below 1 wherever x > 0 (``below_one``)."""
    return below_one(1.0 - np.asarray(x, dtype=float), x)


def h_not(x: Array) -> Array:
    """1 − x (Zadeh's complement; ``is not`` and ``not (...)``), below 1 where x > 0."""
    return complement(x)


HEDGES: dict[str, Hedge] = {
    "very": h_very,
    "somewhat": h_somewhat,
    "extremely": h_extremely,
    "seldom": h_seldom,
    "any": h_any,
    "not": h_not,
}


def hedge_chain(mu: Array, names: Iterable[str]) -> Array:
    """The hedges and ``not`` of one literal applied to μ, innermost first, each step carrying the
    pair (v, c) with c = 1 − v computed without cancellation.

    ``not extremely T`` near μ = 1 is 2(1 − μ)², not 1 − (1 − 2(1 − μ)²): the second rounds to 0
    once (1 − μ)² < 2⁻⁵⁴, so a rule that should fire weakly would not fire at all (issue 11). So
    every hedge also gives its complement from (v, c): very 1 − v² = c(1 + v), somewhat
    1 − √v = c / (1 + √v), extremely/seldom their other branch; ``not`` swaps the two. c starts as
    1 − μ (exact for μ ≥ ½). A value that rounded up to 1 while its complement is positive ends
    as the largest double below 1 (``below_one``). The C backend emits the same steps
    (``compile/c/firing.py``)."""
    v = np.asarray(mu, dtype=float)
    c = 1.0 - v
    for name in names:
        if name == "not":
            v, c = c, v
        elif name == "any":
            v, c = np.ones_like(v), np.zeros_like(v)
        elif name == "very":
            v, c = v * v, c * (1.0 + v)
        elif name == "somewhat":
            r = np.sqrt(v)
            v, c = r, c / (1.0 + r)
        elif name == "extremely":
            low = v <= 0.5
            v, c = (np.where(low, 2.0 * v * v, 1.0 - 2.0 * c * c),
                    np.where(low, 1.0 - 2.0 * v * v, 2.0 * c * c))
        elif name == "seldom":
            low = v <= 0.5
            with np.errstate(invalid="ignore"):
                lo_v = np.sqrt(0.5 * v)
                hi_c = np.sqrt(0.5 * c)
            v, c = np.where(low, lo_v, 1.0 - hi_c), np.where(low, 1.0 - lo_v, hi_c)
        else:
            raise KeyError(name)
    return below_one(v, c)


def fold(norm: Norm, operands: Iterable[Array]) -> Array:
    """norm(norm(a, b), c) …: every t-norm and s-norm here is associative and commutative, so the
    order of the operands does not change the result."""
    return reduce(norm, operands)
