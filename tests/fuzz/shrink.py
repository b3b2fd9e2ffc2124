"""Delta debugging on specs: the smallest system that still shows a failure.

``shrink(spec, fails)`` tries smaller variants of the spec, in order of how much each removes
(a rules block, a rule or table, a table row or column or cell, an output, an unused input or
term, a setting or option, a hedge, a ``not``, a sub-expression, a weight, digits of a number),
and keeps every variant for which ``fails(variant)`` is still True, until no variant helps or the
budget (calls, seconds) runs out. Variants that do not render or load are simply not failing
(unless the failure is about loading), so the predicate alone decides.
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import Any, Callable, Iterator

from .spec import (AndSpec, ExprSpec, IsSpec, NotSpec, OrSpec, ParenSpec, PartitionSpec,
                   RuleSpec, SystemSpec, TableSpec, TermSpec, VarSpec)


def _used_terms(spec: SystemSpec) -> set[tuple[str, str]]:
    used: set[tuple[str, str]] = set()

    def walk(e: ExprSpec) -> None:
        if isinstance(e, IsSpec):
            used.add((e.variable, e.term))
        elif isinstance(e, (NotSpec, ParenSpec)):
            walk(e.operand)
        else:
            for o in e.operands:
                walk(o)

    for block in spec.blocks:
        for it in block:
            if isinstance(it, RuleSpec):
                walk(it.antecedent)
                used.update(it.consequents)
            else:
                used.update((it.column, c) for c in it.header)
                used.update((it.row, r) for r, _ in it.rows)
                if it.when:
                    used.add(it.when)
                for _, cells in it.rows:
                    for cell in cells:
                        if cell:
                            used.update((o, v) for o, v in zip(it.outputs, cell) if v)
    return used


def _used_vars(spec: SystemSpec) -> set[str]:
    return {v for v, _ in _used_terms(spec)}


def _subexprs(e: ExprSpec) -> Iterator[ExprSpec]:
    """Smaller antecedents: each operand alone, the expression without one operand, simpler
    literals, and the same inside each operand."""
    if isinstance(e, ParenSpec):
        yield e.operand
        for s in _subexprs(e.operand):
            yield ParenSpec(s)
    elif isinstance(e, NotSpec):
        yield e.operand
        for s in _subexprs(e.operand):
            yield NotSpec(s)
    elif isinstance(e, IsSpec):
        if e.hedges:
            yield replace(e, hedges=())
            for k in range(len(e.hedges)):
                yield replace(e, hedges=e.hedges[:k] + e.hedges[k + 1:])
        if e.negated:
            yield replace(e, negated=False)
    else:
        cls = AndSpec if isinstance(e, AndSpec) else OrSpec
        yield from e.operands
        if len(e.operands) > 2:
            for k in range(len(e.operands)):
                yield cls(e.operands[:k] + e.operands[k + 1:])
        for k, op in enumerate(e.operands):
            for s in _subexprs(op):
                yield cls(e.operands[:k] + (s,) + e.operands[k + 1:])


def _set_block(spec: SystemSpec, b: int, items: tuple[Any, ...]) -> SystemSpec:
    return spec.with_(blocks=spec.blocks[:b] + (items,) + spec.blocks[b + 1:])


def _drop_output(spec: SystemSpec, name: str) -> SystemSpec:
    blocks = []
    for block in spec.blocks:
        items: list[Any] = []
        for it in block:
            if isinstance(it, RuleSpec):
                cons = tuple(c for c in it.consequents if c[0] != name)
                if cons:
                    items.append(replace(it, consequents=cons))
            elif name in it.outputs:
                k = it.outputs.index(name)
                if len(it.outputs) == 1:
                    continue
                rows = tuple((lab, tuple(None if c is None or all(
                    v is None for j, v in enumerate(c) if j != k) else c[:k] + c[k + 1:]
                                          for c in cells)) for lab, cells in it.rows)
                items.append(replace(it, outputs=it.outputs[:k] + it.outputs[k + 1:], rows=rows))
            else:
                items.append(it)
        blocks.append(tuple(items))
    return spec.with_(outputs=tuple(o for o in spec.outputs if o.name != name),
                      blocks=tuple(blocks))


def _drop_input(spec: SystemSpec, i: int) -> SystemSpec:
    def strip(o: VarSpec) -> VarSpec:
        items = tuple(replace(t, params=t.params[:i] + t.params[i + 1:])
                      if isinstance(t, TermSpec) and t.shape == "linear" else t for t in o.items)
        return replace(o, items=items)

    return spec.with_(inputs=spec.inputs[:i] + spec.inputs[i + 1:],
                      outputs=tuple(strip(o) for o in spec.outputs))


def _with_var(spec: SystemSpec, v: VarSpec) -> SystemSpec:
    if v.kind == "input":
        return spec.with_(inputs=tuple(v if u.name == v.name else u for u in spec.inputs))
    return spec.with_(outputs=tuple(v if u.name == v.name else u for u in spec.outputs))


def _explicit(v: VarSpec, parsed: Any) -> VarSpec | None:
    """The variable with its partitions written out as the terms the parser made of them."""
    if parsed is None or not any(isinstance(it, PartitionSpec) for it in v.items):
        return None
    try:
        pv = parsed.variables[v.name]
    except (KeyError, AttributeError):
        return None
    items: list[Any] = []
    for it in v.items:
        if isinstance(it, PartitionSpec):
            items.extend(TermSpec(n, pv.term(n).shape, tuple(pv.term(n).params)) for n in it.names)
        else:
            items.append(it)
    return replace(v, items=tuple(items))


def _simpler_number(x: float) -> Iterator[float]:
    for digits in (1, 2, 3, 6):
        y = float(f"{x:.{digits}g}")
        if y != x:
            yield y


def candidates(spec: SystemSpec, parsed: Any = None) -> Iterator[SystemSpec]:
    for b in range(len(spec.blocks)):
        yield spec.with_(blocks=spec.blocks[:b] + spec.blocks[b + 1:],
                         block_names=spec.block_names[:b] + spec.block_names[b + 1:])
    for b, block in enumerate(spec.blocks):
        for k in range(len(block)):
            yield _set_block(spec, b, block[:k] + block[k + 1:])
    for o in spec.outputs:
        if len(spec.outputs) > 1:
            yield _drop_output(spec, o.name)
    used = _used_vars(spec)
    for i, v in enumerate(spec.inputs):
        if v.name not in used and len(spec.inputs) > 1:
            yield _drop_input(spec, i)
    for b, block in enumerate(spec.blocks):
        for k, it in enumerate(block):
            def put(new: Any, b: int = b, k: int = k, block: tuple = block) -> SystemSpec:
                return _set_block(spec, b, block[:k] + (new,) + block[k + 1:])
            if isinstance(it, TableSpec):
                for r in range(len(it.rows)):
                    if len(it.rows) > 1:
                        yield put(replace(it, rows=it.rows[:r] + it.rows[r + 1:]))
                for c in range(len(it.header)):
                    if len(it.header) > 1:
                        yield put(replace(it, header=it.header[:c] + it.header[c + 1:], rows=tuple(
                            (lab, cells[:c] + cells[c + 1:]) for lab, cells in it.rows)))
                for r, (lab, cells) in enumerate(it.rows):
                    for c, cell in enumerate(cells):
                        if cell is not None:
                            rows = list(it.rows)
                            rows[r] = (lab, cells[:c] + (None,) + cells[c + 1:])
                            yield put(replace(it, rows=tuple(rows)))
                if it.when:
                    yield put(replace(it, when=None))
                continue
            if len(it.consequents) > 1:
                for c in range(len(it.consequents)):
                    yield put(replace(it, consequents=it.consequents[:c] + it.consequents[c + 1:]))
            for sub in _subexprs(it.antecedent):
                yield put(replace(it, antecedent=sub))
            if it.weight is not None:
                yield put(replace(it, weight=None))
            if it.separator != ", " or it.weight_word != "weight":
                yield put(replace(it, separator=", ", weight_word="weight"))
    used_terms = _used_terms(spec)
    for v in spec.inputs + spec.outputs:
        ex = _explicit(v, parsed)
        if ex is not None:
            yield _with_var(spec, ex)
        for k, it in enumerate(v.items):
            names = it.names if isinstance(it, PartitionSpec) else (it.name,)
            if len(v.items) > 1 and not any((v.name, n) in used_terms for n in names):
                yield _with_var(spec, replace(v, items=v.items[:k] + v.items[k + 1:]))
        for attr in ("unit", "default", "defuzzifier", "resolution", "out_of_range"):
            if getattr(v, attr) is not None:
                yield _with_var(spec, replace(v, **{attr: None}))
    for k in range(len(spec.settings)):
        yield spec.with_(settings=spec.settings[:k] + spec.settings[k + 1:])
    if spec.keyword_case != "lower" or spec.doc or any(spec.block_names):
        yield spec.with_(keyword_case="lower", doc=None, block_names=())
    for v in spec.inputs + spec.outputs:  # last: shorter numbers, for readable reproducers
        for k, it in enumerate(v.items):
            if isinstance(it, TermSpec):
                for j, p in enumerate(it.params):
                    for y in _simpler_number(p):
                        t = replace(it, params=it.params[:j] + (y,) + it.params[j + 1:])
                        yield _with_var(spec, replace(v, items=v.items[:k] + (t,) + v.items[k + 1:]))


def shrink(spec: SystemSpec, fails: Callable[[SystemSpec], bool],
           parse: Callable[[SystemSpec], Any] | None = None, max_calls: int = 400,
           seconds: float = 30.0) -> tuple[SystemSpec, int]:
    """(smallest failing spec found, predicate calls made)."""
    deadline = time.monotonic() + seconds
    calls = 0
    progress = True
    while progress and calls < max_calls and time.monotonic() < deadline:
        progress = False
        parsed = parse(spec) if parse else None
        for cand in candidates(spec, parsed):
            if calls >= max_calls or time.monotonic() >= deadline:
                break
            calls += 1
            try:
                ok = fails(cand)
            except Exception:  # noqa: BLE001 - a variant the checks cannot run is not failing
                ok = False
            if ok:
                spec = cand
                progress = True
                break  # restart from the new, smaller spec
    return spec, calls
