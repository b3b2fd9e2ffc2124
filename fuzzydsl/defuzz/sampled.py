"""Sampled defuzzifiers (centroid, bisector, mom, som, lom on MATLAB's grid) and the
Takagi-Sugeno weighted average / weighted sum; see ``fuzzydsl.defuzz`` for the sampling rule."""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
from numpy.typing import NDArray

from .workspace import Workspace

Array = NDArray[Any]


def sample_grid(lo: float, hi: float, n: int, rule: str = "linspace") -> Array:
    """The sample points of the universe: ``linspace`` (MATLAB, the default) or ``midpoint``."""
    if rule == "midpoint":
        return lo + (np.arange(n) + 0.5) * ((hi - lo) / n)
    return np.linspace(lo, hi, n)


# --- sampled defuzzifiers: x (R,), mu (R, N) → value (N,), valid (N,) ----------------------------
# ``ws`` (optional): scratch buffers to reuse; the results then live in it until the next call.


def _ws(ws: Workspace | None) -> "Workspace":
    return Workspace() if ws is None else ws


def centroid(x: Array, mu: Array, ws: Workspace | None = None) -> tuple[Array, Array]:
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


def bisector(x: Array, mu: Array, ws: Workspace | None = None) -> tuple[Array, Array]:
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


def mom(x: Array, mu: Array, ws: Workspace | None = None) -> tuple[Array, Array]:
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


def som(x: Array, mu: Array, ws: Workspace | None = None) -> tuple[Array, Array]:
    """Smallest x_k where μ_k is maximal."""
    ws = _ws(ws)
    _, ok = _top(x, mu, ws)
    k = np.argmax(mu, axis=0)  # the first maximum
    return np.take(x, k, out=ws(x, "value", (mu.shape[1],))), ok


def lom(x: Array, mu: Array, ws: Workspace | None = None) -> tuple[Array, Array]:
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
