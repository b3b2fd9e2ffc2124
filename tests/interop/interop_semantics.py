"""What a system means, as a plain value: two systems that compute the same thing by the same
rules compare equal here even when they were written differently.

Dropped: spans, where settings were written, tables (their cells are rules either way),
``partition`` provenance. Resolved: each output's defuzzifier, its grid (``exact`` or a number
of samples, as the engine will use it) and its no-rule value (the default, else the middle of the
range); each input's out-of-range mode. Antecedents are flattened (nested and-in-and) and the
operands of and/or ordered by input, since every t-norm and s-norm is commutative and
associative.
"""

from __future__ import annotations

from typing import Any

from fuzzydsl.ir import exact_obstacle
from fuzzydsl.model import And, Expression, Is, Not, Or, System


DUALS = {("min", "max"), ("prod", "probor"), ("bounded_difference", "bounded_sum"),
         ("drastic_product", "drastic_sum"), ("einstein_product", "einstein_sum"),
         ("hamacher_product", "hamacher_sum"), ("nilpotent_minimum", "nilpotent_maximum")}


def expression(e: Expression, order: dict[str, int], duals: bool = False,
               negate: bool = False) -> Any:
    """With ``duals`` (and/or are De Morgan duals) a 'not' is pushed down to the literals, which
    is how formats without a compound 'not' write it."""
    if isinstance(e, Is):
        return ("is", order[e.variable], e.variable, e.term, e.hedges, e.negated != negate)
    if isinstance(e, Not):
        if duals:
            return expression(e.operand, order, duals, not negate)
        return ("not", expression(e.operand, order))
    kind = "and" if isinstance(e, And) else "or"
    if negate:
        kind = "or" if kind == "and" else "and"
    ops: list[Any] = []
    for o in e.operands:
        sub = expression(o, order, duals, negate)
        ops.extend(sub[1] if sub[0] == kind else [sub])
    if len(ops) == 1:
        return ops[0]
    return (kind, tuple(sorted(ops, key=repr)))


def meaning(s: System, *, names: bool = True) -> Any:
    st = s.settings
    # rules may test outputs too (fuzzylite's vocabulary): they come after the inputs
    order = {v.name: i for i, v in enumerate(s.inputs + s.outputs)}
    inputs = tuple((v.name, v.low, v.high, v.unit, v.out_of_range or st.out_of_range,
                    tuple((t.name, t.shape, t.params) for t in v.terms), v.enabled)
                   for v in s.inputs)
    outputs = []
    for o in s.outputs:
        res = s.resolution_of(o)
        if o.is_sugeno:
            grid: Any = None
        elif isinstance(res, int):
            grid = (res, st.sampling)  # N points with both ends, or the midpoints of N cells
        else:
            grid = "exact" if exact_obstacle(s, o) is None else 101
        fallback = o.default if o.default is not None else (o.low + o.high) / 2
        outputs.append((o.name, o.low, o.high, o.unit, s.defuzzifier_of(o), grid, fallback,
                        tuple((t.name, t.shape, t.params) for t in o.terms),
                        (o.enabled, o.lock_previous, o.lock_range)))
    mamdani = any(not o.is_sugeno for o in s.outputs)
    duals = (st.and_, st.or_) in DUALS
    rules = tuple((expression(r.antecedent, order, duals),
                   tuple(sorted((c.variable, c.term, c.hedges) for c in r.consequents)), r.weight,
                   r.block) for r in s.rules)
    ops = (st.and_, st.or_) + ((st.implication, st.aggregation) if mamdani else ())
    blocks = tuple((s.block_ops(i), b.enabled, b.activation, b.rules, b.threshold, b.comparison)
                   for i, b in enumerate(s.blocks))
    return ((s.name, s.doc) if names else ()) + (ops, inputs, tuple(outputs), rules, blocks)
