"""Linguistic variables and their terms, validated where they are built."""

from __future__ import annotations

from typing import Any, Iterable, Literal

from pydantic import model_validator

from .. import formula as formulas
from ..errors import FuzzyNameError, FuzzyValueError, did_you_mean
from ..membership import MATLAB_ALIASES, SHAPES
from ..type2.fou import Lower, check_term
from .base import (MAMDANI_DEFUZZIFIERS, MAX_MAGNITUDE, MIN_RELATIVE_WIDTH, MONOTONIC_SHAPES,
                   NO_SPAN,
                   SUGENO_DEFUZZIFIERS, Frozen, Span, check_resolution)


# --- variables and terms ----------------------------------------------------------------------


class Term(Frozen):
    """A linguistic term: ``NB = triangle(-1, -0.667, -0.333)``."""

    name: str
    shape: str
    params: tuple[float, ...]
    span: Span = NO_SPAN
    name_span: Span = NO_SPAN
    partition: str | None = None  # e.g. "triangle" when made by partition(triangle)
    lower: Lower | None = None  # interval type-2: the lower membership function (fuzzydsl.type2)
    # function terms (shape "function"): the formula's canonical text, where it is written, and
    # its tree (spans as written); params is then (key,), see fuzzydsl/formula.py
    formula: str | None = None
    formula_span: Span = NO_SPAN
    formula_tree: Any = None

    @model_validator(mode="before")
    @classmethod
    def _formula(cls, data: Any) -> Any:
        """Parse and register a function term's formula; its key becomes the one parameter."""
        if not isinstance(data, dict) or data.get("shape") != "function":
            return data
        data = dict(data)
        text, tree = data.get("formula"), data.get("formula_tree")
        at = data.get("formula_span") or data.get("span") or NO_SPAN
        if tree is None:
            if not isinstance(text, str):
                raise FuzzyValueError("a function term needs a formula", data.get("span"))
            tree = formulas.parse(text, at if at is not NO_SPAN else None)
        formulas.check(tree, sorted(formulas.names_in(tree)), "", MAX_MAGNITUDE)  # functions, arity
        f = formulas.register(tree)
        data.update(formula=f.text, formula_tree=tree, params=(f.key,))
        return data

    @model_validator(mode="after")
    def _check(self) -> "Term":
        if self.formula is not None and self.shape != "function":
            raise FuzzyValueError(f"term '{self.name}': only function terms take a formula",
                                  self.span)
        shape = SHAPES.get(self.shape)
        if shape is None:
            hint = did_you_mean(self.shape, [*SHAPES, *MATLAB_ALIASES])  # MATLAB names too
            raise FuzzyNameError(f"unknown membership function '{self.shape}'", self.span, hint=hint)
        if not shape.variadic and len(self.params) != len(shape.params):
            raise FuzzyValueError(
                f"{self.shape}({', '.join(shape.params)}) takes {len(shape.params)} parameters, "
                f"got {len(self.params)}", self.span)
        msg = shape.check(self.params)
        if msg:
            raise FuzzyValueError(f"term '{self.name}': {self.shape}: {msg}", self.span)
        check_term(self)
        return self

    @property
    def is_sugeno(self) -> bool:
        if self.shape == "function":  # of the inputs: a Takagi-Sugeno consequent; of x: a shape
            return bool(self.formula_names - {"x"})
        return SHAPES[self.shape].sugeno

    def __setstate__(self, state: Any) -> None:
        """Unpickled in another process (a sweep's workers): register the formula there too,
        since its key is all the engine reads."""
        super().__setstate__(state)
        if self.formula_tree is not None:
            formulas.register(self.formula_tree)

    @property
    def formula_names(self) -> set[str]:
        """The variable names a function term's formula reads (none for other shapes)."""
        return formulas.names_in(self.formula_tree) if self.formula_tree is not None else set()


class Variable(Frozen):
    """An input or output linguistic variable with its universe [low, high]."""

    kind: Literal["input", "output"]
    name: str
    low: float
    high: float
    terms: tuple[Term, ...]
    doc: str | None = None  # the optional quoted description after the name
    unit: str | None = None
    default: float | None = None  # outputs: the value when no rule fires
    default_span: Span = NO_SPAN
    defuzzifier: str | None = None  # outputs: overrides the system's
    resolution: int | Literal["exact"] | None = None  # outputs: overrides the system's
    out_of_range: Literal["clamp", "error"] | None = None  # inputs: overrides the system's
    enabled: bool = True  # a disabled input tests as degree 0; a disabled output takes no rule
    lock_previous: bool = False  # outputs: hold the last value when no rule fires (stateful)
    lock_range: bool = False  # outputs: clamp the value to [low, high]
    span: Span = NO_SPAN
    name_span: Span = NO_SPAN
    range_span: Span = NO_SPAN

    @model_validator(mode="after")
    def _check(self) -> "Variable":
        if not self.low < self.high:
            raise FuzzyValueError(
                f"range of '{self.name}' must have low < high; got [{self.low:g}, {self.high:g}]",
                self.range_span)
        self._check_limits()
        seen: dict[str, Term] = {}
        for t in self.terms:
            if t.name in seen:
                raise FuzzyNameError(f"duplicate term '{t.name}' in '{self.name}'", t.name_span,
                                     hint=f"first defined at line {seen[t.name].name_span.line}")
            seen[t.name] = t
        if not self.terms and self.kind == "output":  # an input without terms is read, not tested
            raise FuzzyValueError(f"'{self.name}' has no terms", self.name_span)
        for t in self.terms:
            if t.shape == "function" and self.kind == "input":
                formulas.check(t.formula_tree, ["x"], f"the term of input '{self.name}' reads "
                               "only x, the input's value")
            if t.shape == "function" and "x" in t.formula_names and t.formula_names != {"x"}:
                formulas.check(t.formula_tree, ["x"], f"'x' is the value of '{self.name}'; a "
                               "formula reads either x (a membership function) or the inputs "
                               "(a Takagi-Sugeno output), not both")
        if self.kind == "input" and (self.lock_previous or self.lock_range):
            raise FuzzyValueError(f"lock_previous and lock_range are for outputs; input "
                                  f"'{self.name}' clamps with out_of_range clamp", self.span)
        if self.kind == "input":
            for t in self.terms:
                if t.is_sugeno:
                    raise FuzzyValueError(
                        f"'{t.shape}' is a Takagi-Sugeno output term; input '{self.name}' needs a "
                        "membership function", t.span)
        else:
            kinds = {t.is_sugeno for t in self.terms}
            if len(kinds) > 1:
                raise FuzzyValueError(
                    f"output '{self.name}' mixes Takagi-Sugeno terms (constant, linear) with "
                    "membership functions", self.terms[-1].span)
            if self.default is not None and not self.low <= self.default <= self.high:
                raise FuzzyValueError(
                    f"default {self.default:g} of '{self.name}' lies outside its range "
                    f"[{self.low:g}, {self.high:g}]", self.default_span)
            if self.defuzzifier is not None:
                allowed = SUGENO_DEFUZZIFIERS if self.is_sugeno else MAMDANI_DEFUZZIFIERS
                if self.defuzzifier in SUGENO_DEFUZZIFIERS and not self.is_sugeno:
                    self._check_tsukamoto()
                elif self.defuzzifier not in allowed:
                    kind = "Takagi-Sugeno" if self.is_sugeno else "Mamdani"
                    raise FuzzyValueError(
                        f"defuzzifier '{self.defuzzifier}' does not apply to {kind} output "
                        f"'{self.name}'; use one of {', '.join(allowed)}", self.span)
        return self

    def _check_tsukamoto(self) -> None:
        """A weighted defuzzifier over membership functions is Tsukamoto's inference: every term
        must be monotonic, so that a degree names one point of the universe."""
        for t in self.terms:
            if t.shape not in MONOTONIC_SHAPES:
                raise FuzzyValueError(
                    f"output '{self.name}' is a Tsukamoto output ({self.defuzzifier} over "
                    f"membership functions), but its term '{t.name}' ({t.shape}) is not monotonic",
                    t.span, hint=f"Tsukamoto terms are {', '.join(MONOTONIC_SHAPES)}; or use a "
                    "Mamdani defuzzifier such as centroid")

    @property
    def is_tsukamoto(self) -> bool:
        """A Mamdani-shaped output under a weighted defuzzifier (see ``_check_tsukamoto``)."""
        return (self.kind == "output" and not self.is_sugeno
                and self.defuzzifier in SUGENO_DEFUZZIFIERS)

    def _check_limits(self) -> None:
        """The range and every parameter within ±MAX_MAGNITUDE, and a range wide enough to
        sample (the parser checks each number it reads; this catches models built in code)."""
        def beyond(values: Iterable[float]) -> bool:
            return any(not abs(x) <= MAX_MAGNITUDE for x in values)  # also NaN

        # located where the number is written: the term that holds it, else the range
        bad = next((t for t in self.terms if beyond(t.params)), None)
        if bad is not None or beyond((self.low, self.high)):
            where = bad.span if bad is not None and bad.span is not None else self.range_span
            raise FuzzyValueError(f"'{self.name}': numbers must be finite and lie within "
                                  f"±{MAX_MAGNITUDE:g}", where)
        width = self.high - self.low
        if width < MIN_RELATIVE_WIDTH * max(abs(self.low), abs(self.high)):
            raise FuzzyValueError(
                f"range of '{self.name}' is too narrow for its magnitude: the width "
                f"{width:g} must be at least {MIN_RELATIVE_WIDTH:g} of the larger end", self.range_span)
        if self.resolution is not None:
            check_resolution(self.resolution, self.span)

    @property
    def is_sugeno(self) -> bool:
        return self.kind == "output" and bool(self.terms) and self.terms[0].is_sugeno

    def term(self, name: str) -> Term:
        for t in self.terms:
            if t.name == name:
                return t
        raise KeyError(name)

    @property
    def term_names(self) -> tuple[str, ...]:
        return tuple(t.name for t in self.terms)

