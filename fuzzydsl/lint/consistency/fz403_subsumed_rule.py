"""A rule made redundant by a more general one with the same consequents.

## What it does
Reports a rule B when another rule A concludes at least B's consequents, with at least B's
weight, and A's antecedent is more general: B is `A and something more` (more precisely: read as
an `or` of `and`-clauses, every clause of B contains every proposition of some clause of A; `or`
clauses are only compared when `or = max`). The t-norm never exceeds its operands, so B never
fires more than A and adds nothing under max aggregation.

## Why it matters
The specific rule looks like it refines the general one, but it concludes the same thing; often
one of its consequents was meant to differ. A warning.

## Example
```
if e is NB then dKp is PB
if e is NB and ed is Z then dKp is PB       # subsumed by the rule above
```

## How to fix
Delete the specific rule, or give it the consequent it was meant to have.
"""

from __future__ import annotations

from itertools import combinations, product
from typing import Iterator

from ...model import Expression, Is, Not, Or
from ..context import AntecedentKey, Context, antecedent_key
from ..diagnostic import Diagnostic, Related
from ..registry import check
from ._same import where

#: an `and` of literals, each an ``antecedent_key``
Clause = frozenset[AntecedentKey]

MAX_CLAUSES = 64


def clauses(expr: Expression, or_is_max: bool) -> list[Clause] | None:
    """The antecedent as an `or` of `and`-clauses of literals, or None when it is not one (or too
    large). A `not` of a compound is an opaque literal."""
    if isinstance(expr, (Is, Not)):
        return [frozenset([antecedent_key(expr)])]
    parts: list[list[Clause]] = []
    for op in expr.operands:
        part = clauses(op, or_is_max)
        if part is None:
            return None
        parts.append(part)
    if isinstance(expr, Or):
        if not or_is_max:
            return None
        out = [c for p in parts for c in p]
    else:
        out = [Clause().union(*combo) for combo in product(*parts)]
    return out if len(out) <= MAX_CLAUSES else None


def more_general(a: list[Clause], b: list[Clause]) -> bool:
    """Every clause of b contains some clause of a (so b ≤ a pointwise)."""
    return all(any(ca <= cb for ca in a) for cb in b)


@check("FZ403", "subsumed-rule", "warning")
def subsumed_rule(ctx: Context) -> Iterator[Diagnostic]:
    rules = ctx.system.rules
    or_is_max = ctx.system.settings.or_ == "max"
    forms = [clauses(r.antecedent, or_is_max) for r in rules]
    keys = [antecedent_key(r.antecedent) for r in rules]
    cons = [frozenset((c.variable, c.term) for c in r.consequents) for r in rules]
    index = _ClauseIndex(forms)
    for j, b in enumerate(rules):
        form = forms[j]
        if form is None or b.weight == 0:  # weight 0: FZ404
            continue
        for i in index.candidates(form):  # in rule order: the first match is reported
            a = rules[i]
            if i == j or keys[i] == keys[j] or a.weight < b.weight:
                continue
            if not cons[j] <= cons[i] or not more_general(forms[i], forms[j]):  # type: ignore[arg-type]
                continue
            if i > j and cons[i] == cons[j] and more_general(forms[j], forms[i]):  # type: ignore[arg-type]
                continue  # equivalent rules: reported at the later one only
            yield ctx.diag(
                "FZ403",
                f"this rule is subsumed by {where(a)}: that rule is more general and concludes "
                "the same, so this one never adds anything",
                b.span, related=(Related(a.span, "the more general rule"),),
                fix="delete this rule, or give it the consequent it was meant to have")
            break


MAX_SUBSETS_LITERALS = 12  # clauses longer than this are matched by a scan of every rule


class _ClauseIndex:
    """The rules that could be more general than a given one, without comparing all pairs.

    A more general rule A has, for B's first clause, some clause that is a subset of it; so
    the candidates are the rules owning a clause equal to one of the subsets of that clause
    (a clause has few literals). That keeps FZ403 near-linear on 10,000-rule files, where
    comparing every pair took most of a minute.
    """

    def __init__(self, forms: list[list[Clause] | None]) -> None:
        self.count = len(forms)
        self.owners: dict[Clause, list[int]] = {}
        for i, form in enumerate(forms):
            for clause in form or ():
                self.owners.setdefault(clause, []).append(i)

    def candidates(self, form: list[Clause]) -> list[int]:
        if not form:
            return []
        first = min(form, key=len)  # every clause must be covered; the shortest has fewest subsets
        if len(first) > MAX_SUBSETS_LITERALS:
            return list(range(self.count))
        literals = list(first)
        found: set[int] = set()
        for size in range(len(literals) + 1):
            for subset in combinations(literals, size):
                found.update(self.owners.get(frozenset(subset), ()))
        return sorted(found)
