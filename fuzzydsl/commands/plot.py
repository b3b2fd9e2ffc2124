"""Draw a rule base: membership functions, control surfaces, and the rules fired at a point.

    fuzzyc plot rules/fuzzy_pi.fz -o fuzzy_pi.png
    fuzzyc plot rules/angular_pi.fz -o angular.svg --at d=0.2 --point e=0.3 de=-0.1 d=0.2
    fuzzyc plot rules/avoidance.fz -o avoid.pdf --surface IR1,IR9 --at IR2=0.3 IR3=0.3 IR8=0.3
    fuzzyc plot rules/avoidance.fz -o omega.png --output Omegaob --style 3d

One figure, three sections: every variable's membership functions (one panel each); the control
surface of each output over two inputs (--surface IN1,IN2, default the first two; one name
gives a curve), the other inputs held at --at values (default the middle of their range); and at
one input point (--point, default the middle of every range) the rules that fired, strongest
first, and each output's aggregated set with its defuzzified value (Sugeno outputs: the rule
outputs and their weights). Hatched surface areas: no rule fires, the output takes its default.

The format follows the -o extension (png, svg, pdf). The file is written atomically: on any
error nothing is written. Bad arguments are one line and exit 1; .fz errors print as in
``fuzzyc check``.
"""

from __future__ import annotations

import argparse
import re
from typing import Sequence

from ..loading import load
from ..plot import GRID, PlotError, format_of, plot_system

NAME = "plot"
HELP = "draw membership functions, control surfaces and rule firing (png, svg, pdf)"

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE", help=".fz file")
    p.add_argument("-o", "--out", required=True, metavar="OUT",
                   help="the figure to write: .png, .svg or .pdf")
    p.add_argument("--surface", metavar="IN1,IN2",
                   help="the inputs of the surfaces (default: the first two; one name: a curve)")
    p.add_argument("--at", nargs="+", action="extend", default=[], metavar="NAME=VALUE",
                   help="values of the inputs the surface does not run over (default: mid-range)")
    p.add_argument("--point", nargs="+", action="extend", default=[], metavar="NAME=VALUE",
                   help="the input point of the firing and output panels (default: mid-range)")
    p.add_argument("--output", action="append", default=[], metavar="NAME",
                   help="draw the surface and output panel of this output only (repeatable)")
    p.add_argument("--grid", type=int, default=GRID, metavar="N",
                   help=f"surface nodes per axis (default {GRID})")
    p.add_argument("--style", choices=("contour", "3d"), default="contour",
                   help="filled contours with colour bars (default) or 3-D surfaces")
    p.add_argument("--dpi", type=int, default=110, help="png resolution (default 110)")


def _pairs(items: Sequence[str], flag: str) -> dict[str, str]:
    out: dict[str, str] = {}
    for arg in items:
        name, sep, text = arg.partition("=")
        name = name.strip()
        if not sep or not _IDENT.match(name):
            raise PlotError(f"{flag}: expected name=value, got '{arg}'")
        if name in out:
            raise PlotError(f"{flag}: '{name}' is given twice")
        out[name] = text.strip()
    return out


def run(args: argparse.Namespace) -> int:
    from ..extras import require

    require("matplotlib", "fuzzyc plot")
    format_of(args.out)  # before loading: a bad name costs nothing
    if not 2 <= args.grid <= 1001:
        raise PlotError(f"--grid {args.grid}: give 2 to 1001 nodes per axis")
    if not 10 <= args.dpi <= 1200:
        raise PlotError(f"--dpi {args.dpi}: give 10 to 1200")
    at, point = _pairs(args.at, "--at"), _pairs(args.point, "--point")
    system = load(args.file)
    path = plot_system(system, args.out, surface_over=args.surface, at=at, point=point,
                       outputs=args.output or None, grid=args.grid, style=args.style,
                       dpi=args.dpi)
    print(f"wrote {path}")
    return 0
