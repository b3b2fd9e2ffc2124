"""Shared by FZ401 and FZ402: pairs of rules with the same antecedent."""

from __future__ import annotations

from typing import Iterator

from ...model import Rule
from ..context import AntecedentKey, Context, antecedent_key


def same_antecedent(ctx: Context) -> Iterator[tuple[Rule, Rule]]:
    """(earlier, later) for every later rule whose antecedent equals an earlier one's (once per
    later rule: the first earlier match)."""
    seen: dict[AntecedentKey, Rule] = {}
    for r in ctx.system.rules:
        key = antecedent_key(r.antecedent)
        if key in seen:
            yield seen[key], r
        else:
            seen[key] = r


def conflicts(a: Rule, b: Rule) -> list[tuple[str, str, str]]:
    """(output, a's term, b's term) for every output both conclude with different terms."""
    ta = {c.variable: c.term for c in a.consequents}
    return [(c.variable, ta[c.variable], c.term) for c in b.consequents
            if c.variable in ta and ta[c.variable] != c.term]


def where(rule: Rule) -> str:
    if rule.cell is not None:
        return f"the table cell {rule.cell.row}/{rule.cell.column} at line {rule.span.line}"
    return f"the rule at line {rule.span.line}"
