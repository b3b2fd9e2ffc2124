"""MATLAB ``.fis`` files of interval type-2 systems (``mamfistype2``, ``sugfistype2``).

What a type-2 file adds to a type-1 one, as this module reads and writes it:

    [System]  Type='mamdanitype2' (or 'sugenotype2') and TypeReductionMethod='karnikmendel'
              ('ekm', 'iasc', 'eiasc');
    MFs       one more vector after the parameters: [LowerScale LowerLag] or
              [LowerScale LowerLag(left) LowerLag(right)], e.g.
              MF1='near':'trimf',[0 0.5 1],[0.8 0.1 0.1]

A line without that vector in a type-2 file is a type-1 MF (lower = upper). An explicit lower
shape (``lower=triangle(...)``) has no MATLAB form: writing one is a loss, refused unless allowed.
Sugeno outputs (constant, linear) stay type-1, as in MATLAB.
"""

from __future__ import annotations

import re
from typing import Callable

from ..errors import FuzzySyntaxError, FuzzyValueError, Span
from ..model import System, Term, span_of
from .fou import Lower, is_type2

#: TypeReductionMethod ↔ type_reduction
READ_REDUCTION = {"karnikmendel": "karnik_mendel", "ekm": "ekm", "iasc": "iasc", "eiasc": "eiasc"}
WRITE_REDUCTION = {v: k for k, v in READ_REDUCTION.items()}


def read_kind(kind: str) -> tuple[str, bool]:
    """('mamdani' | 'sugeno' | other, is type-2) of a ``Type=`` value, lower-cased."""
    if kind in ("mamdanitype2", "sugenotype2"):
        return kind[: -len("type2")], True
    return kind, False


def read_reduction(value: str, span: Span) -> str:
    method = READ_REDUCTION.get(value.lower())
    if method is None:
        raise FuzzyValueError(f"TypeReductionMethod '{value}' is not supported: fuzzydsl reads "
                              f"{', '.join(repr(k) for k in READ_REDUCTION)} (a custom MATLAB "
                              "function cannot be imported)", span)
    return method


def read_lower(rest: str, span: Span, vector: Callable[..., list[float]]) -> Lower | None:
    """The lower MF vector that may follow an MF's parameters (``rest`` is what follows them)."""
    if not rest.strip():
        return None
    m = re.fullmatch(r"\s*,\s*(\[[^\]]*\])\s*", rest)
    if not m:
        raise FuzzySyntaxError(f"unexpected '{rest.strip()}' after the parameters (a type-2 MF "
                               "takes [LowerScale LowerLag])", span)
    v = vector(m.group(1), span, "the lower MF")
    if len(v) not in (2, 3):
        raise FuzzyValueError(f"a type-2 MF's lower vector is [LowerScale LowerLag] or "
                              f"[LowerScale LowerLag LowerLag]; got {len(v)} numbers", span)
    lag = (v[1], v[1]) if len(v) == 2 else (v[1], v[2])
    return Lower(scale=v[0], lag=lag, span=span_of(span))


def system_type(system: System, sugeno: bool) -> list[str]:
    """The [System] lines a type-2 system adds (none for type-1)."""
    if not is_type2(system):
        return []
    return [f"TypeReductionMethod='{WRITE_REDUCTION[system.settings.type_reduction]}'"]


def type_name(system: System, sugeno: bool) -> str:
    base = "sugeno" if sugeno else "mamdani"
    return base + ("type2" if is_type2(system) else "")


def lower_vector(system: System, term: Term) -> tuple[str, str | None]:
    """(the text to append to an MF line, a loss message or None)."""
    if not is_type2(system) or term.shape in ("constant", "linear"):
        return "", None
    lw = term.lower
    if lw is None:
        return ",[1 0]", None
    def num(x: float) -> str:
        return format(x, ".17g")
    loss = None
    if lw.shape is not None:
        loss = (f"term '{term.name}': an explicit lower MF ({lw.shape}) has no MATLAB form; "
                f"written as LowerScale {num(lw.scale)} of the upper MF")
    left, right = lw.lag if lw.shape is None else (0.0, 0.0)
    lags = num(left) if left == right else f"{num(left)} {num(right)}"
    return f",[{num(lw.scale)} {lags}]", loss
