"""Draw a rule base: membership functions, control surfaces, and the rules fired at a point.

    fuzzyc plot rules/fuzzy_pi.fz -o fuzzy_pi.png
    fuzzyc plot rules/fuzzy_pi.fz -o mf.png --kind mf --variables e,dKp
    fuzzyc plot rules/angular_pi.fz -o angular.svg --at d=0.2 --point e=0.3 de=-0.1 d=0.2
    fuzzyc plot rules/avoidance.fz -o avoid.pdf --surface IR1,IR9 --at IR2=0.3 IR3=0.3 IR8=0.3
    fuzzyc plot rules/avoidance.fz -o omega.png --kind surface --variables Omegaob --style 3d

--kind picks what to draw (MATLAB's names in brackets): mf, every variable's membership
functions (plotmf); surface, the control surface of each output over two inputs (gensurf;
--surface IN1,IN2, default the first two; one name gives a curve), the other inputs held at --at
values (default the middle of their range); rules, at one input point (--point, default the
middle of every range) the rules that fired, strongest first, and each output's aggregated set
with its defuzzified value (ruleview; Sugeno outputs: the rule outputs and their weights); all
(the default), the three on one page. --variables NAME,... draws only those variables (its
outputs pick the surfaces and output panels). Hatched surface areas: no rule fires, the output
takes its default. --size W,H sets the page in inches (default: from the number of panels).

The format follows the -o extension (png, svg, pdf). The file is written atomically: on any
error nothing is written. Bad arguments are one line and exit 2; .fz errors print as in
``fuzzyc check`` (exit 1). On a terminal, progress goes to stderr.
"""

from __future__ import annotations

import argparse
import sys
from typing import Sequence

from ..loading import load
from ..plot import KINDS, PlotError, format_of, plot_system
from ..plot.data import GRID
from ..progress import Progress
from ._common import UsageError, name_values

LIST_FLAGS = ("--at", "--point")

NAME = "plot"
HELP = "draw membership functions, control surfaces and rule firing (png, svg, pdf)"



def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE", help=".fz file")
    p.add_argument("-o", "--output", metavar="OUT",
                   help="the figure to write: .png, .svg or .pdf (required)")
    p.add_argument("--out", dest="old_out", metavar="OUT", help=argparse.SUPPRESS)  # deprecated
    p.add_argument("--kind", choices=KINDS, default="all",
                   help="mf (plotmf), surface (gensurf), rules (ruleview) or all (default)")
    p.add_argument("--variables", action="append", default=[], metavar="NAME,...",
                   help="draw only these variables (outputs among them pick the surfaces)")
    p.add_argument("--size", metavar="W,H", help="page size in inches (default: from the panels)")
    p.add_argument("--surface", metavar="IN1,IN2",
                   help="the inputs of the surfaces (default: the first two; one name: a curve)")
    p.add_argument("--at", action="append", default=[], metavar="NAME=VALUE",
                   help="values of the inputs the surface does not run over (default: mid-range)")
    p.add_argument("--point", action="append", default=[], metavar="NAME=VALUE",
                   help="the input point of the firing and output panels (default: mid-range)")
    p.add_argument("--grid", type=int, default=GRID, metavar="N",
                   help=f"surface nodes per axis (default {GRID})")
    p.add_argument("--style", choices=("contour", "3d"), default="contour",
                   help="filled contours with colour bars (default) or 3-D surfaces")
    p.add_argument("--dpi", type=int, default=110, help="png resolution (default 110)")


def _pairs(items: Sequence[str], flag: str) -> dict[str, str]:
    try:
        return name_values(items, flag, command=NAME)
    except UsageError as err:
        raise PlotError(err.message) from None


def _size(text: str | None) -> tuple[float, float] | None:
    if text is None:
        return None
    parts = text.replace("x", ",").split(",")
    try:
        w, h = (float(p) for p in parts)
    except ValueError:
        raise PlotError(f"--size {text}: give width,height in inches, e.g. 12,8") from None
    if not (1 <= w <= 100 and 1 <= h <= 100):
        raise PlotError(f"--size {text}: give 1 to 100 inches each")
    return w, h


def run(args: argparse.Namespace) -> int:
    from ..extras import require

    require("matplotlib", "fuzzyc plot")
    if args.old_out is not None:
        print("fuzzyc plot: warning: --out is deprecated; use -o/--output", file=sys.stderr)
        args.output = args.output or args.old_out
    if args.output is None:
        raise UsageError("give the figure to write with -o/--output FILE.png|svg|pdf",
                         command=NAME)
    format_of(args.output)  # before loading: a bad name costs nothing
    if not 2 <= args.grid <= 1001:
        raise PlotError(f"--grid {args.grid}: give 2 to 1001 nodes per axis")
    if not 10 <= args.dpi <= 1200:
        raise PlotError(f"--dpi {args.dpi}: give 10 to 1200")
    at, point = _pairs(args.at, "--at"), _pairs(args.point, "--point")
    variables = [n.strip() for v in args.variables for n in v.split(",") if n.strip()]
    size = _size(args.size)
    system = load(args.file)
    with Progress().stage(f"drawing {system.name}"):
        path = plot_system(system, args.output, surface_over=args.surface, at=at, point=point,
                           variables=variables or None, grid=args.grid, style=args.style,
                           dpi=args.dpi, kind=args.kind, size=size)
    print(f"wrote {path}")
    return 0
