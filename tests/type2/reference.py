"""An independent evaluator of interval type-2 systems, one point at a time in plain Python, for
the differential tests: its own membership formulas (triangle, trapezoid, gaussian), its own
lower-MF rule (MATLAB's scale and lag written per side), its own norms and an exhaustive type
reduction. It shares no code with ``fuzzydsl.type2`` or the engine."""

from __future__ import annotations

import math
from typing import Any, Sequence

T = {"min": min, "prod": lambda a, b: a * b}
S = {"max": max, "probor": lambda a, b: a + b - a * b, "sum": lambda a, b: a + b}
H = {"very": lambda m: m * m, "somewhat": math.sqrt}


def upper(shape: str, p: Sequence[float], x: float) -> float:
    if shape == "triangle":
        a, b, c = p
        if x < a or x > c:
            return 0.0
        if x <= b:
            return 1.0 if b == a else (x - a) / (b - a)
        return 1.0 if c == b else (c - x) / (c - b)
    if shape == "trapezoid":
        a, b, c, d = p
        if x < a or x > d:
            return 0.0
        if x < b:
            return (x - a) / (b - a)
        if x <= c:
            return 1.0
        return (d - x) / (d - c)
    if shape == "gaussian":
        m, s = p
        return math.exp(-((x - m) ** 2) / (2 * s * s))
    raise ValueError(shape)


def lower(term: Any, x: float) -> float:
    u = upper(term.shape, term.params, x)
    lw = term.lower
    if lw is None:
        return u
    if lw.shape is not None:
        return lw.scale * upper(lw.shape, lw.params, x)
    p = term.params
    top = {"triangle": lambda: p[1], "trapezoid": lambda: (p[1] + p[2]) / 2}.get(term.shape)
    lag = lw.lag[0] if top is None or x <= top() else lw.lag[1]
    return lw.scale * max(0.0, min(1.0, (u - lag) / (1 - lag)))


def exhaustive(x: list[float], lo: list[float], hi: list[float]) -> tuple[float, float] | None:
    pts = sorted(zip(x, lo, hi))
    xs, ls, hs = [p[0] for p in pts], [p[1] for p in pts], [p[2] for p in pts]
    n = len(xs)
    left, right = [], []
    for k in range(n + 1):
        wl = hs[:k] + ls[k:]
        wr = ls[:k] + hs[k:]
        if sum(wl) > 0:
            left.append(sum(a * b for a, b in zip(xs, wl)) / sum(wl))
        if sum(wr) > 0:
            right.append(sum(a * b for a, b in zip(xs, wr)) / sum(wr))
    if not any(h > 0 for h in hs):
        return None
    return min(left), max(right)


def fire(expr: Any, point: dict[str, float], system: Any, t: Any, s: Any) -> tuple[float, float]:
    kind = type(expr).__name__
    if kind == "Is":
        term = system.variables[expr.variable].term(expr.term)
        lo, hi = lower(term, point[expr.variable]), upper(term.shape, term.params, point[expr.variable])
        for h in reversed(expr.hedges):
            lo, hi = H[h](lo), H[h](hi)
        return (1 - hi, 1 - lo) if expr.negated else (lo, hi)
    if kind == "Not":
        lo, hi = fire(expr.operand, point, system, t, s)
        return 1 - hi, 1 - lo
    parts = [fire(o, point, system, t, s) for o in expr.operands]
    f = t if kind == "And" else s
    lo, hi = parts[0]
    for a, b in parts[1:]:
        lo, hi = f(lo, a), f(hi, b)
    return lo, hi


def evaluate(system: Any, point: dict[str, float]) -> dict[str, tuple[float, float] | None]:
    """output → (yl, yr), or None where no rule fires."""
    st = system.settings
    t, s, imp, agg = T[st.and_], S[st.or_], T[st.implication], S[st.aggregation]
    point = {v.name: min(max(point[v.name], v.low), v.high) for v in system.inputs}
    firing = [tuple(r.weight * f for f in fire(r.antecedent, point, system, t, s))
              for r in system.rules]
    out: dict[str, tuple[float, float] | None] = {}
    for o in system.outputs:
        concl = [(f, o.term(c.term)) for f, r in zip(firing, system.rules)
                 for c in r.consequents if c.variable == o.name]
        if o.is_sugeno:
            zs = []
            for _, term in concl:
                c = term.params
                zs.append(c[0] if term.shape == "constant"
                          else sum(ci * point[v.name] for ci, v in zip(c, system.inputs)) + c[-1])
            out[o.name] = exhaustive(zs, [f[0] for f, _ in concl], [f[1] for f, _ in concl])
            continue
        n = o.resolution or st.resolution or 101
        xs = [o.low + (o.high - o.low) * k / (n - 1) for k in range(n)]
        los, his = [], []
        for xv in xs:
            lo_v = hi_v = 0.0
            for (fl, fh), term in concl:
                lo_v = agg(lo_v, imp(fl, lower(term, xv)))
                hi_v = agg(hi_v, imp(fh, upper(term.shape, term.params, xv)))
            los.append(lo_v)
            his.append(hi_v)
        out[o.name] = exhaustive(xs, los, his)
    return out
