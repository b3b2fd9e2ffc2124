"""The data tables of the exact fixed-point mode, and the error bound they carry.

Run time (``templates/fixed_exact.c.j2``): every input term's μ from its polyline (one slope
reciprocal per segment), the rules' firing strengths (a flat and/or table, or the IR's postfix
program when some rule needs it), per output term the max of its rules' firing (``h_t``), then
the closed-form centroid: the output range is cut at compile time into intervals where every
term concluded by some rule is linear (its vertices, and with ``implication = min`` the crossings
of two terms); inside an interval the aggregate ``max_t I(h_t, μ_t(y))`` is linear between its
kinks, which are found at run time (``μ_t(y) = h_s`` by a precomputed inverse slope for min; the
crossing of two scaled terms by one division for prod), and integrated exactly in ``uint64_t``
trapezoids: ``2·area`` and ``6·moment`` in integers, ``c = 6·moment / (3 · 2·area)``.

Takagi-Sugeno outputs (constant and linear terms, weighted_average / weighted_sum) skip the
intervals: their tables, run time and bound are in ``sugeno``.

Error bound (in μ LSBs, 2^-16, unless said otherwise), derived from the quantisation steps:

* input term degree: ``1`` (the floor of the shift) + ``1/8`` (slope reciprocal rounding over at
  most 2^30 positions) + ``1/2`` (a vertex's μ rounded to Q16) + the term's steepest slope times
  one position (its vertices rounded to the position grid, half a position at each end);
* norms and hedges propagate it: min/max keep the larger error, prod/probor add the operands'
  errors plus ``1/2`` (rounded product), the bounded ones add them, ``very`` doubles it plus
  ``1/2``, ``extremely`` (2-Lipschitz) doubles it plus 1, ``not`` keeps it, a weight ≠ 1 adds
  ``1``; the firing error of an output, ``e_h``, is the largest over the rules concluding it;
* the aggregate: output term values at the interval ends rounded (``1/2``) at ends rounded to
  the Q20 grid (``slope_y``, the steepest term in LSB per Q20 step); evaluation ``1.125``; a
  kink found up to 1.5 Q20 steps off (min: the inverse slope's rounding and floor) or 1 step
  (prod: the floor of the division) moves the trapezoids by at most the slope jump times that
  distance; a crossing of two rounded terms off its interval boundary by at most 1 LSB (min).
  So the computed trapezoids T differ from the true aggregate A by at most
  ``e_A = max(e_h, e_mu) + 1.125 + 3·slope_y + 1`` (min) or
  ``e_A = e_h + e_mu + 1.625 + 2·slope_y`` (prod) everywhere on the range;
* the centroid: with c, c' the centroids of A and T on the range scaled to [0, 1],
  ``c' − c = ∫(y − c)(T − A) dy / ∫T``, and ``∫|y − c| dy ≤ 1/2``, so
  ``|c' − c| ≤ e_A / (2 · area)`` where ``area = ∫T`` in LSB (what ``out->area[j]`` returns,
  floored, so the bound only grows); in output codes that is ``K / area`` with
  ``K = e_A · 65535 / 2``, plus ``C = 1/2 + 65535 / 2^20`` for the final rounding.

The bound holds against the engine evaluated at the value of the input codes
(``formats.value_of``); it is unbounded where ``area`` is 0 (no rule fires in integers while the
engine's aggregate is tiny but not empty).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...ir import AND, IR, MODIFIERS, OP_AND, OP_LOAD, OP_NOT, OP_OR, OutputIR
from . import formats as F
from .shared import OutputBound, input_polyline
from .sugeno import sugeno_context

Context = dict[str, Any]


@dataclass
class ExactTables:
    context: Context = field(default_factory=dict)
    bounds: list[OutputBound] = field(default_factory=list)


# --- inputs -------------------------------------------------------------------------------------


def _inputs(ir: IR) -> tuple[Context, list[list[float]]]:
    px: list[int] = []
    mu: list[int] = []
    slopes: list[int] = []
    first: list[int] = []
    base: list[int] = [0]
    errors: list[list[float]] = []
    for var in ir.inputs:
        errs = []
        for t in range(var.n_terms):
            xs, ys = input_polyline(var.shape(t), var.term_params(t), var.low, var.high)
            first.append(len(px))
            ps = [F.position(x, var.low, var.high) for x in xs]
            ms = [F.q16(y) for y in ys]
            px.extend(ps)
            mu.extend(ms)
            steep = 0.0
            for k in range(len(ps)):
                if k + 1 < len(ps):
                    slopes.append(F.slope_reciprocal(ms[k + 1] - ms[k], ps[k + 1] - ps[k]))
                    dx = (xs[k + 1] - xs[k]) / (var.high - var.low) * F.POS_MAX
                    if dx > 0:
                        steep = max(steep, abs(ys[k + 1] - ys[k]) * F.MU_ONE / dx)
                else:
                    slopes.append(0)
            errs.append(1.125 + 0.5 + steep + 1.0)  # + 1: stored in uint16, 1.0 as 65535
        errors.append(errs)
        base.append(base[-1] + var.n_terms)
    first.append(len(px))
    ctx: Context = {"in_px": px, "in_mu": packed(mu), "in_slope": wide(slopes), "in_first": first,
                    "in_base": base, "n_in_terms": base[-1], "n_vertices": len(px)}
    return ctx, errors


# --- rules --------------------------------------------------------------------------------------


def _chain_error(names: tuple[str, ...], e: float) -> float:
    for name in names:
        if name == "very":
            e = 2 * e + 0.5
        elif name == "extremely":
            e = 2 * e + 1.0
        elif name == "any":
            e = 0.0
    return e


def _norm_error(norm: str, errs: list[float]) -> float:
    if norm in ("min", "max"):
        return max(errs)
    if norm in ("prod", "probor"):
        return sum(errs) + 0.5 * (len(errs) - 1)
    return sum(errs)  # bounded_difference, bounded_sum


def _rule_errors(ir: IR, e_in: list[list[float]]) -> list[float]:
    out = []
    for r in range(ir.n_rules):
        stack: list[float] = []
        for op, a, b, c in ir.rule_program(r):
            if op == OP_LOAD:
                stack.append(_chain_error(ir.chain(int(c)), e_in[int(a)][int(b)]))
            elif op in (OP_AND, OP_OR):
                n = int(a)
                args, stack = stack[-n:], stack[:-n]
                stack.append(_norm_error(ir.and_ if op == OP_AND else ir.or_, args))
            elif op == OP_NOT:
                pass
        e = stack[-1]
        if ir.weights[r] != 1.0:
            e += 1.0
        out.append(e + 1.0)  # h is stored in uint16 too
    return out


@dataclass(frozen=True)
class Packed:
    """Non-negative integers stored in the narrowest C type after a common left shift
    (degrees are mostly 0, 1/2 and 1: uint8 with shift 15 instead of int32)."""

    values: list[int]
    ctype: str
    shift: int


def packed(values: list[int]) -> Packed:
    for shift in range(16, -1, -1):
        if all(v % (1 << shift) == 0 for v in values):
            break
    top = max(values, default=0) >> shift
    ctype = "uint8_t" if top < 256 else "uint16_t" if top < 65536 else "uint32_t"
    return Packed([v >> shift for v in values], ctype, shift)


@dataclass(frozen=True)
class Wide:
    """Slopes as uint32 when they fit (half the flash of uint64 on most rule bases)."""

    values: list[str]
    ctype: str


def wide(values: list[int]) -> Wide:
    if max(values, default=0) < (1 << 32):
        return Wide([f"UINT32_C({v})" for v in values], "uint32_t")
    return Wide([f"UINT64_C({v})" for v in values], "uint64_t")


def _int_type(values: list[int], signed: bool = False) -> str:
    lo, hi = (min(values), max(values)) if values else (0, 0)
    if signed:
        return "int8_t" if -128 <= lo and hi < 128 else "int16_t"
    return "uint8_t" if hi < 256 else "uint16_t"


def _rules(ir: IR) -> Context:
    flat = bool(np.all(ir.kind != 2))
    ctx: Context = {"flat": flat, "n_rules": ir.n_rules}
    if flat:
        terms = [int(v) for v in ir.terms.ravel()]
        chains = [int(v) for v in ir.chains.ravel()]
        ctx.update(rule_terms=terms, term_type=_int_type(terms, signed=True),
                   rule_chains=chains if any(chains) else None, chain_type=_int_type(chains),
                   rule_or=[int(k) for k in ir.kind] if np.any(ir.kind != AND) else None)
    else:
        prog = [int(v) for v in ir.program.ravel()]
        ctx.update(program=prog, program_type=_int_type(prog),
                   program_start=[int(v) for v in ir.program_start],
                   start_type=_int_type([int(v) for v in ir.program_start]),
                   stack_depth=_stack_depth(ir))
    rows = [[MODIFIERS.index(m) for m in ir.chain(c)] for c in range(ir.chain_table.shape[0])]
    width = max([len(c) for c in rows] + [1])
    ctx["chain_table"] = [c + [0] * (width - len(c)) for c in rows]
    ctx["chain_width"] = width
    ctx["uses_chains"] = any(any(c) for c in rows)
    ctx["hedge_codes"] = {name: MODIFIERS.index(name) for name in MODIFIERS if name}
    weights = [F.q16(float(w)) for w in ir.weights]
    ctx["weights"] = weights if any(w != F.MU_ONE for w in weights) else None
    cons = [int(v) for v in ir.consequents.ravel()]
    ctx["consequents"] = cons
    ctx["cons_type"] = _int_type(cons, signed=True)
    return ctx


def _stack_depth(ir: IR) -> int:
    depth = best = 0
    for op, a, _, _ in ir.program:
        if op == OP_LOAD:
            depth += 1
        elif op in (OP_AND, OP_OR):
            depth -= int(a) - 1
        best = max(best, depth)
    return max(best, 1)


# --- outputs ------------------------------------------------------------------------------------


def _piece(xs: np.ndarray, ys: np.ndarray, u: float, v: float) -> tuple[float, float]:
    """The values at u and v of the linear piece of a polyline covering (u, v)."""
    m = 0.5 * (u + v)
    for k in range(len(xs) - 1):
        if xs[k] <= m <= xs[k + 1] and xs[k] < xs[k + 1]:
            f = (ys[k + 1] - ys[k]) / (xs[k + 1] - xs[k])
            return ys[k] + f * (u - xs[k]), ys[k] + f * (v - xs[k])
    return 0.0, 0.0


def _intervals(out: OutputIR, terms: list[int], split: bool) -> list[tuple[float, float]]:
    cuts = {out.low, out.high}
    for t in terms:
        cuts.update(float(x) for x in out.polyline(t)[0])
    edges = sorted(c for c in cuts if out.low <= c <= out.high)
    pieces = [(u, v) for u, v in zip(edges, edges[1:]) if v > u]
    if not split:
        return pieces
    result: list[tuple[float, float]] = []
    for u, v in pieces:
        inner = set()
        vals = [_piece(*out.polyline(t), u, v) for t in terms]
        for i in range(len(vals)):
            for j in range(i + 1, len(vals)):
                du, dv = vals[i][0] - vals[j][0], vals[i][1] - vals[j][1]
                if du * dv < 0:
                    inner.add(u + (v - u) * du / (du - dv))
        cut = [u, *sorted(inner), v]
        result.extend((a, b) for a, b in zip(cut, cut[1:]) if b > a)
    return result


def _outputs(ir: IR, e_rule: list[float]) -> tuple[Context, list[OutputBound]]:
    split = ir.implication == "min"
    iv_u: list[int] = []
    iv_v: list[int] = []
    iv_first: list[int] = []
    act_t: list[int] = []
    act_m: list[int] = []
    act_g: list[int] = []
    act_k: list[int] = []
    out_first: list[int] = []
    fallback: list[int] = []
    bounds: list[OutputBound] = []
    most = 1
    sg_rows, sg_bounds = sugeno_context(ir, e_rule)
    for o, out in enumerate(ir.outputs):
        out_first.append(len(iv_u))
        fallback.append(round(F.code_of(out.fallback, out.low, out.high)))
        if out.sugeno:  # no intervals: the weighted mean of sugeno.py
            bounds.append(sg_bounds[o])
            continue
        rules = [r for r in range(ir.n_rules) if ir.consequents[r, o] >= 0]
        terms = sorted({int(ir.consequents[r, o]) for r in rules})
        e_h = max([e_rule[r] for r in rules] + [0.0])
        slope_y = 0.0
        for u, v in _intervals(out, terms, split):
            uq, vq = F.y_position(u, out.low, out.high), F.y_position(v, out.low, out.high)
            if vq <= uq:
                continue
            actives = []
            for t in terms:
                a, b = _piece(*out.polyline(t), u, v)
                ma, mb = F.q16(a), F.q16(b)
                if ma == 0 and mb == 0:
                    continue
                slope_y = max(slope_y, abs(b - a) * F.MU_ONE / ((v - u) / (out.high - out.low)
                                                                 * F.Y_ONE))
                actives.append((t, ma, mb))
            if not actives:
                continue
            iv_u.append(uq)
            iv_v.append(vq)
            iv_first.append(len(act_t))
            for t, ma, mb in actives:
                act_t.append(t)
                act_m.extend((ma, mb))
                act_g.append(F.slope_reciprocal(mb - ma, vq - uq))
                act_k.append(0 if ma == mb else
                             ((vq - uq) * (1 << F.KINK_SHIFT) + abs(mb - ma) // 2) // abs(mb - ma))
            k = len(actives)
            most = max(most, 2 + (k * k if split else k * (k - 1) // 2))
        e_mu = 0.5 + slope_y
        if split:
            e_a = max(e_h, e_mu) + 1.125 + 3 * slope_y + 1.0
        else:
            e_a = e_h + e_mu + 1.625 + 2 * slope_y
        bounds.append(OutputBound(out.name, 0.5 + F.CODE_MAX / F.Y_ONE + 1e-9,
                                  e_a * F.CODE_MAX / 2, e_h, e_a))
    out_first.append(len(iv_u))
    iv_first.append(len(act_t))
    ctx: Context = {"iv_u": iv_u, "iv_v": iv_v, "iv_first": iv_first, "act_t": act_t,
                    "act_m": packed(act_m), "act_g": wide(act_g),
                    "act_k": wide(act_k) if split else None,
                    "out_first": out_first, "fallback": fallback, "max_candidates": most,
                    "implication": ir.implication,
                    "h_base": list(np.cumsum([0] + [o.n_terms for o in ir.outputs])),
                    "n_h": sum(o.n_terms for o in ir.outputs),
                    "sugeno": sg_rows, "has_mamdani": bool(iv_u),  # else only fallbacks
                    "out_sugeno": [int(o.sugeno) for o in ir.outputs]}
    ctx["h_base"] = [int(v) for v in ctx["h_base"]]
    return ctx, bounds


def exact_tables(ir: IR) -> ExactTables:
    """Everything ``fixed_exact.c.j2`` needs, and each output's error bound."""
    in_ctx, e_in = _inputs(ir)
    rule_ctx = _rules(ir)
    out_ctx, bounds = _outputs(ir, _rule_errors(ir, e_in))
    ctx: Context = {**in_ctx, **rule_ctx, **out_ctx, "and_": ir.and_, "or_": ir.or_}
    return ExactTables(ctx, bounds)
