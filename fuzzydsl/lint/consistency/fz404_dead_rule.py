"""A rule that can never fire.

## What it does
Reports a rule with weight 0, and a rule whose antecedent is 0 at every point of the input
space: `x is A and x is B` with A and B disjoint, `x is not T` where T is 1 over the whole
universe, a term that is 0 everywhere in the range. The largest firing strength is bounded from
above (exactly for an `and` of propositions on different inputs: each input's part is evaluated
on a dense grid of its universe, and the t-norm is monotone); a rule is reported only when that
bound is 0, so a report is never a false alarm.

## Why it matters
A dead rule is code that does nothing while looking like it does something; usually a term name
is wrong. A warning.

## Example
```
if e is NB and e is PB then u is Z      # NB and PB never overlap
```

## How to fix
Correct the antecedent (or remove the rule; give it a weight above 0 if it was disabled by
mistake).
"""

from __future__ import annotations

from functools import reduce
from typing import Iterator

import numpy as np

from ...model import And, Expression, Is, Not
from ..context import AntecedentKey, Context, antecedent_key
from ..diagnostic import Diagnostic
from ..evaluate import SNORMS, TNORMS, activation, variables_of
from ..registry import check


#: antecedent_key -> (lower, upper) bound of its activation
Memo = dict[AntecedentKey, tuple[float, float]]


def bounds(ctx: Context, expr: Expression, memo: Memo | None = None,
           ops: tuple[str, str] | None = None) -> tuple[float, float]:
    """(lower bound of the smallest, upper bound of the largest) activation over the input space,
    with the rule block's operators ``ops`` (and, or; default the system's)."""
    memo = {} if memo is None else memo
    settings = ctx.system.settings
    ops = ops or (settings.and_, settings.or_)
    names = variables_of(expr)
    if len(names) == 1:
        key = antecedent_key(expr)
        if key not in memo:
            (name,) = names
            a = activation(ctx.system, expr, {name: ctx.grid(name)}, ops=ops)
            memo[key] = (float(np.min(a)), float(np.max(a)))
        return memo[key]
    if isinstance(expr, Not):
        lo, hi = bounds(ctx, expr.operand, memo, ops)
        return 1.0 - hi, 1.0 - lo
    assert not isinstance(expr, Is)
    norm = TNORMS[ops[0]] if isinstance(expr, And) else SNORMS[ops[1]]
    parts: list[tuple[float, float]] = []
    if isinstance(expr, And):
        # the propositions on one input are evaluated together, exactly, on its grid
        by_var: dict[str, list[Expression]] = {}
        for op in expr.operands:
            vs = variables_of(op)
            if len(vs) == 1:
                by_var.setdefault(next(iter(vs)), []).append(op)
            else:
                parts.append(bounds(ctx, op, memo, ops))
        for name, group in by_var.items():
            if len(group) == 1:
                parts.append(bounds(ctx, group[0], memo, ops))
                continue
            a = reduce(norm, [activation(ctx.system, op, {name: ctx.grid(name)}, ops=ops)
                              for op in group])
            parts.append((float(np.min(a)), float(np.max(a))))
    else:
        parts = [bounds(ctx, op, memo, ops) for op in expr.operands]
    lo = reduce(norm, [np.float64(p[0]) for p in parts])
    hi = reduce(norm, [np.float64(p[1]) for p in parts])
    return float(lo), float(hi)


@check("FZ404", "dead-rule", "warning")
def dead_rule(ctx: Context) -> Iterator[Diagnostic]:
    memos: dict[int, Memo] = {}  # one per rule block: each has its own operators
    for r in ctx.system.rules:
        memo = memos.setdefault(r.block, {})
        if r.weight == 0:
            yield ctx.diag("FZ404", "this rule can never fire: its weight is 0",
                           r.span,
                           fix="remove the rule, or give it a weight above 0")
            continue
        and_, or_, _ = ctx.system.block_ops(r.block)
        _, hi = bounds(ctx, r.antecedent, memo, (and_, or_))
        if hi <= 1e-12:
            yield ctx.diag(
                "FZ404", "this rule can never fire: its antecedent is 0 at every point of the "
                "input space", r.span,
                fix="check the antecedent: its terms never hold together, or are 0 in the range")
