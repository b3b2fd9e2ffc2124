"""Validate controllers on many simulated runs: random targets, random obstacle scenes, files.

``fuzzyc sweep SPEC.toml`` runs the spec's families (see ``fuzzydsl/sweep/spec.py`` and
``examples/sweeps/``) with its controllers; ``fuzzyc sweep DIR/`` runs every scenario file in a
folder. Prints a summary per controller (success = settled at the target without contact;
median / p95 / max of the metrics), writes one row per run (``-o results.csv`` or ``.parquet``),
every failure as a replayable scenario in ``--failures DIR`` (``fuzzyc simulate`` on it
reproduces the run exactly) and figures (``--plot``). ``--workers N``: a local process pool;
``--scheduler tcp://HOST:PORT``: a dask.distributed cluster. Results do not depend on either.
Ctrl-C stops and keeps the finished rows. Exit status: 0 every run succeeded, 1 some failed,
2 bad input, 130 interrupted.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

NAME = "sweep"
HELP = "run controllers on many random or listed scenarios (batched; local pool or dask)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("spec", metavar="SPEC.toml|DIR", help="sweep spec, or a folder of scenario files")
    p.add_argument("--controller", action="append", default=[], metavar="NAME|FILE.fz",
                   help="controller(s) to run instead of the spec's (repeatable); a .fz file replaces "
                        "the rule base with its inputs in fuzzy_pi (e, ed), two_fuzzy_pi (e, de, d) "
                        "or avoidance (IR1..IR9)")
    p.add_argument("-o", "--output", metavar="RESULTS.csv", help="one row per run (.csv or .parquet)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--plot", metavar="OUT.png", help="success map and CDFs per controller")
    p.add_argument("--failures", metavar="DIR", help="write every failed run as a scenario file here")
    p.add_argument("--workers", type=int, default=0, metavar="N", help="local worker processes")
    p.add_argument("--scheduler", metavar="ADDRESS", help="dask.distributed scheduler, tcp://HOST:PORT")
    p.add_argument("--seed", type=int, metavar="S", help="the sweep's seed (overrides the spec's)")
    p.add_argument("--chunk", type=int, default=0, metavar="N", help="runs per chunk (default: automatic)")


from ._common import EXIT_FINDINGS, EXIT_USAGE, exit_status


def _error(msg: str) -> int:
    print(f"fuzzyc sweep: {msg}", file=sys.stderr)
    return 2


def run(args: argparse.Namespace) -> int:
    from pydantic import ValidationError

    from ..sim.registry import make_batch_controller
    from ..sweep.executor import execute
    from ..sweep.families import total_runs
    from ..sweep.report import plot_sweep, write_failures
    from ..sweep.results import format_summary, sort_rows, summary, write_table
    from ..errors import FuzzyError
    from ..sweep.loading import load_spec
    from ..sweep.spec import ControllerEntry, SpecError, controller_from_fz, spec_for_folder

    for path, flag in ((args.output, "-o"), (args.plot, "--plot")):
        if path and not Path(path).parent.is_dir():
            return _error(f"{flag} {path}: folder {Path(path).parent} does not exist")
    if args.output and Path(args.output).suffix not in (".csv", ".parquet"):
        return _error(f"-o {args.output}: expected a .csv or .parquet file")
    if args.workers < 0:
        return _error("--workers must be >= 0")
    try:
        if Path(args.spec).is_dir():
            spec = spec_for_folder(args.spec, [c for c in args.controller if not c.endswith(".fz")])
        else:
            spec = load_spec(args.spec)
    except SpecError as e:
        print(f"fuzzyc sweep: {e}", file=sys.stderr)
        # the one exit-code rule: an unreadable spec 2, a bad spec (a bad file) 1
        unreadable = bool(e.issues) and not e.issues[0].key
        return EXIT_USAGE if unreadable else EXIT_FINDINGS
    upd = {}
    if args.controller:
        try:
            upd["controllers"] = [controller_from_fz(c) if c.endswith(".fz") else ControllerEntry(name=c)
                                  for c in args.controller]
        except FuzzyError as e:
            print(e, file=sys.stderr)
            return exit_status(e)
        except ValueError as e:
            return _error(str(e))
    if args.seed is not None:
        upd["seed"] = args.seed
    if upd:
        src, base = spec.source, spec.base
        spec = spec.model_copy(update=upd)
        spec._source, spec._base = src, base
    for c in spec.controllers:  # a bad name or parameter fails here, before any run
        try:
            make_batch_controller(c.name, c.params)
        except KeyError as e:
            return _error(str(e.args[0]))
        except (ValidationError, TypeError, ValueError) as e:
            return _error(f"controller {c.name!r}: {e}")

    titles = [c.title for c in spec.controllers]
    n = total_runs(spec) * len(titles)
    rows: list[dict[str, Any]] = []
    tty = sys.stderr.isatty()
    interrupted = False
    try:
        for chunk in execute(spec, workers=args.workers, scheduler=args.scheduler, chunk_size=args.chunk):
            rows.extend(chunk)
            if tty:
                print(f"\r  {len(rows)}/{n} runs", end="", file=sys.stderr, flush=True)
    except KeyboardInterrupt:
        interrupted = True
    except (RuntimeError, OSError) as e:
        return _error(str(e))
    if tty:
        print(file=sys.stderr)
    rows = sort_rows(rows, titles)
    summ = summary(rows, titles)
    try:
        if args.output and rows:
            write_table(rows, args.output)
        if args.failures:
            write_failures(spec, rows, Path(args.failures))
        if args.plot and rows:
            plot_sweep(rows, titles, args.plot, spec)
    except (OSError, RuntimeError) as e:
        return _error(f"cannot write output: {e}")
    if args.json:
        print(json.dumps({"runs": len(rows), "interrupted": interrupted, "controllers": summ}, indent=2))
    else:
        print(format_summary(summ))
    if interrupted:
        print(f"fuzzyc sweep: interrupted; {len(rows)} of {n} runs kept", file=sys.stderr)
        return 130
    return 0 if all(r["success"] for r in rows) else 1
