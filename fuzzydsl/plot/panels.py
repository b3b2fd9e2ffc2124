"""One panel on a given matplotlib axes: membership functions, the surface or curve of an output,
the rules that fired, an output's aggregated set; and the labels they share."""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from ..errors import did_you_mean
from ..membership import evaluate as membership
from ..model import System, Variable
from .data import (GRID, MAX_BARS, PlotError, Surface, aggregated_set, fine_grid, fired_rules,
                   output_variable, sugeno_rules, surface)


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
        x = fine_grid(var, 801)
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


def held_text(system: System, held: Mapping[str, float]) -> str:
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
    out = output_variable(system, output)
    surf = surf if surf is not None else surface(system, inputs, at, n)
    if surf.y_name is None:
        return draw_curve(ax, system, output, surf, fontsize=fontsize)
    xv, yv = system.input(surf.x_name), system.input(surf.y_name)
    Z = surf.values[output]
    assert surf.y is not None  # a y_name comes with its values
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
    out = output_variable(system, output)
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


def rule_text(system: System, r: int) -> str:
    """A compact reading of rule r: ``→ dKp PB, dKi NB`` for a table cell (the row and column
    are in :func:`rule_label`), ``IR1 Close & IR2 Far → Vxob Zero, Vyob ForwardBig`` for a free
    rule."""
    rule = system.rules[r]
    weight = f"  (weight {rule.weight:g})" if rule.weight != 1.0 else ""
    then = ", ".join(" ".join([c.variable, *c.hedges, c.term]) for c in rule.consequents)
    if rule.cell is not None:
        return f"→ {then}{weight}"
    then = ", ".join(" ".join([c.variable, *c.hedges, c.term]) for c in rule.consequents)
    return f"{_compact(rule.antecedent, True)} → {then}{weight}"


def _compact(e: Any, top: bool = False) -> str:
    from ..model import And, Is, Not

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
    out = output_variable(system, output)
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
