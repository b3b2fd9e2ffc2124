"""How far a lookup table strays from the engine between its nodes: the engine sampled on the grid,
the measurement points (cell centres, edge midpoints, random, faces, beside nodes and steps) and
the measured error (the method is described in ``fuzzydsl.compile.lut``)."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

N_CENTRES = 100_000
N_EDGES = 30_000
N_RANDOM = 100_000
N_FACES = 10_000
N_BESIDE = 20_000  # points just beside a node (where a jump at a node shows)
N_STEP = 500  # points on and beside each step of an input term, per step
N_NODES = 5_000  # grid nodes among the points (for the no-rule flags there)
EVAL_BLOCK = 1 << 17  # points per engine call while sampling (bounds the memory used)

Array = np.ndarray

# --- compiling -----------------------------------------------------------------------------------


def _engine_at(engine: Any, names: Sequence[str], X: Array,
               fallback: Array | None = None) -> Array:
    """(n_outputs, N) engine values at the points X (d, N), in blocks to bound memory; with
    ``fallback`` (a bool array (n_outputs, N)) also where no rule fired."""
    n = X.shape[1]
    outs = engine.output_names
    res = np.empty((len(outs), n))
    for s in range(0, n, EVAL_BLOCK):
        e = min(n, s + EVAL_BLOCK)
        r = engine.evaluate({name: X[i, s:e] for i, name in enumerate(names)},
                            firing=fallback is not None)
        for k, o in enumerate(outs):
            res[k, s:e] = r[o]
            if fallback is not None:
                fallback[k, s:e] = r.fallback[o]
    return res


def sample(engine: Any, axes: Sequence[Array]) -> Array:
    """The engine on every node of the grid of the given axes: (*size, n_outputs)."""
    size = tuple(len(a) for a in axes)
    d = len(size)
    total = int(np.prod(size))
    values = np.empty((total, len(engine.output_names)))
    # walk the nodes in C order, EVAL_BLOCK at a time, without materialising the full mesh
    for s in range(0, total, EVAL_BLOCK):
        e = min(total, s + EVAL_BLOCK)
        idx = np.unravel_index(np.arange(s, e), size)
        X = np.empty((d, e - s))
        for i in range(d):
            X[i] = axes[i][idx[i]]
        values[s:e] = _engine_at(engine, engine.input_names, X).T
    return values.reshape(tuple(size) + (len(engine.output_names),))


def _mid(a: Array, b: Array) -> Array:
    """Half-way between a <= b, without the overflow of (a + b)/2 near ±1e308."""
    mid: Array = a + (b - a) / 2
    return mid


def measurement_points(axes: Sequence[Array], seed: int, scale: float = 1.0,
                       steps: Sequence[tuple[int, float]] = ()) -> tuple[Array, slice]:
    """The points the error is measured on (see the module docstring), on the cells of the
    given axes, and the slice of the uniform random ones (for the RMS). ``scale`` multiplies
    every count (tests use > 1); ``steps`` are (input, coordinate) pairs where an input term
    jumps (``fuzzydsl.compile.jumps``): points on them and just beside them are added."""
    rng = np.random.default_rng(seed)
    size = [len(a) for a in axes]
    low = np.array([a[0] for a in axes])
    high = np.array([a[-1] for a in axes])
    d = len(size)
    cells = np.asarray(size) - 1
    parts = []
    n_cells = int(np.prod(cells.astype(np.float64)))
    n_c = int(N_CENTRES * scale)
    if n_cells <= n_c:
        idx = np.unravel_index(np.arange(n_cells), tuple(cells))
    else:
        idx = tuple(rng.integers(0, c, n_c) for c in cells)
    parts.append(np.array([_mid(axes[i][idx[i]], axes[i][idx[i] + 1]) for i in range(d)]))
    n_e = int(N_EDGES * scale)
    E = np.array([axes[i][rng.integers(0, size[i], n_e)] for i in range(d)])
    along = rng.integers(0, d, n_e)
    for i in range(d):
        m = along == i
        k = rng.integers(0, cells[i], int(m.sum()))
        E[i, m] = _mid(axes[i][k], axes[i][k + 1])
    parts.append(E)
    n_r = int(N_RANDOM * scale)
    R = rng.uniform(low[:, None], high[:, None], (d, n_r))
    start = sum(p.shape[1] for p in parts)
    parts.append(R)
    n_f = int(N_FACES * scale)
    F = rng.uniform(low[:, None], high[:, None], (d, n_f))
    which = rng.integers(0, d, n_f)
    side = rng.integers(0, 2, n_f).astype(bool)
    F[which, np.arange(n_f)] = np.where(side, high[which], low[which])
    parts.append(F)
    # beside a node: a jump that sits on a node (a rectangle's edge, a foot where the output
    # falls back to its default) shows only there, at 1e-9 of a cell from the node
    n_b = int(N_BESIDE * scale)
    B = rng.uniform(low[:, None], high[:, None], (d, n_b))
    along = rng.integers(0, d, n_b)
    for i in range(d):
        m = np.flatnonzero(along == i)
        k = rng.integers(0, size[i], len(m))
        w = np.diff(axes[i])
        left = rng.integers(0, 2, len(m)).astype(bool) & (k > 0)
        left |= k == size[i] - 1
        gap = np.where(left, -w[np.maximum(k - 1, 0)], w[np.minimum(k, size[i] - 2)]) * 1e-9
        B[i, m] = np.clip(axes[i][k] + gap, low[i], high[i])
    parts.append(B)
    # nodes themselves (error 0): where the output takes its no-rule value only on nodes (two
    # terms' feet meeting there), their flags show the jump that the points beside them measure
    n_n = int(N_NODES * scale)
    parts.append(np.array([axes[i][rng.integers(0, size[i], n_n)] for i in range(d)]))
    for i, x in steps:  # on a step and on both sides of it
        n_s = max(3, int(N_STEP * scale))
        S = rng.uniform(low[:, None], high[:, None], (d, n_s))
        eps = 1e-9 * (high[i] - low[i])
        S[i] = np.clip(x + np.array([0.0, -eps, eps])[np.arange(n_s) % 3], low[i], high[i])
        parts.append(S)
    return np.concatenate(parts, axis=1), slice(start, start + n_r)


def measure(table: Any, engine: Any, seed: int, scale: float = 1.0,
            steps: Sequence[tuple[int, float]] = ()) -> tuple[Array, Array, int, Array, Array]:
    """(max, rms, n_points, fallback, X) of |table − engine| per output between the nodes, with
    the engine's no-rule flags (n_outputs, N) at the points X (d, N)."""
    X, rand = measurement_points(table.axes, seed, scale, steps)
    fallback = np.zeros((table.n_outputs, X.shape[1]), dtype=bool)
    want = _engine_at(engine, table.input_names, X, fallback)
    got = table.evaluate_array(X)
    err = np.abs(got - want)
    return err.max(axis=1), np.sqrt(np.mean(err[:, rand] ** 2, axis=1)), X.shape[1], fallback, X

