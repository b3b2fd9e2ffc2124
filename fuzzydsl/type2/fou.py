"""The footprint of uncertainty: a term's lower membership function.

MATLAB's ``fismftype2`` derives the lower MF from the upper one: ``LowerScale`` s ∈ (0, 1] is its
height and ``LowerLag`` λ ∈ [0, 1) the upper degree at which it starts to rise, so

    lower(x) = s · max(0, (upper(x) − λ) / (1 − λ))

which for a triangle or trapezoid is the same shape with its feet moved inwards to where the upper
MF reaches λ, scaled by s. Shapes with a flat top or a peak in the middle (triangle, trapezoid,
gaussian2, pi_shape) take two lags, left and right of the top. ``lower(x) ≤ upper(x)`` holds by
construction (u ≤ 1). An explicit lower shape is written ``lower=triangle(...)``, scaled by s;
that it stays under the upper one is the linter's to prove (FZ320).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Iterable, Sequence

import numpy as np
from numpy.typing import NDArray
from pydantic import model_validator

from ..errors import FuzzyNameError, FuzzyValueError, did_you_mean
from ..formula import Ref, walk
from ..membership import MATLAB_ALIASES, SHAPES
from ..membership import evaluate as membership
from ..model.base import NO_SPAN, Frozen, Span, span_of

if TYPE_CHECKING:  # only for the type checker: the model imports this module
    from ..model import System, Term

Array = NDArray[np.float64]

#: shapes with a top in the middle: the lag may differ on its two sides (MATLAB's asymmetric MFs)
TWO_SIDED = ("triangle", "trapezoid", "gaussian2", "pi_shape")
#: the keyword arguments of a term call that describe its lower MF
KEYWORDS = ("lower_scale", "lower_lag", "lower")


class Lower(Frozen):
    """A term's lower membership function: ``scale`` × (the lagged upper, or ``shape(params)``)."""

    scale: float = 1.0
    lag: tuple[float, float] = (0.0, 0.0)  # (left, right) of the top; equal for one-sided shapes
    shape: str | None = None  # an explicit lower shape instead of the lagged upper
    params: tuple[float, ...] = ()
    span: Span = NO_SPAN

    @model_validator(mode="after")
    def _check(self) -> "Lower":
        if not 0.0 < self.scale <= 1.0:
            raise FuzzyValueError(f"lower_scale must lie in (0, 1]; got {self.scale:g}", self.span)
        for lag in self.lag:
            if not 0.0 <= lag < 1.0:
                raise FuzzyValueError(f"lower_lag must lie in [0, 1); got {lag:g}", self.span)
        if self.shape is not None:
            if self.lag != (0.0, 0.0):
                raise FuzzyValueError("lower_lag lags the upper MF; an explicit lower=shape(...) "
                                      "takes only lower_scale", self.span)
            shape = SHAPES.get(self.shape)
            if shape is None or shape.sugeno:
                raise FuzzyNameError(f"unknown membership function '{self.shape}' for lower",
                                     self.span, hint=did_you_mean(self.shape, list(SHAPES)))
            if not shape.variadic and len(self.params) != len(shape.params):
                raise FuzzyValueError(
                    f"lower={self.shape}({', '.join(shape.params)}) takes {len(shape.params)} "
                    f"parameters, got {len(self.params)}", self.span)
            msg = shape.check(self.params)
            if msg:
                raise FuzzyValueError(f"lower={self.shape}: {msg}", self.span)
        return self

    @property
    def is_identity(self) -> bool:
        """The lower MF equals the upper one (a type-1 term written as type-2)."""
        return self.shape is None and self.scale == 1.0 and self.lag == (0.0, 0.0)


def check_term(term: "Term") -> None:
    """What the term itself must satisfy: a membership function (not constant/linear), and two
    different lags only where the shape has two sides."""
    lw = term.lower
    if lw is None:
        return
    if SHAPES[term.shape].sugeno:
        raise FuzzyValueError(f"term '{term.name}': a Takagi-Sugeno output term ({term.shape}) "
                              "has no lower membership function; only the inputs of a type-2 "
                              "Sugeno system are type-2", lw.span)
    if lw.lag[0] != lw.lag[1] and term.shape not in TWO_SIDED:
        raise FuzzyValueError(f"term '{term.name}': {term.shape} takes one lower_lag; two "
                              f"(left, right) only for {', '.join(TWO_SIDED)}", lw.span)


def _top(shape: str, p: Sequence[float]) -> float:
    """Where a two-sided shape's left side ends (its peak, or the middle of its top)."""
    if shape == "triangle":
        return p[1]
    if shape == "trapezoid":
        return 0.5 * (p[1] + p[2])
    if shape == "gaussian2":
        return 0.5 * (p[0] + p[2])
    return 0.5 * (p[1] + p[2])  # pi_shape


def lower_mu(term: "Term", x: Array, upper: Array | None = None) -> Array:
    """The lower membership degrees of ``term`` at the points ``x`` (its upper ones when the
    term is type-1). ``upper``: the upper degrees at x, when already computed."""
    lw = term.lower
    if upper is None:
        upper = membership(term.shape, term.params, x)
    if lw is None or lw.is_identity:
        return np.asarray(upper, dtype=np.float64)
    if lw.shape is not None:
        return np.asarray(lw.scale * membership(lw.shape, lw.params, x), dtype=np.float64)
    left, right = lw.lag
    lag: Array | float = left
    if left != right:
        lag = np.where(np.asarray(x) <= _top(term.shape, term.params), left, right)
    rise = np.clip((upper - lag) / (1.0 - lag), 0.0, 1.0)
    return np.asarray(lw.scale * rise, dtype=np.float64)


def terms_of(system: "System") -> Iterable["Term"]:
    for v in system.inputs + system.outputs:
        yield from v.terms


def is_type2(system: "System") -> bool:
    """True when some term of the system has a lower membership function."""
    return any(t.lower is not None for t in terms_of(system))


def first_type2_term(system: "System") -> "Term | None":
    return next((t for t in terms_of(system) if t.lower is not None), None)


def refusal(system: "System") -> tuple[str, Span] | None:
    """Why the type-1 pipeline (its engine, the IR, lookup tables, C lut mode, fixed point) cannot
    take this system, located at its first type-2 term; None for a type-1 system."""
    term = first_type2_term(system)
    if term is None:
        return None
    return (f"'{system.name}' is an interval type-2 system (term '{term.name}' has a lower "
            "membership function): the type-1 engine and what is built on it (lookup tables, "
            "C lut mode, fixed point, plots) cannot evaluate it; System.evaluate (the type-2 "
            "engine), fuzzyc eval and C exact mode (fuzzyc compile --target c) do", term.span)


def system_obstacle(system: "System") -> tuple[str, Span] | None:
    """Why a type-2 system cannot be evaluated as written, with where: MATLAB's type-2 systems
    defuzzify Mamdani outputs by the centroid of the type-reduced set on samples and Sugeno
    outputs by the weighted average (type reduction of the rule outputs)."""
    if not is_type2(system):
        return None
    outs = {o.name for o in system.outputs}
    for out in system.outputs:
        defuzz = system.defuzzifier_of(out)
        for t in out.terms:  # the type-2 engine type-reduces every output on its own
            read = sorted(t.formula_names & outs) if t.shape == "function" else []
            if read:
                at = span_of(next(m.span for m in walk(t.formula_tree)
                                  if isinstance(m, Ref) and m.name == read[0]))
                return (f"the formula of '{out.name}'.{t.name} reads output '{read[0]}': a "
                        "type-2 system's outputs are type-reduced independently, so a formula "
                        "can read only the inputs", at)
        if out.is_sugeno:
            if defuzz != "weighted_average":
                return (f"type-2 Sugeno output '{out.name}' needs the weighted_average "
                        f"defuzzifier (type reduction of the rule outputs), not {defuzz}",
                        out.span)
            continue
        if defuzz != "centroid":
            return (f"type-2 output '{out.name}' is type-reduced and defuzzified by the centroid; "
                    f"the {defuzz} defuzzifier has no type-2 form", out.span)
        if system.resolution_of(out) == "exact":
            return (f"type-2 output '{out.name}' is type-reduced on samples: resolution = exact "
                    "is not available; give a number of samples (MATLAB's default is 101)",
                    out.span)
    return None


def lower_from_args(args: list[tuple[str, Any, Any]], shape_of: Any, number_of: Any,
                    span_of: Any) -> tuple[list[tuple[str, Any, Any]], Lower | None]:
    """Split a term call's arguments into its own and the lower MF's keywords (``lower_scale=``,
    ``lower_lag=`` a number or a (left, right) pair, ``lower=shape(...)``). The callbacks turn
    the parser's tokens into values and spans (this module does not know the parser)."""
    rest: list[tuple[str, Any, Any]] = []
    values: dict[str, Any] = {}
    at: Any = None
    for arg in args:
        kind, value, tok = arg
        key = value[0] if kind in ("keyword", "keyword_pair", "keyword_call") else None
        if key not in KEYWORDS:
            rest.append(arg)
            continue
        if key in values:
            raise FuzzyValueError(f"'{key}' is given twice", span_of(tok))
        at = at or span_of(tok)
        if key == "lower":
            if kind != "keyword_call":
                raise FuzzyValueError("lower= takes a membership function, e.g. "
                                      "lower=triangle(0.2, 0.5, 0.8)", span_of(tok))
            values[key] = shape_of(value[1])
        elif kind == "keyword_pair":
            if key != "lower_lag":
                raise FuzzyValueError(f"'{key}' takes one number", span_of(tok))
            values[key] = value[1]
        elif kind == "keyword":
            number = number_of(value[1])
            values[key] = (number, number) if key == "lower_lag" else number
        else:
            raise FuzzyValueError(f"'{key}' takes a number", span_of(tok))
    if not values:
        return rest, None
    shape, params = values.get("lower", (None, ()))
    alias = MATLAB_ALIASES.get(shape) if shape is not None else None
    if alias is not None and len(params) == len(alias.order):
        shape, params = alias.shape, alias.to_shape(params)
    return rest, Lower(scale=values.get("lower_scale", 1.0), lag=values.get("lower_lag", (0.0, 0.0)),
                       shape=shape, params=tuple(params), span=at)
