"""Random .fz systems inside what the exact fixed-point mode carries, for its bound checks.

``random_fixed_system(rng)`` draws 1-3 inputs and 1-2 outputs on random (also tiny and huge)
ranges, every piecewise-linear shape (triangles, trapezoids, shoulders, ramps, points with
intermediate degrees, narrow terms), every supported and/or norm, implication min or prod,
the hedges very/extremely/any/not, ``not`` over groups (the postfix-program path), weights and
rules that cover the inputs sparsely (weak firing, small areas, the no-rule default).
``random_fixed_system(rng, sugeno=True)`` makes some or all outputs Takagi-Sugeno: constant and
linear terms (slopes up to a few ranges per input range, so values leave the output range as
nav_speed's do), ``weighted_average`` or ``weighted_sum`` per output, beside Mamdani outputs.
"""

from __future__ import annotations

import random

AND = ["min", "prod", "bounded_difference"]
OR = ["max", "probor", "bounded_sum"]
HEDGES = ["", "", "", "very ", "extremely ", "any ", "not ", "not very "]


def _range(rng: random.Random) -> tuple[float, float]:
    scale = 10 ** rng.uniform(-3, 3)
    lo = round(rng.uniform(-1, 1) * scale, 6)
    return lo, round(lo + scale * rng.uniform(0.5, 2), 6)


def _term(rng: random.Random, lo: float, hi: float) -> str:
    w = hi - lo
    pts = sorted(round(lo + w * rng.uniform(-0.1, 1.1), 6) for _ in range(4))
    a, b, c, d = pts
    k = rng.random()
    if k < 0.35:
        return f"triangle({a}, {b}, {c})" if a < c else f"triangle({a}, {b}, {a + w / 3})"
    if k < 0.65:
        return f"trapezoid({a}, {b}, {c}, {d})" if a < d else f"triangle({lo}, {lo}, {hi})"
    if k < 0.75:
        return f"ramp({a}, {d})" if a < d else f"ramp({lo}, {hi})"
    if k < 0.85:
        narrow = w * 10 ** rng.uniform(-4, -1)
        m = round(lo + w * rng.random(), 6)
        return f"triangle({m - narrow:.9g}, {m:.9g}, {m + narrow:.9g})"
    ys = [round(rng.random(), 3) for _ in range(4)]
    return "points(" + ", ".join(f"{x}, {y}" for x, y in zip(pts, ys)) + ")"


def _literal(rng: random.Random, var: str, terms: list[str]) -> str:
    return f"{var} is {rng.choice(HEDGES)}{rng.choice(terms)}"


def _sugeno_term(rng: random.Random, lo: float, hi: float,
                 ins: list[tuple[float, float]]) -> str:
    w = hi - lo
    if rng.random() < 0.4:
        return f"constant({round(lo + w * rng.uniform(0, 1), 6)})"  # the linter: inside
    cs = [round(rng.choice([0.0, 1.0, 1.0]) * rng.uniform(-3, 3) * w / (b - a), 6)
          for a, b in ins]
    mid = sum(c * 0.5 * (a + b) for c, (a, b) in zip(cs, ins))
    c0 = round(lo + w * rng.uniform(0, 1) - mid, 6)
    return "linear(" + ", ".join(str(c) for c in [*cs, c0]) + ")"


def random_fixed_system(rng: random.Random, name: str = "fx", sugeno: bool = False) -> str:
    n_in, n_out = rng.randint(1, 3), rng.randint(1, 2)
    lines = [f"system {name} {{",
             f"    and = {rng.choice(AND)}  or = {rng.choice(OR)}  "
             f"implication = {rng.choice(['min', 'prod'])}  aggregation = max  "
             "defuzzifier = centroid  out_of_range = clamp",
             "}"]
    ins: list[tuple[str, list[str]]] = []
    ranges: list[tuple[float, float]] = []
    for i in range(n_in):
        lo, hi = _range(rng)
        ranges.append((lo, hi))
        terms = [f"t{k}" for k in range(rng.randint(1, 4))]
        lines.append(f"input x{i} [{lo}, {hi}] {{")
        if rng.random() < 0.3:
            lines.append(f"    {' '.join(terms)} = partition(triangle)" if len(terms) > 1
                         else f"    t0 = {_term(rng, lo, hi)}")
        else:
            lines.extend(f"    {t} = {_term(rng, lo, hi)}" for t in terms)
        lines.append("}")
        ins.append((f"x{i}", terms))
    outs: list[tuple[str, list[str]]] = []
    for j in range(n_out):
        lo, hi = _range(rng)
        terms = [f"o{k}" for k in range(rng.randint(1, 5))]
        default = round(lo + (hi - lo) * rng.random(), 6)
        if sugeno and (j == 0 or rng.random() < 0.5):
            how = rng.choice(["weighted_average", "weighted_average", "weighted_sum"])
            lines.append(f"output y{j} [{lo}, {hi}] default {default} defuzzifier {how} {{")
            lines.extend(f"    {t} = {_sugeno_term(rng, lo, hi, ranges)}" for t in terms)
        else:
            lines.append(f"output y{j} [{lo}, {hi}] default {default} {{")
            if rng.random() < 0.4 and len(terms) > 1:
                lines.append(f"    {' '.join(terms)} = partition(triangle)")
            else:
                lines.extend(f"    {t} = {_term(rng, lo, hi)}" for t in terms)
        lines.append("}")
        outs.append((f"y{j}", terms))
    lines.append("rules {")
    for _ in range(rng.randint(1, 8)):
        used = rng.sample(ins, rng.randint(1, len(ins)))
        lits = [_literal(rng, v, t) for v, t in used]
        conn = rng.choice([" and ", " or "])
        cond = conn.join(lits)
        if len(lits) > 1 and rng.random() < 0.25:
            cond = f"not ({cond})"
        if rng.random() < 0.2:
            v, t = rng.choice(ins)
            cond = f"({cond}) and {_literal(rng, v, t)}"
        cons = ", ".join(f"{v} is {rng.choice(t)}"
                         for v, t in rng.sample(outs, rng.randint(1, len(outs))))
        weight = f" weight {round(rng.uniform(0.05, 1), 3)}" if rng.random() < 0.3 else ""
        lines.append(f"    if {cond} then {cons}{weight}")
    lines.append("}")
    return "\n".join(lines) + "\n"
