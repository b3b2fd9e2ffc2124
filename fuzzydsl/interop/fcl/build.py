"""A read FCL function block -> the model: what ``read.py`` collected, completed and checked."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ...errors import FuzzyValueError
from ...model import exact_obstacle
from ...model import Rule, Settings, Span, System, Term, Variable
from ..common import (Kind, LOST, NOTE, Imported, Loss, UnsupportedError, clamp_is_invisible, num,
                      unclamped_note)
from .names import METHOD_OUT


@dataclass
class Declared:
    """A variable as the reader collects it, block by block, before it is a model ``Variable``."""

    kind: Kind
    raw: str
    name: str
    span: Span
    low: float | None = None
    high: float | None = None
    range_span: Span | None = None
    terms: list[Term] | None = None
    term_map: dict[str, str] | None = None
    block_span: Span | None = None
    method: tuple[str, Span] | None = None
    default: tuple[float, Span] | None = None
    accu: tuple[str, Span] | None = None
    unit: str | None = None


def build(name: str, span: Span, rules: list[Rule], variables: dict[str, Declared],
          settings: dict[str, tuple[str, Span]], doc: str | None, losses: list[Loss]
          ) -> Imported:
    """The model of a read function block: variables completed (a range from the terms, an
    assumed METHOD), one system-wide ACCU and defuzzifier, and what the model computes
    differently from an FCL engine added to ``losses``."""
    inputs: list[tuple[Variable, Declared]] = []
    outputs: list[tuple[Variable, Declared]] = []
    for v in variables.values():
        if v.terms is None:
            raise FuzzyValueError(f"'{v.raw}' is declared but never "
                                  f"{'FUZZIFY' if v.kind == 'input' else 'DEFUZZIFY'}'d",
                                  v.span)
        if not v.terms:
            raise UnsupportedError(f"'{v.raw}' has no terms", v.block_span or v.span)
        if v.low is None or v.high is None:
            v.low, v.high = _infer_range(v, losses)
        attrs: dict[str, Any] = {}
        if v.kind == "output":
            if v.default is not None:
                attrs["default"], attrs["default_span"] = v.default
            if v.method is None:
                sugeno = v.terms[0].is_sugeno
                v.method = ("weighted_average" if sugeno else "centroid", v.block_span or v.span)
                losses.append(Loss(f"'{v.raw}' has no METHOD; {v.method[0]} is assumed",
                                        v.block_span, NOTE))
        var = Variable(kind=v.kind, name=v.name, low=v.low, high=v.high,
                       terms=tuple(v.terms), unit=v.unit, span=v.block_span or v.span, name_span=v.span,
                       range_span=v.range_span or v.span, **attrs)
        (inputs if v.kind == "input" else outputs).append((var, v))
    if not outputs:
        raise FuzzyValueError("the function block has no output", span)
    accu = settings.get("ACCU")
    accus = {v.accu[0] for o, v in outputs if v.accu is not None and not o.terms[0].is_sugeno}
    if accu is not None:
        accus.add(accu[0])
    if len(accus) > 1:
        raise UnsupportedError("the outputs accumulate with different ACCU operators; a .fz "
                               "system has one", next(v.accu[1] for _, v in outputs if v.accu))
    mamdani = [(o, v) for o, v in outputs if not o.is_sugeno]
    first = (mamdani or outputs)[0][1]
    assert first.method is not None
    system_defuzz = first.method[0]
    outs = []
    for o, v in outputs:
        assert v.method is not None
        d, dspan = v.method
        if o.is_sugeno and d not in ("weighted_average", "weighted_sum"):
            raise UnsupportedError(f"METHOD {d} needs membership functions; '{v.raw}' has "
                                   "singletons", dspan)
        if not o.is_sugeno and d in ("weighted_average", "weighted_sum"):
            raise UnsupportedError(f"'{v.raw}': METHOD {METHOD_OUT[d]} needs singleton terms",
                                   dspan)
        if o.is_sugeno and system_defuzz not in ("weighted_average", "weighted_sum") \
                and d == "weighted_average":
            d = system_defuzz
        outs.append(o.model_copy(update={"defuzzifier": None if d == system_defuzz else d}))
    st = settings
    model_settings = Settings(and_=st["AND"][0] if "AND" in st else "min",
                        or_=st["OR"][0] if "OR" in st else "max",
                        implication=st["ACT"][0] if "ACT" in st else "min",
                        aggregation=accus.pop() if accus else "max",
                        defuzzifier=system_defuzz)
    system = System(name=name, doc=doc, settings=model_settings,
                    inputs=tuple(i for i, _ in inputs),
                    outputs=tuple(outs), rules=tuple(rules), span=span, name_span=span)
    for o in system.outputs:
        if not o.is_sugeno and exact_obstacle(system, o) is not None:
            losses.append(Loss(
                f"output '{o.name}': FCL's {system.defuzzifier_of(o)} is an integral; "
                f"fuzzydsl samples it at 101 points here ({exact_obstacle(system, o)})",
                o.span, LOST))
    for var in system.inputs:
        if not clamp_is_invisible(var):
            losses.append(unclamped_note(var, "an FCL engine", var.span))
    return Imported(system, losses)

def _infer_range(v: Declared, losses: list[Loss]) -> tuple[float, float]:
    xs: list[float] = []
    assert v.terms is not None
    for t in v.terms:
        if t.shape == "points":
            xs += list(t.params[0::2])
        elif t.shape in ("triangle", "trapezoid", "singleton", "constant", "rectangle"):
            xs += list(t.params)
        else:
            raise UnsupportedError(f"'{v.raw}' has no RANGE and its '{t.shape}' term does "
                                   "not bound one: add RANGE := (low .. high);",
                                   v.block_span or v.span)
    lo, hi = min(xs), max(xs)
    if not lo < hi:
        raise UnsupportedError(f"'{v.raw}' has no RANGE and its terms span no interval",
                               v.block_span or v.span)
    losses.append(Loss(f"'{v.raw}' has no RANGE; [{num(lo)}, {num(hi)}] is taken from "
                            "its terms", v.block_span, NOTE))
    return lo, hi
