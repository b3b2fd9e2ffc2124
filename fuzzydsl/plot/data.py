"""The numbers behind the panels, as plain arrays that tests check against the engine: the
surface, a Mamdani output's aggregated set, a Sugeno output's rule outputs, the rules that fired;
and the requests (input names, values) checked once with messages that say what to do."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from .. import norms
from ..errors import FuzzyValueError, did_you_mean
from ..membership import SHAPES
from ..membership import evaluate as membership
from ..engine import engine_of
from ..model import System, Variable

Array = np.ndarray

FORMATS = ("png", "svg", "pdf")
MAX_BARS = 25  # rules shown in the firing chart
GRID = 41  # surface nodes per axis
FINE = 1001  # samples of an aggregated set


class PlotError(FuzzyValueError):
    """A bad plotting request (unknown input, bad value, unknown format): one line, no location,
    and a usage error under fuzzyc's exit-code rule (exit 2)."""

    kind = "usage"

    def headline(self) -> str:
        return f"fuzzyc plot: {self.message}" + (f" ({self.hint})" if self.hint else "")

    def render(self) -> str:
        return self.headline()


# --- requests: names and values checked once, with messages that say what to do ----------------


def _input(system: System, name: str, flag: str) -> Variable:
    names = [v.name for v in system.inputs]
    for v in system.inputs:
        if v.name == name:
            return v
    what = "an output" if any(o.name == name for o in system.outputs) else "not an input"
    raise PlotError(f"{flag}: '{name}' is {what} of {system.name}; inputs are {', '.join(names)}",
                    hint=did_you_mean(name, names))


def output_variable(system: System, name: str, flag: str = "--output") -> Variable:
    names = [o.name for o in system.outputs]
    for o in system.outputs:
        if o.name == name:
            return o
    raise PlotError(f"{flag}: '{name}' is not an output of {system.name}; outputs are "
                    f"{', '.join(names)}", hint=did_you_mean(name, names))


def _values(system: System, given: Mapping[str, Any] | None, flag: str) -> dict[str, float]:
    out: dict[str, float] = {}
    for name, value in (given or {}).items():
        var = _input(system, name, flag)
        try:
            x = float(value)
        except (TypeError, ValueError):
            raise PlotError(f"{flag} {name}={value}: not a number") from None
        if not math.isfinite(x):
            raise PlotError(f"{flag} {name}={value}: give a finite number")
        if not var.low <= x <= var.high:
            raise PlotError(f"{flag} {name}={x:g} is outside the range of {name} "
                            f"[{var.low:g}, {var.high:g}]")
        out[name] = x
    return out


def point_of(system: System, given: Mapping[str, Any] | None = None,
             flag: str = "--point") -> dict[str, float]:
    """A full input point: the given values, the middle of the range for the others."""
    values = _values(system, given, flag)
    return {v.name: values.get(v.name, 0.5 * (v.low + v.high)) for v in system.inputs}


def surface_inputs(system: System, names: str | Sequence[str] | None) -> tuple[str, ...]:
    """The one or two inputs a surface runs over (default: the first two, or the only one)."""
    if names is None:
        return tuple(v.name for v in system.inputs[:2])
    if isinstance(names, str):
        names = [n.strip() for n in names.split(",")]
    names = tuple(names)
    if not 1 <= len(names) <= 2 or any(not n for n in names):
        raise PlotError(f"--surface takes one or two input names separated by a comma "
                        f"(IN1,IN2); got {','.join(names)!r}")
    if len(names) == 2 and len(system.inputs) < 2:
        raise PlotError(f"--surface {','.join(names)}: {system.name} has one input, so it has a "
                        "control curve, not a surface", hint=f"give --surface {system.inputs[0].name} "
                        "or leave --surface out" if system.inputs else None)
    for n in names:
        _input(system, n, "--surface")
    if len(names) == 2 and names[0] == names[1]:
        raise PlotError(f"--surface: '{names[0]}' is given twice; name two different inputs")
    return names


# --- the numbers behind the panels --------------------------------------------------------------


@dataclass(frozen=True)
class Surface:
    """Outputs over a grid of one or two inputs: ``values[name]`` has shape (len(y), len(x)), or
    (len(x),) for a curve; ``fallback[name]`` is True where no rule fired; ``at`` holds the
    values of the other inputs."""

    x_name: str
    y_name: str | None
    x: Array
    y: Array | None
    values: dict[str, Array]
    fallback: dict[str, Array]
    at: dict[str, float]


def surface(system: System, inputs: str | Sequence[str] | None = None,
            at: Mapping[str, Any] | None = None, n: int = GRID) -> Surface:
    """Every output on an n × n grid over two inputs (n points over one), in one engine call."""
    names = surface_inputs(system, inputs)
    if not names:
        raise PlotError(f"{system.name} has no inputs to draw a surface over")
    if not 2 <= int(n) <= 1001:
        raise PlotError(f"the grid needs 2 to 1001 points per axis; got {n}")
    fixed = _values(system, at, "--at")
    for name in names:
        if name in fixed:
            raise PlotError(f"--at {name}: '{name}' is an axis of the surface; --at fixes the "
                            "other inputs")
    held = {v.name: fixed.get(v.name, 0.5 * (v.low + v.high))
            for v in system.inputs if v.name not in names}
    xv = system.input(names[0])
    xs = np.linspace(xv.low, xv.high, int(n))
    grid: dict[str, Any] = dict(held)
    ys = None
    if len(names) == 2:
        yv = system.input(names[1])
        ys = np.linspace(yv.low, yv.high, int(n))
        grid[names[0]], grid[names[1]] = np.meshgrid(xs, ys)
    else:
        grid[names[0]] = xs
    res = system.engine.evaluate(grid, firing=True)
    values = {o.name: np.asarray(res[o.name], dtype=float) for o in system.outputs}
    fallback = {o.name: np.asarray(res.fallback[o.name], dtype=bool) for o in system.outputs}
    return Surface(names[0], names[1] if len(names) == 2 else None, xs, ys, values, fallback,
                   held)


@dataclass(frozen=True)
class Aggregate:
    """A Mamdani output's aggregated set μ(x) at one point, and what the engine made of it."""

    output: str
    x: Array
    mu: Array
    value: float  # the engine's output at the point
    fallback: bool  # no rule fired: value is the default (or the middle of the range)
    defuzzifier: str


def aggregated_set(system: System, output: str, point: Mapping[str, Any] | None = None,
                   x: Array | None = None, n: int = FINE) -> Aggregate:
    """μ(x) = S_r I(w_r, μ_{t_r}(x)) over the rules r concluding ``output`` (engine docstring,
    step 4), sampled at ``x`` (default: n points over the universe plus every term vertex, so
    the drawn curve has its corners where they are).

    The firing strengths w_r come from the engine; the aggregation is done here again, from the
    IR's rule→term table and the norms, so the centroid of this curve is an independent check of
    the engine's value (tests/test_plot.py).
    """
    out = output_variable(system, output)
    if out.is_sugeno:
        raise PlotError(f"'{output}' is a Takagi-Sugeno output; it has no aggregated set "
                        "(see sugeno_rules)")
    pt = point_of(system, point)
    engine = engine_of(system)
    ir = engine.ir
    o = ir.output_names.index(output)
    oir = ir.outputs[o]
    x = fine_grid(out, int(n)) if x is None else np.asarray(x, dtype=float)
    res = engine.evaluate(pt, firing=True)
    w = np.asarray(res.firing, dtype=float)
    imp = norms.TNORMS[ir.implication]
    agg = norms.AGGREGATIONS[ir.aggregation]
    samples = [membership(oir.shape(t), oir.term_params(t), x) for t in range(oir.n_terms)]
    mu = np.zeros_like(x)
    for r in np.nonzero(ir.consequents[:, o] >= 0)[0]:
        mu = agg(mu, imp(np.full_like(x, w[r]), samples[int(ir.consequents[r, o])]))
    return Aggregate(output, x, mu, float(res[output]), bool(res.fallback[output]),
                     system.defuzzifier_of(out))


@dataclass(frozen=True)
class SugenoRules:
    """A Takagi-Sugeno output at one point: the rules concluding it, their outputs z_r (the
    consequent evaluated at the clamped inputs) and firing strengths w_r."""

    output: str
    rules: Array
    z: Array
    w: Array
    value: float
    fallback: bool
    defuzzifier: str


def sugeno_rules(system: System, output: str,
                 point: Mapping[str, Any] | None = None) -> SugenoRules:
    """z_r = c·x + c₀ of each rule's term and its weight w_r (engine docstring, step 5)."""
    out = output_variable(system, output)
    if not out.is_sugeno:
        raise PlotError(f"'{output}' is a Mamdani output; see aggregated_set")
    pt = point_of(system, point)
    engine = engine_of(system)
    ir = engine.ir
    o = ir.output_names.index(output)
    coef = ir.outputs[o].coefficients
    xs = np.array([min(max(pt[v.name], v.low), v.high) for v in system.inputs])
    res = engine.evaluate(pt, firing=True)
    rules = np.nonzero(ir.consequents[:, o] >= 0)[0]
    terms = ir.consequents[rules, o]
    z = coef[terms, :-1] @ xs + coef[terms, -1]
    w = np.asarray(res.firing, dtype=float)[rules]
    return SugenoRules(output, rules, z, w, float(res[output]), bool(res.fallback[output]),
                       system.defuzzifier_of(out))


def fired_rules(system: System, point: Mapping[str, Any] | None = None,
                limit: int | None = MAX_BARS) -> tuple[Array, Array, int]:
    """(rule indices, strengths, how many fired): the rules with w > 0, strongest first (ties in
    rule order), at most ``limit``."""
    pt = point_of(system, point)
    w = np.asarray(system.engine.evaluate(pt, firing=True).firing, dtype=float)
    idx = np.nonzero(w > 0)[0]
    idx = idx[np.argsort(-w[idx], kind="stable")]
    total = len(idx)
    if limit is not None:
        idx = idx[:limit]
    return idx, w[idx], total


def fine_grid(var: Variable, n: int) -> Array:
    """n points over the universe plus the vertices of the piecewise-linear terms, so corners
    (triangle peaks, shoulders) are drawn where they are, not cut."""
    xs = [np.linspace(var.low, var.high, n)]
    for t in var.terms:
        shape = SHAPES[t.shape]
        if shape.piecewise_linear and shape.polyline is not None:
            xs.append(shape.polyline(t.params, var.low, var.high)[0])
    x = np.unique(np.concatenate(xs))
    return x[(x >= var.low) & (x <= var.high)]
