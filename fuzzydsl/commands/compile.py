"""Compile a .fz system to a numpy lookup table or to standalone C.

    fuzzyc compile rules/fuzzy_pi.fz --target lut -o fuzzy_pi.npz
    fuzzyc compile rules/fuzzy_pi.fz --target lut -o t.npz --grid e=101,ed=51
    fuzzyc compile rules/fuzzy_pi.fz --target lut -o t.npz --max-error 0.5% --max-bytes 8MiB
    fuzzyc compile rules/fuzzy_pi.fz --target c -o build/            exact, double
    fuzzyc compile rules/fuzzy_pi.fz --target c -o build/ --float float --mode lut --grid 65
    fuzzyc compile rules/fuzzy_pi.fz --target c -o build/ --float fixed --report size
    fuzzyc compile rules/avoidance.fz --target lut -o avoid.npz --form firing
    fuzzyc compile rules/fuzzy_pi.fz --target arduino -o FuzzyPi/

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
  --form output | firing    output (default): the outputs on the grid, multilinear
                            interpolation; firing: every rule's strength on a grid with two
                            cells between breakpoints, simplex interpolation, and the exact
                            output stage run on them (fuzzydsl.compile.lut_firing: on
                            rules/avoidance.fz 3.2 MiB, error at rounding level)
--float fixed writes integer-only C (codes 0..65535 per variable, Q16 degrees, the error bound
in the header: fuzzydsl.compile.fixed); --target arduino writes that pair as an Arduino library
folder with an example sketch; --report size builds what was written for Cortex-M0 and M4F and
prints flash, RAM and stack (fuzzydsl.compile.targets.size).
--firing auto | sparse | dense   exact float/double C: how the rule strengths are written.
                            auto (default) takes the sparse firing where it pays off: only
                            the rules that can fire on the point's segments, per-cell lists
                            and a lookup of the crisp cells (fast, but its tables cost flash:
                            rules/avoidance.fz ~42 KB on Cortex-M4 against ~10 KB dense);
                            dense writes every strength out. All give the same results.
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

from ..chain.load import is_chain_file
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
    p.add_argument("--target", choices=("lut", "c", "arduino"), required=True,
                   help="lut: numpy lookup table (.npz); c: a .h/.c pair; arduino: a library "
                   "folder (fixed point)")
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="the .npz file (lut) or the directory for the .h/.c pair (c)")
    p.add_argument("--grid", action="append", metavar="N|name=N,...",
                   help="lookup-table nodes per input")
    p.add_argument("--max-error", action="append", metavar="E|P%|name=E,...",
                   help="refine the grid until the recorded interpolation error is within E")
    p.add_argument("--max-bytes", metavar="SIZE", default=None,
                   help="largest lookup table allowed (default 64MiB)")
    p.add_argument("--form", choices=("output", "firing"), default=None,
                   help="lut: tabulate the outputs (multilinear, default) or the rules' "
                   "strengths (simplex, exact output stage)")
    p.add_argument("--seed", type=int, default=0, help="seed of the error-measurement points")
    p.add_argument("--float", dest="float_type", choices=("float", "double", "fixed"),
                   default=None, help="C: the number type of the interface and the arithmetic "
                   "(default double; fixed: integers only, the default of --target arduino)")
    p.add_argument("--report", choices=("size",), default=None,
                   help="C: print flash, RAM and stack for Cortex-M0 and M4F")
    p.add_argument("--mode", choices=("exact", "lut"), default="exact",
                   help="C: exact engine semantics, or an embedded lookup table")
    p.add_argument("--firing", choices=("auto", "sparse", "dense"), default=None,
                   help="exact float/double C: sparse firing where it pays off (auto, the "
                   "default), wherever it applies, or never (dense: smallest code)")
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
                                ("--max-bytes", args.max_bytes), ("--form", args.form))
                 if v is not None]
        if given:
            raise UsageError(f"{', '.join(given)} only apply to --target lut and --mode lut",
                             command=NAME)
    out = Path(args.output)
    float_type = args.float_type or ("fixed" if args.target == "arduino" else "double")
    if args.target == "arduino" and float_type != "fixed":
        raise UsageError("--target arduino writes fixed-point C; --float must be fixed",
                         command=NAME)
    if args.target == "lut" and (args.float_type or args.report):
        flag = "--float" if args.float_type else "--report"
        raise UsageError(f"{flag} applies to --target c and arduino", command=NAME)
    if args.firing is not None and (args.target != "c" or args.mode != "exact"
                                    or float_type == "fixed"):
        raise UsageError("--firing applies to --target c --mode exact with --float double or "
                         "float", command=NAME)
    if args.target == "lut" and out.is_dir():
        raise UsageError(f"-o {out} is a directory; --target lut writes one .npz file",
                         command=NAME)
    if is_chain_file(args.file):  # several systems connected: one table or one C function
        if args.firing is not None:
            raise UsageError("--firing applies to a single system's C, not a chain",
                             command=NAME)
        from ..chain.cli import run_compile

        return run_compile(args, grid_spec, error_spec, max_bytes)
    system = load(args.file)
    progress = Progress()
    table = None
    notes: list[str] = []
    files: dict[str, str] = {}
    if uses_grid:
        try:
            grid = parse_grid(grid_spec, system)
            bounds = parse_max_error(error_spec, system)
        except CompileError as err:
            if err.path is None:
                raise _usage(err) from None
            raise
        build: Any = compile_lut
        if args.form == "firing":
            if float_type == "fixed":
                raise UsageError("--form firing has no fixed-point C; use --form output",
                                 command=NAME)
            from ..compile.lut_firing import compile_firing

            build = compile_firing
        with progress.stage(f"sampling the lookup table of {system.name}"):
            table = build(system, grid, max_error=bounds, max_bytes=max_bytes,
                          seed=args.seed, log=lambda text: progress.note(f"refining: {text}"))
    if args.target == "lut":
        assert table is not None
        with progress.stage(f"writing {out}"):
            table.save(out)
        written = [out]
    elif float_type == "fixed":
        written, files, notes = _fixed(system, args, table, out, progress)
    else:
        from ..compile.c import generate_c, write_c

        with progress.stage(f"generating C ({args.mode}, {float_type})"):
            files = generate_c(system, float_type=float_type, mode=args.mode, table=table,
                               firing=args.firing or "auto")
            written = write_c(files, out)
    if args.json:
        doc: dict[str, object] = {"system": system.name, "target": args.target,
                                  "written": [str(w) for w in written]}
        if table is not None:
            doc["form"] = table.meta.get("form", "output")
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
        for note in notes:
            print(note)
    if args.report == "size" and args.target != "lut":
        from ..compile.targets.report import size_lines

        with progress.stage("building for Cortex-M0 and M4F"):
            lines = size_lines(system, files, float_type == "fixed")
        for line in lines:
            print(line)
    sys.stdout.flush()
    if table is not None:
        for warning in table_warnings(system, table):
            print(warning.render(), file=sys.stderr)
    return 0


def _fixed(system: Any, args: argparse.Namespace, table: Any, out: Path,
           progress: Progress) -> tuple[list[Path], dict[str, str], list[str]]:
    """--float fixed (a .h/.c pair) or --target arduino (a library folder)."""
    from ..compile.c import write_c
    from ..compile.fixed import generate_fixed

    with progress.stage(f"generating fixed-point C ({args.mode})"):
        fixed = generate_fixed(system, mode=args.mode, table=table)
    header = fixed.files[next(n for n in fixed.files if n.endswith(".h"))]
    notes = [line.strip(" *") for line in header.splitlines()
             if line.startswith(" *   ")]
    if args.target == "arduino":
        from ..compile.targets.arduino import library_files, write_library

        return write_library(library_files(system, fixed), out), fixed.files, notes
    return write_c(fixed.files, out), fixed.files, notes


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
