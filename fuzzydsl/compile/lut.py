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

import math
from typing import Any, Mapping, Sequence

import numpy as np
from pathlib import Path

from ..inputs import warns_when_clamped
from ..model import System
from .errors import CompileError
from .jumps import records as _jump_records
from .jumps import refuse_jumps as _refuse_jumps
from .lut_file import FORMAT, FORMAT_VERSION
from .lut_grid import (DEFAULT_BUDGET, DEFAULT_MAX_BYTES, DEFAULT_NODES, _mib, aligned_size,
                       axis_nodes, breakpoints, default_sizes, parse_bytes, parse_grid,
                       parse_max_error, table_bytes)
from .lut_measure import measure, measurement_points, sample
from .lut_table import LookupTable, load_lut
from .provenance import compiler_version, source_hash

__all__ = ["DEFAULT_BUDGET", "DEFAULT_MAX_BYTES", "DEFAULT_NODES", "LookupTable", "aligned_size",
           "axis_nodes", "breakpoints", "compile_lut", "compiler_version", "default_sizes",
           "load_lut", "measure", "measurement_points", "parse_bytes", "parse_grid",
           "parse_max_error", "sample", "source_hash", "table_bytes"]

SAFETY = 1.25  # recorded bound = SAFETY x the largest error measured between the nodes
MAX_REFINEMENTS = 12

Array = np.ndarray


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
        "not_a_bound": _jump_records(found),
    }
    return table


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

    if system.stateful:  # a table maps inputs to outputs; a held value depends on the past
        from .errors import located
        held = next(o for o in system.outputs if o.lock_previous)
        raise located(system, f"output '{held.name}' holds its previous value (lock_previous): "
                      "a lookup table cannot, its value depends on the points before",
                      held.span, hint="evaluate it with the engine and a State, or drop "
                      "lock_previous for a table")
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

