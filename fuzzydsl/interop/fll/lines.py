"""An FLL file's ``key: value`` lines, grouped in blocks (Engine, InputVariable, OutputVariable,
RuleBlock), and how a value is read as a number."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ...model import Span
from ..common import finite


@dataclass
class Line:
    key: str
    value: str
    line: int
    key_span: Span
    value_span: Span
    comment: str = ""
    offset: int = 0  # character offset of the value's first character within its line
    line_start: int = 0


@dataclass
class Block:
    kind: str  # Engine, InputVariable, OutputVariable, RuleBlock
    head: Line
    lines: list[Line] = field(default_factory=list)

    def get(self, key: str) -> Line | None:
        found = [l for l in self.lines if l.key == key]
        return found[-1] if found else None

    def need(self, key: str) -> Line:
        """The last line for ``key`` where the caller knows there is one (a check of its value
        just passed)."""
        found = self.get(key)
        assert found is not None, key
        return found

    def all(self, key: str) -> list[Line]:
        return [l for l in self.lines if l.key == key]




def number(text: str, span: Span) -> float:
    """A number; ``nan`` too (fuzzylite's 'no value', e.g. ``default: nan``): whoever
    takes it decides, and ``formats.require_finite`` refuses any left in the model."""
    if text.lower() in ("nan", "-nan", "+nan"):
        return math.nan
    return finite(text, span)
