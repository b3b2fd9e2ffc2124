"""Compile a .fz system to a numpy lookup table or to standalone C.

    fuzzyc compile rules/fuzzy_pi.fz --target lut -o fuzzy_pi.npz
    fuzzyc compile rules/fuzzy_pi.fz --target lut -o t.npz --grid e=101,ed=51
    fuzzyc compile rules/fuzzy_pi.fz --target lut -o t.npz --max-error 0.5% --max-bytes 8MiB
    fuzzyc compile rules/fuzzy_pi.fz --target c -o build/            exact, double
    fuzzyc compile rules/fuzzy_pi.fz --target c -o build/ --float float --mode lut --grid 65

--target lut writes OUT.npz (load it with ``fuzzydsl.load_lut``); --target c writes
``DIR/<system>.h`` and ``DIR/<system>.c`` (the directory is created if needed; other files in
it are left alone). Both print what they wrote and the interpolation error they recorded.
--grid, --max-error and --max-bytes apply to the lut target and to --mode lut:
  --grid N | name=N,...     nodes per input (default: 101, fewer for many inputs so that the
                            table stays within 16 MiB). The terms' breakpoints are always
                            nodes: an input keeps uniform nodes when they hit every breakpoint
                            (the default count snaps down to one that does), else its nodes
                            are the breakpoints plus fillers where its memberships change
  --max-error E | P% | name=E,...   refine the grid until the recorded bound holds
  --max-bytes SIZE          refuse tables larger than this (default 64MiB)
Every output is written atomically: when the compile fails, earlier output is untouched.
--json prints what was written and the table's grid and recorded errors as one JSON object. On
a terminal, progress (sampling, refinements, C generation) goes to stderr.
Exit status: 0 written; 1 a bad .fz or a table that cannot meet --max-error/--max-bytes; 2 a bad
flag or an unreadable file.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from ..compile.errors import CompileError
from ..compile.lut import DEFAULT_MAX_BYTES, compile_lut, parse_bytes, parse_grid, parse_max_error
from ..loading import load
from ..progress import Progress
from ._common import UsageError, print_json, split_items

LIST_FLAGS = ("--grid", "--max-error")

NAME = "compile"
HELP = "compile a system to a lookup table (.npz) or to C (.h/.c)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE", help="the .fz system")
    p.add_argument("--target", choices=("lut", "c"), required=True,
                   help="lut: numpy lookup table (.npz); c: a .h/.c pair")
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="the .npz file (lut) or the directory for the .h/.c pair (c)")
    p.add_argument("--grid", action="append", metavar="N|name=N,...",
                   help="lookup-table nodes per input")
    p.add_argument("--max-error", action="append", metavar="E|P%|name=E,...",
                   help="refine the grid until the recorded interpolation error is within E")
    p.add_argument("--max-bytes", metavar="SIZE", default=None,
                   help="largest lookup table allowed (default 64MiB)")
    p.add_argument("--seed", type=int, default=0, help="seed of the error-measurement points")
    p.add_argument("--float", dest="float_type", choices=("float", "double"), default="double",
                   help="C: the floating-point type of the interface and the arithmetic")
    p.add_argument("--mode", choices=("exact", "lut"), default="exact",
                   help="C: exact engine semantics, or an embedded lookup table")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing on success")
    p.add_argument("--json", action="store_true",
                   help="print what was written (and the table's grid and errors) as JSON")


def _joined(values: list[str] | None) -> str | None:
    """Repeated or space-separated NAME=VALUE words as the one comma list the parsers take."""
    return ",".join(split_items(values)) if values else None


def _usage(err: CompileError) -> UsageError:
    return UsageError(err.message, command=NAME, hint=err.hint)


def run(args: argparse.Namespace) -> int:
    grid_spec, error_spec = _joined(args.grid), _joined(args.max_error)
    try:
        max_bytes = (parse_bytes(args.max_bytes) if args.max_bytes is not None
                     else DEFAULT_MAX_BYTES)
    except CompileError as err:
        raise _usage(err) from None
    uses_grid = args.target == "lut" or args.mode == "lut"
    if not uses_grid:
        given = [f for f, v in (("--grid", grid_spec), ("--max-error", error_spec),
                                ("--max-bytes", args.max_bytes)) if v is not None]
        if given:
            raise UsageError(f"{', '.join(given)} only apply to --target lut and --mode lut",
                             command=NAME)
    out = Path(args.output)
    if args.target == "lut" and out.is_dir():
        raise UsageError(f"-o {out} is a directory; --target lut writes one .npz file",
                         command=NAME)
    system = load(args.file)
    progress = Progress()
    table = None
    if uses_grid:
        try:
            grid = parse_grid(grid_spec, system)
            bounds = parse_max_error(error_spec, system)
        except CompileError as err:
            if err.path is None:
                raise _usage(err) from None
            raise
        with progress.stage(f"sampling the lookup table of {system.name}"):
            table = compile_lut(system, grid, max_error=bounds, max_bytes=max_bytes,
                                seed=args.seed, log=lambda text: progress.note(f"refining: {text}"))
    if args.target == "lut":
        assert table is not None
        with progress.stage(f"writing {out}"):
            table.save(out)
        written = [out]
    else:
        from ..compile.c import generate_c, write_c

        with progress.stage(f"generating C ({args.mode}, {args.float_type})"):
            files = generate_c(system, float_type=args.float_type, mode=args.mode, table=table)
            written = write_c(files, out)
    if args.json:
        doc: dict[str, object] = {"system": system.name, "target": args.target,
                                  "written": [str(w) for w in written]}
        if table is not None:
            doc["grid"] = dict(zip(table.input_names, (int(k) for k in table.size)))
            doc["bytes"] = int(table.nbytes)
            doc["max_error"] = dict(zip(table.output_names,
                                        (float(e) for e in table.max_error)))
        print_json(doc)
    elif not args.quiet:
        for w in written:
            print(f"wrote {w}")
        if table is not None:
            print(table.summary())
    sys.stdout.flush()
    if table is not None:
        for warning in table_warnings(system, table):
            print(warning.render(), file=sys.stderr)
    return 0


WARN_FRACTION = 0.01  # of an output's range: a larger table error gets a warning


def table_warnings(system: Any, table: Any) -> list[Any]:
    """Located warnings about a table's error: each reason it is not a bound (the output can
    jump), and each output whose recorded error exceeds 1 % of its range."""
    from ..compile.errors import located
    from ..compile.jumps import ADVICE

    out = []
    for j in table.jumps:
        which = ", ".join(f"'{o}'" for o in (j.outputs or table.output_names))
        out.append(located(system, f"warning: the table's max error for {which} is not a "
                           f"bound: {j.cause}", j.span, hint=ADVICE))
    for k, var in enumerate(system.outputs):
        span = var.high - var.low
        e = float(table.max_error[k])
        if e > WARN_FRACTION * span:
            out.append(located(system, f"warning: output '{var.name}': the table's max error "
                               f"{e:.3g} is {100 * e / span:.3g}% of its range (above "
                               f"{100 * WARN_FRACTION:g}%)", var.name_span,
                               hint=f"use a finer --grid, or {ADVICE.removeprefix('use ')}"))
    return out
