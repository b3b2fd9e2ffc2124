"""Tsukamoto outputs: each monotonic term's inverse, the point of the universe where the term's
membership equals a rule's degree; the output is the degrees' weighted average (or sum) of those
points. The inverses are fuzzylite's formulas (Ramp, Sigmoid, SShape, ZShape, Concave)."""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
from numpy.typing import NDArray

Array = NDArray[Any]


def _ramp(y: Array, start: float, end: float) -> Array:
    return start + (end - start) * y


def _sigmoid(y: Array, inflection: float, slope: float) -> Array:
    with np.errstate(divide="ignore"):
        return inflection + np.log(1.0 / y - 1.0) / -slope


def _s_shape(y: Array, start: float, end: float) -> Array:
    return np.where(y <= 0.5, start + (end - start) * np.sqrt(y / 2.0),
                    end - (end - start) * np.sqrt((1.0 - y) / 2.0))


def _z_shape(y: Array, start: float, end: float) -> Array:
    return np.where(y <= 0.5, end - (end - start) * np.sqrt(y / 2.0),
                    start + (end - start) * np.sqrt((1.0 - y) / 2.0))


def _concave(y: Array, inflection: float, end: float) -> Array:
    with np.errstate(divide="ignore"):
        return (inflection - end) / y + 2.0 * end - inflection


INVERSES: dict[str, Callable[..., Array]] = {
    "ramp": _ramp, "sigmoid": _sigmoid, "s_shape": _s_shape, "z_shape": _z_shape,
    "concave": _concave,
}


def inverse(shape: str, params: tuple[float, ...], y: Array, low: float, high: float) -> Array:
    """The point where the term's membership is y. y above 1 (several rules' degrees summed): a
    ramp's line continues (fuzzylite's formula); a curve, which has no point above 1, takes 1,
    where it fully holds. An infinite point (a sigmoid at 0 or 1) is the end of the universe it
    tends to."""
    y = np.asarray(y, dtype=float)
    z = INVERSES[shape](y if shape == "ramp" else np.minimum(y, 1.0), *params)
    return np.where(np.isposinf(z), high, np.where(np.isneginf(z), low, z))


def defuzzify(W: Array, shapes: list[tuple[str, tuple[float, ...]]], low: float, high: float,
              weighted_sum: bool) -> tuple[Array, Array]:
    """(values, fired) from per-term degrees W (n_terms, N): Σ w·z / Σ w (or Σ w·z); terms with
    degree 0 carry no weight and are not inverted."""
    num = np.zeros(W.shape[1])
    den = np.zeros(W.shape[1])
    for t, (shape, params) in enumerate(shapes):
        w = W[t]
        live = w > 0
        if not live.any():
            continue
        z = inverse(shape, params, np.where(live, w, 0.5), low, high)
        num += np.where(live, w * z, 0.0)
        den += w
    fired = den > 0
    if weighted_sum:
        return num, fired
    return np.divide(num, den, out=np.zeros_like(num), where=fired), fired
