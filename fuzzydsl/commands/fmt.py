"""Format .fz files in place: one canonical layout, every comment kept.

Term definitions and table columns are aligned, statements sit one per line at a fixed
indentation, system settings take a stable order, and every comment stays with the statement it
was written next to. The formatter never changes what a file means (it checks the model before
writing) and leaves a file that does not parse untouched, printing the error.

    fuzzyc fmt rules/              format every .fz file under rules/ in place
    fuzzyc fmt --check rules/      exit 1 and list the files that would change (CI)
    fuzzyc fmt --diff a.fz         print a unified diff, change nothing (exit 0)
    fuzzyc fmt --check --diff a.fz print the diff and exit 1 if it is not empty
    fuzzyc fmt --json rules/       change nothing; one JSON object per file
    fuzzyc fmt -  < a.fz           read stdin, write the formatted text to stdout

Folders are searched for *.fz as by ``fuzzyc lint`` (default excludes, .gitignore).
Exit status (as black): 0 when nothing changed, everything was written, or --diff alone printed a
diff; 1 when --check found files to change or a file does not parse; 2 when a file cannot be read.
"""

from __future__ import annotations

import argparse
import difflib
import sys

from ..chain.fmt import format_chain_file, format_chain_text
from ..chain.load import is_chain_file, is_chain_text
from ..errors import FuzzyError
from ..fmt import format_file, format_text
from ..sources import find_sources
from ._common import EXIT_FINDINGS, error_json, exit_status, plural, print_json

NAME = "fmt"
HELP = "format .fz files in place (canonical layout, comments kept)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("files", nargs="+", metavar="FILE",
                   help=".fz files or directories (searched for *.fz); '-' reads stdin")
    p.add_argument("--check", action="store_true",
                   help="change nothing; list the files that would change and exit 1 if any")
    p.add_argument("--diff", action="store_true",
                   help="change nothing; print a unified diff of what would change")
    p.add_argument("--json", action="store_true",
                   help="change nothing; print a JSON list: per file its path, whether it "
                        "would change, or its error")
    p.add_argument("--exclude", action="append", default=[], metavar="PATTERN",
                   help="skip files and folders matching this glob (besides the defaults)")


def run(args: argparse.Namespace) -> int:
    status = 0
    write = not (args.check or args.diff or args.json)
    changed_count = 0
    report: list[dict[str, object]] = []
    for path in find_sources(args.files, exclude=args.exclude):
        try:
            if path == "-":
                text = sys.stdin.read()
                new = (format_chain_text(text, "<stdin>") if is_chain_text(text)
                       else format_text(text, "<stdin>"))
                if write:
                    sys.stdout.write(new)
                    continue
            elif is_chain_file(path):  # several systems connected: fuzzydsl/chain
                text, new = format_chain_file(path, write=write)
            else:
                text, new = format_file(path, write=write)
        except FuzzyError as err:
            status = max(status, exit_status(err))
            if args.json:
                report.append({"path": path, "changed": None, "error": error_json(err)})
            else:
                print(err.render(), file=sys.stderr)
            continue
        if args.json:
            report.append({"path": path, "changed": new != text, "error": None})
        if new == text:
            continue
        changed_count += 1
        if args.diff:
            sys.stdout.writelines(difflib.unified_diff(
                text.splitlines(keepends=True), new.splitlines(keepends=True),
                fromfile=f"{path} (original)", tofile=f"{path} (formatted)"))
        if args.check:
            if not args.json:
                print(f"would reformat {path}")
            status = max(status, EXIT_FINDINGS)
        elif write and path != "-":
            print(f"formatted {path}", file=sys.stderr)
    if args.json:
        print_json(report)
    elif args.check and status == 0:
        print("all files are formatted", file=sys.stderr)
    elif args.check and changed_count:
        print(f"{plural(changed_count, 'file')} would be reformatted", file=sys.stderr)
    return status
