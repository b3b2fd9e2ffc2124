"""Evaluate a .fz system at points given on the command line or in a CSV table.

    fuzzyc eval rules/fuzzy_pi.fz e=0.3 ed=-0.1            one point, one output per line
    fuzzyc eval rules/fuzzy_pi.fz e=0.3 ed=-0.1 --json     the same as a JSON object
    fuzzyc eval rules/fuzzy_pi.fz e=0.3 ed=-0.1 --firing   and which rules fired, how strongly
    fuzzyc eval rules/fuzzy_pi.fz --csv in.csv -o out.csv  a whole table (header = input names)
    fuzzyc eval rules/angular_pi.fz d=0.2 --csv in.csv     d fixed, e and de from the table

``name=value`` points (separated by spaces or commas) fix inputs; with --csv they fix the inputs
the table does not have as columns, and --json prints the results as a list of row objects
instead of CSV. The output table has one column per output (``--keep-inputs`` puts the input
columns first) and is written atomically: on any error nothing is written. Errors are one line;
exit status 1 for a bad .fz or table, 2 for a bad argument or a file that cannot be read.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import re
import sys
from typing import Any, Sequence

import numpy as np

from ..atomic import write_text
from ..chain.load import is_chain_file
from ..engine import Evaluation, engine_of
from ..errors import FuzzyFileError, FuzzyValueError, did_you_mean
from ..model import And, Expression, Is, Not, Rule, System
from ..loading import load
from ._common import UsageError, name_values, plural, print_json

NAME = "eval"
HELP = "evaluate a system at points (name=value ...) or over a CSV table"

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


class ArgumentError(UsageError):
    """A bad command-line argument: reported as ``fuzzyc eval: message``, exit 2."""

    def __init__(self, message: str, *, hint: str | None = None) -> None:
        super().__init__(message, command=NAME, hint=hint)


class TableError(FuzzyValueError):
    """Bad content in the --csv table: ``in.csv: line 3: message``."""

    def headline(self) -> str:
        return f"{self.path}: {self.message}" + (f" ({self.hint})" if self.hint else "")

    def render(self) -> str:
        return self.headline()


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE", help=".fz file")
    p.add_argument("points", nargs="*", metavar="NAME=VALUE", help="input values")
    p.add_argument("--csv", metavar="IN.csv", help="evaluate every row of this table")
    p.add_argument("-o", "--output", metavar="OUT.csv",
                   help="with --csv: write the results here (default: stdout)")
    p.add_argument("--keep-inputs", action="store_true",
                   help="with --csv: repeat the input columns before the outputs")
    p.add_argument("--json", action="store_true",
                   help="print JSON (with --csv: a list of row objects, written to -o if given)")
    p.add_argument("--firing", action="store_true",
                   help="also show the rules that fired (index, file:line:col, strength)")


def run(args: argparse.Namespace) -> int:
    if is_chain_file(args.file):  # several systems connected: fuzzydsl/chain
        from ..chain.cli import run_eval

        return run_eval(args)
    system = load(args.file)
    fixed = _parse_points(args.points, system)
    if args.csv:
        if args.firing:
            raise ArgumentError("--firing shows one point; drop it or give name=value points")
        return _run_table(system, args, fixed)
    if args.output or args.keep_inputs:
        raise ArgumentError("-o/--keep-inputs go with --csv")
    _check_complete(system, fixed)
    # System.evaluate is annotated dict until h-engine's #12 fix (it returns an Evaluation);
    # unused-ignore keeps this line clean once it is fixed, when the ignore can go
    res: Evaluation = system.evaluate(fixed, firing=True)
    if args.json:
        doc: dict[str, Any] = {"outputs": dict(res.outputs)}
        doc["fallback"] = {k: bool(v) for k, v in res.fallback.items()}
        if args.firing:
            doc["firing"] = [{"rule": r + 1, "line": rule.span.line, "column": rule.span.column,
                              "strength": float(res.firing[r]), "text": describe(rule)}
                             for r, rule in _fired(system, res.firing)]
        print_json(doc)
        return 0
    width = max(len(o.name) for o in system.outputs)
    for out in system.outputs:
        note = ""
        if res.fallback[out.name]:
            why = "its default" if out.default is not None else "the middle of its range"
            concluding = [r for r, rule in _fired(system, res.firing)
                          if any(c.variable == out.name for c in rule.consequents)]
            # rules that fired for this output but whose aggregate is empty (zero area, e.g. a
            # term outside the range) are not "no rule fired": say which it is
            # a Takagi-Sugeno output's value is undefined there: a formula (0/0, or an earlier
            # output without a value)
            empty = ("their formula is undefined here" if out.is_sugeno
                     else "the rules that fired for it give an empty set")
            note = (f"   (no rule fired: {why})" if not concluding else f"   ({empty}: {why})")
        unit = f" {out.unit}" if out.unit else ""
        print(f"{out.name:<{width}} = {res[out.name]:.10g}{unit}{note}")
    if args.firing:
        for v in system.inputs:  # say where the engine saw another value than the one given
            x = fixed[v.name]
            if (x < v.low or x > v.high) and (v.out_of_range or
                                              system.settings.out_of_range) == "clamp":
                edge = v.low if x < v.low else v.high
                print(f"input {v.name} = {x:g} is outside [{v.low:g}, {v.high:g}]: clamped to "
                      f"{edge:g}, the rules saw {v.name} = {edge:g}")
        fired = _fired(system, res.firing)
        print(f"{len(fired)} of {plural(len(system.rules), 'rule')} fired:")
        where = system.path or "<string>"
        for r, rule in fired:
            print(f"  rule {r + 1:>3}  {where}:{rule.span.line}:{rule.span.column}  "
                  f"{res.firing[r]:.6g}  {describe(rule)}")
    return 0


# --- arguments ---------------------------------------------------------------------------------


def _parse_points(points: Sequence[str], system: System) -> dict[str, float]:
    names = [v.name for v in system.inputs]
    values: dict[str, float] = {}
    try:
        pairs = name_values(points, "input point", command=NAME)
    except UsageError as err:
        raise ArgumentError(err.message, hint=f"inputs are {', '.join(names)}") from None
    for name, text in pairs.items():
        if name not in names:
            raise ArgumentError(f"'{name}' is not an input of {system.name}; inputs are "
                                f"{', '.join(names)}", hint=did_you_mean(name, names))
        try:
            value = float(text)
        except ValueError:
            raise ArgumentError(f"{name}={text}: not a number") from None
        if math.isnan(value):
            raise ArgumentError(f"{name}=nan: give a number")
        values[name] = value
    return values


def _check_complete(system: System, given: dict[str, Any]) -> None:
    missing = [v.name for v in system.inputs if v.name not in given]
    if missing:
        raise ArgumentError(f"missing input{'s' if len(missing) > 1 else ''} "
                            f"{', '.join(missing)}; {system.name} expects "
                            + " ".join(f"{v.name}=…" for v in system.inputs))


# --- tables ------------------------------------------------------------------------------------


def _read_table(path: str, system: System, fixed: dict[str, float]) -> dict[str, np.ndarray]:
    try:
        # utf-8-sig: Excel's "CSV UTF-8" starts with a byte-order mark, not part of the header
        with open(path, newline="", encoding="utf-8-sig") as fh:
            text = fh.read()
    except FileNotFoundError:
        raise FuzzyFileError("no such file", path=path) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise FuzzyFileError(f"cannot read: {exc}", path=path) from None
    rows = [r for r in csv.reader(io.StringIO(text))]
    while rows and not any(c.strip() for c in rows[-1]):
        rows.pop()
    if not rows:
        raise TableError("empty table; the first line must name the inputs", path=path)
    header = [h.strip() for h in rows[0]]
    names = [v.name for v in system.inputs]
    for h in header:
        if h not in names:
            raise TableError(f"line 1: column '{h}' is not an input of {system.name} "
                                 f"(inputs are {', '.join(names)})", path=path,
                                 hint=did_you_mean(h, names))
        if h in fixed:
            raise TableError(f"line 1: '{h}' is both a column and given as {h}=…", path=path)
    if len(set(header)) != len(header):
        dup = next(h for h in header if header.count(h) > 1)
        raise TableError(f"line 1: column '{dup}' appears twice", path=path)
    missing = [n for n in names if n not in header and n not in fixed]
    if missing:
        raise TableError(f"line 1: no column for {', '.join(missing)} (give a column or "
                             f"{missing[0]}=value)", path=path)
    data = np.empty((len(rows) - 1, len(header)))
    for k, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise TableError(f"line {k}: {len(row)} fields, the header has {len(header)}",
                                 path=path)
        for j, cell in enumerate(row):
            try:
                value = float(cell)
            except ValueError:
                raise TableError(f"line {k}: {header[j]} = '{cell.strip()}' is not a number",
                                     path=path) from None
            if math.isnan(value):
                raise TableError(f"line {k}: {header[j]} is NaN", path=path)
            data[k - 2, j] = value
    columns = {h: data[:, j] for j, h in enumerate(header)}
    # out_of_range = error inputs: report the CSV line, not an index into the batch
    for i, var in enumerate(system.inputs):
        if var.name in columns and not engine_of(system).ir.inputs[i].clamp:
            col = columns[var.name]
            bad = np.nonzero((col < var.low) | (col > var.high))[0]
            if bad.size:
                k = int(bad[0])
                raise TableError(f"line {k + 2}: {var.name} = {col[k]:g} is outside its range "
                                     f"[{var.low:g}, {var.high:g}] (out_of_range = error)",
                                     path=path)
    n = len(data)
    for name, value in fixed.items():
        columns[name] = np.full(n, value)
    return columns


def _run_table(system: System, args: argparse.Namespace, fixed: dict[str, float]) -> int:
    columns = _read_table(args.csv, system, fixed)
    result = system.evaluate(columns) if len(next(iter(columns.values()), [])) else {
        o.name: np.zeros(0) for o in system.outputs}
    names = [o.name for o in system.outputs]
    ins = [v.name for v in system.inputs] if args.keep_inputs else []
    header = ins + names
    cols = [columns[n] for n in ins] + [np.asarray(result[n]) for n in names]
    buf = io.StringIO()
    if args.json:  # the same table as a list of row objects
        rows = [dict(zip(header, (float(v) for v in row))) for row in zip(*cols)]
        buf.write(json.dumps(rows, indent=2) + "\n")
    else:
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(header)
        for row in zip(*cols):
            writer.writerow([repr(float(v)) for v in row])
    if args.output:
        write_text(args.output, buf.getvalue())
    else:
        sys.stdout.write(buf.getvalue())
    return 0


# --- firing report -----------------------------------------------------------------------------


def _fired(system: System, firing: np.ndarray) -> list[tuple[int, Rule]]:
    return [(r, rule) for r, rule in enumerate(system.rules) if firing[r] > 0]


def describe(rule: Rule) -> str:
    """``if e is NS and ed is PS then dKp is PS, dKi is Z [weight w]``, rebuilt from the model."""
    then = ", ".join(" ".join([c.variable, "is", *c.hedges, c.term]) for c in rule.consequents)
    weight = f" weight {rule.weight:g}" if rule.weight != 1.0 else ""
    return f"if {_expr(rule.antecedent, top=True)} then {then}{weight}"


def _expr(e: Expression, top: bool = False) -> str:
    if isinstance(e, Is):
        words = [e.variable, "is"] + (["not"] if e.negated else []) + list(e.hedges) + [e.term]
        return " ".join(words)
    if isinstance(e, Not):
        return f"not {_expr(e.operand)}"
    joiner = " and " if isinstance(e, And) else " or "
    text = joiner.join(_expr(op) for op in e.operands)
    return text if top or len(e.operands) == 1 else f"({text})"
