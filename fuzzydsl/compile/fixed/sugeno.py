"""Takagi-Sugeno outputs in the exact fixed-point mode, and the error bound they carry.

Engine semantics (``fuzzydsl.engine``, step 5/6): per term t, ``W_t`` = the sum of the firing of
the rules concluding it (weights included), ``z_t = Σᵢ cᵢ·xᵢ + c₀`` on the clamped inputs;
``weighted_average`` = ``Σ W_t z_t / Σ W_t``, ``weighted_sum`` = ``Σ W_t z_t`` (the engine does
*not* clamp either to the output range, so neither does the C: the int32 output code may leave
0..65535); ``Σ W_t = 0``: the output's fallback.

Formats (all precomputed here as integers):

* ``z_t`` in output codes is linear in the input codes: ``u_t = Σᵢ a_tᵢ·codeᵢ + b_t`` with
  ``a_tᵢ = cᵢ (highᵢ − lowᵢ) / span`` and ``b_t = (Σᵢ cᵢ lowᵢ + c₀ − L) · 65535 / span``
  (``L`` = the output's low for weighted_average, 0 for weighted_sum, whose value is not a convex
  combination). The C holds ``A_tᵢ = round(a_tᵢ·2^P)``, ``B_t = round((b_t − O)·2^P)`` as int64_t
  (Q``P`` codes), ``O`` an integer offset below every ``u_t`` on the input box, so
  ``Y_t = max(0, B_t + Σ A_tᵢ·codeᵢ) >> G`` is a non-negative Q``F`` code (``P = F + G``; ``F``
  as large as keeps ``Σ W_t Y_t`` below 2^62, ``G`` as large as keeps the int64 sum below 2^62).
* ``W_t``: uint32 sums of the Q16 firing (1.0 stored as 65535, as for the centroid).
* weighted_average: ``Q = ⌊Σ W_t Y_t / Σ W_t⌋`` by shift-and-subtract (``fz_quotn``, as many
  steps as the quotient has bits: no ``/``), ``code = O + ((Q + 2^(F−1)) >> F)``.
* weighted_sum: ``T = Σ W_t Y_t + (O·2^F)·Σ W_t + CL`` with ``CL = round((K − L₀)·2^(16+F))``,
  ``L₀ = low·65535/span`` and ``K`` a power of two above every ``|code|``, so ``T ≥ 0``;
  ``code = ((T + 2^(15+F)) >> (16+F)) − K``.

Error bound (output codes), derived from the quantisation steps:

* ``e_z``: ``Y_t`` vs the exact ``(u_t − O)·2^F``: each rounded coefficient is off by ≤ 1/2 in
  Q``P``, times a code ≤ 65535, plus ``B_t``'s 1/2: ``(n·65535 + 1)/2 · 2^−P`` codes; the floor
  of ``>> G``: ``2^−F`` codes. So ``e_z = 2^−F + (n·65535 + 1) · 2^−(P+1)``.
* ``E = Σ_t E_t``: the firing error of each rule in Q16 LSB (``exact._rule_errors``: the same
  derivation as the centroid's ``e_h``), summed over the rules concluding the output.
* weighted_average: with ``c`` the engine's and ``ĉ`` the C's average (before rounding),
  ``ĉ − c = Σ Ŵ_t (Ŷ_t − Y_t)/Σ Ŵ + Σ (Ŵ_t − W_t)(Y_t − c)/Σ Ŵ`` (because
  ``Σ W_t (Y_t − c) = 0``); the first is a convex combination (≤ ``e_z``), the second is at most
  ``E · D / Σ Ŵ`` with ``D`` the largest spread ``u_s − u_t`` of two concluded terms (and the
  fallback) on the input box. With the quotient's floor (``2^−F``) and the final rounding
  (``1/2``): ``|code − engine code| ≤ 1/2 + 2^−F + e_z + E·D / area``, ``area = Σ Ŵ`` (what
  ``out->area[j]`` returns). Where the engine's ``Σ W`` is 0 but the C's is not, ``area ≤ E`` and
  the C's average stays within the terms' values: the ``D`` that includes the fallback covers it.
* weighted_sum: ``Σ Ŵ_t Ŷ_t − Σ W_t Y_t = Σ Ŵ_t (Ŷ_t − Y_t) + Σ (Ŵ_t − W_t) Y_t``, in codes
  ``≤ Ŵmax·e_z/65536 + Σ_t E_t · max|u_t| / 65536`` (``Ŵmax`` = 65535 per concluding rule), plus
  ``CL``'s rounding and the final ``1/2``; where the engine falls back and the C does not
  (``area ≤ E``), the fallback's distance ``|fb − code(0)|`` on top: ``per_area = E·|fb − code(0)|``.

Unbounded where ``area`` is 0 and the engine's ``Σ W`` is not (no rule fires in integers).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ...ir import AND, IR, OutputIR
from . import formats as F
from .shared import OutputBound, input_polyline

BUDGET = 62  # bits every uint64/int64 sum stays below
MAX_F = 20
MAX_G = 24
CODE_LIMIT = 1 << 30  # int32 output codes: values this far off the range are refused


class SugenoRange(ValueError):
    """The linear terms take values too far off the output range for int32 codes."""


@dataclass(frozen=True)
class SugenoOutput:
    """One output's tables and shifts for ``fixed_exact.c.j2``."""

    j: int
    kind: str  # "wa" or "ws"
    a: list[int]  # (n_terms, n_inputs) row-major, Q(P) codes per input code
    b: list[int]  # (n_terms,), Q(P) codes
    f: int
    g: int
    offset: int
    quot_bits: int
    k_bias: int
    cl: int


def _scaled(ir: IR, out: OutputIR, low_shift: float) -> tuple[list[list[float]], list[float]]:
    span = out.high - out.low
    rows: list[list[float]] = []
    consts: list[float] = []
    for t in range(out.n_terms):
        c = [float(v) for v in out.coefficients[t]]
        rows.append([c[i] * (v.high - v.low) / span for i, v in enumerate(ir.inputs)])
        base = sum(c[i] * v.low for i, v in enumerate(ir.inputs)) + c[-1]
        consts.append((base - low_shift) * F.CODE_MAX / span)
    return rows, consts


Box = list[tuple[float, float]]


def _box(a: list[float], b: float, box: Box | None = None) -> tuple[float, float]:
    """min and max of a·code + b over the codes of ``box`` (default [0, 65535]^n)."""
    box = box or [(0.0, float(F.CODE_MAX))] * len(a)
    return (b + sum(min(x * lo, x * hi) for x, (lo, hi) in zip(a, box)),
            b + sum(max(x * lo, x * hi) for x, (lo, hi) in zip(a, box)))


def _support(ir: IR, i: int, t: int) -> tuple[float, float]:
    """The codes where input term t of input i can have μ > 0 in the engine or the C: its
    polyline's support widened by one code each side (vertices rounded to positions)."""
    var = ir.inputs[i]
    xs, ys = input_polyline(var.shape(t), var.term_params(t), var.low, var.high)
    pos = [k for k in range(len(ys)) if ys[k] > 0]
    if not pos:
        return (0.0, 0.0)
    lo = xs[max(pos[0] - 1, 0)]
    hi = xs[min(pos[-1] + 1, len(xs) - 1)]
    c_lo, c_hi = (float(F.code_of(x, var.low, var.high)) for x in (lo, hi))
    return (max(0.0, math.floor(c_lo) - 1.0), min(float(F.CODE_MAX), math.ceil(c_hi) + 1.0))


def rule_box(ir: IR, r: int) -> Box:
    """Input codes outside of which rule r's firing is 0 (engine and C): an ``and`` of plain
    literals (very/extremely keep 0 at 0) is 0 outside each literal's support; any other rule
    (or, not, any, a general program) may fire anywhere."""
    full = [(0.0, float(F.CODE_MAX))] * ir.n_inputs
    if int(ir.kind[r]) != AND:
        return full
    box = list(full)
    for i in range(ir.n_inputs):
        t = int(ir.terms[r, i])
        if t < 0:
            continue
        if any(m in ("any", "not") for m in ir.chain(int(ir.chains[r, i]))):
            continue
        box[i] = _support(ir, i, t)
    return box


def _hull(boxes: list[Box]) -> Box | None:
    if not boxes:
        return None
    return [(min(b[i][0] for b in boxes), max(b[i][1] for b in boxes))
            for i in range(len(boxes[0]))]


def _meet(a: Box, b: Box) -> Box | None:
    box = [(max(x[0], y[0]), min(x[1], y[1])) for x, y in zip(a, b)]
    return None if any(lo > hi for lo, hi in box) else box


def sugeno_output(ir: IR, o: int, e_rule: list[float]) -> tuple[SugenoOutput, OutputBound]:
    """The tables and the bound of Sugeno output ``o`` (``SugenoRange`` when int32 cannot
    carry it)."""
    out = ir.outputs[o]
    n_in = ir.n_inputs
    kind = "wa" if out.defuzzifier == "weighted_average" else "ws"
    span = out.high - out.low
    low_code = out.low * F.CODE_MAX / span  # L₀
    rows, consts = _scaled(ir, out, out.low if kind == "wa" else 0.0)
    rules = [r for r in range(ir.n_rules) if ir.consequents[r, o] >= 0]
    terms = sorted({int(ir.consequents[r, o]) for r in rules})
    fb = float(F.code_of(out.fallback, out.low, out.high))
    boxes = [_box(rows[t], consts[t]) for t in terms] or [(0.0, 0.0)]
    ulo = min(lo for lo, _ in boxes)
    uhi = max(hi for _, hi in boxes)
    if kind == "wa":
        ulo, uhi = min(ulo, fb), max(uhi, fb)
    if max(abs(ulo), abs(uhi)) >= CODE_LIMIT:
        raise SugenoRange(f"its linear terms reach {max(abs(ulo), abs(uhi)):.3g} codes, beyond "
                          "the int32 codes' ±2^30")
    offset = math.floor(ulo) - 1
    y_max = math.ceil(uhi - offset) + 1
    w_max = 65535 * len(rules)
    w_bits = max(w_max, 1).bit_length()
    f = min(MAX_F, BUDGET - w_bits - y_max.bit_length())
    k_bias = 0
    cl = 0
    if kind == "ws":
        m = w_max / 65536 * max(abs(ulo), abs(uhi)) + abs(low_code) + 1
        if m >= CODE_LIMIT // 2:  # K + m (K ≤ 2^30 then) stays an int32 before − K
            raise SugenoRange(f"its weighted sum can reach {m:.3g} codes, beyond the int32 "
                              "codes' ±2^29 that a weighted sum may take")
        k_bias = 1 << math.ceil(math.log2(m + 2))
        # |O·2^F·ΣW| and (K − L₀)·2^(16+F) stay within the budget too
        f = min(f, BUDGET - 2 - w_bits - (abs(offset) + 1).bit_length(),
                BUDGET - 2 - 16 - (2 * k_bias).bit_length())
        cl = round((k_bias - low_code) * 2 ** (16 + f)) if f >= 1 else 0
    if f < 1:
        raise SugenoRange("its values and firing sums leave no fraction bit in 64-bit sums")
    widest = max([abs(consts[t] - offset) + sum(abs(x) for x in rows[t]) * F.CODE_MAX
                  for t in range(out.n_terms)] + [1.0])
    g = max(0, min(MAX_G, BUDGET - f - math.ceil(math.log2(widest + 1))))
    p = f + g
    a = [round(x * 2 ** p) for t in range(out.n_terms) for x in rows[t]]
    b = [round((consts[t] - offset) * 2 ** p) for t in range(out.n_terms)]
    quot_bits = (y_max << f).bit_length() + 1
    e_z = 2.0 ** -f + (n_in * F.CODE_MAX + 1) * 2.0 ** -(p + 1)
    e_sum = sum(e_rule[r] for r in rules)
    slack = 1e-6
    full: Box = [(0.0, float(F.CODE_MAX))] * n_in
    if kind == "wa":
        # the spread of two terms that can fire at one point, or a term and the fallback:
        # each term on the hull of its rules' boxes
        spread = 0.0
        cands: list[tuple[list[float], float, Box]] = [([0.0] * n_in, fb, full)]
        for t in terms:
            hull = _hull([rule_box(ir, r) for r in rules if int(ir.consequents[r, o]) == t])
            if hull is not None:
                cands.append((rows[t], consts[t], hull))
        for ra, ca, ba in cands:
            for rb, cb, bb in cands:
                both = _meet(ba, bb)
                if both is not None:
                    diff = [x - y for x, y in zip(ra, rb)]
                    spread = max(spread, _box(diff, ca - cb, both)[1])
        constant = 0.5 + 2.0 ** -f + e_z + slack
        per_area = e_sum * spread
    else:
        u_abs = max(abs(ulo), abs(uhi))
        constant = (0.5 + w_max / 65536 * e_z + e_sum * u_abs / 65536 + 2.0 ** -(17 + f)
                    + slack)
        per_area = e_sum * abs(fb + low_code)
    e_h = max([e_rule[r] for r in rules] + [0.0])
    tables = SugenoOutput(o, kind, a, b, f, g, offset, quot_bits, k_bias, cl)
    return tables, OutputBound(out.name, constant, per_area, e_h, e_sum)


def sugeno_context(ir: IR, e_rule: list[float]) -> tuple[list[dict[str, Any]],
                                                         dict[int, OutputBound]]:
    """The template rows of every Sugeno output and their bounds by output index."""
    rows: list[dict[str, Any]] = []
    bounds: dict[int, OutputBound] = {}
    for o, out in enumerate(ir.outputs):
        if not out.sugeno:
            continue
        s, bound = sugeno_output(ir, o, e_rule)
        bounds[o] = bound
        rows.append({"j": s.j, "kind": s.kind, "n_terms": out.n_terms,
                     "a": [f"INT64_C({v})" for v in s.a] or ["0"],
                     "b": [f"INT64_C({v})" for v in s.b], "f": s.f, "g": s.g,
                     "offset": s.offset, "quot_bits": s.quot_bits, "k_bias": s.k_bias,
                     "cl": f"INT64_C({s.cl})",
                     "fallback": round(F.code_of(out.fallback, out.low, out.high))})
    return rows, bounds
