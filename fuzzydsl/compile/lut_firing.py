"""The firing table (``fuzzyc compile --target lut --form firing``): every rule's firing strength
sampled on a grid and interpolated on simplices, the engine's own output stage (implication,
aggregation, defuzzification, Sugeno averages, no-rule defaults) run exactly on them.

A table of the whole function (``fuzzydsl.compile.lut``) must interpolate the defuzzifier too: a
ratio of polynomials in the levels that bends sharply where a small level appears beside a large
one, so on rules/avoidance.fz (5 inputs) its max error falls only like the cell width, 11–15 %
of the range at 12 MiB and still ~5 % at 57 MiB (``benchmarks/lut_forms.py``). The strengths
alone are min/max of memberships: piecewise linear, creased only where two inputs' degrees are
equal, which the mirrored simplices of ``lut_kuhn`` follow exactly on breakpoint-aligned grids
with two cells per interval (avoidance: 7 nodes per input, 7⁵ × 25 strengths, 3.2 MiB). What is
left is rounding, and the recorded bound says so only as a measurement: ``max_error`` is
``SAFETY`` × the largest output error seen on the measurement points of ``lut_measure`` (cell
centres, edge midpoints, uniform random points, faces, beside nodes and steps) plus points on
the creases (two inputs at equal or mirrored positions in their intervals), floored at
``FLOOR`` × the output's range, with ``meta["error"]["kind"]`` ``"estimate"`` (or
``"not a bound"`` where an output can jump, as for the other form).

File: the ``.npz`` of ``LookupTable`` with ``format_version`` 3, ``meta["form"] = "firing"``,
``values`` of shape (*size, n_rules) (the strengths, weights applied), a ``flip`` member (bool,
one per cell of every input: the mirrored cells) and ``meta["source_text"]``, the .fz text the
output stage is rebuilt from when the file is loaded.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from ..errors import FuzzyFileError
from ..inputs import matrix_inputs, matrix_outputs
from ..model import System
from .errors import CompileError
from .jumps import records, refuse_jumps
from .lut_file import npz_bytes
from .lut_grid import DEFAULT_MAX_BYTES, _mib
from .lut_kuhn import Kuhn, firing_nodes, flips
from .lut_measure import EVAL_BLOCK, measurement_points

Array = np.ndarray
FORM = "firing"
FORMAT_VERSION = 3
SAFETY = 1.25
FLOOR = 1e-12  # of each output's range: the recorded bound is never below rounding
N_CREASE = 20_000  # points on the creases of the strengths (two inputs' degrees equal)
MAX_SUB = 16  # cells per breakpoint interval tried by --max-error refinement


@dataclass
class FiringTable:
    """Rule strengths on a grid, evaluated with the engine's interface (module docstring)."""

    values: Array  # (*size, n_rules)
    axes: Sequence[Array]
    flip: Sequence[Array]
    engine: Any  # the reference engine of the system rebuilt from the source: its output plans
    max_error: Array = field(default_factory=lambda: np.zeros(0))
    measured_max: Array = field(default_factory=lambda: np.zeros(0))
    rms_error: Array = field(default_factory=lambda: np.zeros(0))
    meta: dict[str, Any] = field(default_factory=dict)
    path: str | None = None
    jumps: Sequence[Any] = ()

    def __post_init__(self) -> None:
        self.values = np.ascontiguousarray(self.values, dtype=np.float64)
        ir = self.engine.ir
        self.input_names: tuple[str, ...] = ir.input_names
        self.output_names: tuple[str, ...] = ir.output_names
        self.size = tuple(int(n) for n in self.values.shape[:-1])
        if self.values.shape[-1] != ir.n_rules or len(self.size) != ir.n_inputs:
            raise ValueError(f"strengths of shape {self.values.shape} for {ir.n_inputs} inputs "
                             f"and {ir.n_rules} rules")
        self.axes = [np.ascontiguousarray(a, dtype=np.float64) for a in self.axes]
        self.flip = [np.asarray(f, dtype=bool) for f in self.flip]
        for i, (a, f) in enumerate(zip(self.axes, self.flip)):
            v = ir.inputs[i]
            if a.shape != (self.size[i],) or f.shape != (self.size[i] - 1,) or \
                    not (a[0] == v.low and a[-1] == v.high and np.all(np.diff(a) > 0)):
                raise ValueError(f"input {i}: nodes must increase strictly from low to high, "
                                 "one flip per cell")
        self.low = np.array([v.low for v in ir.inputs])
        self.high = np.array([v.high for v in ir.inputs])
        self.out_low = np.array([o.low for o in ir.outputs])
        self.out_high = np.array([o.high for o in ir.outputs])
        self.fallback = np.array([o.fallback for o in ir.outputs])
        self.uniform = tuple(bool(np.array_equal(a, np.linspace(a[0], a[-1], len(a))))
                             for a in self.axes)
        self._kuhn = Kuhn(self.values, self.axes, self.flip)

    @property
    def n_inputs(self) -> int:
        return len(self.input_names)

    @property
    def n_outputs(self) -> int:
        return len(self.output_names)

    @property
    def n_rules(self) -> int:
        return int(self.values.shape[-1])

    @property
    def nbytes(self) -> int:
        return int(self.values.nbytes)

    def summary(self) -> str:
        grid = " x ".join(f"{n}={k}" for n, k in zip(self.input_names, self.size))
        jumpy = self.unbounded_outputs()
        errs = ", ".join(f"{n} {'~' if n in jumpy else '≤'} {e:.3g} ({100 * e / (h - l):.3g}% "
                         f"of range{', not a bound' if n in jumpy else ''})"
                         for n, e, l, h in zip(self.output_names, self.max_error, self.out_low,
                                               self.out_high))
        return (f"{self.meta.get('system', '?')}: firing table ({self.n_rules} rules, simplex "
                f"interpolation, exact output stage), grid {grid}, {_mib(self.nbytes)}; "
                f"max error {errs}")

    def unbounded_outputs(self) -> set[str]:
        found = self.meta.get("error", {}).get("not_a_bound") or []
        names: set[str] = set()
        for j in found:
            names |= set(j.get("outputs") or self.output_names) if isinstance(j, dict) else set()
        return names

    # -- evaluation -------------------------------------------------------------------------------

    def firing(self, X: Array) -> Array:
        """(n_rules, N) interpolated strengths at the checked points X (d, N)."""
        return self._kuhn(np.asarray(X, dtype=np.float64))

    def evaluate_array(self, X: Array) -> Array:
        """(n_outputs, N) at the points X (n_inputs, N), already checked and clamped."""
        from .. import defuzz
        from ..engine import CHUNK

        X = np.asarray(X, dtype=np.float64)
        n = X.shape[1]
        out = np.empty((self.n_outputs, n))
        ws = defuzz.Workspace()
        for s in range(0, n, CHUNK):
            e = min(n, s + CHUNK)
            Xb = np.ascontiguousarray(X[:, s:e])
            w = np.ascontiguousarray(self._kuhn(Xb))
            for k, plan in enumerate(self.engine.outputs):
                v, ok = plan.evaluate(w, Xb, ws)
                out[k, s:e] = np.where(ok, v, plan.out.fallback)
        return out

    def evaluate(self, inputs: Mapping[str, Any]) -> Any:
        """The engine's interface: dict name → array (input shape) or float for scalars; an
        (N, M) array gives (N, K). Inputs are checked and clamped by the engine's own reader."""
        eng = self.engine
        matrix = (None if type(inputs) is dict else
                  matrix_inputs(inputs, self.input_names, eng.system.name, eng._input_error))
        if matrix is not None:
            return matrix_outputs(self.evaluate(matrix[0]), self.output_names, matrix[1])
        X, shape, scalar = eng.read_inputs(inputs)
        out = self.evaluate_array(X)
        if scalar:
            return {name: float(out[k, 0]) for k, name in enumerate(self.output_names)}
        return {name: out[k].reshape(shape) for k, name in enumerate(self.output_names)}

    # -- files ------------------------------------------------------------------------------------

    def to_bytes(self) -> bytes:
        clamp = np.array([bool(v.clamp) for v in self.engine.ir.inputs])
        return npz_bytes({
            "values": self.values, "nodes": np.concatenate(self.axes),
            "flip": np.concatenate(self.flip), "low": self.low, "high": self.high,
            "size": np.asarray(self.size, dtype=np.int64), "clamp": clamp,
            "out_low": self.out_low, "out_high": self.out_high, "fallback": self.fallback,
            "max_error": np.asarray(self.max_error, dtype=np.float64),
            "measured_max": np.asarray(self.measured_max, dtype=np.float64),
            "rms_error": np.asarray(self.rms_error, dtype=np.float64),
            "meta": np.array(__import__("json").dumps(self.meta, sort_keys=True,
                                                      ensure_ascii=False))})

    def save(self, path: str | Path) -> None:
        from .atomic import write_bytes

        write_bytes(path, self.to_bytes())


def from_file(data: Mapping[str, Array], meta: dict[str, Any], path: str) -> FiringTable:
    """A firing table from the checked arrays of its file (``lut_file.read_table``)."""
    from ..engine import Engine
    from ..errors import FuzzyError
    from ..loading import loads

    text = meta.get("source_text")
    if not isinstance(text, str):
        raise FuzzyFileError("not a fuzzydsl lookup table: a firing table without its "
                             "'source_text'", path=path)
    try:
        system = loads(text, meta.get("source") or path)
    except FuzzyError as exc:
        raise FuzzyFileError(f"not a fuzzydsl lookup table: its source_text does not load "
                             f"({str(exc).splitlines()[0]})", path=path) from None
    size = [int(n) for n in data["size"]]
    cut = np.cumsum(size)[:-1]
    axes = np.split(np.asarray(data["nodes"], dtype=np.float64), cut)
    flip_all = np.asarray(data.get("flip", np.zeros(0, dtype=bool)), dtype=bool)
    if flip_all.shape != (sum(size) - len(size),):
        raise FuzzyFileError("not a fuzzydsl lookup table: 'flip' needs one entry per cell",
                             path=path)
    flip = np.split(flip_all, np.cumsum([n - 1 for n in size])[:-1])
    try:
        return FiringTable(values=data["values"], axes=axes, flip=flip, engine=Engine(system),
                           max_error=data["max_error"], measured_max=data["measured_max"],
                           rms_error=data["rms_error"], meta=meta, path=path)
    except ValueError as exc:
        raise FuzzyFileError(f"not a fuzzydsl lookup table: {exc}", path=path) from None


# --- compiling -----------------------------------------------------------------------------------


def sample_firing(engine: Any, axes: Sequence[Array]) -> Array:
    """The engine's rule strengths on every node of the grid: (*size, n_rules)."""
    size = tuple(len(a) for a in axes)
    total = int(np.prod(size))
    values = np.empty((total, engine.ir.n_rules))
    for s in range(0, total, EVAL_BLOCK):
        e = min(total, s + EVAL_BLOCK)
        idx = np.unravel_index(np.arange(s, e), size)
        pts = {name: axes[i][idx[i]] for i, name in enumerate(engine.input_names)}
        values[s:e] = engine.evaluate(pts, firing=True).firing
    return values.reshape(size + (engine.ir.n_rules,))


def crease_points(system: System, axes: Sequence[Array], seed: int, n: int) -> Array:
    """Uniform points where two inputs sit at equal or mirrored positions of the intervals
    between their breakpoints (where min/max of their degrees crease), jittered by 0 or ±1e-9
    of the interval."""
    from .lut_grid import breakpoints

    rng = np.random.default_rng(seed + 104729)
    d = len(axes)
    low = np.array([a[0] for a in axes])
    high = np.array([a[-1] for a in axes])
    X = rng.uniform(low[:, None], high[:, None], (d, n))
    if d < 2 or n == 0:
        return X
    edges = [np.unique(np.concatenate([[lo], breakpoints(v)[0], [hi]]))
             for v, lo, hi in zip(system.inputs, low, high)]
    i = rng.integers(0, d, n)
    j = (i + rng.integers(1, d, n)) % d
    for k in range(n):
        ei, ej = edges[i[k]], edges[j[k]]
        a = int(np.clip(np.searchsorted(ei, X[i[k], k], side="right") - 1, 0, len(ei) - 2))
        t = (X[i[k], k] - ei[a]) / (ei[a + 1] - ei[a])
        b = int(rng.integers(0, len(ej) - 1))
        if rng.integers(0, 2):
            t = 1.0 - t
        t += (int(rng.integers(0, 3)) - 1) * 1e-9
        X[j[k], k] = float(np.clip(ej[b] + t * (ej[b + 1] - ej[b]), low[j[k]], high[j[k]]))
    return X


def _engine_outputs(engine: Any, X: Array) -> tuple[Array, Array, Array]:
    """(outputs (K, N), strengths (R, N), no-rule flags (K, N)) of the engine at X (d, N)."""
    n = X.shape[1]
    K, R = len(engine.output_names), engine.ir.n_rules
    out, fire = np.empty((K, n)), np.empty((R, n))
    flags = np.zeros((K, n), dtype=bool)
    for s in range(0, n, EVAL_BLOCK):
        e = min(n, s + EVAL_BLOCK)
        r = engine.evaluate({nm: X[i, s:e] for i, nm in enumerate(engine.input_names)},
                            firing=True)
        fire[:, s:e] = r.firing.T
        for k, o in enumerate(engine.output_names):
            out[k, s:e] = r[o]
            flags[k, s:e] = r.fallback[o]
    return out, fire, flags


def _build(system: System, engine: Any, axes: list[Array], seed: int, scale: float,
           jumps: Sequence[Any]) -> FiringTable:
    from .jumps import foot_jump
    from .provenance import compiler_version, source_hash

    ir = engine.ir
    flip = [flips(v, a) for v, a in zip(system.inputs, axes)]
    values = sample_firing(engine, axes)
    text = _source_text(system, ir)
    meta: dict[str, Any] = {
        "format": "fuzzydsl-lut", "format_version": FORMAT_VERSION, "form": FORM,
        "system": system.name, "doc": system.doc, "line": system.name_span.line,
        "column": system.name_span.column, "n_rules": int(ir.n_rules),
        "inputs": [{"name": v.name, "unit": v.unit, "low": v.low, "high": v.high,
                    "line": v.name_span.line, "column": v.name_span.column}
                   for v in system.inputs],
        "outputs": [{"name": v.name, "unit": v.unit, "low": v.low, "high": v.high}
                    for v in system.outputs],
        "source": Path(system.path).name if system.path else None,
        "source_sha256": source_hash(system), "source_text": text,
        "compiler": compiler_version(),
    }
    table = FiringTable(values=values, axes=axes, flip=flip, engine=engine, meta=meta)
    steps = [(j.input, x) for j in jumps if j.input is not None for x in j.at]
    P, rand = measurement_points(axes, seed, scale, steps)
    C = crease_points(system, axes, seed, int(N_CREASE * scale))
    X = np.concatenate([P, C], axis=1)
    want, fire, flags = _engine_outputs(engine, X)
    got = table.evaluate_array(X)
    err = np.abs(got - want)
    width = table.out_high - table.out_low
    table.measured_max = err.max(axis=1)
    table.rms_error = np.sqrt(np.mean(err[:, rand] ** 2, axis=1))
    table.max_error = np.maximum(SAFETY * table.measured_max, FLOOR * width)
    fire_err = float(np.max(np.abs(table.firing(X) - fire))) if fire.size else 0.0
    found = list(jumps)
    for o in range(ir.n_outputs):
        foot = foot_jump(system, ir, o, flags[o], X)
        if foot is not None:
            found.append(foot)
    table.jumps = found
    table.meta["error"] = {
        "method": "max |table - engine| over the lookup-table measurement points (cell centres, "
                  "grid-edge midpoints, uniform random points, faces, beside nodes and steps) "
                  "and points on the strengths' creases; max_error = max(safety x measured max, "
                  "floor x range); rms over the uniform random points",
        "safety": SAFETY, "floor": FLOOR, "seed": seed, "points": int(X.shape[1]),
        "firing_max_error": fire_err,
        "kind": "not a bound" if found else "estimate",
        "not_a_bound": records(found),
    }
    return table


def compile_firing(system: System, grid: Mapping[str, int] | int | None = None, *,
                   max_error: Mapping[str, float] | float | None = None,
                   max_bytes: int = DEFAULT_MAX_BYTES, seed: int = 0, engine: Any = None,
                   log: Any = None, measure_scale: float = 1.0) -> FiringTable:
    """The firing table of ``system`` (module docstring). Nodes: each input's breakpoints with
    two cells per interval where a term changes (``lut_kuhn.firing_nodes``), or ``grid`` nodes
    per input where given (``lut_grid.axis_nodes``). ``max_error`` refines the default grid
    (4, 6, … cells per interval) until every recorded bound holds, within ``max_bytes``."""
    from ..engine import Engine
    from .jumps import static_jumps
    from .lut_grid import axis_nodes

    engine = engine or Engine(system)
    given = ({v.name: int(grid) for v in system.inputs} if isinstance(grid, (int, np.integer))
             else dict(grid or {}))
    bounds = ({o.name: float(max_error) for o in system.outputs}
              if isinstance(max_error, (int, float)) else dict(max_error or {}))
    jumps = static_jumps(system, engine.ir)
    last = ""
    for sub in range(2, MAX_SUB + 1, 2):
        axes = [axis_nodes(v, given[v.name]) if v.name in given else
                firing_nodes(v, sub, smooth_nodes=8 * sub + 1) for v in system.inputs]
        size = [len(a) for a in axes]
        nbytes = 8 * math.prod(size) * max(1, engine.ir.n_rules)
        if nbytes > max_bytes:
            grid_txt = ",".join(f"{v.name}={k}" for v, k in zip(system.inputs, size))
            why = (f"cannot meet --max-error within --max-bytes {_mib(max_bytes)}: {last}; "
                   if last else "")
            raise CompileError(f"{why}the firing table on grid {grid_txt} ({engine.ir.n_rules} "
                               f"rules) would take {_mib(nbytes)}, more than --max-bytes "
                               f"{_mib(max_bytes)}", path=system.path,
                               hint="use a coarser --grid, raise --max-bytes or use --form "
                                    "output")
        table = _build(system, engine, axes, seed, measure_scale, jumps)
        refuse_jumps(system, table, bounds)
        if log is not None:
            log(table.summary())
        failing = [(o, table.max_error[k], bounds[o]) for k, o in enumerate(table.output_names)
                   if o in bounds and not table.max_error[k] <= bounds[o]]
        if not failing or given:
            if failing:
                o, e, b = failing[0]
                raise CompileError(f"cannot meet --max-error: '{o}' error {e:.3g} > {b:.3g} on "
                                   "the grid given", path=system.path,
                                   hint="drop --grid to let the grid be refined")
            return table
        last = "; ".join(f"'{o}' error {e:.3g} > {b:.3g}" for o, e, b in failing)
    raise CompileError(f"cannot meet --max-error with {MAX_SUB} cells per interval: {last}",
                       path=system.path)


def _source_text(system: System, ir: Any) -> str:
    """The system's canonical .fz text (self-contained, whatever file it came from), checked to
    load back into the same rules: the file's output stage is rebuilt from it."""
    from ..loading import loads
    from ..printer import to_fz

    text = to_fz(system)
    try:
        back = loads(text, system.path)
    except Exception as exc:  # noqa: BLE001 - a printer gap: refuse rather than write a bad file
        raise CompileError(f"--form firing needs the system's text to load back: {exc}",
                           path=system.path) from None
    from ..ir import lower

    again = lower(back)
    if again.n_rules != ir.n_rules or again.output_names != ir.output_names or \
            again.input_names != ir.input_names:
        raise CompileError("--form firing: the system's printed text does not give back the "
                           "same rules", path=system.path)
    return text


__all__ = ["FiringTable", "compile_firing", "crease_points", "from_file", "sample_firing"]
