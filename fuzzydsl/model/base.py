"""The model's ground: spans that never affect equality, the frozen pydantic base, the limits
every command can handle, and the vocabulary (canonical operator names and their aliases)."""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict

from .. import errors
from ..errors import FuzzyValueError


class Span(errors.Span):
    """A source span that never affects equality (see module docstring)."""

    __repr__ = errors.Span.__repr__

    def __eq__(self, other: object) -> bool:
        return isinstance(other, errors.Span)

    def __hash__(self) -> int:
        return 0


def span_of(s: errors.Span | None) -> Span:
    if s is None:
        return Span(1, 1, 1, 2)
    return Span(s.line, s.column, s.end_line, s.end_column, s.start, s.end)


NO_SPAN = Span(1, 1, 1, 2)

# --- limits: what every command can handle, checked when a model is built ------------------------

#: Largest magnitude of any number in a system. Ranges, centroids (Σ x·μ) and the exact centroid's
#: polynomial terms (x²) must stay finite in double precision, with room for the sums.
MAX_MAGNITUDE = 1e100
#: Deepest nesting of an antecedent (`not`, `and`/`or`, parentheses): every stage walks
#: expressions recursively, and Python's stack is about a thousand frames.
MAX_NESTING = 64
#: Most samples of an output's universe: the engine holds points × resolution degrees.
MAX_RESOLUTION = 100_001
#: Narrowest range relative to its magnitude: below this the samples of a universe repeat.
MIN_RELATIVE_WIDTH = 1e-9


def check_resolution(value: object, span: "errors.Span") -> None:
    if isinstance(value, int) and not isinstance(value, bool):
        if value < 2:
            raise FuzzyValueError(f"resolution must be at least 2; got {value}", span)
        if value > MAX_RESOLUTION:
            raise FuzzyValueError(f"resolution {value} is above the limit of {MAX_RESOLUTION} "
                                  "samples", span, hint="use resolution = exact for a closed "
                                  "form, or fewer samples")


# --- vocabulary: canonical names and the aliases users may write ------------------------------

TNORMS = ("min", "prod", "bounded_difference", "drastic_product", "einstein_product",
          "hamacher_product", "nilpotent_minimum")
SNORMS = ("max", "probor", "bounded_sum", "drastic_sum", "einstein_sum", "hamacher_sum",
          "nilpotent_maximum", "normalized_sum")
AGGREGATIONS = SNORMS + ("sum",)
MAMDANI_DEFUZZIFIERS = ("centroid", "bisector", "mom", "som", "lom")
SUGENO_DEFUZZIFIERS = ("weighted_average", "weighted_sum")
DEFUZZIFIERS = MAMDANI_DEFUZZIFIERS + SUGENO_DEFUZZIFIERS
OUT_OF_RANGE = ("clamp", "error")
#: interval type-2 type reduction (MATLAB's TypeReductionMethod: karnikmendel, ekm, iasc, eiasc)
TYPE_REDUCTIONS = ("karnik_mendel", "ekm", "iasc", "eiasc")
HEDGES = ("very", "somewhat", "extremely", "seldom", "any")
#: hedges a consequent may carry: they modify the rule's activation degree (fuzzylite's order)
CONSEQUENT_HEDGES = ("very", "somewhat", "extremely", "seldom", "not")
#: how a rule block chooses the rules it fires (fuzzylite's activation methods)
ACTIVATIONS = ("general", "first", "last", "highest", "lowest", "proportional", "threshold")
COMPARISONS = ("<", "<=", "==", "!=", ">=", ">")
#: terms whose membership is monotonic, so a Tsukamoto output can invert them
MONOTONIC_SHAPES = ("ramp", "sigmoid", "s_shape", "z_shape", "concave")

ALIASES = {
    "minimum": "min", "product": "prod", "algebraic_product": "prod", "lukasiewicz": "bounded_difference",
    "drastic": "drastic_product", "einstein": "einstein_product", "hamacher": "hamacher_product",
    "maximum": "max", "probabilistic_sum": "probor", "algebraic_sum": "probor",
    "mean_of_maximum": "mom", "smallest_of_maximum": "som", "largest_of_maximum": "lom",
    "wtaver": "weighted_average", "wtsum": "weighted_sum",
    "karnikmendel": "karnik_mendel", "km": "karnik_mendel", "enhanced_karnik_mendel": "ekm",
}


def canonical(word: str) -> str:
    w = word.lower()
    return ALIASES.get(w, w)



class Metadata:
    """A mixin for containers that describe the text, not the meaning (like ``Span``): any two
    compare equal, so they never make two models unequal."""

    _container: type = object  # what it compares equal to: any dict, any tuple, ...

    def __eq__(self, other: object) -> bool:
        return isinstance(other, self._container)

    def __ne__(self, other: object) -> bool:
        return not self == other

    def __hash__(self) -> int:
        return 0


class SpanMap(Metadata, dict[str, Any]):  # type: ignore[misc]
    """Where each setting was written."""

    _container = dict


class Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", arbitrary_types_allowed=True)


class Name(Frozen):
    """A name as written, with where it was written."""

    value: str
    span: Span = NO_SPAN
