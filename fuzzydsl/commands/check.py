"""Parse and validate .fz files.

    fuzzyc check rules/fuzzy_pi.fz        one file
    fuzzyc check rules/                   every *.fz below (default excludes, .gitignore)
    fuzzyc check --json rules/            one JSON object per file

Prints ``path:line:col: message`` with the source line and a caret for each file that has an
error, and a one-line summary for each clean file. Exit status 0 when every file is clean, 1 when
one does not parse or validate, 2 when one cannot be read (see ``fuzzyc --help``).
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ..chain.cli import check_report
from ..chain.load import is_chain_file
from ..errors import FuzzyError
from ..loading import load
from ..sources import find_sources
from ._common import EXIT_CLEAN, error_json, exit_status, print_json

NAME = "check"
HELP = "parse and validate .fz files"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("files", nargs="+", metavar="PATH",
                   help=".fz files or folders (searched recursively for *.fz)")
    p.add_argument("-q", "--quiet", action="store_true", help="print errors only")
    p.add_argument("--json", action="store_true",
                   help="print a JSON list: per file its path, ok, summary or error")


def run(args: argparse.Namespace) -> int:
    status = EXIT_CLEAN
    report: list[dict[str, Any]] = []
    files = find_sources(args.files)
    if not files:
        print(f"fuzzyc check: warning: no .fz files under {', '.join(args.files)}",
              file=sys.stderr)
        return EXIT_CLEAN
    for path in files:
        if is_chain_file(path):  # several systems connected: fuzzydsl/chain
            try:
                entry = check_report(path)
            except FuzzyError as err:
                status = max(status, exit_status(err))
                if args.json:
                    report.append({"path": path, "ok": False, "error": error_json(err)})
                else:
                    print(err.render(), file=sys.stderr)
                continue
            if args.json:
                report.append(entry)
            elif not args.quiet:
                print(f"{path}: {entry['summary']}")
            continue
        try:
            system = load(path)
        except FuzzyError as err:
            status = max(status, exit_status(err))
            if args.json:
                report.append({"path": path, "ok": False, "error": error_json(err)})
            else:
                print(err.render(), file=sys.stderr)
            continue
        if args.json:
            report.append({"path": path, "ok": True, "system": system.name,
                           "inputs": [v.name for v in system.inputs],
                           "outputs": [v.name for v in system.outputs],
                           "rules": len(system.rules), "summary": system.summary()})
        elif not args.quiet:
            print(f"{path}: {system.summary()}")
    if args.json:
        print_json(report)
    return status
