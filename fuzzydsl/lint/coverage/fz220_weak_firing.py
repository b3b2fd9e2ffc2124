"""A point of the input space where the strongest rule for an output fires below ε.

## What it does
Samples the input space on the grid of term peaks and the midpoints between neighbouring peaks
(every input crossed with every other; above 20,000 points a fixed-seed random subset), computes
each rule's firing strength there with the system's own `and`/`or` operators, hedges and rule
weights, and reports, for each output, the points where the strongest rule concluding it fires
below ε (default 0.5). Points where FZ210/FZ211/FZ212 already report a missing combination (of
the terms most active there) are left out. Reported at the strongest rule there (or the `system`
name when none fires), the first 10 points per output one by one, the rest counted; the witness is
the point.

## Why it matters
Every combination may have its rule and the output still rest on weak evidence: a hedge
(`very A`), a product t-norm between two half-active terms (0.5 · 0.5 = 0.25), a small weight, or
terms that cross low. There the output is pulled towards whatever fires and the default gains
weight. A warning.

## Example
```
system s { and = prod }
...
if e is N and ed is N then u is N      # at the crossing of N and Z on both inputs: 0.25
```

## How to fix
Use `and = min`, let terms cross at μ ≥ ε, remove the hedge or raise the weight — or lower ε.
"""

from __future__ import annotations

from typing import Iterator

import numpy as np

from ..context import TOL, Context
from ..diagnostic import Diagnostic
from ..evaluate import fmt_num, fmt_point, mu
from ..registry import check

MAX_LISTED = 10


@check("FZ220", "weak-firing", "warning")
def weak_firing(ctx: Context) -> Iterator[Diagnostic]:
    system = ctx.system
    pts = ctx.sample_points
    if not pts or not system.rules:
        return
    n = len(next(iter(pts.values())))
    strongest = ctx.sample_strongest
    for out in system.outputs:
        if out.name not in strongest:
            continue  # FZ503 says the output is never concluded
        best, who = strongest[out.name]
        weak = best < ctx.epsilon - TOL
        weak &= ~_reported(ctx, out.name, n)
        points = np.flatnonzero(weak)
        for k in points[:MAX_LISTED]:
            point = {name: float(v[k]) for name, v in pts.items()}
            rule = system.rules[int(who[k])] if best[k] > 0 else None
            span = rule.span if rule is not None else system.name_span
            by = f" (line {rule.span.line})" if rule is not None else ""
            yield ctx.diag(
                "FZ220",
                f"at {fmt_point(point)} the strongest rule for {out.name}{by} fires only "
                f"{fmt_num(best[k])} < ε = {fmt_num(ctx.epsilon)}",
                span, witness=point,
                fix="let the terms cross at μ ≥ ε, use and = min, or add a rule for this region")
        if len(points) > MAX_LISTED:
            k = points[MAX_LISTED]
            point = {name: float(v[k]) for name, v in pts.items()}
            rest = len(points) - MAX_LISTED
            yield ctx.diag("FZ220", f"... and {rest} more sample point{'s' if rest > 1 else ''} "
                           f"where {out.name} fires below ε (the next: {fmt_point(point)})",
                           system.name_span, witness=point)


def _reported(ctx: Context, output: str, n: int) -> np.ndarray:
    """Sample points where one of the most active term combinations has no rule at all (those
    are the completeness checks' findings, not weak firing)."""
    skip = np.zeros(n, dtype=bool)
    if not ctx.enumerable:
        return skip
    holes = np.argwhere(ctx.uncovered[output])
    if not len(holes):
        return skip
    tops = []
    for v in ctx.inputs:
        m = np.vstack([mu(t, ctx.sample_points[v.name]) for t in v.terms])
        tops.append(m >= m.max(axis=0) - 1e-9)  # terms × points
    for combo in holes:
        hit = np.ones(n, dtype=bool)
        for j, k in enumerate(combo):
            hit &= tops[j][k]
        skip |= hit
    return skip
