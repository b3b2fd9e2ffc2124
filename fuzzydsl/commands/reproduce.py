"""Run one of the paper's experiment sets and print it beside the paper's numbers.

Sets: table2 (single fuzzy-PI, Table 2), table3 (two fuzzy-PI, Table 3), quadrants (Fig. 9),
obstacles (sections 5.2 and 6), best (our controller on all twelve scenarios, with the bounds
we hold it to). ``--controller`` runs a set with another controller (e.g. ``table3
--controller best``). A progress bar goes to stderr when it is a terminal (fuzzydsl.progress).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

NAME = "reproduce"
LIST_FLAGS = ("--param",)
HELP = "reproduce the paper's tables (table2, table3, quadrants, obstacles, best)"

_SETS = ("table2", "table3", "quadrants", "obstacles", "best")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("set", choices=_SETS, metavar="SET", help="one of: " + ", ".join(_SETS))
    p.add_argument("--controller", metavar="NAME", help="controller instead of the set's own")
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                   help="controller parameter (JSON value), repeatable")
    p.add_argument("--scenarios", metavar="DIR", help="folder with the scenario files (default: the built-in ones, "
                        "examples/scenarios/ in a checkout)")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.add_argument("--plot", metavar="OUT.png", help="write a figure of the set")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    from pydantic import ValidationError

    from ..progress import Progress
    from ..sim.reproduce import ScenarioError, format_result, result_json, run_set
    from .simulate import parse_params

    def error(msg: str) -> int:
        print(f"fuzzyc reproduce: {msg}", file=sys.stderr)
        return 2

    if args.plot:
        from ..extras import require

        require("matplotlib", "fuzzyc reproduce --plot")
        parent = Path(args.plot).parent
        if str(parent) and not parent.is_dir():
            return error(f"--plot {args.plot}: folder {parent} does not exist")
    try:
        params = parse_params(args.param)
    except ValueError as e:
        return error(str(e))
    try:
        res = run_set(args.set, args.controller, params, args.scenarios,
                      progress=None if args.no_progress else Progress().step)
    except KeyError as e:
        return error(str(e.args[0]))
    except ScenarioError as e:
        return error(str(e))
    except ValidationError as e:
        errs = "; ".join(f"{'.'.join(str(x) for x in er['loc'])}: {er['msg']}" for er in e.errors())
        return error(f"controller parameters: {errs}")
    if args.plot:
        from ..sim.plotting import plot_set

        try:
            plot_set(res, args.plot)
        except OSError as e:
            return error(f"cannot write {args.plot}: {e}")
    print(json.dumps(result_json(res), indent=2) if args.json else format_result(res))
    if args.set == "best" or (args.controller == "best"):
        return 0 if all(r.passes_best() for r in res.runs) else 1
    return 0
