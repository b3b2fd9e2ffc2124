"""The grid of a lookup table: the ``--grid``/``--max-error``/``--max-bytes`` options, the default
number of nodes per input, and where the nodes go (breakpoints first, fillers where terms change).

Inside a cell whose edges contain no breakpoint of an input's piecewise-linear terms, every
membership of that input is linear, so the nodes of an input are its terms' breakpoints in the
range plus filler nodes up to the requested count (see ``axis_nodes``)."""

from __future__ import annotations

import math
import re
from typing import Any, Sequence

import numpy as np

from ..errors import did_you_mean
from ..model import System
from .errors import CompileError

DEFAULT_NODES = 101  # per input, when the size budget allows
DEFAULT_BUDGET = 16 * 2**20  # bytes of table a default grid may use (within --max-bytes)
DEFAULT_MAX_BYTES = 64 * 2**20

Array = np.ndarray

# --- grid and error options ----------------------------------------------------------------------


def parse_grid(spec: str | None, system: System) -> dict[str, int]:
    """``--grid``: ``N`` (every input) or ``e=101,ed=51`` (the inputs not named keep the default).
    Returns the sizes given, by input name."""
    if spec is None:
        return {}
    names = [v.name for v in system.inputs]
    text = spec.strip()
    if re.fullmatch(r"[^=,]+", text):
        return {n: _grid_size(text, "--grid") for n in names}
    sizes: dict[str, int] = {}
    for part in text.split(","):
        name, eq, value = part.partition("=")
        name = name.strip()
        if not eq or not name:
            raise CompileError(f"--grid: expected N or name=N[,name=N...]; got {spec!r}")
        if name not in names:
            raise CompileError(f"--grid: unknown input {name!r}; system '{system.name}' has "
                               f"{', '.join(names)}", hint=did_you_mean(name, names))
        if name in sizes:
            raise CompileError(f"--grid: input {name!r} given twice")
        sizes[name] = _grid_size(value, f"--grid {name}")
    return sizes


def _grid_size(text: str, what: str) -> int:
    try:
        n = int(text.strip())
    except ValueError:
        raise CompileError(f"{what}: expected a whole number of nodes; got {text.strip()!r}") \
            from None
    if n < 2:
        raise CompileError(f"{what}: a grid needs at least 2 nodes per input; got {n}")
    return n


def parse_max_error(spec: str | None, system: System) -> dict[str, float] | None:
    """``--max-error``: ``E`` (output units, every output), ``P%`` (percent of each output's
    range) or ``name=E,name=P%`` per output (outputs not named are not constrained)."""
    if spec is None:
        return None
    outs = {v.name: v for v in system.outputs}
    text = spec.strip()
    if "=" not in text:
        return {n: _error_value(text, v.high - v.low) for n, v in outs.items()}
    bounds: dict[str, float] = {}
    for part in text.split(","):
        name, _, value = part.partition("=")
        name = name.strip()
        if name not in outs:
            raise CompileError(f"--max-error: unknown output {name!r}; system '{system.name}' "
                               f"has {', '.join(outs)}", hint=did_you_mean(name, outs))
        bounds[name] = _error_value(value, outs[name].high - outs[name].low)
    return bounds


def _error_value(text: str, span: float) -> float:
    t = text.strip()
    scale = 1.0
    if t.endswith("%"):
        t, scale = t[:-1], span / 100.0
    try:
        e = float(t) * scale
    except ValueError:
        raise CompileError(f"--max-error: expected a number, a percentage or name=value; got "
                           f"{text.strip()!r}") from None
    if not e > 0 or not math.isfinite(e):
        raise CompileError(f"--max-error: the bound must be a positive number; got {text.strip()!r}")
    return e


def parse_bytes(text: str) -> int:
    """``--max-bytes``: 67108864, 64MiB, 64M, 500k ..."""
    m = re.fullmatch(r"\s*(\d+(?:\.\d*)?)\s*([kKmMgG]?)(i?[bB])?\s*", text)
    if not m:
        raise CompileError(f"--max-bytes: expected a size such as 64MiB or 1000000; got {text!r}")
    scale = {"": 1, "k": 2**10, "m": 2**20, "g": 2**30}[m.group(2).lower()]
    n = int(float(m.group(1)) * scale)
    if n <= 0:
        raise CompileError(f"--max-bytes: must be positive; got {text!r}")
    return n


def table_bytes(sizes: Sequence[int], n_outputs: int) -> int:
    return 8 * n_outputs * int(np.prod(np.asarray(sizes, dtype=np.float64)))


def default_sizes(n_inputs: int, n_outputs: int, max_bytes: int = DEFAULT_MAX_BYTES) -> int:
    """Nodes per input of the default grid: DEFAULT_NODES, or fewer so that the whole table fits
    min(DEFAULT_BUDGET, max_bytes) (5 inputs x 3 outputs: 14 nodes per input, 12.3 MiB)."""
    budget = min(DEFAULT_BUDGET, max_bytes) / (8.0 * max(1, n_outputs))
    n = int(math.floor(budget ** (1.0 / max(1, n_inputs)) + 1e-9))
    return max(2, min(DEFAULT_NODES, n))


def aligned_size(var: Any, n_max: int) -> int:
    """A default number of nodes for one input: among n_max and the few below it (down to
    0.8·n_max), the largest whose nodes hit every breakpoint of the input's piecewise-linear
    terms, else n_max (kinks between nodes are where interpolation errs most): Table 1's
    partition of [-1, 1] has breakpoints at multiples of 1/3, and 97 nodes hit them all where
    101 miss them (max error 0.67% instead of 1.1% of the output range)."""
    from ..membership import SHAPES

    lo, hi = float(var.low), float(var.high)
    xs: list[float] = []
    for t in var.terms:
        shape = SHAPES[t.shape]
        if shape.piecewise_linear:
            xs.extend(_vertices(shape, t.params, lo, hi))
    pts = np.unique([x for x in xs if lo < x < hi])
    if len(pts) == 0 or n_max <= 3:
        return n_max
    for n in range(n_max, max(2, int(math.ceil(0.8 * n_max))) - 1, -1):
        u = (pts - lo) * (n - 1) / (hi - lo)
        if float(np.abs(u - np.round(u)).max()) < 1e-6:
            return n
    return n_max


def _polyline(shape: Any, params: Sequence[float], lo: float, hi: float) -> tuple[Array, Array]:
    """The vertices of a piecewise-linear shape clipped to [lo, hi]."""
    assert shape.polyline is not None, "only piecewise-linear shapes have a polyline"
    xs, ys = shape.polyline(params, lo, hi)
    return xs, ys


def _vertices(shape: Any, params: Sequence[float], lo: float, hi: float) -> list[float]:
    return [float(x) for x in _polyline(shape, params, lo, hi)[0]]


def breakpoints(var: Any) -> tuple[Array, bool]:
    """(sorted interior breakpoints of the input's piecewise-linear terms, whether every term
    is piecewise linear)."""
    from ..membership import SHAPES

    lo, hi = float(var.low), float(var.high)
    xs: list[float] = []
    all_pl = True
    for t in var.terms:
        shape = SHAPES[t.shape]
        if shape.piecewise_linear:
            xs.extend(_vertices(shape, t.params, lo, hi))
        else:
            all_pl = False
    pts = np.unique([x for x in xs if lo < x < hi])
    if len(pts) > 1:  # merge breakpoints closer than rounding (1e-12 of the range)
        keep = np.concatenate([[True], np.diff(pts) > 1e-12 * (hi - lo)])
        pts = pts[keep]
    return pts.astype(np.float64), all_pl


def _hits(pts: Array, lo: float, hi: float, n: int) -> bool:
    u = (pts - lo) * (n - 1) / (hi - lo)
    return len(pts) == 0 or float(np.abs(u - np.round(u)).max()) < 1e-6


def _flat(var: Any, a: float, b: float) -> bool:
    """Every term of the (all piecewise-linear) input constant on (a, b), an interval between
    consecutive breakpoints (so each term is one line there)."""
    from ..membership import SHAPES

    q = np.array([a + (b - a) / 3.0, a + 2.0 * (b - a) / 3.0])
    for t in var.terms:
        px, py = _polyline(SHAPES[t.shape], t.params, float(var.low), float(var.high))
        y = np.interp(q, px, py)
        if y[0] != y[1]:
            return False
    return True


def axis_nodes(var: Any, n: int, snap: bool = False) -> Array:
    """The n nodes of one input (module docstring): uniform when the input has no breakpoints
    or n uniform nodes hit them all (with ``snap``, the default grid, also a count between
    0.8·n and n that does, see ``aligned_size``); uniform too when n cannot hold every
    breakpoint; else the breakpoints plus n − 2 − #breakpoints fillers, each placed in the
    interval (between breakpoints where some term changes) whose spacing is then the widest."""
    lo, hi = float(var.low), float(var.high)
    pts, all_pl = breakpoints(var)
    if snap:
        m = aligned_size(var, n)
        if _hits(pts, lo, hi, m):
            return np.linspace(lo, hi, m)
    if _hits(pts, lo, hi, n) or n < len(pts) + 2:
        return np.linspace(lo, hi, n)
    edges = np.concatenate([[lo], pts, [hi]])
    widths = np.diff(edges)
    weight = widths.copy()
    if all_pl:
        flat = np.array([_flat(var, a, b) for a, b in zip(edges[:-1], edges[1:])])
        if not flat.all():
            weight[flat] = 0.0
    import heapq

    count = [0] * len(widths)
    heap = [(-w, j) for j, w in enumerate(weight) if w > 0]
    heapq.heapify(heap)
    for _ in range(n - len(edges)):
        _, j = heapq.heappop(heap)
        count[j] += 1
        heapq.heappush(heap, (-weight[j] / (count[j] + 1), j))
    parts = [np.linspace(a, b, k + 2)[:-1] for a, b, k in zip(edges[:-1], edges[1:], count)]
    nodes = np.concatenate(parts + [[hi]])
    nodes[0], nodes[-1] = lo, hi
    # fillers of an interval a few ulps wide (a range far from 0) round onto each other
    unique: Array = np.unique(nodes)
    return unique


def _mib(n: float) -> str:
    return f"{n / 2**20:.1f} MiB"

