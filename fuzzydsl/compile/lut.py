"""Lookup tables: a system sampled on a rectilinear grid, evaluated by multilinear interpolation.

``compile_lut(system)`` evaluates the reference engine on every node of a rectilinear grid (one
sorted array of nodes per input, both ends of every range included), measures how far
multilinear interpolation strays from the engine *between* the nodes, and returns a
``LookupTable``; ``save`` writes it as ``.npz``, ``load_lut`` reads it back.

Nodes (``axis_nodes``). Inside a cell whose edges contain no breakpoint of an input's
piecewise-linear terms, every membership of that input is linear, so the nodes of an input are
its terms' breakpoints in the range (the polylines' vertices; smooth shapes have none) plus
filler nodes up to the requested count, spread as evenly as possible over the intervals between
breakpoints where some term changes (an interval where every term of an all-piecewise-linear
input is constant gets none: the output does not vary, or varies affinely (Sugeno linear), along
that input there, so extra nodes cannot help). An input keeps a uniform axis (arithmetic cell
indexing, the fast path) when it has no breakpoints or when a uniform grid hits all of them
(the default grid takes the largest such count between 0.8x and 1x its budget: Table 1's 97). ``LookupTable.evaluate`` has the engine's interface: a dict
of scalars or arrays in, a dict out (floats for all-scalar input), inputs clamped to their range
(or rejected with the engine's message where the source says ``out_of_range = error``), NaN an
error, missing/unknown inputs an error naming the expected ones.

File format (``numpy.savez``, no pickles; ``format`` = ``fuzzydsl-lut``, ``format_version`` 2)
    ``values``     float64, shape (n_1, ..., n_d, n_outputs): the engine at the nodes
    ``nodes``      float64 (n_1 + ... + n_d,): the node coordinates of input 1, then input 2, ...
                   (each strictly increasing from low_i to high_i). Version 1 files have no
                   ``nodes``: node k of input i is at ``low_i + k·(high_i − low_i)/(n_i − 1)``
                   (``load_lut`` reads both)
    ``low, high``  float64 (d,): the input ranges; ``size`` int64 (d,): nodes per input
    ``clamp``      bool (d,): clamp out-of-range input (True) or reject it (False)
    ``out_low, out_high, fallback``  float64 (n_outputs,): output ranges and no-rule values
    ``max_error``  float64 (n_outputs,): the recorded error bound (see below), output units
    ``measured_max, rms_error``      float64 (n_outputs,): what was measured
    ``meta``       a JSON string: format, format_version, system, doc, inputs/outputs (name,
                   unit, source line and column), source path and sha256, compiler version, the
                   error-measurement method, its seed and point counts

Error bound. Interpolation is exact at the nodes; between them the error of each output is
measured on (a) every cell centre (a random sample of 100,000 cells when there are more),
(b) 30,000 midpoints of grid edges (one coordinate half-way between two adjacent nodes, the
others on nodes; cells and edges are those of the actual, possibly non-uniform, axes), (c)
100,000 uniform random points in the box, (d) 10,000 random points on its faces (one
coordinate at an end of its range, where clamped inputs land), (e) 20,000 points 1e-9 of a
cell beside a node (a jump that sits on a node shows only there) and (f) 500 points on and
beside every step of an input term (``fuzzydsl.compile.jumps``), plus 5,000 nodes (where the
engine's no-rule flags show a default taken on nodes only). ``measured_max`` is the
largest error seen, ``rms_error`` the RMS over (c) (an estimate of the L2 error over the box).
The recorded ``max_error`` is ``SAFETY`` (1.25) times the measured maximum, and what it is
worth is recorded in ``meta["error"]["kind"]``:

* ``"estimate"``: no output can jump. The engine's output is then continuous and piecewise
  smooth, but it has creases along curves that are not axis-aligned (min/max of two inputs'
  degrees, the switch between clipped terms), where no second-derivative bound holds, so no
  a-priori bound is derived: the number is a sampled maximum with a safety factor, checked by
  the tests on fresh seeds with more points (and on random systems), not a proof.
* ``"not a bound"``: some output can jump (``meta["error"]["not_a_bound"]`` and
  ``LookupTable.jumps`` name each cause and where it is written: a singleton/rectangle/vertical
  side of an input term, a drastic/nilpotent norm, a mom/som/lom/bisector defuzzifier, the
  no-rule default where the rules' supports end). A continuous interpolant errs by up to the
  jump next to it on every grid. ``--max-error`` refuses such an output (a located error at the
  cause); ``fuzzyc compile`` warns about each cause and about any output whose recorded error
  exceeds 1 % of its range.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from ..errors import FuzzyFileError, FuzzyValueError, Span, did_you_mean
from ..inputs import (InputSpec, check_names, matrix_inputs, matrix_outputs, read_arrays,
                      warns_when_clamped)
from ..model import System
from .atomic import write_bytes
from .errors import CompileError

FORMAT = "fuzzydsl-lut"
FORMAT_VERSION = 2
SAFETY = 1.25  # recorded bound = SAFETY x the largest error measured between the nodes
DEFAULT_NODES = 101  # per input, when the size budget allows
DEFAULT_BUDGET = 16 * 2**20  # bytes of table a default grid may use (within --max-bytes)
DEFAULT_MAX_BYTES = 64 * 2**20
MAX_REFINEMENTS = 12

N_CENTRES = 100_000
N_EDGES = 30_000
N_RANDOM = 100_000
N_FACES = 10_000
N_BESIDE = 20_000  # points just beside a node (where a jump at a node shows)
N_STEP = 500  # points on and beside each step of an input term, per step
N_NODES = 5_000  # grid nodes among the points (for the no-rule flags there)
EVAL_BLOCK = 1 << 17  # points per engine call while sampling (bounds the memory used)
CHUNK = 8192  # points per interpolation block: every temporary stays in the L2 cache

Array = np.ndarray


def compiler_version() -> str:
    from .. import __version__

    return f"fuzzyc {__version__}"


def source_hash(system: System) -> str | None:
    """sha256 of the source file's bytes (None for a system that was not loaded from a file)."""
    if not system.path:
        return None
    try:
        return hashlib.sha256(Path(system.path).read_bytes()).hexdigest()
    except OSError:
        return None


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
            xs.extend(float(x) for x in shape.polyline(t.params, lo, hi)[0])
    pts = np.unique([x for x in xs if lo < x < hi])
    if len(pts) == 0 or n_max <= 3:
        return n_max
    for n in range(n_max, max(2, int(math.ceil(0.8 * n_max))) - 1, -1):
        u = (pts - lo) * (n - 1) / (hi - lo)
        if float(np.abs(u - np.round(u)).max()) < 1e-6:
            return n
    return n_max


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
            xs.extend(float(x) for x in shape.polyline(t.params, lo, hi)[0])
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
        px, py = SHAPES[t.shape].polyline(t.params, float(var.low), float(var.high))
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
    return nodes


def _mib(n: float) -> str:
    return f"{n / 2**20:.1f} MiB"


# --- the table -----------------------------------------------------------------------------------


@dataclass
class LookupTable:
    """A sampled system with the engine's ``evaluate`` interface (see the module docstring)."""

    values: Array  # (*size, n_outputs)
    low: Array
    high: Array
    clamp: Array
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    out_low: Array
    out_high: Array
    fallback: Array
    max_error: Array = field(default_factory=lambda: np.zeros(0))
    measured_max: Array = field(default_factory=lambda: np.zeros(0))
    rms_error: Array = field(default_factory=lambda: np.zeros(0))
    meta: dict[str, Any] = field(default_factory=dict)
    path: str | None = None
    axes: Sequence[Array] | None = None  # node coordinates per input (None: uniform)
    #: why max_error is not a bound (``fuzzydsl.compile.jumps.Jump``s), found when compiled
    jumps: Sequence[Any] = ()

    def __post_init__(self) -> None:
        self.values = np.ascontiguousarray(self.values, dtype=np.float64)
        self.low = np.asarray(self.low, dtype=np.float64)
        self.high = np.asarray(self.high, dtype=np.float64)
        self.clamp = np.asarray(self.clamp, dtype=bool)
        self.size = tuple(int(n) for n in self.values.shape[:-1])
        if self.axes is None:
            self.axes = [np.linspace(lo, hi, n) for lo, hi, n in zip(self.low, self.high, self.size)]
        axes = [np.ascontiguousarray(a, dtype=np.float64) for a in self.axes]
        if len(axes) != len(self.size):
            raise ValueError(f"{len(axes)} node arrays for {len(self.size)} inputs")
        for i, a in enumerate(axes):
            if a.shape != (self.size[i],):
                raise ValueError(f"input {i}: {a.size} nodes for a table of {self.size[i]}")
            if not (a[0] == self.low[i] and a[-1] == self.high[i] and np.all(np.diff(a) > 0)):
                raise ValueError(f"input {i}: nodes must increase strictly from low to high")
        self.axes = axes
        #: per input: nodes equal to linspace(low, high, n) (arithmetic cell indexing)
        self.uniform = tuple(bool(np.array_equal(a, np.linspace(lo, hi, len(a))))
                             for a, lo, hi in zip(axes, self.low, self.high))
        self._interp = _Interpolator(self.values, axes, self.uniform)
        self._scalar = _ScalarPath(self)

    # -- descriptive ------------------------------------------------------------------------------

    @property
    def n_inputs(self) -> int:
        return len(self.input_names)

    @property
    def n_outputs(self) -> int:
        return len(self.output_names)

    @property
    def nbytes(self) -> int:
        return int(self.values.nbytes)

    @property
    def units(self) -> dict[str, str | None]:
        return {v["name"]: v.get("unit") for v in self.meta.get("inputs", []) +
                self.meta.get("outputs", [])}

    @property
    def warns(self) -> list[bool]:
        """Per input: clamping it gives a FuzzyRangeWarning (tables from before this was
        recorded: no warning, as they behaved)."""
        ins = self.meta.get("inputs", [])
        return [bool(ins[i].get("warn_out_of_range", False)) if i < len(ins)
                and isinstance(ins[i], dict) else False for i in range(len(self.input_names))]

    def axis(self, name: str) -> Array:
        """The node coordinates of one input."""
        return self.axes[self.input_names.index(name)].copy()

    def summary(self) -> str:
        grid = " x ".join(f"{n}={k}" for n, k in zip(self.input_names, self.size))
        rect = [n for n, u in zip(self.input_names, self.uniform) if not u]
        if rect:
            grid += f" (non-uniform, nodes on the breakpoints: {', '.join(rect)})"
        jumpy = self.unbounded_outputs()
        errs = ", ".join(f"{n} {'~' if n in jumpy else '≤'} {e:.3g} ({100 * e / (h - l):.3g}% "
                         f"of range{', not a bound' if n in jumpy else ''})"
                         for n, e, l, h in zip(self.output_names, self.max_error, self.out_low,
                                               self.out_high))
        return f"{self.meta.get('system', '?')}: grid {grid}, {_mib(self.nbytes)}; max error {errs}"

    def unbounded_outputs(self) -> set[str]:
        """The outputs whose recorded max_error is no bound (they can jump: see ``jumps``)."""
        found = self.meta.get("error", {}).get("not_a_bound") or []
        names: set[str] = set()
        for j in found:
            names |= set(j.get("outputs") or self.output_names) if isinstance(j, dict) else set()
        return names

    # -- evaluation -------------------------------------------------------------------------------

    def evaluate(self, inputs: Mapping[str, Any]) -> dict[str, Any]:
        """Outputs at the given points (dict name → array of the broadcast input shape, or float
        for all-scalar input), inputs clamped or rejected as the engine does. An (N, M) array
        (one column per input) gives an (N, K) array (one column per output), as the engine."""
        fast = self._scalar(inputs)
        if fast is not None:
            return fast
        error = lambda msg, i, hint: self._error(msg, i, hint)  # noqa: E731
        matrix = matrix_inputs(inputs, self.input_names, self.meta.get("system", "?"), error)
        if matrix is not None:  # an N×M array, as the engine takes it
            return matrix_outputs(self.evaluate(matrix[0]), self.output_names, matrix[1])
        X, shape, scalar = self._read_inputs(inputs)
        out = self._interp(X)
        if scalar:
            return {name: float(out[k, 0]) for k, name in enumerate(self.output_names)}
        return {name: out[k].reshape(shape) for k, name in enumerate(self.output_names)}

    def evaluate_array(self, X: Array) -> Array:
        """(n_outputs, N) at the points X (n_inputs, N), already validated (no clamping check)."""
        return self._interp(np.asarray(X, dtype=np.float64))

    def _error(self, message: str, i: int | None = None, hint: str | None = None) -> FuzzyValueError:
        ins = self.meta.get("inputs", [])
        at = ins[i] if i is not None and i < len(ins) else self.meta
        line, col = int(at.get("line", 1)), int(at.get("column", 1))
        return FuzzyValueError(message, Span(line, col, line, col + 1),
                               path=self.meta.get("source") or self.path, hint=hint)

    def _read_inputs(self, inputs: Mapping[str, Any]) -> tuple[Array, tuple[int, ...], bool]:
        specs = [InputSpec(name, float(lo), float(hi), bool(c), w)
                 for name, lo, hi, c, w in zip(self.input_names, self.low, self.high, self.clamp,
                                               self.warns)]
        error = lambda msg, i, hint: self._error(msg, i, hint)  # noqa: E731
        check_names(inputs, self.input_names, self.meta.get("system", "?"), error)
        return read_arrays(inputs, specs, error)

    # -- files ------------------------------------------------------------------------------------

    def to_bytes(self) -> bytes:
        return _npz_bytes({
            "values": self.values, "nodes": np.concatenate(self.axes), "low": self.low,
            "high": self.high, "size": np.asarray(self.size, dtype=np.int64), "clamp": self.clamp,
            "out_low": np.asarray(self.out_low, dtype=np.float64),
            "out_high": np.asarray(self.out_high, dtype=np.float64),
            "fallback": np.asarray(self.fallback, dtype=np.float64),
            "max_error": np.asarray(self.max_error, dtype=np.float64),
            "measured_max": np.asarray(self.measured_max, dtype=np.float64),
            "rms_error": np.asarray(self.rms_error, dtype=np.float64),
            "meta": np.array(json.dumps(self.meta, sort_keys=True, ensure_ascii=False))})

    def save(self, path: str | Path) -> None:
        """Write the table as .npz atomically (an earlier file stays intact if this fails)."""
        write_bytes(path, self.to_bytes())


def _npz_bytes(arrays: Mapping[str, Array]) -> bytes:
    """What ``numpy.savez`` writes, with a fixed timestamp on every member: savez stamps the zip
    entries with the current time, so two compiles of one file would differ byte for byte."""
    import io
    import zipfile

    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_STORED) as z:
        for name, a in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            with z.open(info, "w", force_zip64=True) as f:
                np.lib.format.write_array(f, np.asanyarray(a), allow_pickle=False)
    return buf.getvalue()


def load_lut(path: str | Path) -> LookupTable:
    """Read a table written by ``fuzzyc compile --target lut`` (or ``LookupTable.save``)."""
    p = str(path)
    try:
        with np.load(p, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except FileNotFoundError:
        raise FuzzyFileError("no such file", path=p) from None
    except IsADirectoryError:
        raise FuzzyFileError("is a directory, not a lookup table", path=p) from None
    except (OSError, ValueError) as exc:
        raise FuzzyFileError(f"not a fuzzydsl lookup table (.npz): {exc}", path=p) from None
    try:
        meta = json.loads(str(data["meta"]))
        if meta.get("format") != FORMAT:
            raise ValueError(f"format is {meta.get('format')!r}, not {FORMAT!r}")
        if int(meta.get("format_version", 0)) > FORMAT_VERSION:
            raise ValueError(f"format_version {meta['format_version']} is newer than this "
                             f"fuzzydsl understands ({FORMAT_VERSION})")
        values = data["values"]
        size = [int(n) for n in data["size"]]
        if tuple(values.shape[:-1]) != tuple(size):
            raise ValueError("values do not match the grid size")
        axes = None  # version 1: uniform axes
        if "nodes" in data:
            nodes = np.asarray(data["nodes"], dtype=np.float64)
            if nodes.shape != (sum(size),):
                raise ValueError("nodes do not match the grid size")
            axes = np.split(nodes, np.cumsum(size)[:-1])
        return LookupTable(axes=axes,
            values=values, low=data["low"], high=data["high"], clamp=data["clamp"],
            input_names=tuple(v["name"] for v in meta["inputs"]),
            output_names=tuple(v["name"] for v in meta["outputs"]),
            out_low=data["out_low"], out_high=data["out_high"], fallback=data["fallback"],
            max_error=data["max_error"], measured_max=data["measured_max"],
            rms_error=data["rms_error"], meta=meta, path=p)
    except (KeyError, ValueError, TypeError) as exc:
        raise FuzzyFileError(f"not a fuzzydsl lookup table: {exc}", path=p) from None


# --- interpolation -------------------------------------------------------------------------------


class _Interpolator:
    """Multilinear interpolation on a rectilinear grid, vectorised over blocks of CHUNK points.

    Per input, the cell i and the position t ∈ [0, 1] in it: on a uniform axis
    u = (x − low)·(n − 1)/(high − low), i = ⌊u⌋, t = u − i (arithmetic); on a non-uniform one
    i = searchsorted(nodes, x, "right") − 1, t = (x − nodes[i])·w[i] (w: the inverse cell
    widths). For one and two inputs the table is turned into per-cell polynomial coefficients
    once (bilinear: f = a + t·(b + d·s) + c·s), padded with a degenerate cell after the last node
    so that the top of the range (i = n − 1, t = 0) needs no special case: four gathers and six
    array operations per output. Three inputs and more gather the 2^d corners of each cell and
    reduce them one axis at a time.
    """

    def __init__(self, values: Array, axes: Sequence[Array], uniform: Sequence[bool]) -> None:
        self.size = values.shape[:-1]
        self.d = len(self.size)
        self.n_out = values.shape[-1]
        self.uniform = list(uniform)
        self.nodes = [np.asarray(a, dtype=np.float64) for a in axes]
        self.low = [float(a[0]) for a in axes]
        self.inv = [(len(a) - 1) / (float(a[-1]) - float(a[0])) for a in axes]
        # inverse cell widths, with a 0 for the degenerate cell after the last node
        self.winv = [np.concatenate([1.0 / np.diff(a), [0.0]]) for a in self.nodes]
        if self.d <= 2:
            self.coef = self._coefficients(values)
        else:
            self.flat = [np.ascontiguousarray(values[..., k]).reshape(-1) for k in range(self.n_out)]
            strides = np.cumprod((1,) + tuple(self.size[::-1]))[:-1][::-1]
            self.strides = [int(s) for s in strides]
            corners = np.array(np.meshgrid(*([[0, 1]] * self.d), indexing="ij")).reshape(self.d, -1)
            self.offsets = (np.asarray(self.strides)[:, None] * corners).sum(axis=0).astype(np.intp)
            self.block = max(512, CHUNK // (1 << (self.d - 2)))

    def _coefficients(self, values: Array) -> list[list[Array]]:
        V = values
        if self.d == 1:
            V = V[:, None, :]  # a second axis of one node: the bilinear code with s = 0
        Vp = np.concatenate([V, V[-1:]], axis=0)
        Vp = np.concatenate([Vp, Vp[:, -1:]], axis=1)
        f00, f10, f01, f11 = Vp[:-1, :-1], Vp[1:, :-1], Vp[:-1, 1:], Vp[1:, 1:]
        parts = (f00, f10 - f00, f01 - f00, f11 - f10 - f01 + f00)
        self.ny = V.shape[1]
        return [[np.ascontiguousarray(p[..., k]).reshape(-1) for p in parts]
                for k in range(self.n_out)]

    def __call__(self, X: Array) -> Array:
        n = X.shape[1]
        out = np.empty((self.n_out, n))
        block = CHUNK if self.d <= 2 else self.block
        for s in range(0, n, block):
            e = min(n, s + block)
            if self.d <= 2:
                self._bilinear(X[:, s:e], out[:, s:e])
            else:
                self._multilinear(X[:, s:e], out[:, s:e])
        return out

    def _cell(self, x: Array, i: int, top: int) -> tuple[Array, Array]:
        """(cell, t) of the coordinates x on input i, the cell at most ``top`` (n − 1: the
        degenerate cell with t = 0 at the top node; n − 2: the last cell with t = 1)."""
        if self.uniform[i]:
            u = np.subtract(x, self.low[i])
            u *= self.inv[i]
            np.clip(u, 0.0, self.size[i] - 1, out=u)  # inputs are clamped; this guards rounding
            c = u.astype(np.intp)
            if top < self.size[i] - 1:
                np.minimum(c, top, out=c)
            u -= c
            return c, u
        nodes = self.nodes[i]
        c = np.searchsorted(nodes, x, side="right")
        c -= 1
        np.clip(c, 0, top, out=c)
        t = np.subtract(x, np.take(nodes, c))
        t *= np.take(self.winv[i], c)
        return c, t

    def _bilinear(self, X: Array, out: Array) -> None:
        i, t = self._cell(X[0], 0, self.size[0] - 1)
        if self.d == 2:
            j, s = self._cell(X[1], 1, self.size[1] - 1)
            i *= self.ny
            i += j
        else:
            s = np.zeros_like(t)
        tmp = np.empty_like(t)
        for k, (a, b, c, d) in enumerate(self.coef):
            o = out[k]
            np.take(d, i, out=o)
            o *= s
            np.take(b, i, out=tmp)
            o += tmp
            o *= t
            np.take(c, i, out=tmp)
            tmp *= s
            o += tmp
            np.take(a, i, out=tmp)
            o += tmp

    def _multilinear(self, X: Array, out: Array) -> None:
        n = X.shape[1]
        base = np.zeros(n, dtype=np.intp)
        ts = []
        for i in range(self.d):
            c, u = self._cell(X[i], i, self.size[i] - 2)  # the top node: last cell with t = 1
            c *= self.strides[i]
            base += c
            ts.append(u)
        idx = base[None, :] + self.offsets[:, None]  # (2^d, n)
        for k in range(self.n_out):
            v = np.take(self.flat[k], idx)
            for i in range(self.d):  # corners are ordered with axis 0 slowest: halve from it
                half = v.shape[0] // 2
                lo, hi = v[:half], v[half:]
                hi -= lo
                hi *= ts[i]
                lo += hi
                v = lo
            out[k] = v[0]


class _ScalarPath:
    """``evaluate`` for one point given as Python (or numpy) scalars, in pure Python: bisect on
    the node lists, the 2^d corners read through a memoryview, the same lerp tree as the
    vectorised code (first input first). A simulator's control step calls the table once per
    step, where the array machinery costs tens of microseconds. Anything unusual (missing or
    unknown names, NaN, non-numbers, rejected out-of-range input) returns None and goes the
    array way, which raises the engine's errors."""

    def __init__(self, table: LookupTable) -> None:
        self.names = table.input_names
        self.outs = table.output_names
        self.d = len(self.names)
        self.K = len(self.outs)
        self.lo = [float(v) for v in table.low]
        self.hi = [float(v) for v in table.high]
        self.clamp = [bool(c) for c in table.clamp]
        self.n = list(table.size)
        self.uniform = list(table.uniform)
        self.inv = [(n - 1) / (h - l) for n, l, h in zip(self.n, self.lo, self.hi)]
        self.nodes = [a.tolist() for a in table.axes]
        self.winv = [(1.0 / np.diff(a)).tolist() for a in table.axes]
        strides = [self.K] * self.d
        for i in range(self.d - 2, -1, -1):
            strides[i] = strides[i + 1] * self.n[i + 1]
        self.strides = strides
        self.offsets = [sum(((c >> (self.d - 1 - i)) & 1) * strides[i] for i in range(self.d))
                        for c in range(1 << self.d)]
        self.mv = memoryview(table.values.reshape(-1))
        self.warn = table.warns

    def __call__(self, inputs: Any) -> dict[str, float] | None:
        from bisect import bisect_right

        if type(inputs) is not dict or len(inputs) != self.d:
            return None
        base = 0
        ts = []
        for i, name in enumerate(self.names):
            v = inputs.get(name)
            if type(v) is not float:
                if isinstance(v, (int, np.floating, np.integer)) and not isinstance(v, bool):
                    try:
                        v = float(v)
                    except OverflowError:  # an int beyond the float range: refused there
                        return None
                else:
                    return None
            if not (self.lo[i] <= v <= self.hi[i]):
                if v != v or not self.clamp[i] or self.warn[i]:
                    return None  # the general path raises or warns
                v = self.lo[i] if v < self.lo[i] else self.hi[i]
            top = self.n[i] - 2
            if self.uniform[i]:
                u = (v - self.lo[i]) * self.inv[i]
                c = int(u)
                if c > top:
                    c = top
                t = u - c
            else:
                c = bisect_right(self.nodes[i], v) - 1
                if c > top:
                    c = top
                t = (v - self.nodes[i][c]) * self.winv[i][c]
            base += c * self.strides[i]
            ts.append(t)
        mv = self.mv
        res = {}
        for k, name in enumerate(self.outs):
            at = base + k
            vals = [mv[at + off] for off in self.offsets]
            for t in ts:
                half = len(vals) // 2
                vals = [a + (b - a) * t for a, b in zip(vals[:half], vals[half:])]
            res[name] = vals[0]
        return res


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
    return a + (b - a) / 2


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


def measure(table: LookupTable, engine: Any, seed: int, scale: float = 1.0,
            steps: Sequence[tuple[int, float]] = ()) -> tuple[Array, Array, int, Array, Array]:
    """(max, rms, n_points, fallback, X) of |table − engine| per output between the nodes, with
    the engine's no-rule flags (n_outputs, N) at the points X (d, N)."""
    X, rand = measurement_points(table.axes, seed, scale, steps)
    fallback = np.zeros((table.n_outputs, X.shape[1]), dtype=bool)
    want = _engine_at(engine, table.input_names, X, fallback)
    got = table.evaluate_array(X)
    err = np.abs(got - want)
    return err.max(axis=1), np.sqrt(np.mean(err[:, rand] ** 2, axis=1)), X.shape[1], fallback, X


def _build(system: System, engine: Any, axes: Sequence[Array], seed: int,
           measure_scale: float = 1.0, jumps: Sequence[Any] = ()) -> LookupTable:
    from .jumps import foot_jump

    ir = engine.ir
    low = np.array([v.low for v in ir.inputs])
    high = np.array([v.high for v in ir.inputs])
    values = sample(engine, axes)
    meta = {
        "format": FORMAT, "format_version": FORMAT_VERSION, "system": system.name,
        "doc": system.doc, "line": system.name_span.line, "column": system.name_span.column,
        "inputs": [{"name": v.name, "unit": v.unit, "low": v.low, "high": v.high,
                    "line": v.name_span.line, "column": v.name_span.column,
                    "warn_out_of_range": warns_when_clamped(system, v)}
                   for v in system.inputs],
        "outputs": [{"name": v.name, "unit": v.unit, "low": v.low, "high": v.high}
                    for v in system.outputs],
        # the file name only: the same source gives the same bytes from any folder
        "source": Path(system.path).name if system.path else None,
        "source_sha256": source_hash(system),
        "compiler": compiler_version(),
    }
    table = LookupTable(values=values, low=low, high=high, axes=axes,
                        clamp=np.array([v.clamp for v in ir.inputs]),
                        input_names=ir.input_names, output_names=ir.output_names,
                        out_low=np.array([o.low for o in ir.outputs]),
                        out_high=np.array([o.high for o in ir.outputs]),
                        fallback=np.array([o.fallback for o in ir.outputs]), meta=meta)
    steps = [(j.input, x) for j in jumps if j.input is not None for x in j.at]
    mx, rms, n_points, fallback, X = measure(table, engine, seed, measure_scale, steps)
    table.measured_max = mx
    table.rms_error = rms
    table.max_error = SAFETY * mx
    found = list(jumps)
    for o in range(ir.n_outputs):
        foot = foot_jump(system, ir, o, fallback[o], X)
        if foot is not None:
            found.append(foot)
    table.jumps = found
    table.meta["error"] = {
        "method": "max |lut - engine| over cell centres, grid-edge midpoints, uniform random "
                  "points, random face points, points 1e-9 of a cell beside the nodes and "
                  "points on and beside every step of an input term; max_error = safety x "
                  "measured max; rms over the uniform random points",
        "safety": SAFETY, "seed": seed, "points": n_points,
        # a sampled maximum is an estimate; where the output can jump it is no bound at all
        "kind": "not a bound" if found else "estimate",
        "not_a_bound": [{"cause": j.cause, "line": getattr(j.span, "line", None),
                         "column": getattr(j.span, "column", None),
                         "outputs": list(j.outputs) if j.outputs is not None else None}
                        for j in found],
    }
    return table


def _refuse_jumps(system: System, table: LookupTable, bounds: Mapping[str, float]) -> None:
    """``--max-error`` asks for a bound; where an output can jump the table has none (its error
    near the jump is the jump's size on every grid): refuse, at the source of the jump."""
    from .errors import located
    from .jumps import ADVICE

    for j in table.jumps:
        hit = [o for o in bounds if j.outputs is None or o in j.outputs]
        if hit:
            raise located(system, f"--max-error cannot be guaranteed for output '{hit[0]}': "
                          f"{j.cause}", j.span, hint=ADVICE)


def compile_lut(system: System, grid: Mapping[str, int] | int | None = None, *,
                max_error: Mapping[str, float] | float | None = None,
                max_bytes: int = DEFAULT_MAX_BYTES, seed: int = 0,
                engine: Any = None, log: Any = None, measure_scale: float = 1.0) -> LookupTable:
    """Sample ``system`` on a grid and measure its interpolation error (module docstring).

    ``grid``: nodes per input (a dict by name, or one number for all); inputs not given get the
    default (``default_sizes``, snapped to the breakpoints). Each input's nodes come from
    ``axis_nodes``: its breakpoints plus fillers (a uniform axis where that loses nothing).
    ``max_error``: bound(s) in output units; the grid is refined
    (nodes per input x ~1.5, all inputs together) until every recorded bound holds, or a
    ``CompileError`` says why not when the next table would exceed ``max_bytes``.
    """
    from ..engine import Engine

    engine = engine or Engine(system)
    names = [v.name for v in system.inputs]
    outs = [v.name for v in system.outputs]
    n_default = default_sizes(len(names), len(outs), max_bytes)
    given = ({n: int(grid) for n in names} if isinstance(grid, (int, np.integer))
             else dict(grid or {}))
    size = [int(given[v.name]) if v.name in given else n_default for v in system.inputs]
    snap = [v.name not in given for v in system.inputs]
    if isinstance(max_error, (int, float)):
        bounds = {o: float(max_error) for o in outs}
    else:
        bounds = dict(max_error or {})
    from .jumps import static_jumps

    where = system.path
    jumps = static_jumps(system, engine.ir)
    last_report = ""  # why the previous grid failed its bound (set before any refinement)
    for attempt in range(MAX_REFINEMENTS + 1):
        axes = [axis_nodes(v, k, snap=sn and attempt == 0)
                for v, k, sn in zip(system.inputs, size, snap)]
        size = [len(a) for a in axes]
        nbytes = table_bytes(size, len(outs))
        if nbytes > max_bytes:
            grid_txt = ",".join(f"{n}={k}" for n, k in zip(names, size))
            if attempt == 0:
                raise CompileError(f"the lookup table on grid {grid_txt} would take "
                                   f"{_mib(nbytes)}, more than --max-bytes {_mib(max_bytes)}",
                                   path=where, hint="use a coarser --grid or raise --max-bytes")
            raise CompileError(
                f"cannot meet --max-error within --max-bytes {_mib(max_bytes)}: {last_report}; "
                f"the next grid ({grid_txt}) would take {_mib(nbytes)}", path=where,
                hint="raise --max-bytes or accept a larger error")
        table = _build(system, engine, axes, seed, measure_scale, jumps)
        _refuse_jumps(system, table, bounds)
        failing = [(o, table.max_error[k], bounds[o]) for k, o in enumerate(outs)
                   if o in bounds and not table.max_error[k] <= bounds[o]]
        if log is not None:
            log(table.summary())
        if not failing:
            return table
        last_report = "; ".join(f"'{o}' error {e:.3g} > {b:.3g}" for o, e, b in failing) + \
            " at grid " + ",".join(f"{n}={k}" for n, k in zip(names, size))
        size = [max(k + 1, int(math.ceil((k - 1) * 1.5)) + 1) for k in size]
    raise CompileError(f"cannot meet --max-error after {MAX_REFINEMENTS} refinements: "
                       f"{last_report}", path=where)
