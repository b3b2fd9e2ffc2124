"""What ``fuzzyc check`` and ``fuzzyc eval`` do with a chain file (the commands ask
``is_chain_file`` first and hand chain files here; a one-system file never comes here)."""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import sys
from typing import Any

import numpy as np

from ..atomic import write_text
from ..commands._common import UsageError, name_values, print_json
from ..errors import FuzzyFileError, FuzzyValueError, did_you_mean
from .evaluation import evaluate_all
from .load import load
from .model import Chain

__all__ = ["check_report", "run_eval"]


def check_report(path: str) -> dict[str, Any]:
    """``fuzzyc check``'s JSON entry of a clean chain file (raises its located error)."""
    chain = load(path)
    return {"path": path, "ok": True, "chain": chain.name,
            "systems": {m.name: m.system.name for m in chain.members},
            "inputs": list(chain.input_names), "outputs": list(chain.output_names),
            "order": list(chain.order), "summary": chain.summary()}


def _points(args: argparse.Namespace, chain: Chain) -> dict[str, float]:
    names = list(chain.input_names)
    try:
        pairs = name_values(args.points, "input point", command="eval")
    except UsageError as err:
        raise UsageError(err.message, command="eval",
                         hint=f"inputs are {', '.join(names)}") from None
    values: dict[str, float] = {}
    for name, text in pairs.items():
        if name not in names:
            raise UsageError(f"'{name}' is not an input of chain {chain.name}; inputs are "
                             f"{', '.join(names)}", command="eval", hint=did_you_mean(name, names))
        try:
            value = float(text)
        except ValueError:
            raise UsageError(f"{name}={text}: not a number", command="eval") from None
        if math.isnan(value):
            raise UsageError(f"{name}=nan: give a number", command="eval")
        values[name] = value
    return values


def run_eval(args: argparse.Namespace) -> int:
    """``fuzzyc eval CHAIN.fz name=value ... [--json]`` or ``--csv in.csv [-o out.csv]``."""
    chain = load(args.file)
    if args.firing:
        raise UsageError("--firing shows the rules of one system; evaluate a member's own file "
                         "for it", command="eval")
    fixed = _points(args, chain)
    if args.csv:
        return _table(args, chain, fixed)
    if args.output or args.keep_inputs:
        raise UsageError("-o/--keep-inputs go with --csv", command="eval")
    missing = [n for n in chain.input_names if n not in fixed]
    if missing:
        raise UsageError(f"missing input{'s' if len(missing) > 1 else ''} {', '.join(missing)}; "
                         f"{chain.name} expects " + " ".join(f"{n}=…" for n in chain.input_names),
                         command="eval")
    stages = evaluate_all(chain, fixed)
    outputs = {o.name: float(stages[o.source.system][o.source.variable]) for o in chain.outputs}
    if args.json:
        print_json({"outputs": outputs, "systems": {k: {o: float(x) for o, x in v.items()}
                                                    for k, v in stages.items()}})
        return 0
    width = max(len(n) for n in outputs)
    for o in chain.outputs:
        unit = chain.output_variables[o.name].unit
        print(f"{o.name:<{width}} = {outputs[o.name]:.10g}{' ' + unit if unit else ''}"
              f"   ({o.source})")
    return 0


def _table(args: argparse.Namespace, chain: Chain, fixed: dict[str, float]) -> int:
    try:
        with open(args.csv, newline="", encoding="utf-8-sig") as fh:
            rows = list(csv.reader(fh))
    except FileNotFoundError:
        raise FuzzyFileError("no such file", path=args.csv) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise FuzzyFileError(f"cannot read: {exc}", path=args.csv) from None
    rows = [r for r in rows if any(c.strip() for c in r)]
    if not rows:
        raise FuzzyValueError("empty table; the first line must name the inputs", path=args.csv)
    header = [h.strip() for h in rows[0]]
    names = chain.input_names
    for h in header:
        if h not in names or h in fixed or header.count(h) > 1:
            why = ("is not an input of chain " + chain.name if h not in names else
                   "is also given as name=value" if h in fixed else "appears twice")
            raise FuzzyValueError(f"{args.csv}: line 1: column '{h}' {why}", path=args.csv)
    missing = [n for n in names if n not in header and n not in fixed]
    if missing:
        raise FuzzyValueError(f"{args.csv}: line 1: no column for {', '.join(missing)}",
                              path=args.csv)
    data = np.empty((len(rows) - 1, len(header)))
    for k, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise FuzzyValueError(f"{args.csv}: line {k}: {len(row)} fields, the header has "
                                  f"{len(header)}", path=args.csv)
        for j, cell in enumerate(row):
            try:
                data[k - 2, j] = float(cell)
            except ValueError:
                raise FuzzyValueError(f"{args.csv}: line {k}: {header[j]} = '{cell.strip()}' "
                                      "is not a number", path=args.csv) from None
    columns: dict[str, Any] = {h: data[:, j] for j, h in enumerate(header)}
    for n, v in fixed.items():
        columns[n] = np.full(len(data), v)
    stages = evaluate_all(chain, columns) if len(data) else {}
    outs = [np.asarray(stages[o.source.system][o.source.variable]) if stages else np.zeros(0)
            for o in chain.outputs]
    ins = list(names) if args.keep_inputs else []
    head = ins + list(chain.output_names)
    cols = [columns[n] for n in ins] + outs
    buf = io.StringIO()
    if args.json:
        buf.write(json.dumps([dict(zip(head, map(float, r))) for r in zip(*cols)], indent=2)
                  + "\n")
    else:
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(head)
        for r in zip(*cols):
            w.writerow([repr(float(v)) for v in r])
    if args.output:
        write_text(args.output, buf.getvalue())
    else:
        sys.stdout.write(buf.getvalue())
    return 0


def _as_system(chain: Chain) -> Any:
    """The chain's inputs and outputs under the chain's names, for the --grid and --max-error
    parsers of ``fuzzydsl.compile.lut`` (they read names and ranges only)."""
    from types import SimpleNamespace

    ins = [chain.input_variables[n].model_copy(update={"name": n}) for n in chain.input_names]
    outs = [chain.output_variables[n].model_copy(update={"name": n})
            for n in chain.output_names]
    return SimpleNamespace(name=chain.name, inputs=ins, outputs=outs)


def run_compile(args: argparse.Namespace, grid_spec: str | None, error_spec: str | None,
                max_bytes: int) -> int:
    """``fuzzyc compile CHAIN.fz --target lut|c``: one table or one C function for the chain."""
    from pathlib import Path

    from ..compile.c import write_c
    from ..compile.errors import CompileError
    from ..compile.lut import parse_grid, parse_max_error
    from .c import generate_chain_c
    from .lut import compile_chain_lut

    if args.target == "arduino" or args.float_type == "fixed" or args.report:
        what = "--target arduino" if args.target == "arduino" else (
            "--float fixed" if args.float_type == "fixed" else "--report")
        raise UsageError(f"{what} is not available for a chain (fixed point is per system: "
                         "compile each member's file)", command="compile")
    chain = load(args.file)
    out = Path(args.output)
    table = None
    written: list[Path]
    if args.target == "lut":
        try:
            grid = parse_grid(grid_spec, _as_system(chain))
            bounds = parse_max_error(error_spec, _as_system(chain))
        except CompileError as err:
            raise UsageError(err.message, command="compile", hint=err.hint) from None
        table = compile_chain_lut(chain, grid, max_error=bounds, max_bytes=max_bytes,
                                  seed=args.seed)
        table.save(out)
        written = [out]
    else:
        if grid_spec or error_spec:
            raise UsageError("--grid and --max-error apply to a chain's --target lut; with "
                             "--target c --mode lut each member gets its own default table",
                             command="compile")
        files = generate_chain_c(chain, float_type=args.float_type or "double", mode=args.mode)
        written = write_c(files, out)
    if args.json:
        doc: dict[str, Any] = {"chain": chain.name, "target": args.target,
                               "written": [str(w) for w in written]}
        if table is not None:
            doc["grid"] = dict(zip(table.input_names, (int(k) for k in table.size)))
            doc["max_error"] = dict(zip(table.output_names, map(float, table.max_error)))
            doc["error_kind"] = table.meta["error"]["kind"]
        print_json(doc)
    elif not args.quiet:
        for w in written:
            print(f"wrote {w}")
        if table is not None:
            print(table.summary())
            for j in table.jumps:
                print(f"warning: the table's max error for {', '.join(j.outputs or ())} is not "
                      f"a bound: {j.cause}", file=sys.stderr)
    return 0


def run_convert(args: argparse.Namespace) -> int:
    """``fuzzyc convert CHAIN.fz DIR/``: the chain as a MATLAB FIS tree (``fuzzydsl.chain.fis``)."""
    from pathlib import Path

    from ..atomic import write_text
    from ..interop.common import LOST
    from .fis import export_fistree

    out = Path(args.output)
    if out.suffix.lower() in (".fis", ".fcl", ".fll", ".fz"):
        raise UsageError(f"{args.input} is a chain of systems; a {out.suffix} file holds one. "
                         "Give a folder: it gets one .fis per system, the MATLAB code that "
                         "builds the fistree, and a .fz chain over the .fis files",
                         command="convert")
    if out.exists() and not out.is_dir():
        raise FuzzyFileError("exists and is not a folder", path=str(out))
    chain = load(args.input)
    files, losses = export_fistree(chain)
    lost = [(m, l) for m, l in losses if l.severity == LOST]
    for m, loss in losses:
        print(f"{m}: {loss.render(chain.systems[m].path)}", file=sys.stderr)
    written = not lost or args.allow_lossy
    if written:
        out.mkdir(parents=True, exist_ok=True)
        for name, text in files.items():
            write_text(out / name, text)
    if args.json:
        print_json({"input": args.input, "output": str(out), "chain": chain.name,
                    "written": written, "files": sorted(files),
                    "differences": [{"system": m, "severity": l.severity,
                                     "message": l.render(chain.systems[m].path)}
                                    for m, l in losses]})
    elif not written:
        print(f"fuzzyc convert: {args.input} -> {out}/ is lossy ({len(lost)} difference"
              f"{'s' if len(lost) != 1 else ''} above); nothing written. Re-run with "
              "--allow-lossy to write it anyway.", file=sys.stderr)
    else:
        print(f"{out}/: chain {chain.name} as a MATLAB FIS tree: "
              + ", ".join(sorted(files)))
    return 0 if written else 1
