"""Test points for a system: random ones and the places where bugs live.

Per input: every term parameter (feet, peaks, shoulders, singleton values), its neighbouring
doubles (one ulp either side), the range ends, and values beyond them (clamping, or the error
where ``out_of_range = error``). Each special value of one input is combined with random values of
the others; a few points set every input to a special value at once.
"""

from __future__ import annotations

import math
import random
from typing import Any


def special_values(var: Any) -> list[float]:
    lo, hi = float(var.low), float(var.high)
    vals = {lo, hi, 0.5 * (lo + hi)}
    for t in var.terms:
        for p in t.params:
            p = float(p)
            if lo - (hi - lo) <= p <= hi + (hi - lo):
                vals.update((p, math.nextafter(p, -math.inf), math.nextafter(p, math.inf)))
    span = hi - lo
    vals.update((math.nextafter(lo, -math.inf), math.nextafter(hi, math.inf), lo - 0.1 * span,
                 hi + 0.25 * span))
    return sorted(v for v in vals if math.isfinite(v))


def points(system: Any, seed: int, n_random: int = 8, n_special: int = 24) -> list[dict[str, float]]:
    rng = random.Random(seed)
    ins = list(system.inputs)
    special = {v.name: special_values(v) for v in ins}

    def rand(v: Any) -> float:
        return rng.uniform(float(v.low), float(v.high))

    out: list[dict[str, float]] = [{v.name: rand(v) for v in ins} for _ in range(n_random)]
    pool = [(v, x) for v in ins for x in special[v.name]]
    rng.shuffle(pool)
    for v, x in pool[:n_special]:
        p = {u.name: rand(u) for u in ins}
        p[v.name] = x
        out.append(p)
    for _ in range(max(1, n_special // 8)):
        out.append({v.name: rng.choice(special[v.name]) for v in ins})
    return out
