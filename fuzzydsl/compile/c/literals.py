"""Numbers, names and comments as C text: the literal of a value in the target type, and the
description of a variable for the header's struct comments."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import CompileError
from ..names import comment_text

FLT_MAX = float(np.finfo(np.float32).max)
MAX_STRING = 4095  # characters in a string literal that C99 guarantees (5.2.4.1)


class Num:
    """Literal formatting for one floating-point type. ``fail(v)`` raises the (located) error
    for a value the type cannot hold: non-finite, or beyond ±FLT_MAX in float."""

    def __init__(self, real: str, fail: Any = None) -> None:
        self.real = real
        self.f = "f" if real == "float" else ""
        self.big = "1e30f" if real == "float" else "1e300"
        self.fail = fail

    def __call__(self, v: float) -> str:
        v = float(v)
        if not math.isfinite(v) or (self.real == "float" and abs(v) > FLT_MAX):
            if self.fail is not None:
                self.fail(v)
            raise CompileError(f"cannot write the number {v:g} as a C {self.real} literal")
        if self.real == "float":
            s = "%.9g" % float(np.float32(v))
        else:
            s = repr(v)
        if not any(c in s for c in ".en"):
            s += ".0"
        return s + self.f

    def fn(self, name: str) -> str:
        return name + self.f


@dataclass
class Var:
    name: str
    cname: str
    describe: str
    low: str
    high: str
    extra: dict[str, Any] = field(default_factory=dict)


def describe(v: Any, kind: str, fallback: float | None = None, clamp: bool = True) -> str:
    parts = [f"{kind} '{comment_text(v.name)}' in [{v.low:g}, {v.high:g}]"]
    if v.unit:
        parts.append(f'unit "{comment_text(v.unit)}"')
    if kind == "input":
        parts.append("clamped" if clamp else "out of range: no-rule values")
    if fallback is not None:
        parts.append(f"no rule: {fallback:g}")
    return ", ".join(parts)

