r"""A `-` cell (or `-` slot) of a table whose combination no other rule covers.

## What it does
Reports each table cell written `-` (all outputs) or with a `-` slot (`PB/-`: no rule for the
second output) when no other rule covers that combination for that output. The span is the cell
(or the slot); the witness is the row and column terms' peaks.

## Why it matters
A `-` says "no rule here", but the controller still meets that combination: there the output
takes its `default`. Most often a `-` is a cell somebody deleted or has not written yet, so it
is an error. A gap that is really wanted is marked as such, with its reason, on the row:
`NB   PB/NB  -  PM/NM   # noqa: FZ211 the tuner holds its gains here`.

## Example
```
table e \ ed -> dKp / dKi {
          N      Z      P
    N     PB/NB  -      Z/Z
    ...
```

## How to fix
Fill the cell, or suppress it with a `# noqa: FZ211` comment that says why it is empty.
"""

from __future__ import annotations

from typing import Iterator

from ..context import Context
from ..diagnostic import Diagnostic
from ..evaluate import seq
from ..registry import check


@check("FZ211", "empty-cell", "error")
def empty_cell(ctx: Context) -> Iterator[Diagnostic]:
    for g in ctx.gaps:
        if g.kind != "cell":
            continue
        assert g.table is not None and g.span is not None  # a cell's gap has both
        t = ctx.system.tables[g.table]
        row = ctx.inputs[ctx.index[t.row_variable.value]]
        col = ctx.inputs[ctx.index[t.column_variable.value]]
        r, c = g.combo[ctx.index[row.name]], g.combo[ctx.index[col.name]]
        where = f"{row.name} is {row.terms[r].name}, {col.name} is {col.terms[c].name}"
        yield ctx.diag(
            "FZ211",
            f"table cell {where} is '-': no rule gives {seq(g.outputs)} at "
            f"{ctx.combo_text(g.combo)}",
            g.span, witness=ctx.combo_point(g.combo),
            fix="fill the cell, or mark it deliberate with '# noqa: FZ211 <reason>' on its row")
