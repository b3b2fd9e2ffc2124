"""One lookup table for a whole chain: the chain sampled on a grid of its own inputs, with the
interpolation error measured against the chain's evaluation (``fuzzydsl.compile.lut``'s method,
its ``LookupTable`` and ``.npz`` format, so ``fuzzydsl.load_lut`` reads it).

Each chain input's nodes are the breakpoints of every system input it feeds, plus fillers (as
``axis_nodes`` does for one input). Creases inside the chain (a member's output crossing a
breakpoint of the next member's input) do not lie on grid lines; the measurement samples the
whole box, and the recorded error is, as for one system, 1.25 x the largest error measured: an
estimate where no member can jump, and "not a bound" (naming the member and the cause) where
one can, for every chain output downstream of it.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..compile.errors import CompileError
from ..compile.jumps import Jump, foot_jump, static_jumps
from ..compile.lut import SAFETY, compiler_version
from ..compile.lut_file import FORMAT, FORMAT_VERSION
from ..compile.lut_grid import (DEFAULT_MAX_BYTES, _mib, axis_nodes, default_sizes,
                                table_bytes)
from ..compile.lut_measure import measure, sample
from ..compile.lut_table import LookupTable
from ..evaluation import Evaluation
from ..inputs import warns_when_clamped
from .evaluation import clamps, run
from .model import Chain

__all__ = ["ChainEvaluator", "compile_chain_lut", "downstream"]

MAX_REFINEMENTS = 12


class ChainEvaluator:
    """The chain behind the interface the table's sampling and measurement call."""

    def __init__(self, chain: Chain) -> None:
        self.chain = chain
        self.input_names = chain.input_names
        self.output_names = chain.output_names

    def evaluate(self, inputs: Mapping[str, Any], *, firing: bool = False) -> Evaluation:
        stages = run(self.chain, inputs)
        outs = {o.name: stages[o.source.system][o.source.variable] for o in self.chain.outputs}
        flags = {o.name: stages[o.source.system].fallback[o.source.variable]
                 for o in self.chain.outputs}
        return Evaluation(outs, fallback=flags)


def downstream(chain: Chain, member: str) -> set[str]:
    """The members ``member`` feeds, directly or through others, and itself."""
    found = {member}
    for name in chain.order:  # evaluation order: a feeder always comes first
        if name in found:
            found |= {t.system for link in chain.links if link.source.system == name
                      for t in link.targets}
    return found


def _jumps(chain: Chain) -> list[Jump]:
    out = []
    for m in chain.members:
        hit = downstream(chain, m.name)
        names = tuple(o.name for o in chain.outputs if o.source.system in hit)
        if not names:
            continue
        for j in static_jumps(m.system, m.system.engine.ir):  # type: ignore[attr-defined]
            out.append(Jump(f"{m.name}: {j.cause}", j.span, outputs=names))
    return out


def _axes(chain: Chain, sizes: list[int], snap: bool) -> list[np.ndarray]:
    axes = []
    for ci, n in zip(chain.inputs, sizes):
        first = chain.variable(ci.targets[0])
        nodes = [axis_nodes(first, n, snap=snap)]
        for t in ci.targets[1:]:  # the other targets' breakpoints inside the first's range
            var = chain.variable(t)
            if var.low < first.high and var.high > first.low:
                extra = axis_nodes(var, 2, snap=False)
                nodes.append(extra[(extra > first.low) & (extra < first.high)])
        axes.append(np.unique(np.concatenate(nodes)))
    return axes


def _build(chain: Chain, axes: list[np.ndarray], seed: int, jumps: list[Jump]) -> LookupTable:
    ev = ChainEvaluator(chain)
    firsts = [(chain.systems[ci.targets[0].system], chain.variable(ci.targets[0]))
              for ci in chain.inputs]
    outs = [chain.output_variables[o.name] for o in chain.outputs]
    fallbacks = [chain.systems[o.source.system].engine.ir.outputs[  # type: ignore[attr-defined]
        [v.name for v in chain.systems[o.source.system].outputs].index(o.source.variable)
    ].fallback for o in chain.outputs]
    meta: dict[str, Any] = {
        "format": FORMAT, "format_version": FORMAT_VERSION, "system": chain.name,
        "doc": chain.doc, "line": chain.name_span.line, "column": chain.name_span.column,
        "chain": {"order": list(chain.order),
                  "systems": {m.name: m.system.name for m in chain.members}},
        "inputs": [{"name": ci.name, "unit": v.unit, "low": v.low, "high": v.high,
                    "line": ci.name_span.line, "column": ci.name_span.column,
                    "warn_out_of_range": warns_when_clamped(s, v)}
                   for ci, (s, v) in zip(chain.inputs, firsts)],
        "outputs": [{"name": o.name, "unit": v.unit, "low": v.low, "high": v.high}
                    for o, v in zip(chain.outputs, outs)],
        "source": Path(chain.path).name if chain.path else None,
        "compiler": compiler_version(),
    }
    table = LookupTable(values=sample(ev, axes), low=np.array([v.low for _, v in firsts]),
                        high=np.array([v.high for _, v in firsts]), axes=axes,
                        clamp=np.array([clamps(s, v) for s, v in firsts]),
                        input_names=chain.input_names, output_names=chain.output_names,
                        out_low=np.array([v.low for v in outs]),
                        out_high=np.array([v.high for v in outs]),
                        fallback=np.array(fallbacks, dtype=float), meta=meta)
    mx, rms, n_points, fallback, X = measure(table, ev, seed)
    table.measured_max, table.rms_error, table.max_error = mx, rms, SAFETY * mx
    found = list(jumps)
    for k, o in enumerate(chain.outputs):
        if fallback[k].any() and not fallback[k].all():
            src = chain.systems[o.source.system]
            j = foot_jump(src, src.engine.ir,  # type: ignore[attr-defined]
                          [v.name for v in src.outputs].index(o.source.variable),
                          fallback[k], np.zeros((len(src.inputs), X.shape[1])))
            if j is not None:
                found.append(Jump(f"{o.source.system}: no rule fires for output "
                                  f"'{o.source.variable}' somewhere in the chain's box: it jumps "
                                  "to its no-rule value", j.span, outputs=(o.name,)))
    table.jumps = found
    meta["error"] = {
        "method": "max |lut - chain| on the points of fuzzydsl.compile.lut's method; "
                  "max_error = safety x measured max",
        "safety": SAFETY, "seed": seed, "points": n_points,
        "kind": "not a bound" if found else "estimate",
        "not_a_bound": [{"cause": j.cause, "line": getattr(j.span, "line", None),
                         "column": getattr(j.span, "column", None),
                         "outputs": list(j.outputs) if j.outputs is not None else None}
                        for j in found],
    }
    return table


def compile_chain_lut(chain: Chain, grid: Mapping[str, int] | int | None = None, *,
                      max_error: Mapping[str, float] | float | None = None,
                      max_bytes: int = DEFAULT_MAX_BYTES, seed: int = 0) -> LookupTable:
    """The chain's table (module docstring); ``grid``, ``max_error`` and ``max_bytes`` as for
    ``compile_lut``: the grid is refined x1.5 until every bound holds or the table would be too
    large (a ``CompileError`` saying which)."""
    names = list(chain.input_names)
    outs = list(chain.output_names)
    given = ({n: int(grid) for n in names} if isinstance(grid, (int, np.integer))
             else dict(grid or {}))
    for n in given:
        if n not in names:
            raise CompileError(f"--grid: unknown input {n!r}; chain '{chain.name}' has "
                               f"{', '.join(names)}", path=chain.path)
    default = default_sizes(len(names), len(outs), max_bytes)
    sizes = [int(given.get(n, default)) for n in names]
    bounds = ({o: float(max_error) for o in outs} if isinstance(max_error, (int, float))
              else dict(max_error or {}))
    jumps = _jumps(chain)
    for j in jumps:
        hit = [o for o in bounds if j.outputs is None or o in j.outputs]
        if hit:
            raise CompileError(f"--max-error cannot be guaranteed for output '{hit[0]}': "
                               f"{j.cause}", path=chain.path, hint="use --target c")
    report = ""
    for attempt in range(MAX_REFINEMENTS + 1):
        axes = _axes(chain, sizes, snap=attempt == 0 and not given)
        sizes = [len(a) for a in axes]
        nbytes = table_bytes(sizes, len(outs))
        if nbytes > max_bytes:
            more = f"cannot meet --max-error ({report}): " if attempt else ""
            raise CompileError(f"{more}the chain's table on grid "
                               f"{','.join(f'{n}={k}' for n, k in zip(names, sizes))} would take "
                               f"{_mib(nbytes)}, more than --max-bytes {_mib(max_bytes)}",
                               path=chain.path, hint="use a coarser --grid, raise --max-bytes, "
                               "or compile to C")
        table = _build(chain, axes, seed, jumps)
        failing = [(o, e, bounds[o]) for o, e in zip(outs, table.max_error)
                   if o in bounds and not e <= bounds[o]]
        if not failing:
            return table
        report = "; ".join(f"'{o}' error {e:.3g} > {b:.3g}" for o, e, b in failing)
        sizes = [max(k + 1, int(math.ceil((k - 1) * 1.5)) + 1) for k in sizes]
    raise CompileError(f"cannot meet --max-error after {MAX_REFINEMENTS} refinements: {report}",
                       path=chain.path)
