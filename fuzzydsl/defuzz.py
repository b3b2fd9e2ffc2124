"""Defuzzifiers: sampled (centroid, bisector, mom, som, lom), exact centroids of piecewise-linear
aggregates, and the Takagi-Sugeno weighted average / weighted sum.

Sampling rule (the language's semantics for ``resolution = N``): MATLAB's. The universe is
sampled at ``x_k = linspace(lo, hi, N)`` (both ends included) and the aggregate μ_k = μ(x_k) is
reduced by plain discrete sums:

    centroid  Σ μ_k x_k / Σ μ_k
    bisector  x_k for the first k with Σ_{i≤k} μ_i ≥ ½ Σ μ_i
    mom       mean of the x_k where μ_k = max μ
    som, lom  smallest / largest x_k where μ_k = max μ   (MATLAB's som/lom compare |x|; we do not)

Compared with the integral, the discrete centroid weights the two end samples by a full step
instead of half a step: an O(h) bias, h = (hi − lo)/(N − 1), wherever μ(lo) or μ(hi) > 0.
pyfuzzylite instead uses the midpoint rule on N cells, x_k = lo + (k + ½)(hi − lo)/N (O(h²));
``sample_grid(..., rule="midpoint")`` gives that grid for cross-checks.

Exact centroid: for piecewise-linear terms, implication min or prod and aggregation max or sum,
the aggregate is itself piecewise linear and ∫μ, ∫xμ are computed in closed form per point (see
``ExactMaxMin``, ``ExactMaxProd``, ``ExactSum``). All functions are vectorised over N points;
arrays are laid out (k, N): one row per term/rule/sample, the points along the fast axis.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from .membership import evaluate as membership

Array = np.ndarray

_BIG = 1e300  # stands in for 1/0 where a slope is zero (see _Layer.band)


def sample_grid(lo: float, hi: float, n: int, rule: str = "linspace") -> Array:
    """The sample points of the universe: ``linspace`` (MATLAB, the default) or ``midpoint``."""
    if rule == "midpoint":
        return lo + (np.arange(n) + 0.5) * ((hi - lo) / n)
    return np.linspace(lo, hi, n)


# --- sampled defuzzifiers: x (R,), mu (R, N) → value (N,), valid (N,) ----------------------------
# ``ws`` (optional): scratch buffers to reuse; the results then live in it until the next call.


def _ws(ws: "Workspace | None") -> "Workspace":
    return Workspace() if ws is None else ws


def centroid(x: Array, mu: Array, ws: "Workspace | None" = None) -> tuple[Array, Array]:
    """Σ μ_k x_k / Σ μ_k."""
    ws = _ws(ws)
    n = mu.shape[1]
    ones_x = ws(x, "1x", (2, len(x)))  # [1; x]: both sums in one pass over μ
    ones_x[0] = 1.0
    ones_x[1] = x
    sums = np.matmul(ones_x, mu, out=ws(x, "sums", (2, n)))
    den, num = sums[0], sums[1]
    ok = np.greater(den, 0.0, out=ws(x, "ok", (n,), bool))
    value = ws(x, "value", (n,))
    value[...] = 0.0
    return np.divide(num, den, out=value, where=ok), ok


def bisector(x: Array, mu: Array, ws: "Workspace | None" = None) -> tuple[Array, Array]:
    """x_k of the first k whose running sum reaches half the total (MATLAB defuzz 'bisector')."""
    ws = _ws(ws)
    n = mu.shape[1]
    cs = np.cumsum(mu, axis=0, out=ws(x, "cs", mu.shape))
    total = cs[-1]
    half = np.multiply(total, 0.5, out=ws(x, "half", (n,)))
    reached = np.greater_equal(cs, half, out=ws(x, "reached", mu.shape, bool))
    k = np.argmax(reached, axis=0)
    return np.take(x, k, out=ws(x, "value", (n,))), np.greater(total, 0.0,
                                                               out=ws(x, "ok", (n,), bool))


def _top(x: Array, mu: Array, ws: Workspace) -> tuple[Array, Array]:
    n = mu.shape[1]
    top = np.max(mu, axis=0, out=ws(x, "top", (n,)))
    return top, np.greater(top, 0.0, out=ws(x, "ok", (n,), bool))


def mom(x: Array, mu: Array, ws: "Workspace | None" = None) -> tuple[Array, Array]:
    """Mean of the x_k where μ_k is maximal."""
    ws = _ws(ws)
    n = mu.shape[1]
    top, ok = _top(x, mu, ws)
    at = np.equal(mu, top, out=ws(x, "at", mu.shape))  # 1.0 at the maxima, else 0.0
    ones_x = ws(x, "1x", (2, len(x)))
    ones_x[0] = 1.0
    ones_x[1] = x
    sums = np.matmul(ones_x, at, out=ws(x, "sums", (2, n)))
    return np.divide(sums[1], sums[0], out=ws(x, "value", (n,))), ok


def som(x: Array, mu: Array, ws: "Workspace | None" = None) -> tuple[Array, Array]:
    """Smallest x_k where μ_k is maximal."""
    ws = _ws(ws)
    _, ok = _top(x, mu, ws)
    k = np.argmax(mu, axis=0)  # the first maximum
    return np.take(x, k, out=ws(x, "value", (mu.shape[1],))), ok


def lom(x: Array, mu: Array, ws: "Workspace | None" = None) -> tuple[Array, Array]:
    """Largest x_k where μ_k is maximal."""
    ws = _ws(ws)
    _, ok = _top(x, mu, ws)
    k = np.argmax(mu[::-1], axis=0)  # the last maximum, counted from the end
    np.subtract(len(x) - 1, k, out=k)
    return np.take(x, k, out=ws(x, "value", (mu.shape[1],))), ok


SAMPLED: dict[str, Callable[..., tuple[Array, Array]]] = {
    "centroid": centroid, "bisector": bisector, "mom": mom, "som": som, "lom": lom,
}


# --- Takagi-Sugeno: W (n_terms, N) summed firing per term, z (n_terms, N) term values ----------


def weighted_average(W: Array, z: Array) -> tuple[Array, Array]:
    """Σ_r w_r z_r / Σ_r w_r over the rules (grouped by term: Σ_t W_t z_t / Σ_t W_t)."""
    den = W.sum(axis=0)
    num = np.einsum("tn,tn->n", W, z)
    ok = den > 0
    return np.divide(num, den, out=np.zeros_like(num), where=ok), ok


def weighted_sum(W: Array, z: Array) -> tuple[Array, Array]:
    """Σ_r w_r z_r (no normalisation)."""
    return np.einsum("tn,tn->n", W, z), W.sum(axis=0) > 0


SUGENO: dict[str, Callable[[Array, Array], tuple[Array, Array]]] = {
    "weighted_average": weighted_average, "weighted_sum": weighted_sum,
}


# --- exact centroids ---------------------------------------------------------------------------


class Pieces:
    """The output terms cut into pieces on which every term is one straight line.

    ``edges`` are the sorted breakpoints: every vertex of every term inside [lo, hi], plus (with
    ``split_crossings``) every point where two terms' lines cross, so that on each piece the
    terms keep one order from top to bottom. ``y0, y1`` (n_terms, n_pieces) are each term's line
    at the left and right end of each piece (one-sided limits, so vertical edges are fine).
    """

    def __init__(self, shapes: Sequence[tuple[str, tuple[float, ...]]],
                 vertices: Sequence[Array], lo: float, hi: float, split_crossings: bool) -> None:
        xs = np.concatenate([np.asarray(v, dtype=float) for v in vertices] + [np.array([lo, hi])])
        self.shapes = shapes
        eps = SNAP * (hi - lo)
        edges = _snap(np.clip(xs, lo, hi), eps)
        y0, y1 = self._lines(edges)
        if split_crossings:
            extra = []
            for j in range(len(edges) - 1):
                d0 = y0[:, j][:, None] - y0[:, j][None, :]
                d1 = y1[:, j][:, None] - y1[:, j][None, :]
                s, t = np.nonzero(np.triu(d0 * d1 < 0, 1))
                u = d0[s, t] / (d0[s, t] - d1[s, t])
                extra.extend(edges[j] + u * (edges[j + 1] - edges[j]))
            if extra:
                edges = _snap(np.concatenate([edges, extra]), eps)
                y0, y1 = self._lines(edges)
        self.edges, self.y0, self.y1 = edges, y0, y1
        self.x0, self.w = edges[:-1], np.diff(edges)

    def _lines(self, edges: Array) -> tuple[Array, Array]:
        # A term is linear on each piece, so two interior samples give its line exactly; sampling
        # inside keeps away from the vertices, where a vertical edge has two values.
        a, b = edges[:-1], edges[1:]
        p, q = a + (b - a) / 3.0, a + 2.0 * (b - a) / 3.0
        y0 = np.empty((len(self.shapes), len(a)))
        y1 = np.empty_like(y0)
        for t, (shape, params) in enumerate(self.shapes):
            mp, mq = membership(shape, params, p), membership(shape, params, q)
            y0[t] = np.clip(2.0 * mp - mq, 0.0, 1.0)
            y1[t] = np.clip(2.0 * mq - mp, 0.0, 1.0)
        return y0, y1


SNAP = 1e-12  # breakpoints closer than this fraction of the range are one breakpoint


def _snap(xs: Array, eps: float) -> Array:
    """Sorted unique breakpoints, merging those within eps of the previous one.

    Partitions computed in floating point put "the same" vertex at −5.6e-17 in one term and 0 in
    the next; without merging, such slivers double the number of pieces (and so the work per
    point) for a contribution of order 1e-17.
    """
    xs = np.unique(xs)
    keep = np.concatenate([[True], np.diff(xs) > eps])
    out = xs[keep]
    out[-1] = xs[-1]  # keep the universe end exact
    return out


class _Layer:
    """One line per piece (a rank of ``ExactMaxMin``, or the (rule, piece) slots of ``ExactSum``)
    with what ``band`` needs, precomputed.

    A line runs from its top q (at x_top) down to its bottom p over a piece of width w; with s the
    fraction from the top end (0) to the bottom end (1) it is l(s) = q − (q − p)s. The band of it
    between the levels lo ≤ hi, v(s) = clamp(l(s) − lo, 0, hi − lo), is hi − lo up to
    sb = clamp((q − hi)/(q − p)), then linear from gb = clamp(q − lo, 0, hi − lo) at sb to
    ga = clamp(p − lo, 0, hi − lo) at sa = clamp((q − lo)/(q − p)), and 0 beyond:

        ∫v ds  = sb·(hi − lo) + (sa − sb)(gb + ga)/2
        ∫s v ds = (hi − lo)·sb²/2 + (sa − sb)(gb(2sb + sa) + ga(sb + 2sa))/6

    a sum of non-negative terms each proportional to the band's height: no F(0) − F(h)
    difference, so a weak rule's area keeps its relative accuracy (the C backend's ``fz_band``).
    """

    def __init__(self, term: Array, y0: Array, y1: Array, x0: Array, w: Array, mid: float) -> None:
        self.term = term.astype(np.intp)
        up = y1 > y0
        self.q = np.maximum(y0, y1)[:, None]
        self.p = np.minimum(y0, y1)[:, None]
        delta = (self.q - self.p)[:, 0]
        self.inv = np.where(delta > 0, 1.0 / np.where(delta > 0, delta, 1.0), _BIG)[:, None]
        xh = np.where(up, x0 + w, x0) - mid  # the top end, about the universe middle (precision)
        self.w = w[:, None]
        self.wxh = (w * xh)[:, None]
        self.wsw = (w * np.where(up, -w, w))[:, None]  # s runs towards the bottom end

    def band(self, lo: Array, hi: Array, ws: "Workspace | None" = None,
             scale: Array | None = None) -> tuple[Array, Array]:
        """Σ over pieces of ∫ v dx and ∫ (x − mid) v dx (see the class docstring); lo, hi of
        shape (n_pieces, N). ``scale`` (N,) multiplies the heights (a power of two: exact), for
        levels so small that the products would lose precision in subnormals.

        The sums over pieces add the rows in order, so a point's result does not depend on how
        many other points are in the batch."""
        ws = Workspace() if ws is None else ws
        shape = lo.shape
        hgt = np.subtract(hi, lo, out=ws(self, "hgt", shape))
        sb = np.subtract(self.q, hi, out=ws(self, "sb", shape))
        sb *= self.inv
        np.maximum(sb, 0.0, out=sb)
        np.minimum(sb, 1.0, out=sb)
        sa = np.subtract(self.q, lo, out=ws(self, "sa", shape))
        gb = np.minimum(np.maximum(sa, 0.0, out=ws(self, "gb", shape)), hgt, out=ws(self, "gb", shape))
        sa *= self.inv
        np.maximum(sa, 0.0, out=sa)
        np.minimum(sa, 1.0, out=sa)
        ga = np.subtract(self.p, lo, out=ws(self, "ga", shape))
        np.maximum(ga, 0.0, out=ga)
        np.minimum(ga, hgt, out=ga)
        if scale is not None:
            hgt *= scale
            gb *= scale
            ga *= scale
        d = np.subtract(sa, sb, out=ws(self, "d", shape))
        t = ws(self, "t", shape)
        A = ws(self, "A", shape)
        np.add(gb, ga, out=A)
        A *= d
        A *= 0.5
        np.multiply(sb, hgt, out=t)
        A += t  # ∫v ds
        M = ws(self, "M", shape)
        np.multiply(sb, 2.0, out=M)
        M += sa
        M *= gb  # gb(2sb + sa)
        np.multiply(sa, 2.0, out=t)
        t += sb
        t *= ga  # ga(sb + 2sa)
        M += t
        M *= d
        M *= 1.0 / 6.0
        np.multiply(sb, sb, out=t)
        t *= hgt
        t *= 0.5
        M += t  # ∫s v ds
        np.multiply(M, self.wsw, out=M)
        np.multiply(A, self.wxh, out=t)
        M += t
        A *= self.w
        return rowsum(A), rowsum(M)


def level_scale(h: Array) -> Array:
    """(N,) powers of two that bring each column's largest level of h (k, N) into [½, 1) (at
    most 2¹⁰⁰⁰: a subnormal level stays below ½)."""
    top = np.max(h, axis=0) if h.shape[0] else np.zeros(h.shape[1])
    _, e = np.frexp(np.where(top > 0, top, 1.0))
    return np.ldexp(1.0, np.minimum(-e, 1000))


def rowsum(a: Array) -> Array:
    """The sum over the first axis, row after row in order: unlike ``sum``, whose order (pairwise
    or not) depends on the memory layout, hence on the number of points, the result for one
    point does not depend on the batch it is in."""
    if a[0].size == 1:  # a column: reduce would sum it pairwise; two columns sum row by row
        a = np.repeat(a, 2, axis=-1)
        return np.add.reduce(a, axis=0)[..., :1]
    return np.add.reduce(a, axis=0)


class Workspace:
    """Scratch arrays reused from one block of points to the next.

    Allocating a fresh (rows × points) temporary per block costs more than the arithmetic done in
    it: blocks of ~1 MB come straight from mmap, and every first touch of a page faults. The
    engine keeps one workspace per thread, so engines stay safe to share between threads.
    """

    def __init__(self) -> None:
        self._buffers: dict[tuple[int, str, tuple[int, ...], type], Array] = {}

    def __len__(self) -> int:
        return len(self._buffers)

    def __call__(self, owner: object, name: str, shape: tuple[int, ...],
                 dtype: type = float) -> Array:
        key = (id(owner), name, tuple(shape), dtype)
        buf = self._buffers.get(key)
        if buf is None:
            buf = self._buffers[key] = np.empty(shape, dtype=dtype)
        return buf


class ExactMaxMin:
    """Exact ∫μ and ∫xμ of μ(x) = max_t min(h_t, μ_t(x)) (implication min, aggregation max).

    On a piece where the lines are ordered l₁ ≥ l₂ ≥ … ≥ l_A, with M₁ = 0 and
    M_{k+1} = max(M_k, h_k) (the running maximum of the levels in that order),

        μ(x) = Σ_k clamp(l_k − M_k, 0, M_{k+1} − M_k)

    (each term adds what line k shows above everything higher-ranked can reach), so ∫μ and ∫xμ
    are sums of the closed-form bands of ``_Layer.band``.
    No sorting per point and no per-point breakpoints: a handful of array operations per piece.
    """

    needs = "max"

    def __init__(self, pieces: Pieces, mid: float) -> None:
        y0, y1 = pieces.y0, pieces.y1
        active = np.maximum(y0, y1) > 0  # (n_terms, n_pieces)
        keep = active.any(axis=0) & (pieces.w > 0)
        y0, y1, active = y0[:, keep], y1[:, keep], active[:, keep]
        x0, w = pieces.x0[keep], pieces.w[keep]
        n_pieces = int(keep.sum())
        # rank the active lines of each piece by their value at the middle, highest first
        score = np.where(active, 0.5 * (y0 + y1), -1.0)
        order = np.argsort(-score, axis=0, kind="stable")
        depth = int(active.sum(axis=0).max()) if n_pieces else 0
        cols = np.arange(n_pieces)
        self.layers: list[_Layer] = []
        for k in range(depth):
            t = order[k]
            on = active[t, cols]
            ly0 = np.where(on, y0[t, cols], 0.0)  # padding: a zero line adds nothing
            ly1 = np.where(on, y1[t, cols], 0.0)
            self.layers.append(_Layer(t, ly0, ly1, x0, w, mid))
        self.mid = mid

    def area_moment(self, h: Array, ws: Workspace | None = None,
                    scale: Array | None = None) -> tuple[Array, Array]:
        """(∫μ, ∫(x − mid)μ) for levels h (n_terms, N): per rank k the band of line k between
        M_k and M_{k+1} = max(M_k, h_k) (``_Layer.band``)."""
        n = h.shape[1]
        if not self.layers:
            return np.zeros(n), np.zeros(n)
        ws = Workspace() if ws is None else ws
        shape = (len(self.layers[0].term), n)
        M = ws(self, "M", shape)
        M[...] = 0.0
        H = ws(self, "H", shape)
        area = np.zeros(n)
        moment = np.zeros(n)
        for layer in self.layers:
            np.take(h, layer.term, axis=0, out=H, mode="clip")
            np.maximum(M, H, out=H)
            f, g = layer.band(M, H, ws, scale)
            area += f
            moment += g
            M, H = H, M
        return area, moment


class ExactMaxProd:
    """Exact ∫μ and ∫xμ of μ(x) = max_t h_t μ_t(x) (implication prod, aggregation max).

    On each piece the scaled lines h_t l_t cross where the levels say, so per point the
    candidate breakpoints are all pairwise crossings (clipped to the piece); the envelope is linear
    between consecutive sorted candidates and is integrated there exactly (trapezoid for ∫μ, the
    linear-moment formula Δ/6·(f₀(2u₀ + u₁) + f₁(u₀ + 2u₁)) for ∫uμ).
    """

    needs = "max"

    def __init__(self, pieces: Pieces, mid: float) -> None:
        y0, y1 = pieces.y0, pieces.y1
        active = np.maximum(y0, y1) > 0
        keep = active.any(axis=0) & (pieces.w > 0)
        y0, y1, active = y0[:, keep], y1[:, keep], active[:, keep]
        self.x0 = (pieces.x0[keep] - mid)[:, None]
        self.w = pieces.w[keep][:, None]
        n_pieces = y0.shape[1]
        depth = int(active.sum(axis=0).max()) if n_pieces else 0
        order = np.argsort(~active, axis=0, kind="stable")[:depth]  # active terms first
        cols = np.arange(n_pieces)
        self.term = order.astype(np.intp)  # (A, n_pieces)
        on = active[order, cols]
        self.a = np.where(on, y0[order, cols], 0.0)[:, :, None]  # line = a + s·u, u ∈ [0, 1]
        self.s = np.where(on, y1[order, cols] - y0[order, cols], 0.0)[:, :, None]
        self.pairs = [(i, j) for i in range(depth) for j in range(i + 1, depth)]

    def area_moment(self, h: Array, ws: Workspace | None = None,
                    scale: Array | None = None) -> tuple[Array, Array]:
        n = h.shape[1]
        if self.term.size == 0:
            return np.zeros(n), np.zeros(n)
        if scale is not None:
            h = h * scale  # the envelope of h_t·l_t is linear in the levels
        H = h[self.term]  # (A, P, N)
        A0, S = H * self.a, H * self.s  # scaled lines: A0 + S·u
        cands = [np.zeros_like(A0[0]), np.ones_like(A0[0])]
        with np.errstate(divide="ignore", invalid="ignore"):
            for i, j in self.pairs:
                u = (A0[j] - A0[i]) / (S[i] - S[j])
                cands.append(np.clip(np.nan_to_num(u, nan=0.0, posinf=0.0, neginf=0.0), 0.0, 1.0))
        U = np.sort(np.stack(cands), axis=0)  # (K, P, N)
        f = (A0[:, None] + S[:, None] * U[None]).max(axis=0)  # envelope at the candidates
        du = np.diff(U, axis=0)
        fa, fb, ua, ub = f[:-1], f[1:], U[:-1], U[1:]
        int_f = rowsum(du * (fa + fb) * 0.5)
        int_uf = rowsum(du / 6.0 * (fa * (2 * ua + ub) + fb * (ua + 2 * ub)))
        area = rowsum(self.w * int_f)
        moment = rowsum(self.w * (self.x0 * int_f + self.w * int_uf))
        return area, moment


class ExactSum:
    """Exact ∫μ and ∫xμ of μ(x) = Σ_r I(w_r, μ_{t_r}(x)) (aggregation sum: MATLAB's unbounded sum).

    The integrals are linear in the rules. Prod implication: Σ_t W_t·(∫μ_t, ∫xμ_t) with W_t the
    summed firing of the rules concluding t. Min implication: ∫ min(w, l), the band of l between 0
    and w (``_Layer.band``) per piece of the rule's term, summed over the rules.
    """

    def __init__(self, pieces: Pieces, mid: float, implication: str,
                 rule_terms: Array | None = None) -> None:
        self.implication = implication
        self.needs = "sum" if implication == "prod" else "rules"
        y0, y1, x0, w = pieces.y0, pieces.y1, pieces.x0, pieces.w
        xm = x0 - mid
        # ∫ l and ∫ (x − mid) l over each piece, then per term
        xe = xm + w
        self.area_j = w * (y0 + y1) / 2.0  # (n_terms, n_pieces)
        self.moment_j = w / 6.0 * (y0 * (2 * xm + xe) + y1 * (xm + 2 * xe))
        self.area_t = self.area_j.sum(axis=1)
        self.moment_t = self.moment_j.sum(axis=1)
        if implication != "prod":
            assert rule_terms is not None
            rules, pcs = [], []
            for r, t in enumerate(rule_terms):
                js = np.nonzero(np.maximum(y0[t], y1[t]) > 0)[0]
                rules.extend([r] * len(js))
                pcs.extend(js)
            rr, jj = np.array(rules, dtype=np.intp), np.array(pcs, dtype=np.intp)
            tt = np.asarray(rule_terms, dtype=np.intp)[rr] if len(rr) else rr
            self.rule = rr
            self.layer = _Layer(tt, y0[tt, jj], y1[tt, jj], x0[jj], w[jj], mid) if len(rr) else None

    def area_moment(self, v: Array, ws: Workspace | None = None,
                    scale: Array | None = None) -> tuple[Array, Array]:
        """v: summed firing per term (prod) or firing per rule of this output (min)."""
        if self.implication == "prod":
            if scale is not None:
                v = v * scale
            # row by row in a fixed order (not a BLAS product): independent of the batch size
            return rowsum(self.area_t[:, None] * v), rowsum(self.moment_t[:, None] * v)
        if self.layer is None:
            return np.zeros(v.shape[1]), np.zeros(v.shape[1])
        hi = v[self.rule]
        return self.layer.band(np.zeros_like(hi), hi, ws, scale)
