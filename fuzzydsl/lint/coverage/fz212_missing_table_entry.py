r"""A table that lacks a row, a column, or a stack of tables that lacks a layer.

## What it does
Reports, once per missing label, a table whose rows or columns do not list every term of their
input (span: the row or column variable in the table's head), and a stack of tables
(`table e \ de when d is X`) with no table for some term of `d` (span: the `when` variable),
when no other rule covers the combinations that leaves open. The message counts the uncovered
combinations; the witness is the first of them.

## Why it matters
A whole row or column of combinations falls to the outputs' defaults: the rule base does not
cover its input space. An error.

## Example
```
table e \ ed -> u {
          N   Z   P
    N     PB  PS  Z
    P     Z   NS  NB      # no row for e is Z
}
```

## How to fix
Add the row (column, table), or rules that cover its combinations.
"""

from __future__ import annotations

from typing import Iterator

from ..context import Context, Gap
from ..diagnostic import Diagnostic
from ..evaluate import seq
from ..registry import check


@check("FZ212", "missing-table-entry", "error")
def missing_table_entry(ctx: Context) -> Iterator[Diagnostic]:
    groups: dict[tuple[int, str, str, int], list[Gap]] = {}
    for g in ctx.gaps:
        if g.kind not in ("row", "column", "when"):
            continue
        assert g.table is not None  # a row, column or when gap is a table's
        t = ctx.system.tables[g.table]
        var = {"row": t.row_variable, "column": t.column_variable, "when": t.when_variable}[g.kind]
        assert var is not None  # a 'when' gap comes from a stack, which has a when variable
        groups.setdefault((g.table, g.kind, var.value, g.combo[ctx.index[var.value]]), []).append(g)
    for (ti, kind, name, k), gaps in groups.items():
        t = ctx.system.tables[ti]
        term = ctx.inputs[ctx.index[name]].terms[k].name
        outs = sorted({o for g in gaps for o in g.outputs}, key=[o.value for o in t.outputs].index)
        what = {"row": f"the table has no row for {name} is {term}",
                "column": f"the table has no column for {name} is {term}",
                "when": f"the stack of tables has no table for {name} is {term}"}[kind]
        n = len(gaps)
        yield ctx.diag(
            "FZ212",
            f"{what}: {n} combination{'s' if n > 1 else ''} without a rule for {seq(outs)} "
            f"(first: {ctx.combo_text(gaps[0].combo)})",
            gaps[0].span or t.span, witness=ctx.combo_point(gaps[0].combo),
            fix=f"add the {kind if kind != 'when' else 'table'} for {name} is {term}")
