"""What a tune may move: numbers of a ``.fz`` file addressed by path, and how they are written back.

Paths (DESIGN.md "tuning edits numbers, not text"):

* ``VAR.TERM.a`` … ``VAR.TERM.d`` (or ``VAR.TERM.0`` …): one parameter of a membership function
  (for ``linear(c1, …, cn, c0)`` the letters follow the written order);
* ``VAR.TERM``: the term's **position**: every parameter shifted by the same amount;
* ``rules[i].weight``: the weight of free rule ``i`` (0-based, in file order), where it is written.

Natural bounds: the variable's universe; for the slope ``c_i`` of a ``linear`` consequent,
±10 × (output range / range of input i); a weight [0, 1]. A spec may narrow them, never widen.

A moved number drags along the numbers of the same variable that had the same value
(``tie = true``, the default), so the shared breakpoints of a partition stay shared and a
partition stays a partition. Only numbers written in the source can move: a term made by
``partition(...)`` has none, and a path to one is refused with its location.

The tuned text is the original text with only the moved numbers replaced, each written by
:func:`fuzzydsl.printer.number`; comments, layout and every untouched number stay as written.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Sequence

from ..model import System, Term, Variable
from ..printer import number

_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_LETTERS = "abcdefghijklmnopqrstuvwxyz"
_RULE = re.compile(r"^rules\[(\d+)\]\.weight$")


class PathError(ValueError):
    """A parameter path that names nothing movable (the message says why)."""


@dataclass(frozen=True)
class Slot:
    """One written number: its character range in the source and its value."""

    start: int
    end: int
    value: float


@dataclass(frozen=True)
class Parameter:
    """A movable quantity of one file: the slots it sets, how (``shift``: value + delta to every
    slot; else the value itself) and its natural bounds (the variable's universe)."""

    path: str
    slots: tuple[Slot, ...]
    x0: float
    lo: float
    hi: float
    shift: bool = False

    def values(self, x: float) -> list[float]:
        return [s.value + (x - self.x0) if self.shift else x for s in self.slots]


def _term_slots(text: str, term: Term) -> list[Slot]:
    """The written numbers of a term definition ``shape(n1, n2, …)``, in order."""
    src = text[term.span.start:term.span.end]
    open_ = src.find("(")
    out = [Slot(term.span.start + m.start(), term.span.start + m.end(), float(m.group()))
           for m in _NUMBER.finditer(src, open_ + 1)] if open_ >= 0 else []
    return out


def _find_variable(system: System, name: str) -> Variable:
    for v in (*system.inputs, *system.outputs):
        if v.name == name:
            return v
    known = ", ".join(v.name for v in (*system.inputs, *system.outputs))
    raise PathError(f"no variable '{name}' in system '{system.name}' (variables: {known})")


def _find_term(v: Variable, name: str) -> Term:
    for t in v.terms:
        if t.name == name:
            return t
    raise PathError(f"no term '{name}' in '{v.name}' (terms: {', '.join(v.term_names)})")


def _index(part: str, term: Term) -> int:
    if term.shape == "function":  # its one parameter is the formula's key, not a number written
        raise PathError(f"function term '{term.name}' has no parameters to tune: its numbers "
                        "are inside its formula")
    if part.isdigit():
        i = int(part)
    elif len(part) == 1 and part in _LETTERS:
        i = _LETTERS.index(part)
    else:
        raise PathError(f"'{part}' is not a parameter index (a, b, c, … or 0, 1, 2, …)")
    if i >= len(term.params):
        raise PathError(f"{term.shape} '{term.name}' has {len(term.params)} parameters; there is no '{part}'")
    return i


def resolve(system: System, text: str, path: str, tie: bool = True) -> Parameter:
    """The :class:`Parameter` at ``path`` in ``system`` (parsed from ``text``); PathError if none."""
    m = _RULE.match(path)
    if m:
        i = int(m.group(1))
        if i >= len(system.rules):
            raise PathError(f"rules[{i}]: the system has {len(system.rules)} rules")
        r = system.rules[i]
        if r.cell is not None:
            raise PathError(f"rules[{i}] is a table cell; only free rules carry a weight")
        src = text[r.span.start:r.span.end]
        w = re.search(r"\bweight\s+(" + _NUMBER.pattern + r")", src)
        if w is None:
            raise PathError(f"rules[{i}] has no written weight; write 'weight 1' at its end to let it move")
        s = Slot(r.span.start + w.start(1), r.span.start + w.end(1), r.weight)
        return Parameter(path, (s,), r.weight, 0.0, 1.0)
    parts = path.split(".")
    if len(parts) not in (2, 3):
        raise PathError(f"'{path}' is not VAR.TERM, VAR.TERM.PARAM or rules[i].weight")
    v = _find_variable(system, parts[0])
    t = _find_term(v, parts[1])
    if t.partition is not None:
        raise PathError(f"'{v.name}.{t.name}' is made by partition({t.partition}): its numbers are not written; "
                        "write the terms out to tune them")
    slots = _term_slots(text, t)
    if len(slots) != len(t.params) or any(s.value != p for s, p in zip(slots, t.params)):
        raise PathError(f"'{v.name}.{t.name}': cannot locate its written numbers")
    if len(parts) == 2:
        low = v.low - min(t.params) if not t.is_sugeno else -abs(v.high - v.low)
        high = v.high - max(t.params) if not t.is_sugeno else abs(v.high - v.low)
        return Parameter(path, tuple(slots), 0.0, low, high, shift=True)
    i = _index(parts[2], t)
    own = slots[i]
    lo, hi = v.low, v.high
    if t.is_sugeno and t.shape == "linear" and i < len(system.inputs):
        # a slope: it may turn the whole input range into at most 10 output ranges
        u = system.inputs[i]
        lo = -(hi - lo) * 10.0 / (u.high - u.low)
        hi = -lo
    group = [own]
    if tie and not t.is_sugeno:
        for other in v.terms:
            if other.partition is None and not other.is_sugeno:
                group += [s for s in _term_slots(text, other) if s.value == own.value and s != own]
    return Parameter(path, tuple(group), own.value, lo, hi)


@dataclass
class Edit:
    """The moved numbers of one file: slot → new value (later parameters win on a shared slot)."""

    values: dict[tuple[int, int], float] = field(default_factory=dict)

    def set(self, p: Parameter, x: float) -> None:
        for s, val in zip(p.slots, p.values(x)):
            self.values[(s.start, s.end)] = val


def apply(text: str, params: Sequence[Parameter], xs: Sequence[float]) -> str:
    """``text`` with each parameter at its value; every other character unchanged. A number whose
    value did not change keeps its original spelling."""
    edit = Edit()
    for p, x in zip(params, xs):
        edit.set(p, x)
    out, pos = [], 0
    for (a, b), val in sorted(edit.values.items()):
        out.append(text[pos:a])
        old = text[a:b]
        out.append(old if float(old) == val else number(_tidy(val)))
        pos = b
    out.append(text[pos:])
    return "".join(out)


def _tidy(x: float) -> float:
    """Round to 6 significant digits: a tuned breakpoint reads 0.73412, not 0.7341187330911327;
    the rounding (< 1e-6 relative) is far below what a sweep can tell apart."""
    return float(f"{x:.6g}") + 0.0
