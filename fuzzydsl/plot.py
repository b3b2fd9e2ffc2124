"""Figures of a rule base: what MATLAB's Fuzzy Logic Toolbox shows, on one page.

* :func:`draw_memberships` — one variable's membership functions, terms labelled, the x axis
  with the variable's name and unit (Sugeno outputs: constants as stems, linear terms as text);
* :func:`draw_surface` — an output over two inputs, the other inputs held fixed, as a filled
  contour with a colour bar (or a 3-D surface on a 3-D axes); :func:`draw_curve` for one input;
* :func:`draw_firing` — at one input point, the rules that fired, strongest first;
* :func:`draw_aggregate` — at that point, a Mamdani output's aggregated set with its
  defuzzified value, or a Sugeno output's rule outputs z_r with their weights w_r.

:func:`figure` puts them all on one matplotlib ``Figure``; :func:`plot_system` also writes it
(png, svg or pdf from the suffix) atomically. Every ``draw_*`` takes an axes, so a notebook can
draw one panel where it likes::

    fig, ax = plt.subplots()
    fuzzydsl.plot.draw_surface(ax, system, "dKp")

The numbers behind the panels come from functions that return plain arrays, so that they can be
checked against the engine: :func:`surface` (one batched engine call for every output),
:func:`aggregated_set` (the curve the engine defuzzifies, rebuilt from the IR and the norms) and
:func:`sugeno_rules`. Figures are made with ``matplotlib.figure.Figure``, never pyplot: no
backend is selected, no display is needed and no global figure list grows.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from . import norms
from .errors import FuzzyValueError, did_you_mean
from .atomic import replacing
from .membership import SHAPES
from .membership import evaluate as membership
from .model import System, Variable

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


def _output(system: System, name: str, flag: str = "--output") -> Variable:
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
    out = _output(system, output)
    if out.is_sugeno:
        raise PlotError(f"'{output}' is a Takagi-Sugeno output; it has no aggregated set "
                        "(see sugeno_rules)")
    pt = point_of(system, point)
    engine = system.engine
    ir = engine.ir
    o = ir.output_names.index(output)
    oir = ir.outputs[o]
    x = _fine(out, int(n)) if x is None else np.asarray(x, dtype=float)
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
    out = _output(system, output)
    if not out.is_sugeno:
        raise PlotError(f"'{output}' is a Mamdani output; see aggregated_set")
    pt = point_of(system, point)
    engine = system.engine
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


# --- panels -------------------------------------------------------------------------------------


def label(var: Variable) -> str:
    """``name (unit)``, as axis labels read."""
    text = f"{var.name} ({var.unit})" if var.unit else var.name
    return text.replace("$", r"\$")  # never mathtext


def _peak(var: Variable, shape: str, params: tuple[float, ...]) -> float:
    x = np.linspace(var.low, var.high, 1201)
    mu = membership(shape, params, x)
    top = mu.max()
    if top <= 0:
        return float(np.clip(params[0], var.low, var.high))
    at = x[mu >= top - 1e-9]
    return float(0.5 * (at[0] + at[-1]))


def _place_labels(ax: Any, lo: float, hi: float, items: list[tuple[float, str, Any]],
                  fontsize: float, base: float) -> int:
    """Term names above their peaks, staggered onto more rows where neighbours would overlap.
    Returns the number of rows used."""
    width_in = ax.get_window_extent().width / ax.figure.dpi  # before layout: an estimate
    span = hi - lo
    char = 0.58 * fontsize / 72.0 / max(width_in, 0.5)  # one character, in axes fraction
    ends: list[float] = []  # right end of the last label on each row
    rows = 1
    for x, name, color in sorted(items, key=lambda i: i[0]):
        f = (x - lo) / span
        half = 0.5 * len(name) * char
        ha, left = "center", f - half
        if f - half < 0.0:
            ha, left = "left", f
        elif f + half > 1.0:
            ha, left = "right", f - 2 * half
        row = next((k for k, end in enumerate(ends) if left > end + char), len(ends))
        if row == len(ends):
            ends.append(-1.0)
        ends[row] = left + 2 * half
        rows = max(rows, row + 1)
        # labels at an end of the range sit a few points inside the frame, not on its edge
        nudge = {"left": 2.5, "right": -2.5, "center": 0.0}[ha]
        ax.annotate(name, (x, base + 0.13 * row), xytext=(nudge, 0), textcoords="offset points",
                    ha=ha, va="bottom", fontsize=fontsize, color=color, annotation_clip=False)
    return rows


def draw_memberships(ax: Any, system: System, variable: str, value: float | None = None,
                     fontsize: float = 7.5) -> None:
    """The membership functions of one variable; ``value`` marks an input value."""
    var = system.variables.get(variable)
    if var is None:
        names = list(system.variables)
        raise PlotError(f"'{variable}' is not a variable of {system.name}",
                        hint=did_you_mean(variable, names))
    colors = _colors(len(var.terms))
    if var.is_sugeno:
        _draw_sugeno_terms(ax, system, var, colors, fontsize)
    else:
        x = _fine(var, 801)
        items = []
        for t, c in zip(var.terms, colors):
            ax.plot(x, membership(t.shape, t.params, x), color=c, lw=1.4)
            items.append((_peak(var, t.shape, t.params), t.name, c))
        rows = _place_labels(ax, var.low, var.high, items, fontsize, 1.03)
        ax.set_ylim(-0.02, 1.03 + 0.13 * rows + 0.02)
        ax.set_yticks([0, 0.5, 1])
        ax.set_xlim(var.low, var.high)
        ax.set_ylabel("μ", fontsize=fontsize + 1)
    title = f"{var.kind} {var.name}"
    if value is not None:
        ax.vlines(value, 0, 1, color="tab:red", ls="--", lw=1.0)  # below the term labels
        title += f" = {_num(value, var)}" + (f" {var.unit}" if var.unit else "")
    _nice_x(ax)
    ax.set_title(title, fontsize=fontsize + 1.5, pad=4)
    ax.set_xlabel(label(var), fontsize=fontsize + 1)
    ax.tick_params(labelsize=fontsize)
    ax.grid(alpha=0.25)


def _num(value: float, var: Variable) -> str:
    """4 significant digits; rounding noise (1e-17 for a symmetric centroid) shows as 0."""
    if abs(value) < 1e-9 * (var.high - var.low):
        value = 0.0
    return f"{value:.4g}"


def _nice_x(ax: Any, bins: int = 6) -> None:
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(nbins=bins, steps=[1, 2, 2.5, 5, 10]))


def _fine(var: Variable, n: int) -> Array:
    """n points over the universe plus the vertices of the piecewise-linear terms, so corners
    (triangle peaks, shoulders) are drawn where they are, not cut."""
    xs = [np.linspace(var.low, var.high, n)]
    for t in var.terms:
        shape = SHAPES[t.shape]
        if shape.piecewise_linear:
            xs.append(shape.polyline(t.params, var.low, var.high)[0])
    x = np.unique(np.concatenate(xs))
    return x[(x >= var.low) & (x <= var.high)]


def _draw_sugeno_terms(ax: Any, system: System, var: Variable, colors: list[Any],
                       fontsize: float) -> None:
    consts = [(t, c) for t, c in zip(var.terms, colors) if t.shape == "constant"]
    lines = [t for t in var.terms if t.shape == "linear"]
    items = []
    lo, hi = var.low, var.high
    for t, c in consts:
        v = t.params[0]
        ax.vlines(v, 0, 1, color=c, lw=2)
        ax.plot([v], [1], "o", color=c, ms=4)
        items.append((v, t.name, c))
        lo, hi = min(lo, v), max(hi, v)
    ax.set_xlim(lo, hi)
    rows = _place_labels(ax, lo, hi, items, fontsize, 1.03) if items else 0
    if lines:
        names = [v.name for v in system.inputs]
        text = "\n".join(f"{t.name} = " + _linear_text(t.params, names) for t in lines[:8])
        if len(lines) > 8:
            text += f"\n… {len(lines) - 8} more"
        ax.text(0.02, 0.5 if not consts else 0.35, text, transform=ax.transAxes, fontsize=fontsize,
                va="center", family="monospace")
    ax.set_ylim(0, 1.03 + 0.13 * max(rows, 1) + 0.02)
    ax.set_yticks([0, 1] if consts else [])
    ax.set_ylabel("Sugeno terms", fontsize=fontsize + 1)


def _linear_text(params: Sequence[float], names: Sequence[str]) -> str:
    """``2·x − y + 0.5`` for linear(2, -1, 0.5)."""
    terms = [(c, n) for c, n in zip(params[:-1], names) if c != 0]
    if params[-1] != 0 or not terms:
        terms.append((params[-1], ""))
    out = ""
    for k, (c, n) in enumerate(terms):
        mag = "" if n and abs(c) == 1 else f"{abs(c):g}" + ("·" if n else "")
        sign = ("−" if c < 0 else "") if k == 0 else (" − " if c < 0 else " + ")
        out += f"{sign}{mag}{n}"
    return out


def _colors(n: int) -> list[Any]:
    from matplotlib import colormaps

    cmap = colormaps["tab10"] if n <= 10 else colormaps["turbo"]
    return [cmap(i if n <= 10 else i / max(n - 1, 1)) for i in range(n)]


def _held_text(system: System, held: Mapping[str, float]) -> str:
    parts = []
    for v in system.inputs:
        if v.name in held:
            parts.append(f"{v.name} = {held[v.name]:.4g}" + (f" {v.unit}" if v.unit else ""))
    return ", ".join(parts)


def draw_surface(ax: Any, system: System, output: str, surf: Surface | None = None,
                 inputs: str | Sequence[str] | None = None, at: Mapping[str, Any] | None = None,
                 n: int = GRID, fontsize: float = 7.5) -> Any:
    """``output`` over two inputs: filled contour with a colour bar, or a 3-D surface when
    ``ax`` is a 3-D axes; hatched where no rule fires (the output takes its default).
    ``surf`` reuses a :func:`surface` already computed (one engine call for all outputs)."""
    out = _output(system, output)
    surf = surf if surf is not None else surface(system, inputs, at, n)
    if surf.y_name is None:
        return draw_curve(ax, system, output, surf, fontsize=fontsize)
    xv, yv = system.input(surf.x_name), system.input(surf.y_name)
    Z = surf.values[output]
    X, Y = np.meshgrid(surf.x, surf.y)
    lo, hi = float(Z.min()), float(Z.max())
    if hi - lo < 1e-12 * max(1.0, abs(hi)):
        lo, hi = lo - 0.5 * _tiny(out), hi + 0.5 * _tiny(out)
    from matplotlib.ticker import MaxNLocator

    levels = MaxNLocator(nbins=20).tick_values(lo, hi)
    if getattr(ax, "name", "") == "3d":
        m = ax.plot_surface(X, Y, Z, cmap="viridis", vmin=lo, vmax=hi, rstride=1, cstride=1,
                            linewidth=0.1, edgecolor=(0, 0, 0, 0.15), antialiased=True)
        # no z label: the colour bar carries the name and unit (both would collide)
        ax.tick_params(labelsize=fontsize - 1, pad=0)
        ax.view_init(elev=28, azim=-125)
    else:
        m = ax.contourf(X, Y, Z, levels=levels, cmap="viridis")
        ax.contour(X, Y, Z, levels=levels[::4], colors="k", linewidths=0.3, alpha=0.5)
        fb = surf.fallback[output]
        if fb.any() and not fb.all():
            ax.contourf(X, Y, fb.astype(float), levels=[0.5, 1.5], colors="none",
                        hatches=["////"])
        ax.tick_params(labelsize=fontsize)
        _nice_x(ax)
    three_d = getattr(ax, "name", "") == "3d"
    cb = ax.figure.colorbar(m, ax=ax, shrink=0.6 if three_d else 1.0, pad=0.08 if three_d else 0.03,
                            ticks=MaxNLocator(nbins=6))
    cb.set_label(label(out), fontsize=fontsize + 0.5)
    cb.ax.tick_params(labelsize=fontsize)
    ax.set_xlabel(label(xv), fontsize=fontsize + 1)
    ax.set_ylabel(label(yv), fontsize=fontsize + 1)
    title = f"{output}({surf.x_name}, {surf.y_name})"
    if surf.fallback[output].all():
        title += " — no rule fires: default"
    elif surf.fallback[output].any() and not three_d:
        title += "  (hatched: no rule fires)"
    ax.set_title(title, fontsize=fontsize + 1.5, pad=4)
    return m


def _tiny(out: Variable) -> float:
    return 1e-3 * (out.high - out.low)


def draw_curve(ax: Any, system: System, output: str, surf: Surface | None = None,
               inputs: str | None = None, at: Mapping[str, Any] | None = None, n: int = 201,
               fontsize: float = 7.5) -> Any:
    """``output`` against one input (the control curve of a one-input system)."""
    out = _output(system, output)
    surf = surf if surf is not None else surface(system, inputs, at, n)
    if surf.y_name is not None:
        raise PlotError("draw_curve needs a surface over one input")
    xv = system.input(surf.x_name)
    (line,) = ax.plot(surf.x, surf.values[output], color="tab:blue", lw=1.5)
    fb = surf.fallback[output]
    if fb.any():
        ax.plot(surf.x[fb], surf.values[output][fb], ".", color="tab:red", ms=3,
                label="no rule fires: default")
        ax.legend(fontsize=fontsize)
    ax.set_xlim(xv.low, xv.high)
    _nice_x(ax)
    ax.set_xlabel(label(xv), fontsize=fontsize + 1)
    ax.set_ylabel(label(out), fontsize=fontsize + 1)
    ax.set_title(f"{output}({surf.x_name})", fontsize=fontsize + 1.5, pad=4)
    ax.tick_params(labelsize=fontsize)
    ax.grid(alpha=0.25)
    return line


def rule_label(system: System, r: int) -> str:
    """``#12 L44 e=NS ed=Z`` for a table cell, ``#3 L61`` for a free rule (numbers from 1, as in
    ``fuzzyc eval --firing``; L = the source line)."""
    rule = system.rules[r]
    text = f"#{r + 1} L{rule.span.line}"  # rules count from 1, as MATLAB's showrule
    if rule.cell is not None:
        t = system.tables[rule.cell.table]
        text += f" {t.row_variable.value}={rule.cell.row} {t.column_variable.value}={rule.cell.column}"
        if t.when_variable is not None and t.when_term is not None:
            text += f" {t.when_variable.value}={t.when_term.value}"
    return text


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


def rule_text(system: System, r: int) -> str:
    """A compact reading of rule r: ``→ dKp PB, dKi NB`` for a table cell (the row and column
    are in :func:`rule_label`), ``IR1 Close & IR2 Far → Vxob Zero, Vyob ForwardBig`` for a free
    rule."""
    rule = system.rules[r]
    weight = f"  (weight {rule.weight:g})" if rule.weight != 1.0 else ""
    then = ", ".join(f"{c.variable} {c.term}" for c in rule.consequents)
    if rule.cell is not None:
        return f"→ {then}{weight}"
    then = ", ".join(f"{c.variable} {c.term}" for c in rule.consequents)
    return f"{_compact(rule.antecedent, True)} → {then}{weight}"


def _compact(e: Any, top: bool = False) -> str:
    from .model import And, Is, Not

    if isinstance(e, Is):
        return " ".join([e.variable] + (["not"] if e.negated else []) + list(e.hedges) + [e.term])
    if isinstance(e, Not):
        return f"not {_compact(e.operand)}"
    text = (" & " if isinstance(e, And) else " | ").join(_compact(op) for op in e.operands)
    return text if top or len(e.operands) == 1 else f"({text})"


def draw_firing(ax: Any, system: System, point: Mapping[str, Any] | None = None,
                limit: int = MAX_BARS, fontsize: float = 7.0) -> None:
    """Horizontal bars of the firing strengths at ``point``, strongest at the top, each labelled
    by rule number and source line, with the rule written inside its bar."""
    idx, w, total = fired_rules(system, point, limit)
    if total == 0:
        ax.text(0.5, 0.5, "no rule fires at this point", ha="center", va="center",
                transform=ax.transAxes, fontsize=fontsize + 1)
        ax.set_yticks([])
    else:
        ys = np.arange(len(idx))
        ax.barh(ys, w, color="tab:orange", alpha=0.55, height=0.8)
        ax.set_yticks(ys, [rule_label(system, int(r)) for r in idx], fontsize=fontsize)
        ax.set_ylim(max(len(idx), 8) - 0.5, -0.5)  # strongest on top; thin bars when few
        width_in = ax.get_window_extent().width / ax.figure.dpi
        small = fontsize - 1.0
        room = max(10, int(0.97 * width_in / (0.5 * small / 72.0)))
        for y, r, v in zip(ys, idx, w):
            text = rule_text(system, int(r))
            if len(text) > room:
                text = text[: room - 1] + "…"
            ax.text(0.01, y, text, va="center", fontsize=small, clip_on=True)
            ax.text(1.01, y, f"{v:.3g}", va="center", fontsize=small, color="0.25")
    ax.set_xlim(0, 1.0)
    ax.set_xticks([0, 0.25, 0.5, 0.75, 1.0])
    ax.set_xlabel("firing strength", fontsize=fontsize + 1)
    shown = f"the {len(idx)} strongest of {total}" if total > len(idx) else f"{total}"
    ax.set_title(f"rules fired: {shown} of {len(system.rules)}", fontsize=fontsize + 2, pad=4)
    ax.tick_params(axis="x", labelsize=fontsize)
    ax.grid(alpha=0.25, axis="x")


def draw_aggregate(ax: Any, system: System, output: str, point: Mapping[str, Any] | None = None,
                   fontsize: float = 7.5) -> None:
    """Mamdani: the aggregated set, filled, its value marked; Sugeno: z_r stems of height w_r."""
    out = _output(system, output)
    unit = f" {out.unit}" if out.unit else ""
    if out.is_sugeno:
        s = sugeno_rules(system, output, point)
        on = s.w > 0
        if on.any():
            ax.vlines(s.z[on], 0, s.w[on], color="tab:blue", lw=1.5)
            ax.plot(s.z[on], s.w[on], "o", color="tab:blue", ms=4, label="rule output z, weight w")
            top = np.argsort(-s.w[on], kind="stable")[:8]
            for k in top:
                ax.annotate(f"#{int(s.rules[on][k]) + 1}", (s.z[on][k], s.w[on][k]),
                            textcoords="offset points", xytext=(2, 3), fontsize=fontsize - 1)
        # zoom onto the rule outputs (linear consequents may even leave the declared range)
        lo, hi = min([s.value, *s.z[on]]), max([s.value, *s.z[on]])
        pad = max(0.1 * (hi - lo), 0.05 * (out.high - out.low))
        ax.set_xlim(lo - pad, hi + pad)
        ax.set_ylim(0, 1.1 if not on.any() else max(1.1, 1.1 * float(s.w.max())))
        ax.set_ylabel("weight w", fontsize=fontsize + 1)
        what = s.defuzzifier.replace("_", " ")
        value, fallback = s.value, s.fallback
    else:
        a = aggregated_set(system, output, point)
        for t in out.terms:
            ax.plot(a.x, membership(t.shape, t.params, a.x), color="0.6", lw=0.6, ls=":")
        ax.fill_between(a.x, a.mu, color="tab:blue", alpha=0.45, lw=0)
        ax.plot(a.x, a.mu, color="tab:blue", lw=1.0)
        ax.set_xlim(out.low, out.high)
        ax.set_ylim(0, max(1.05, 1.05 * float(a.mu.max())))
        ax.set_ylabel("μ", fontsize=fontsize + 1)
        what = a.defuzzifier
        value, fallback = a.value, a.fallback
    shown = _num(value, out)
    text = f"no rule fires: {shown}{unit}" if fallback else f"{what} = {shown}{unit}"
    _nice_x(ax)
    ax.axvline(value, color="tab:red", lw=1.5, label=text)
    ax.legend(fontsize=fontsize, loc="upper right", framealpha=0.85)
    ax.set_xlabel(label(out), fontsize=fontsize + 1)
    ax.set_title(f"{output}: {'rule outputs' if out.is_sugeno else 'aggregated set'}",
                 fontsize=fontsize + 1.5, pad=4)
    ax.tick_params(labelsize=fontsize)
    ax.grid(alpha=0.25)


# --- the whole page -----------------------------------------------------------------------------


KINDS = ("all", "mf", "surface", "rules")


def _selection(system: System, variables: Sequence[str] | None,
               outputs: Sequence[str] | None) -> tuple[list[str], list[str]]:
    """(variables drawn as membership panels, outputs with a surface and an output panel):
    ``variables`` picks both (its outputs pick the output panels; none: every output)."""
    every = [v.name for v in system.inputs + system.outputs]
    if variables:
        for name in variables:
            if name not in system.variables:
                raise PlotError(f"--variables: '{name}' is not a variable of {system.name}; "
                                f"variables are {', '.join(every)}",
                                hint=did_you_mean(name, every))
        chosen = [n for n in every if n in set(variables)]
    else:
        chosen = every
    names = list(outputs) if outputs else [n for n in chosen if n in
                                           {o.name for o in system.outputs}]
    for name in names:
        _output(system, name)
    return chosen, list(dict.fromkeys(names or [o.name for o in system.outputs]))


def figure(system: System, *, surface_over: str | Sequence[str] | None = None,
           at: Mapping[str, Any] | None = None, point: Mapping[str, Any] | None = None,
           outputs: Sequence[str] | None = None, grid: int = GRID, style: str = "contour",
           columns: int = 4, kind: str = "all", variables: Sequence[str] | None = None,
           size: tuple[float, float] | None = None) -> Any:
    """One Figure: membership functions, control surfaces, and the rules and outputs at a point.

    ``kind``: ``all`` (the three sections), ``mf`` (membership functions, as MATLAB's plotmf),
    ``surface`` (control surfaces, gensurf) or ``rules`` (the rules fired and each output's
    aggregated set at ``point``, ruleview). ``variables`` the variables to draw (their outputs
    also pick the surfaces and output panels; default all), ``outputs`` the outputs alone,
    ``surface_over`` one or two inputs (default: the first two), ``at`` the values of the other
    inputs (default: mid-range), ``point`` the input point of the firing and output panels
    (default: mid-range), ``style`` ``contour`` or ``3d``, ``size`` (width, height) in inches
    (default: from the number of panels). Panels are as wide as the page allows: a system with
    few variables gets fewer, wider columns."""
    from matplotlib.figure import Figure

    if style not in ("contour", "3d"):
        raise PlotError(f"style must be 'contour' or '3d', not {style!r}")
    if kind not in KINDS:
        raise PlotError(f"--kind must be one of {', '.join(KINDS)}, not {kind!r}")
    chosen, names = _selection(system, variables, outputs)
    pt = point_of(system, point)
    surf = None
    if system.inputs and kind in ("all", "surface"):
        two = len(surface_inputs(system, surface_over)) == 2
        surf = surface(system, surface_over, at, grid if two else max(grid, 201))
    bars = min(MAX_BARS, int(fired_rules(system, pt, None)[2]))

    sections: list[tuple[str, str, int, float]] = []  # (what, heading, panels, row height)
    if kind in ("all", "mf") and chosen:
        sections.append(("mf", "Membership functions", len(chosen), 2.5))
    if surf is not None:
        over = f"{surf.x_name} × {surf.y_name}" if surf.y_name else surf.x_name
        held = _held_text(system, surf.at)
        head = "Control surface" if surf.y_name else "Control curve"
        sections.append(("surface", f"{head}{'s' if len(names) > 1 else ''} over {over}"
                         + (f", with {held}" if held else ""), len(names),
                         3.6 if style == "contour" else 4.0))
    if kind in ("all", "rules"):
        sections.append(("rules", "At the point " + _held_text(system, pt), 1 + len(names),
                         max(3.0, 0.17 * bars + 1.3)))
    if not sections:
        raise PlotError(f"nothing to draw: --kind {kind} of {system.name} has no panels")
    # as many columns as the widest section needs, at most ``columns``: few variables, wide
    # panels. A section of ncols + 1 panels goes on one row (narrower panels) rather than leave
    # a row with one panel; the others keep ncols slots so panels line up across sections
    ncols = max(1, min(columns, max(k for _, _, k, _ in sections)))
    cols = [k if k == ncols + 1 else ncols for _, _, k, _ in sections]
    rows = [math.ceil(k / c) for (_, _, k, _), c in zip(sections, cols)]
    heights = [r * h for r, (_, _, _, h) in zip(rows, sections)]
    width = 3.7 * ncols if ncols > 1 else 5.5
    figsize = size or (width, sum(heights) + 0.4 * len(sections) + 0.5)
    fig = Figure(figsize=figsize, layout="constrained")
    title = system.name + (f" — {system.doc}" if system.doc else "")
    fig.suptitle(title, fontsize=11, fontweight="bold")
    subs = fig.subfigures(len(sections), 1, height_ratios=heights) if len(sections) > 1 else [fig]
    for sub, (what, head, count, _), nrows, nc in zip(subs, sections, rows, cols):
        sub.suptitle(head, fontsize=9.5, x=0.01, ha="left")
        if count < nc:  # a short section spreads its panels, equally wide, over the page
            gs = sub.add_gridspec(1, count)
            cells = [gs[0, k] for k in range(count)]
        else:
            gs = sub.add_gridspec(nrows, nc)
            cells = [gs[k // nc, k % nc] for k in range(count)]
        if what == "mf":
            for cell, name in zip(cells, chosen):
                draw_memberships(sub.add_subplot(cell), system, name, pt.get(name))
        elif what == "surface":
            for cell, name in zip(cells, names):
                projection = "3d" if style == "3d" and surf is not None and surf.y_name else None
                draw_surface(sub.add_subplot(cell, projection=projection), system, name, surf)
        else:
            draw_firing(sub.add_subplot(cells[0]), system, pt)
            for cell, name in zip(cells[1:], names):
                draw_aggregate(sub.add_subplot(cell), system, name, pt)
    return fig


def format_of(path: str | os.PathLike[str]) -> str:
    """png, svg or pdf from the file name; anything else is a PlotError."""
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in FORMATS:
        shown = f"'.{suffix}'" if suffix else "no extension"
        raise PlotError(f"cannot tell the format of {os.fspath(path)!r} ({shown}); end the file "
                        f"name in {', '.join('.' + f for f in FORMATS)}")
    return suffix


def save(fig: Any, path: str | os.PathLike[str], dpi: int = 110) -> Path:
    """Write ``fig`` atomically: a temporary file in the same folder, then ``os.replace``; on any
    error nothing is left behind. Text stays text in svg and pdf (searchable, editable)."""
    import matplotlib

    target = Path(path)
    fmt = format_of(target)
    with replacing(target, suffix=f".{fmt}") as tmp, matplotlib.rc_context(
            {"svg.fonttype": "none", "pdf.fonttype": 42, "svg.hashsalt": "fuzzydsl"}):
        fig.savefig(tmp, format=fmt, dpi=dpi)
    return target


def plot_system(system: System, path: str | os.PathLike[str], *,
                surface_over: str | Sequence[str] | None = None,
                at: Mapping[str, Any] | None = None, point: Mapping[str, Any] | None = None,
                outputs: Sequence[str] | None = None, grid: int = GRID, style: str = "contour",
                dpi: int = 110, kind: str = "all", variables: Sequence[str] | None = None,
                size: tuple[float, float] | None = None) -> Path:
    """Draw :func:`figure` and write it to ``path`` (png, svg or pdf) atomically."""
    format_of(path)  # a bad name fails before any work
    fig = figure(system, surface_over=surface_over, at=at, point=point, outputs=outputs,
                 grid=grid, style=style, kind=kind, variables=variables, size=size)
    return save(fig, path, dpi=dpi)


__all__ = ["KINDS", "Aggregate", "PlotError", "Surface", "SugenoRules", "aggregated_set", "draw_aggregate",
           "draw_curve", "draw_firing", "draw_memberships", "draw_surface", "figure", "fired_rules",
           "format_of", "label", "plot_system", "point_of", "rule_label", "rule_text", "save", "sugeno_rules",
           "surface", "surface_inputs"]
