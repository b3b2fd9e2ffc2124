"""The whole page: the panels a system needs laid out on one ``Figure``, and writing it (png, svg
or pdf from the suffix) atomically."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from ..atomic import replacing
from ..errors import did_you_mean
from ..model import System
from .data import (FORMATS, GRID, MAX_BARS, PlotError, fired_rules, output_variable, point_of,
                   surface, surface_inputs)
from .panels import draw_aggregate, draw_firing, draw_memberships, draw_surface, held_text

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
        output_variable(system, name)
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
        held = held_text(system, surf.at)
        head = "Control surface" if surf.y_name else "Control curve"
        sections.append(("surface", f"{head}{'s' if len(names) > 1 else ''} over {over}"
                         + (f", with {held}" if held else ""), len(names),
                         3.6 if style == "contour" else 4.0))
    if kind in ("all", "rules"):
        sections.append(("rules", "At the point " + held_text(system, pt), 1 + len(names),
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
    subs: list[Any] = [fig]
    if len(sections) > 1:
        made = fig.subfigures(len(sections), 1, height_ratios=heights)  # an array of them
        subs = list(made.flat) if isinstance(made, np.ndarray) else [made]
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
