"""Parse and validate .fz files.

Prints ``path:line:col: message`` with the source line and a caret for each file that has an
error (exit 1), a one-line summary for each clean file (exit 0 when all are clean). A missing or
unreadable file is one line and exit 2.
"""

from __future__ import annotations

import argparse
import sys

from ..errors import FuzzyError
from ..loading import load

NAME = "check"
HELP = "parse and validate .fz files"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("files", nargs="+", metavar="FILE", help=".fz files to check")
    p.add_argument("-q", "--quiet", action="store_true", help="print errors only")


def run(args: argparse.Namespace) -> int:
    status = 0
    for path in args.files:
        try:
            system = load(path)
        except FuzzyError as err:
            print(err.render(), file=sys.stderr)
            status = max(status, 2 if err.kind == "file" else 1)
            continue
        if not args.quiet:
            print(f"{path}: {system.summary()}")
    return status
