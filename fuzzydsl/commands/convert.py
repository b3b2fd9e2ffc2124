"""Convert a fuzzy system between .fz, MATLAB .fis, IEC 61131-7 .fcl and fuzzylite .fll.

The formats are chosen by the file extensions. Converting to .fz writes a readable file (rules
that fill a grid come back as tables). What the target format cannot express is refused with a
message naming it (exit 1); what it can express only approximately is a lossy conversion, refused
unless --allow-lossy is given, and then listed. Notes — what changes no number inside the
declared ranges: a unit or a description the target has no place for, a renamed identifier,
differences only for inputs outside the ranges — are always printed and never block. The output
file is written atomically and only when the conversion succeeds; an output that is the input
itself (the same path, a symlink to it, a hard link) is refused.

Why ``.fz`` → ``.fis`` of the paper's rule bases is a loss: they use the exact centroid, and a
``.fis`` file has no resolution field, so MATLAB's evalfis computes the discrete centroid on 101
points. The numbers change (the message measures by how much on random inputs: about 0.4 % of the
range for fuzzy_pi); writing ``resolution 101`` on the outputs makes both tools compute the same
sums, and then the conversion is exact. An output ``default`` other than the middle of its range
is a loss too: evalfis returns the middle where no rule fires.
"""

from __future__ import annotations

import argparse
import os
import sys

from ..atomic import write_text
from ..errors import FuzzyError, FuzzyFileError
from ..interop.common import LOST, Loss
from ..interop.formats import FORMATS, Format, format_of
from ..model import System
from ..parser import read_text

NAME = "convert"
HELP = "convert between .fz, .fis (MATLAB), .fcl (IEC 61131-7) and .fll (fuzzylite)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("input", metavar="IN", help="source file (.fz, .fis, .fcl or .fll)")
    p.add_argument("output", metavar="OUT", help="target file; its extension picks the format")
    p.add_argument("--allow-lossy", action="store_true",
                   help="write even when the target computes different numbers somewhere "
                        "(the differences are listed)")
    p.add_argument("--json", action="store_true",
                   help="print the result (written or not, and every difference) as JSON")


def _same_file(a: str, b: str) -> bool:
    """``b`` is ``a`` under another name: the same path, a symlink to it, a hard link."""
    try:
        return os.path.samefile(a, b)
    except OSError:  # one of them does not exist (yet): it cannot be the other
        return os.path.realpath(a) == os.path.realpath(b)


def run(args: argparse.Namespace) -> int:
    from ..chain.load import is_chain_file

    if is_chain_file(args.input):  # several systems connected: a MATLAB FIS tree, in a folder
        from ..chain.cli import run_convert

        return run_convert(args)
    src, dst = format_of(args.input), format_of(args.output)
    known = ", ".join(FORMATS)
    if src is None:
        raise FuzzyFileError(f"unknown format; the extension must be one of {known}",
                             path=args.input)
    if dst is None:
        raise FuzzyFileError(f"unknown format; the extension must be one of {known}",
                             path=args.output)
    if _same_file(args.input, args.output):
        raise FuzzyFileError(f"is the input file itself (convert {args.input} -> "
                             f"{args.output}); give another output name, nothing was written",
                             path=args.output)
    text = read_text(args.input)
    imported = src.load(text, args.input)
    system = imported.system
    try:
        exported = dst.dump(system)
    except FuzzyError as err:
        raise err.located(args.input, text) from None
    losses = imported.losses + exported.losses
    out_text = exported.text
    summary = system.summary()
    if dst.name == "fz":  # prove the file we are about to write reads back
        from ..loading import loads

        summary = loads(out_text, args.output).summary()
    lost = [l for l in losses if l.severity == LOST]
    if getattr(args, "json", False):
        return _json(args, src, dst, system, losses, lost, out_text)
    for loss in losses:
        if loss.severity != LOST or args.allow_lossy:
            print(loss.render(args.input), file=sys.stderr)
    if lost and not args.allow_lossy:
        for loss in lost:
            print(loss.render(args.input), file=sys.stderr)
        print(f"fuzzyc convert: {args.input} -> {args.output} is lossy ({len(lost)} "
              f"difference{'s' if len(lost) != 1 else ''} above); nothing written. Re-run with "
              "--allow-lossy to write it anyway.", file=sys.stderr)
        return 1
    write_text(args.output, out_text)
    extra = f", {len(lost)} lossy" if lost else ""
    print(f"{args.output}: {summary} (from {src.description}{extra})")
    return 0




def _json(args: argparse.Namespace, src: Format, dst: Format, system: System, losses: list[Loss],
          lost: list[Loss], out_text: str) -> int:
    """--json: one object; the file is written under the same rule as without --json."""
    from ._common import EXIT_FINDINGS, print_json

    written = not lost or args.allow_lossy
    if written:
        write_text(args.output, out_text)
    print_json({"input": args.input, "output": args.output, "from": src.name,
                "to": dst.name, "written": written, "system": system.name,
                "differences": [{"severity": l.severity, "message": l.render(args.input)}
                                for l in losses]})
    return 0 if written else EXIT_FINDINGS
