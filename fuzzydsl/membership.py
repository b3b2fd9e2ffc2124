"""Membership-function shapes: one registry entry per name the language uses.

Each entry carries its parameter names, the ordering its parameters must respect, a vectorised
numpy evaluator, and, for piecewise-linear shapes, the polyline the exact centroid integrates.
Formulas follow fuzzylite's definitions (so cross-checks against pyfuzzylite compare like with
like); the MATLAB name of each shape is given where it differs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence, cast

import numpy as np

from . import formula as _formula

Array = np.ndarray
Evaluator = Callable[..., Array]


@dataclass(frozen=True)
class Shape:
    """One membership-function family.

    ``check`` returns a message when the parameters are not acceptable, else None.
    ``polyline`` (piecewise-linear shapes only) returns the (x, y) vertices of the shape clipped to
    the universe [lo, hi]; the exact centroid integrates over these.
    """

    name: str
    params: tuple[str, ...]
    evaluate: Evaluator
    doc: str
    check: Callable[[Sequence[float]], str | None] = lambda p: None
    polyline: Callable[[Sequence[float], float, float], tuple[Array, Array]] | None = None
    variadic: bool = False  # points(...) and linear(...) take any number of parameters
    sugeno: bool = False  # constant/linear: Takagi-Sugeno output terms only
    matlab: str | None = None

    @property
    def piecewise_linear(self) -> bool:
        return self.polyline is not None


def _ordered(names: str) -> Callable[[Sequence[float]], str | None]:
    """A check that the parameters are non-decreasing, e.g. a <= b <= c for a triangle."""

    def check(p: Sequence[float]) -> str | None:
        for i in range(len(p) - 1):
            if p[i] > p[i + 1]:
                return f"parameters must be ordered {names}; got {_fmt(p)}"
        return None

    return check


def _positive(index: int, name: str) -> Callable[[Sequence[float]], str | None]:
    def check(p: Sequence[float]) -> str | None:
        if not p[index] > 0:
            return f"{name} must be > 0; got {p[index]:g}"
        return None

    return check


def _all(*checks: Callable[[Sequence[float]], str | None]) -> Callable[[Sequence[float]], str | None]:
    def check(p: Sequence[float]) -> str | None:
        for c in checks:
            msg = c(p)
            if msg:
                return msg
        return None

    return check


def _fmt(p: Sequence[float]) -> str:
    return "(" + ", ".join(f"{v:g}" for v in p) + ")"


def _not_point(p: Sequence[float]) -> str | None:
    if p[0] == p[-1]:
        return f"the shape has zero width: first and last parameter are both {p[0]:g}"
    return None


# --- evaluators --------------------------------------------------------------------------------


VERTICAL = 5e-324  # the divisor of a vertical side: the smallest subnormal (see ``sides``)


def sides(a: float, b: float, c: float, d: float) -> tuple[float, float, float, float]:
    """(A, WA, D, WD) such that trapezoid(a, b, c, d) = clip(min((x − A)/WA, (D − x)/WD), 0, 1).

    A sloped side is fuzzylite's formula, (x − a)/(b − a) and (d − x)/(d − c): exactly 0 at and
    beyond the foot and, division being monotone, exactly 1 from b to c; a small degree is one
    correctly rounded quotient (no 1 − (…) near a foot, which is what gave 1e-16 there). A vertical
    side (a = b) is a step at b: A is the float just below b and WA the smallest subnormal, so
    (x − A)/WA is 0 up to A and ≥ 1 (or +inf) from b on; the same for c = d."""
    if b > a:
        A, WA = a, b - a
    else:
        A, WA = float(np.nextafter(b, -np.inf)), VERTICAL
    if d > c:
        D, WD = d, d - c
    else:
        D, WD = float(np.nextafter(c, np.inf)), VERTICAL
    return A, WA, D, WD


def trapezoid(x: Array, a: float, b: float, c: float, d: float) -> Array:
    """Rises on [a, b], 1 on [b, c], falls on [c, d] (MATLAB trapmf). a == b is a left shoulder.

    Exactly 0 outside (a, d), exactly 1 on [b, c] (see ``sides``). Two terms that share a side (a
    partition) have degrees that sum to 1 within 4 units of rounding (2⁻⁵⁰), not exactly: exact
    complements would need 1 − μ for one of them, which costs it its correct rounding."""
    A, WA, D, WD = sides(a, b, c, d)
    x = np.asarray(x, dtype=float)
    with np.errstate(over="ignore"):
        return cast(Array, np.clip(np.minimum((x - A) / WA, (D - x) / WD), 0.0, 1.0))


def triangle(x: Array, a: float, b: float, c: float) -> Array:
    """μ = (x−a)/(b−a) on [a, b], (c−x)/(c−b) on [b, c], 0 elsewhere (MATLAB trimf):
    ``trapezoid(a, b, b, c)``."""
    return trapezoid(x, a, b, b, c)


def rectangle(x: Array, start: float, end: float) -> Array:
    """1 on [start, end], 0 elsewhere."""
    return ((x >= start) & (x <= end)).astype(float)


def ramp(x: Array, start: float, end: float) -> Array:
    """Linear from 0 at ``start`` to 1 at ``end`` (falling when end < start), flat beyond."""
    if start == end:
        return np.zeros_like(x, dtype=float)
    return cast(Array, np.clip((x - start) / (end - start), 0.0, 1.0))


def gaussian(x: Array, mean: float, sigma: float) -> Array:
    """μ = exp(−(x−mean)² / (2σ²)) (MATLAB gaussmf(sigma, mean))."""
    return cast(Array, np.exp(-((x - mean) ** 2) / (2.0 * sigma * sigma)))


def gaussian2(x: Array, mean1: float, sigma1: float, mean2: float, sigma2: float) -> Array:
    """Left half of gaussian(mean1, sigma1) below mean1, right half of gaussian(mean2, sigma2)
    above mean2, 1 between (MATLAB gauss2mf, fuzzylite GaussianProduct)."""
    left = np.where(x < mean1, gaussian(x, mean1, sigma1), 1.0)
    right = np.where(x > mean2, gaussian(x, mean2, sigma2), 1.0)
    return left * right


def bell(x: Array, center: float, width: float, slope: float) -> Array:
    """μ = 1 / (1 + |(x−center)/width|^(2·slope)) (MATLAB gbellmf(width, slope, center))."""
    return cast(Array, 1.0 / (1.0 + np.abs((x - center) / width) ** (2.0 * slope)))


def _logistic(z: Array) -> Array:
    # exp overflow for large |z| is harmless (→ 0 or 1); silence the warning.
    with np.errstate(over="ignore"):
        result: Array = 1.0 / (1.0 + np.exp(-z))
        return result


def sigmoid(x: Array, inflection: float, slope: float) -> Array:
    """μ = 1 / (1 + exp(−slope·(x−inflection))) (MATLAB sigmf(slope, inflection))."""
    return _logistic(slope * (x - inflection))


def sigmoid_difference(x: Array, left: float, rising: float, falling: float, right: float) -> Array:
    """μ = |sig(x; left, rising) − sig(x; right, falling)| (MATLAB dsigmf)."""
    result: Array = np.abs(_logistic(rising * (x - left)) - _logistic(falling * (x - right)))
    return result


def sigmoid_product(x: Array, left: float, rising: float, falling: float, right: float) -> Array:
    """μ = sig(x; left, rising) · sig(x; right, falling) (MATLAB psigmf)."""
    result: Array = _logistic(rising * (x - left)) * _logistic(falling * (x - right))
    return result


def _spline_halves(x: Array, start: float, end: float) -> tuple[Array, Array, Array]:
    """(lower, upper, first) of the smooth spline on [start, end]: lower = 2t², upper = 2u² with
    t = (x − start)/w, u = (end − x)/w clipped to [0, 1], each computed directly (no 1 − (1 − …)),
    and ``first`` where t ≤ ½ (x in the first half)."""
    w = end - start
    t = np.clip((x - start) / w, 0.0, 1.0)
    u = np.clip((end - x) / w, 0.0, 1.0)
    return 2.0 * t * t, 2.0 * u * u, t <= 0.5


def s_shape(x: Array, start: float, end: float) -> Array:
    """Smooth 0→1 spline: 2t² up to the midpoint, 1−2u² after, t = (x−start)/(end−start),
    u = (end−x)/(end−start) (MATLAB smf, fuzzylite SShape)."""
    lower, upper, first = _spline_halves(np.asarray(x, dtype=float), start, end)
    return np.where(first, lower, 1.0 - upper)


def z_shape(x: Array, start: float, end: float) -> Array:
    """Smooth 1→0 spline, 1 − s_shape(start, end), computed directly so that its tail keeps its
    relative accuracy: 1−2t² up to the midpoint, 2u² after (MATLAB zmf, fuzzylite ZShape)."""
    lower, upper, first = _spline_halves(np.asarray(x, dtype=float), start, end)
    return np.where(first, 1.0 - lower, upper)


def pi_shape(x: Array, bottom_left: float, top_left: float, top_right: float, bottom_right: float) -> Array:
    """s_shape(bottom_left, top_left) · z_shape(top_right, bottom_right) (MATLAB pimf)."""
    result: Array = s_shape(x, bottom_left, top_left) * z_shape(x, top_right, bottom_right)
    return result


def cosine(x: Array, center: float, width: float) -> Array:
    """μ = ½(1 + cos(2π(x−center)/width)) on [center − width/2, center + width/2], 0 elsewhere.

    Computed as sin²(π·d/width), d = width/2 − |x − center| the distance to the nearer end of the
    support (the same value): exactly 0 at and beyond the ends, and no 1 + cos cancellation near
    them, so a small μ keeps its relative accuracy."""
    x = np.asarray(x, dtype=float)
    d = width / 2.0 - np.abs(x - center)
    return np.where(d > 0.0, np.square(np.sin(np.maximum(d, 0.0) * (np.pi / width))), 0.0)


def spike(x: Array, center: float, width: float) -> Array:
    """μ = exp(−|10·(x−center)/width|): a sharp peak of height 1 at ``center``."""
    return cast(Array, np.exp(-np.abs(10.0 * (x - center) / width)))


def singleton(x: Array, value: float) -> Array:
    """1 exactly at ``value``, 0 elsewhere (a crisp input term)."""
    result: Array = (x == value).astype(float)
    return result


def points(x: Array, *xy: float) -> Array:
    """Piecewise-linear through (x₁, y₁), (x₂, y₂), …; constant beyond the end points; at a
    repeated x (a vertical edge) the last of its y (as np.interp).

    Inside a segment the value is interpolated from its nearer end (y₀ + (y₁ − y₀)·t or
    y₁ + (y₀ − y₁)·u, t and u the fractions from each end): exactly y at a vertex, exactly 0 or 1
    on a flat segment, and a small μ near a foot keeps its relative accuracy."""
    xs, ys = np.asarray(xy[0::2], dtype=float), np.asarray(xy[1::2], dtype=float)
    x = np.asarray(x, dtype=float)
    n = len(xs)
    j = np.searchsorted(xs, x, side="right") - 1  # last vertex at or left of x
    jc = np.clip(j, 0, n - 2) if n > 1 else np.zeros_like(j)
    x0, x1 = xs[jc], xs[np.minimum(jc + 1, n - 1)]
    y0, y1 = ys[jc], ys[np.minimum(jc + 1, n - 1)]
    with np.errstate(divide="ignore", invalid="ignore"):
        w = x1 - x0
        t = (x - x0) / w
        u = (x1 - x) / w
        inner = np.where(t <= u, y0 + (y1 - y0) * t, y1 + (y0 - y1) * u)
    inner = np.clip(inner, np.minimum(y0, y1), np.maximum(y0, y1))
    at_vertex = ys[np.clip(j, 0, n - 1)]
    inside = (j >= 0) & (j < n - 1) & (x != xs[np.clip(j, 0, n - 1)])
    return np.where(j < 0, ys[0], np.where(inside, inner, at_vertex))


def arc(x: Array, start: float, end: float) -> Array:
    """A quarter circle (fuzzylite Arc) centred at ``end`` with radius |end − start|: 0 at
    ``start``, rising (start < end) or falling (start > end) to 1 at ``end``, 0 before ``start``
    and 1 beyond ``end``. fuzzylite writes μ = √(r² − (x − end)²)/|r|; with u = (x − start)/(end −
    start) clipped to [0, 1] that is √(u(2 − u)), which is exactly 0 at the foot (no r² − r²)."""
    with np.errstate(over="ignore"):  # far from a narrow arc: clipped anyway
        u = np.clip((np.asarray(x, dtype=float) - start) / (end - start), 0.0, 1.0)
    result: Array = np.sqrt(u * (2.0 - u))
    return result


def binary(x: Array, start: float, direction: float) -> Array:
    """1 from ``start`` on in the direction of ``direction``: x ≥ start when direction > start,
    x ≤ start when direction < start, else 0 (fuzzylite Binary, whose files write the direction
    as inf or -inf; any finite number beyond ``start`` says the same)."""
    x = np.asarray(x, dtype=float)
    result: Array = ((x >= start) if direction > start else (x <= start)).astype(float)
    return result


def concave(x: Array, inflection: float, end: float) -> Array:
    """fuzzylite Concave: 1 from ``end`` on (away from ``inflection``), ½ at ``inflection``, and
    (e − i)/((e − i) + (e − x)) on the approach side, tending to 0 but never reaching it. Rising
    when inflection < end, falling when inflection > end; one formula serves both, since
    (i − e)/(i − 2e + x) is the same quotient with both signs flipped."""
    x = np.asarray(x, dtype=float)
    w = end - inflection
    d = end - x
    approach = (d > 0.0) if w > 0.0 else (d < 0.0)  # signs compared, not d·w (it underflows)
    with np.errstate(divide="ignore", invalid="ignore"):
        result: Array = np.where(approach, w / (w + d), 1.0)
    return result


def semi_ellipse(x: Array, start: float, end: float) -> Array:
    """The upper half of an ellipse over [start, end] with height 1 (fuzzylite SemiEllipse):
    √(r² − (x − c)²)/r, r and c the half-width and centre, computed as 2√(t·u) with t, u the
    fractions (x − start)/w and (end − x)/w of the width w: exactly 0 at both ends."""
    x = np.asarray(x, dtype=float)
    w = end - start
    with np.errstate(over="ignore", invalid="ignore"):  # far outside a narrow support
        t = (x - start) / w
        u = (end - x) / w
        inside = (x >= start) & (x <= end)
        result: Array = np.where(inside, 2.0 * np.sqrt(np.clip(t * u, 0.0, None)), 0.0)
    return result


def function(x: Array, key: float) -> Array:
    """A function term (fuzzylite Function) of the input x: the formula registered under
    ``key`` (see fuzzydsl/formula.py), clipped to [0, 1] and 0 where it is undefined."""
    f = _formula.lookup(key)
    x = np.asarray(x, dtype=float)
    result: Array = np.broadcast_to(_formula.degree(_formula.evaluate(f.root, {"x": x})),
                                    x.shape).copy()
    return result


def constant(x: Array, value: float) -> Array:
    """Takagi-Sugeno constant consequent z = value (evaluated by the engine, not as a shape)."""
    return np.full_like(x, value, dtype=float)


def linear(x: Array, *coefficients: float) -> Array:  # pragma: no cover - the engine handles it
    """Takagi-Sugeno linear consequent z = c₁·in₁ + … + cₙ·inₙ + c₀ (one coefficient per input,
    in declaration order, then the constant)."""
    raise TypeError("linear terms are evaluated against all inputs by the engine")


# --- polylines for the exact centroid ------------------------------------------------------------


def _poly_from_vertices(xs: Sequence[float], ys: Sequence[float], lo: float, hi: float) -> tuple[Array, Array]:
    """Extend a shape's vertices flat to the universe ends and clip them to [lo, hi]."""
    x = np.asarray(xs, dtype=float)
    y = np.asarray(ys, dtype=float)
    x = np.concatenate([[min(lo, x[0])], x, [max(hi, x[-1])]])
    y = np.concatenate([[y[0]], y, [y[-1]]])
    inner = np.unique(np.clip(x, lo, hi))
    # Keep vertical edges (two y at one x) by evaluating just left and right of each vertex.
    out_x: list[float] = []
    out_y: list[float] = []
    for xv in inner:
        left = np.interp(xv, x, y, left=y[0], right=y[-1]) if xv == lo else _limit(x, y, xv, -1)
        right = _limit(x, y, xv, +1) if xv < hi else left
        out_x.append(xv)
        out_y.append(left)
        if right != left:
            out_x.append(xv)
            out_y.append(right)
    return np.asarray(out_x), np.asarray(out_y)


def _limit(x: Array, y: Array, xv: float, side: int) -> float:
    """One-sided limit of the polyline (x, y) at xv: side −1 from the left, +1 from the right."""
    idx = np.nonzero(x == xv)[0]
    if idx.size:
        return float(y[idx[0]] if side < 0 else y[idx[-1]])
    return float(np.interp(xv, x, y))


def _triangle_poly(p: Sequence[float], lo: float, hi: float) -> tuple[Array, Array]:
    a, b, c = p
    return _poly_from_vertices([a, b, c], [0.0, 1.0, 0.0], lo, hi)


def _trapezoid_poly(p: Sequence[float], lo: float, hi: float) -> tuple[Array, Array]:
    a, b, c, d = p
    return _poly_from_vertices([a, b, c, d], [0.0, 1.0, 1.0, 0.0], lo, hi)


def _rectangle_poly(p: Sequence[float], lo: float, hi: float) -> tuple[Array, Array]:
    s, e = p
    return _poly_from_vertices([s, s, e, e], [0.0, 1.0, 1.0, 0.0], lo, hi)


def _ramp_poly(p: Sequence[float], lo: float, hi: float) -> tuple[Array, Array]:
    s, e = p
    if s <= e:
        return _poly_from_vertices([s, e], [0.0, 1.0], lo, hi)
    return _poly_from_vertices([e, s], [1.0, 0.0], lo, hi)


def _points_poly(p: Sequence[float], lo: float, hi: float) -> tuple[Array, Array]:
    return _poly_from_vertices(list(p[0::2]), list(p[1::2]), lo, hi)


def _binary_poly(p: Sequence[float], lo: float, hi: float) -> tuple[Array, Array]:
    s, d = p
    return _poly_from_vertices([s, s], [0.0, 1.0] if d > s else [1.0, 0.0], lo, hi)


def _differ(i: int, j: int, text: str) -> Callable[[Sequence[float]], str | None]:
    def check(p: Sequence[float]) -> str | None:
        if p[i] == p[j]:
            return f"{text}; got {_fmt(p)}"
        return None

    return check


def _check_points(p: Sequence[float]) -> str | None:
    if len(p) < 4 or len(p) % 2:
        return "points(...) needs at least two (x, y) pairs"
    xs, ys = p[0::2], p[1::2]
    if any(xs[i] > xs[i + 1] for i in range(len(xs) - 1)):
        return "the x of points(...) must be non-decreasing"
    if any(not 0.0 <= v <= 1.0 for v in ys):
        return "the y of points(...) are memberships and must lie in [0, 1]"
    return None


def _check_linear(p: Sequence[float]) -> str | None:
    if len(p) < 1:
        return "linear(...) needs one coefficient per input and a constant"
    return None


def _ordered_pair(i: int, j: int, text: str) -> Callable[[Sequence[float]], str | None]:
    def check(p: Sequence[float]) -> str | None:
        if p[i] > p[j]:
            return f"parameters must satisfy {text}; got {_fmt(p)}"
        return None

    return check


def _strict(i: int, j: int, text: str) -> Callable[[Sequence[float]], str | None]:
    def check(p: Sequence[float]) -> str | None:
        if not p[i] < p[j]:
            return f"parameters must satisfy {text}; got {_fmt(p)}"
        return None

    return check


SHAPES: dict[str, Shape] = {
    s.name: s
    for s in [
        Shape("triangle", ("a", "b", "c"), triangle, triangle.__doc__ or "",
              _all(_ordered("a <= b <= c"), _not_point), _triangle_poly, matlab="trimf"),
        Shape("trapezoid", ("a", "b", "c", "d"), trapezoid, trapezoid.__doc__ or "",
              _all(_ordered("a <= b <= c <= d"), _not_point), _trapezoid_poly, matlab="trapmf"),
        Shape("rectangle", ("start", "end"), rectangle, rectangle.__doc__ or "",
              _all(_ordered("start <= end"), _not_point), _rectangle_poly),
        Shape("ramp", ("start", "end"), ramp, ramp.__doc__ or "", _not_point, _ramp_poly),
        Shape("gaussian", ("mean", "sigma"), gaussian, gaussian.__doc__ or "",
              _positive(1, "sigma"), matlab="gaussmf"),
        Shape("gaussian2", ("mean1", "sigma1", "mean2", "sigma2"), gaussian2, gaussian2.__doc__ or "",
              _all(_positive(1, "sigma1"), _positive(3, "sigma2")), matlab="gauss2mf"),
        Shape("bell", ("center", "width", "slope"), bell, bell.__doc__ or "",
              _all(_positive(1, "width"), _positive(2, "slope")), matlab="gbellmf"),
        Shape("sigmoid", ("inflection", "slope"), sigmoid, sigmoid.__doc__ or "", matlab="sigmf"),
        Shape("sigmoid_difference", ("left", "rising", "falling", "right"), sigmoid_difference,
              sigmoid_difference.__doc__ or "", _ordered_pair(0, 3, "left <= right"), matlab="dsigmf"),
        Shape("sigmoid_product", ("left", "rising", "falling", "right"), sigmoid_product,
              sigmoid_product.__doc__ or "", _ordered_pair(0, 3, "left <= right"), matlab="psigmf"),
        Shape("s_shape", ("start", "end"), s_shape, s_shape.__doc__ or "",
              _strict(0, 1, "start < end"), matlab="smf"),
        Shape("z_shape", ("start", "end"), z_shape, z_shape.__doc__ or "",
              _strict(0, 1, "start < end"), matlab="zmf"),
        Shape("pi_shape", ("bottom_left", "top_left", "top_right", "bottom_right"), pi_shape,
              pi_shape.__doc__ or "",
              _all(_ordered("bottom_left <= top_left <= top_right <= bottom_right"),
                   _strict(0, 1, "bottom_left < top_left"), _strict(2, 3, "top_right < bottom_right")),
              matlab="pimf"),
        Shape("cosine", ("center", "width"), cosine, cosine.__doc__ or "", _positive(1, "width")),
        Shape("spike", ("center", "width"), spike, spike.__doc__ or "", _positive(1, "width")),
        Shape("singleton", ("value",), singleton, singleton.__doc__ or ""),
        Shape("points", ("x1", "y1", "x2", "y2", "..."), points, points.__doc__ or "",
              _check_points, _points_poly, variadic=True),
        Shape("arc", ("start", "end"), arc, arc.__doc__ or "",
              _differ(0, 1, "start and end must differ (the arc's radius is |end - start|)")),
        Shape("binary", ("start", "direction"), binary, binary.__doc__ or "",
              _differ(0, 1, "direction must lie above start (rising) or below it (falling)"),
              _binary_poly),
        Shape("concave", ("inflection", "end"), concave, concave.__doc__ or "",
              _differ(0, 1, "inflection and end must differ (the shape is 1/2 at the "
                      "inflection and 1 at the end)")),
        Shape("semi_ellipse", ("start", "end"), semi_ellipse, semi_ellipse.__doc__ or "",
              _strict(0, 1, "start < end")),
        Shape("function", ("formula",), function, function.__doc__ or ""),
        Shape("constant", ("value",), constant, constant.__doc__ or "", sugeno=True),
        Shape("linear", ("c1", "...", "c0"), linear, linear.__doc__ or "", _check_linear,
              variadic=True, sugeno=True),
    ]
}


def evaluate(shape: str, params: Sequence[float], x: Array) -> Array:
    """μ of the named shape at the points x."""
    return SHAPES[shape].evaluate(np.asarray(x, dtype=float), *params)


@dataclass(frozen=True)
class MatlabAlias:
    """A MATLAB membership function name, read with MATLAB's parameter order.

    ``order[k]`` is the position in MATLAB's parameter vector of our shape's k-th parameter:
    ``gaussmf(sigma, c)`` is ``gaussian(mean=c, sigma=sigma)``, so gaussmf's order is (1, 0).
    """

    name: str
    shape: str
    matlab_params: tuple[str, ...]
    order: tuple[int, ...]

    def to_shape(self, params: Sequence[float]) -> tuple[float, ...]:
        return tuple(params[i] for i in self.order)


#: MATLAB's names (Fuzzy Logic Toolbox), each with its own parameter order as MATLAB documents it
MATLAB_ALIASES: dict[str, MatlabAlias] = {
    a.name: a
    for a in [
        MatlabAlias("trimf", "triangle", ("a", "b", "c"), (0, 1, 2)),
        MatlabAlias("trapmf", "trapezoid", ("a", "b", "c", "d"), (0, 1, 2, 3)),
        MatlabAlias("gaussmf", "gaussian", ("sigma", "c"), (1, 0)),
        MatlabAlias("gauss2mf", "gaussian2", ("sig1", "c1", "sig2", "c2"), (1, 0, 3, 2)),
        MatlabAlias("gbellmf", "bell", ("a", "b", "c"), (2, 0, 1)),
        MatlabAlias("sigmf", "sigmoid", ("a", "c"), (1, 0)),
        MatlabAlias("dsigmf", "sigmoid_difference", ("a1", "c1", "a2", "c2"), (1, 0, 2, 3)),
        MatlabAlias("psigmf", "sigmoid_product", ("a1", "c1", "a2", "c2"), (1, 0, 2, 3)),
        MatlabAlias("smf", "s_shape", ("a", "b"), (0, 1)),
        MatlabAlias("zmf", "z_shape", ("a", "b"), (0, 1)),
        MatlabAlias("pimf", "pi_shape", ("a", "b", "c", "d"), (0, 1, 2, 3)),
    ]
}
