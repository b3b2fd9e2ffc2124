"""An output feeds an input whose range does not cover the output's range.

## What it does
For each connection `a.y -> b.x` of a chain, compares the range of output `y` with the range of
input `x`, and reports the part of `y`'s range that `x`'s range leaves out.

## Why it matters
A value outside an input's range is clamped to its end (the next system sees the end, however
far beyond it the value was), or, where the input says `out_of_range error`, refused at run
time. Either way the chain does not do what its diagrams suggest. A warning when the input
clamps, an error when it refuses.

## Example
```
output dKp [-0.3, 0.3] { ... }        # in system tuner
input kp [0, 0.2] { ... }              # in system pi
chain c { tuner.dKp -> pi.kp ... }     # dKp below 0 or above 0.2 is clamped
```

## How to fix
Widen the input's range (and its terms) to the output's, or narrow the output's range.
"""

from __future__ import annotations

from typing import Any, Iterator

from ..diagnostic import Diagnostic
from ..registry import declare

declare("FZ601", "chain-range-not-covered", "warning", __name__)


def find(chain: Any) -> Iterator[Diagnostic]:
    for link in chain.links:
        out = chain.variable(link.source)
        for t in link.targets:
            var = chain.variable(t)
            if var.low <= out.low and out.high <= var.high:
                continue
            left = [f"[{out.low:g}, {min(out.high, var.low):g})" if out.low < var.low else "",
                    f"({max(out.low, var.high):g}, {out.high:g}]" if out.high > var.high else ""]
            gap = " and ".join(p for p in left if p)
            system = chain.systems[t.system]
            refuse = (var.out_of_range or system.settings.out_of_range or "clamp") == "error"
            what = "refused at run time (out_of_range = error)" if refuse else \
                f"clamped to [{var.low:g}, {var.high:g}]"
            yield Diagnostic("FZ601", "error" if refuse else "warning",
                             f"{link.source} can be {gap}, outside the range [{var.low:g}, "
                             f"{var.high:g}] of {t}: such values are {what}", t.span,
                             chain.path, fix=f"widen {t}'s range to [{out.low:g}, {out.high:g}] "
                             "or narrow the output's", name="chain-range-not-covered")
