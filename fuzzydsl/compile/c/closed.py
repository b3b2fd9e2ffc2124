"""Exact mode, max-min centroid in closed form where at most two output terms overlap.

On a piece of the output range where at most two terms t, u are non-zero, the aggregate is
max(min(h_t, μ_t), min(h_u, μ_u)) = min(h_t, μ_t) + min(h_u, μ_u) − min(min(h_t, h_u), μ_t, μ_u)
(inclusion–exclusion). When every line of every term rises from 0 (or is flat), and so does
the lower of two overlapping lines on each piece cut at their crossing, each part is a line
from 0 up to some top q clipped at a level c ≤ q, whose area and moment are polynomials in
c' = min(c, q) (for a line of width w from 0 at x_lo up to q, σ = ±1 its direction):

    area   = w·(c' − c'²/(2q))
    moment = w·(x_lo − mid)·(c' − c'²/(2q)) + σ·w²·(c'/2 − c'³/(6q²))

Summing the coefficients of the lines that share a term (or a pair) and a top, the centroid
is a few Horner evaluations per term and per overlapping pair, straight-line code without
branches or table walks: Table 1's partitions of 7 triangles take 7 + 6 of them per output.
The sums are exact integrals of the same aggregate as the band form (``outputs._maxmin``), so
results agree with the engine to rounding; outputs that do not fit keep the band form.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ... import defuzz

SNAP = 1e-12  # end values this close to 0 or 1 are 0 or 1
NOISE = 64 * 2.0 ** -52  # a coefficient this small relative to its summed parts is their rounding
Coefficients = list[float]  # a1, a2, m1, m2, m3: area = c(a1 + c a2), moment = c(m1 + c(m2 + c m3))


def _line(y0: float, y1: float, x0: float, w: float, mid: float) -> tuple[float, Coefficients] | None:
    """(top, coefficients) of one line of a piece, or None when it neither rises from 0 nor
    is flat (a line between two positive levels: no polynomial in one clipped level)."""
    # the pieces' end values are sampled (two interior points, extrapolated): a foot or a
    # peak comes out within rounding of 0 or 1, which is what it is
    y0, y1 = (0.0 if abs(y) < SNAP else 1.0 if abs(y - 1.0) < SNAP else y for y in (y0, y1))
    if y0 == y1:  # flat at level y0: area w c', moment w (x_mid − mid) c'
        return y0, [w, 0.0, w * (x0 + w / 2.0 - mid), 0.0, 0.0]
    if min(y0, y1) != 0.0:
        return None
    q = max(y0, y1)
    sigma = 1.0 if y1 > y0 else -1.0
    x_lo = x0 if sigma > 0 else x0 + w
    d = x_lo - mid
    return q, [w, -w / (2.0 * q), w * d + sigma * w * w / 2.0, -w * d / (2.0 * q),
               -sigma * w * w / (6.0 * q * q)]


def _add(groups: dict[tuple[Any, ...], Coefficients], key: tuple[Any, ...], c: Coefficients,
         size: dict[tuple[Any, ...], Coefficients]) -> None:
    acc = groups.setdefault(key, [0.0] * 5)
    mag = size.setdefault(key, [0.0] * 5)
    for k in range(5):
        acc[k] += c[k]
        mag[k] += abs(c[k])


def _snap(groups: dict[tuple[Any, ...], Coefficients],
          size: dict[tuple[Any, ...], Coefficients]) -> None:
    """A summed coefficient within the rounding of its parts of 0 is 0: the moment of a term
    symmetric about the middle comes out as ±1e-18, which the C would multiply out for
    nothing (and the sum's exact value is 0). The change is below 1e-15 of the output's range."""
    for key, acc in groups.items():
        for k in range(5):
            if abs(acc[k]) <= NOISE * size[key][k]:
                acc[k] = 0.0


def closed_groups(shapes: Any, verts: Any, low: float, high: float, mid: float, n_terms: int
                  ) -> tuple[dict[tuple[Any, ...], Coefficients],
                             dict[tuple[Any, ...], Coefficients]] | None:
    """(per (term, top) and per (term, term, top) the summed coefficients), or None when some
    piece has three terms above 0 or some line does not fit (module docstring)."""
    terms: dict[tuple[Any, ...], Coefficients] = {}
    pairs: dict[tuple[Any, ...], Coefficients] = {}
    size: dict[tuple[Any, ...], Coefficients] = {}
    whole = defuzz.Pieces(shapes, verts, low, high, split_crossings=False)
    for j in range(len(whole.w)):
        if not whole.w[j] > 0:
            continue
        act = [t for t in range(n_terms) if max(whole.y0[t, j], whole.y1[t, j]) > 0]
        if len(act) > 2:
            return None
        for t in act:
            got = _line(float(whole.y0[t, j]), float(whole.y1[t, j]), float(whole.x0[j]),
                        float(whole.w[j]), mid)
            if got is None:
                return None
            _add(terms, (t, got[0]), got[1], size)
    cut = defuzz.Pieces(shapes, verts, low, high, split_crossings=True)
    for j in range(len(cut.w)):
        if not cut.w[j] > 0:
            continue
        act = [t for t in range(n_terms) if max(cut.y0[t, j], cut.y1[t, j]) > 0]
        if len(act) > 2:
            return None
        if len(act) < 2:
            continue
        t, u = act
        # no crossing inside a cut piece: the lower line is the lower at both ends
        y0 = float(min(cut.y0[t, j], cut.y0[u, j]))
        y1 = float(min(cut.y1[t, j], cut.y1[u, j]))
        if max(y0, y1) < SNAP:
            continue
        got = _line(y0, y1, float(cut.x0[j]), float(cut.w[j]), mid)
        if got is None:
            return None
        _add(pairs, (t, u, got[0]), got[1], size)
    _snap(terms, size)
    _snap(pairs, size)
    return terms, pairs


def horner(num: Any, c: str, coefs: Coefficients) -> str | None:
    """c(k0 + c(k1 + c k2 ...)) as C, the zero coefficients left out (exact: for a finite c,
    x + c·0 = x), or None when all are 0."""
    e: str | None = None
    for v in reversed(coefs):
        lit = num(v)
        tail = None if e is None else f"{c} * ({e})" if " " in e else f"{c} * {e}"
        if float(lit.rstrip("f")) == 0.0:
            e = tail
        else:
            e = lit if tail is None else f"{lit} + {tail}"
    if e is None:
        return None
    return f"{c} * ({e})" if " " in e else f"{c} * {e}"


def closed_lines(num: Any, real: str, terms: dict[tuple[Any, ...], Coefficients],
                 pairs: dict[tuple[Any, ...], Coefficients], present: set[int]) -> list[str]:
    """The C statements: area and moment summed over the terms, minus the pairs."""
    n = num
    lines = [f"{real} area = {n(0)}, mom = {n(0)}, c;"]

    def polys(sign: str, c: Coefficients) -> list[str]:
        out = []
        for var, part in (("area", c[:2]), ("mom", c[2:])):
            e = horner(n, "c", part)
            if e is not None:
                out.append(f"{var} {sign}= {e};")
        return out

    for (t, q), c in sorted(terms.items()):
        if t in present:
            lines.append(f"c = h[{t}] > {n(q)} ? {n(q)} : h[{t}];")
            lines += polys("+", c)
    for (t, u, q), c in sorted(pairs.items()):
        if t in present and u in present:
            lines.append(f"c = h[{t}] > h[{u}] ? h[{u}] : h[{t}];")
            lines.append(f"c = c > {n(q)} ? {n(q)} : c;")
            lines += polys("-", c)
    return lines


def group_list(terms: dict[tuple[Any, ...], Coefficients],
               pairs: dict[tuple[Any, ...], Coefficients], present: set[int]
               ) -> list[tuple[int, int, float, Coefficients]]:
    """The groups of ``closed_lines`` in its order as (t, u, top, coefficients), a term as the
    pair (t, t) (min(h_t, h_t) = h_t), a pair's coefficients negated (area − X = area + (−X),
    bit for bit): the rows of the per-cell form (``Sparse.cell_closed``)."""
    rows = [(t, t, q, list(c)) for (t, q), c in sorted(terms.items()) if t in present]
    rows += [(t, u, q, [-v for v in c]) for (t, u, q), c in sorted(pairs.items())
             if t in present and u in present]
    return rows


def usable(groups: Any) -> bool:
    return groups is not None and bool(np.isfinite([v for g in groups for c in g.values() for v in c]).all())
