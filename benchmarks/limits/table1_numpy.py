"""The limit for numpy on rules/fuzzy_pi.fz (Table 1): everything known about this one system,
written as tightly as numpy allows, to measure what the engine's batch path could reach here.

Both inputs are uniform partitions of 7 triangles on [-1, 1]: x lies in segment k = ⌊3(x + 1)⌋
(0..5) where terms k and k + 1 have degrees 1 − f and f (f = 3(x + 1) − k), so 4 of the 49
rules can fire: min of the two degrees, the conclusions read from the table. Each output's
levels h (7, N) are the max of those 4 strengths per term; the centroid of max_t min(h_t, μ_t)
is the inclusion–exclusion closed form (at most two output terms overlap): a symmetric triangle
of half-width d clipped at h has area d·h(2 − h) about its centre, a shoulder d·h(1 − h/2)
with moment d²(h(1−h)²/2 + 1/6 − a²/2 + a³/3) from its vertex (a = 1 − h), the overlap of two
neighbours clipped at g = min(h_a, h_b, ½) area d·g(1 − g) centred between them.

It is not the engine's arithmetic (its degrees are (x − a)/(b − a), these 3(x + 1) − k):
``benchmarks/engine.py`` checks it against the engine to 1e-9 of each range before timing it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
BLOCK = 8192  # points per block: every array stays in cache

_NAMES = ["NB", "NM", "NS", "Z", "PS", "PM", "PB"]
_CELLS = """PB/NB PB/NB PM/NM PM/NM PS/NS Z/Z Z/Z
PB/NB PB/NB PM/NM PS/NS PS/NS Z/Z NS/Z
PM/NB PM/NM PM/NS PS/NS PS/Z Z/PS NS/PS
PM/NM PM/NM PS/NS Z/Z NS/PS NM/PM NM/PM
PS/NM PS/NS Z/Z NS/PS NS/PS NM/PM NM/PB
PS/Z Z/Z NS/PS NM/PS NM/PM NM/PB NB/PB
Z/Z Z/Z NM/PS NM/PM NM/PM NB/PB NB/PB"""
#: Table 1's conclusions, [e term, ed term] → output term, flattened to 7·e + ed
TABLES = [np.array([[_NAMES.index(c.split("/")[j]) for c in row.split()]
                    for row in _CELLS.splitlines()], dtype=np.intp).reshape(-1)
          for j in (0, 1)]
RANGES = [(-0.3, 0.3), (-0.06, 0.06)]


def _segment(x: Array) -> tuple[Array, Array]:
    """(k, f): x in segment k of the 7-term partition of [-1, 1], at fraction f of it."""
    u = (x + 1.0) * 3.0
    k = np.minimum(u.astype(np.intp), 5)
    return k, u - k


def _centroid(h: Array, lo: float, hi: float) -> Array:
    """Centroid of max_t min(h_t, tri_t) for the 7-term partition of [lo, hi] (0 where empty)."""
    d = (hi - lo) / 6.0
    centres = np.linspace(lo, hi, 7)
    P = 2.0 - h
    P *= h  # d·P: the area of a clipped inner triangle; d·P/2 of a shoulder
    half = np.array([0.5, 1, 1, 1, 1, 1, 0.5])
    area = half @ P
    moment = (half * centres) @ P
    for t, sign in ((0, 1.0), (6, -1.0)):  # a shoulder's centroid is not its vertex
        a = 1.0 - h[t]
        a2 = a * a
        moment += (sign * d) * ((h[t] * a2 - a2) * 0.5 + a2 * a * (1.0 / 3.0) + 1.0 / 6.0)
    g = np.minimum(h[:-1], h[1:])
    np.minimum(g, 0.5, out=g)
    G = 1.0 - g
    G *= g
    area -= G.sum(axis=0)
    moment -= (centres[:-1] + 0.5 * d) @ G
    return np.divide(moment, area, out=np.zeros_like(area), where=area > 0)


def table1(e: Array, ed: Array) -> tuple[Array, Array]:
    """(dKp, dKi) at the points (e, ed) (clamped to [-1, 1]), exact centroid."""
    n = len(e)
    outs = [np.empty(n), np.empty(n)]
    for s in range(0, n, BLOCK):
        x, y = np.clip(e[s:s + BLOCK], -1.0, 1.0), np.clip(ed[s:s + BLOCK], -1.0, 1.0)
        m = len(x)
        ke, fe = _segment(x)
        kd, fd = _segment(y)
        de, dd = (1.0 - fe, fe), (1.0 - fd, fd)
        cell = 7 * ke + kd
        cols = np.arange(m)
        w = [np.minimum(de[a], dd[b]) for a in (0, 1) for b in (0, 1)]
        cells = [cell + (7 * a + b) for a in (0, 1) for b in (0, 1)]
        for j, (table, (lo, hi)) in enumerate(zip(TABLES, RANGES)):
            h = np.zeros((7, m))
            flat = h.reshape(-1)
            for c in range(4):
                at = table.take(cells[c], mode="clip")
                at *= m
                at += cols
                np.maximum.at(flat, at, w[c])  # unbuffered: candidates may share a term
            outs[j][s:s + BLOCK] = _centroid(h, lo, hi)
    return outs[0], outs[1]
