"""A combination of input terms that no rule covers.

## What it does
Enumerates every combination of input terms (one term per input) and, for each output, asks
whether some rule concluding that output covers it. A rule covers a combination when its
antecedent holds with each input at the named term, read crisply: `x is A` holds of the
combination exactly when x's term is A, `x is not A` when it is any other term, `and`/`or`/`not`
as in logic, and an input the rule does not mention matches all of its terms. Rules with weight
0 cover nothing. Combinations that belong to a table are reported there (FZ211 for a `-` cell,
FZ212 for a missing row, column or table); this rule reports the others, at the `system` name,
with the first 20 combinations listed one by one and the rest counted. The witness puts every
input at the peak of its term.

Term grids above 1,000,000 combinations are not enumerated.

## Why it matters
At the witness no rule concludes the output, so the output falls to its `default`: the rule base
does not cover its input space. This is an error; a base that is incomplete on purpose says so
with `# fuzzyc: noqa: FZ210 <reason>`.

## Example
```
if e is N then u is N
# nothing for e is Z or e is P
```

## How to fix
Add rules for the listed combinations, or a broader rule (one that leaves an input out covers all
of its terms).
"""

from __future__ import annotations

from typing import Iterator

from ..context import Context
from ..diagnostic import Diagnostic
from ..evaluate import seq
from ..registry import check

MAX_LISTED = 20


@check("FZ210", "missing-rule", "error")
def missing_rule(ctx: Context) -> Iterator[Diagnostic]:
    gaps = [g for g in ctx.gaps if g.kind == "none"]
    for g in gaps[:MAX_LISTED]:
        yield ctx.diag(
            "FZ210",
            f"no rule covers {ctx.combo_text(g.combo)} (for {seq(g.outputs)})",
            g.span or ctx.system.name_span, witness=ctx.combo_point(g.combo),
            fix="add a rule for this combination, or widen a rule that is close to it")
    if len(gaps) > MAX_LISTED:
        rest = len(gaps) - MAX_LISTED
        g = gaps[MAX_LISTED]
        yield ctx.diag(
            "FZ210", f"... and {rest} more combination{'s' if rest > 1 else ''} no rule covers "
            f"(the next: {ctx.combo_text(g.combo)})", g.span or ctx.system.name_span, witness=ctx.combo_point(g.combo))
