"""An interval type-2 term whose lower membership function rises above its upper one.

## What it does
Samples each type-2 term (one with ``lower=shape(...)``) of every variable on the variable's
lint grid (its breakpoints included) and reports the first point where the lower degree exceeds
the upper one. The witness is that point. Lagged and scaled lower MFs (``lower_scale``,
``lower_lag``) stay under the upper one by construction and are never reported.

## Why it matters
An interval type-2 degree is the interval [lower, upper]: a lower end above the upper one is no
interval, so the footprint of uncertainty is not a set, type reduction loses its meaning (its
"lower" set is then not below the "upper" one) and MATLAB refuses such a membership function.
An error.

## Example
```
input x [0, 1] {
    Near = triangle(0, 0.5, 1, lower=triangle(0, 0.6, 1))
}
```

## How to fix
Make the lower shape lie inside the upper one (narrower, or scaled down with ``lower_scale``).
"""

from __future__ import annotations

from typing import Iterator

import numpy as np

from ...membership import evaluate as membership
from ...type2.fou import lower_mu
from ..context import Context
from ..diagnostic import Diagnostic
from ..evaluate import fmt_num
from ..registry import check

TOLERANCE = 1e-12  # rounding of the lower shape's own formula, not a real excess


@check("FZ320", "lower-above-upper", "error")
def lower_above_upper(ctx: Context) -> Iterator[Diagnostic]:
    for var in ctx.mamdani_variables():
        x = ctx.grid(var.name)
        for term in var.terms:
            if term.lower is None or term.lower.shape is None:
                continue
            extra = [p for p in term.lower.params if var.low <= p <= var.high]
            xs = np.unique(np.concatenate([x, np.asarray(extra, dtype=float)]))
            up = membership(term.shape, term.params, xs)
            low = lower_mu(term, xs, up)
            over = np.flatnonzero(low > up + TOLERANCE)
            if len(over) == 0:
                continue
            k = int(over[np.argmax(low[over] - up[over])])
            yield ctx.diag(
                "FZ320",
                f"the lower membership function of '{term.name}' ({var.name}) rises above its "
                f"upper one: {fmt_num(float(low[k]))} > {fmt_num(float(up[k]))} at "
                f"{var.name} = {fmt_num(float(xs[k]))}",
                term.lower.span, witness={var.name: float(xs[k])},
                fix="make the lower shape lie inside the upper one, or scale it down with "
                    "lower_scale")
