"""A chain input feeds inputs of different ranges.

## What it does
Reports a chain input (`input e -> a.e, b.e`) whose targets do not all have the range of the
first one.

## Why it matters
The chain's input takes the range of its first target (the lookup table is built over it, and
the C header states it); a target with another range clamps, or refuses, values the first
accepts, or never sees part of its own range. Usually the two systems were designed for
different scalings of the same signal.

## Example
```
input e -> tuner.e, nav.e     # tuner.e is [-1, 1], nav.e is [-3.2, 3.2]
```

## How to fix
Give the inputs one range, or put a system in between that rescales.
"""

from __future__ import annotations

from typing import Any, Iterator

from ..diagnostic import Diagnostic
from ..registry import declare

declare("FZ602", "chain-input-ranges-differ", "warning", __name__)


def find(chain: Any) -> Iterator[Diagnostic]:
    for ci in chain.inputs:
        first = chain.variable(ci.targets[0])
        for t in ci.targets[1:]:
            var = chain.variable(t)
            if (var.low, var.high) != (first.low, first.high):
                yield Diagnostic("FZ602", "warning",
                                 f"chain input '{ci.name}' has the range [{first.low:g}, "
                                 f"{first.high:g}] of {ci.targets[0]}, but {t} is "
                                 f"[{var.low:g}, {var.high:g}]", t.span, chain.path,
                                 fix="give the inputs one range", name="chain-input-ranges-differ")
