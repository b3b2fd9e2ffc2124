"""What was written (the spec) against what the parser understood (the model).

The reference evaluates the parsed model, so a parser that misreads a precedence, drops a table
cell or builds a partition wrongly would fool it. This check closes that gap: every variable,
option, term and setting, and every rule in source order (tables expanded row by row, cell by
cell, as docs/language.md defines them) must match the spec. Partitions are computed here from
the docs' definition in exact arithmetic and compared within 1e-12 of the range plus 8 ulps of
the range ends (the parser computes them in doubles).
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Any

from .failures import Failure
from .reference import formula as reference_formula
from .generate import ALIASES
from .spec import (AndSpec, ExprSpec, IsSpec, NotSpec, OrSpec, ParenSpec, PartitionSpec,
                   RuleSpec, SystemSpec, TableSpec, TermSpec, VarSpec)

CANONICAL = {alias: name for name, aliases in ALIASES.items() for alias in aliases}
PARTITION_TOL = 1e-12


def partition(shape: str | None, shoulders: bool | None, n: int, lo: float,
              hi: float) -> list[tuple[str, tuple[Fraction, ...]]]:
    """docs/language.md's partition(shape) of n terms on [lo, hi], exactly."""
    shape = shape or "triangle"
    sh = True if shoulders is None else shoulders
    L, H = Fraction(lo), Fraction(hi)
    s = (H - L) / (n - 1)
    c = [L + s * k for k in range(n)]
    out = []
    for k in range(n):
        first, last = k == 0, k == n - 1
        if shape == "triangle":
            if sh and first:
                out.append(("trapezoid", (L, L, L, c[1])))
            elif sh and last:
                out.append(("trapezoid", (c[n - 2], H, H, H)))
            else:
                out.append(("triangle", (c[k] - s, c[k], c[k] + s)))
        elif shape == "trapezoid":  # plateaus of width s/2, slopes between them
            a, b, cc, d = c[k] - 3 * s / 4, c[k] - s / 4, c[k] + s / 4, c[k] + 3 * s / 4
            if sh and first:
                a, b = L, L
            if sh and last:
                cc, d = H, H
            out.append(("trapezoid", (a, b, cc, d)))
        elif shape == "cosine":
            out.append(("cosine", (c[k], 2 * s)))
        else:  # gaussian: neighbours cross at 0.5
            sigma = float(s) / (2 * math.sqrt(2 * math.log(2)))
            out.append(("gaussian", (c[k], Fraction(sigma))))
    return out


def _canon(word: str) -> str:
    w = word.lower()
    return CANONICAL.get(w, w)


def _expr(e: ExprSpec) -> Any:
    if isinstance(e, ParenSpec):
        return _expr(e.operand)
    if isinstance(e, IsSpec):
        return ("is", e.variable, e.term, tuple(h.lower() for h in e.hedges), e.negated)
    if isinstance(e, NotSpec):
        return ("not", _expr(e.operand))
    return ("and" if isinstance(e, AndSpec) else "or", tuple(_expr(o) for o in e.operands))


def _model_expr(e: Any) -> Any:
    if e.kind == "is":
        return ("is", e.variable, e.term, tuple(e.hedges), e.negated)
    if e.kind == "not":
        return ("not", _model_expr(e.operand))
    return (e.kind, tuple(_model_expr(o) for o in e.operands))


def expected_rules(spec: SystemSpec) -> list[tuple[Any, tuple[tuple[str, str], ...], float]]:
    rules = []
    for block in spec.blocks:
        for item in block:
            if isinstance(item, RuleSpec):
                rules.append((_expr(item.antecedent), tuple(item.consequents),
                              1.0 if item.weight is None else item.weight))
                continue
            assert isinstance(item, TableSpec)
            for label, cells in item.rows:
                for col, cell in zip(item.header, cells):
                    if cell is None:
                        continue
                    props = [("is", item.row, label, (), False), ("is", item.column, col, (), False)]
                    if item.when:
                        props.append(("is", item.when[0], item.when[1], (), False))
                    cons = tuple((o, v) for o, v in zip(item.outputs, cell) if v is not None)
                    rules.append((("and", tuple(props)), cons, 1.0))
    return rules


def _terms(v: VarSpec) -> list[tuple[str, str, tuple[Fraction, ...], bool]]:
    """(name, shape, params, computed by a partition)."""
    out = []
    for it in v.items:
        if isinstance(it, PartitionSpec):
            for name, (shape, params) in zip(it.names, partition(it.shape, it.shoulders,
                                                                 len(it.names), v.low, v.high)):
                out.append((name, shape, params, True))
        else:
            assert isinstance(it, TermSpec)
            out.append((it.name, it.shape, tuple(Fraction(p) for p in it.params), False))
    return out


def check(spec: SystemSpec, system: Any) -> list[Failure]:
    fails: list[Failure] = []

    def fail(what: str) -> None:
        fails.append(Failure("spec", "parse", what))

    s = system.settings
    for key, value in spec.settings:
        field = {"and": "and_", "or": "or_"}.get(key, key)
        got = getattr(s, field)
        want: Any = _canon(value)
        if key == "resolution":
            want = "exact" if value == "exact" else int(value)
        if got != want:
            fail(f"setting {key} = {value}: parsed as {got!r}")
    for kind, specs, models in (("input", spec.inputs, system.inputs),
                                ("output", spec.outputs, system.outputs)):
        if [v.name for v in specs] != [v.name for v in models]:
            fail(f"{kind}s {[v.name for v in specs]} parsed as {[v.name for v in models]}")
            return fails
        for vs, vm in zip(specs, models):
            for attr in ("low", "high", "default", "out_of_range", "doc"):
                if getattr(vs, attr) != getattr(vm, attr):
                    fail(f"{vs.name}.{attr}: wrote {getattr(vs, attr)!r}, parsed "
                         f"{getattr(vm, attr)!r}")
            if vs.defuzzifier is not None and _canon(vs.defuzzifier) != vm.defuzzifier:
                fail(f"{vs.name}.defuzzifier: wrote {vs.defuzzifier}, parsed {vm.defuzzifier}")
            if vs.resolution is not None and vs.resolution != vm.resolution:
                fail(f"{vs.name}.resolution: wrote {vs.resolution}, parsed {vm.resolution}")
            want_terms = _terms(vs)
            if [t[0] for t in want_terms] != list(vm.term_names):
                fail(f"{vs.name}: terms {[t[0] for t in want_terms]} parsed as "
                     f"{list(vm.term_names)}")
                continue
            # the parser computes partitions in doubles: a few roundings at the size of the ends
            tol = PARTITION_TOL * (vs.high - vs.low) + 8 * 2.0 ** -52 * max(abs(vs.low),
                                                                             abs(vs.high))
            formulas = {it.name: it.formula for it in vs.items
                        if isinstance(it, TermSpec) and it.formula is not None}
            for (name, shape, params, made), tm in zip(want_terms, vm.terms):
                if shape == "function":  # the same tree, as the reference's own parser reads it
                    if tm.shape != "function" or (reference_formula.parse(formulas[name])
                                                  != reference_formula.parse(tm.formula)):
                        fail(f"{vs.name}.{name}: wrote function({formulas[name]}), parsed "
                             f"{tm.shape} {tm.formula}")
                    continue
                close = (len(params) == len(tm.params) and all(
                    (abs(float(p) - q) <= tol) if made else (Fraction(q) == p)
                    for p, q in zip(params, tm.params)))
                if shape != tm.shape or not close:
                    fail(f"{vs.name}.{name}: expected {shape}{tuple(float(p) for p in params)}, "
                         f"parsed {tm.shape}{tm.params}")
    want_rules = expected_rules(spec)
    if len(want_rules) != len(system.rules):
        fail(f"{len(want_rules)} rules written (tables expanded), {len(system.rules)} parsed")
        return fails
    for k, ((expr, cons, weight), r) in enumerate(zip(want_rules, system.rules)):
        got_cons = tuple((c.variable, c.term) for c in r.consequents)
        if expr != _model_expr(r.antecedent) or cons != got_cons or weight != r.weight:
            fail(f"rule {k + 1} (line {r.span.line}): wrote {expr} -> {cons} weight {weight}, "
                 f"parsed {_model_expr(r.antecedent)} -> {got_cons} weight {r.weight}")
            break
    return fails
