"""Lint .fz files: coverage, completeness, partitions, rule consistency, unused parts.

    fuzzyc lint                              # every *.fz below the current folder
    fuzzyc lint rules/ --output-format sarif -o lint.sarif
    fuzzyc lint --select FZ2 --epsilon 0.4 rules/fuzzy_pi.fz
    fuzzyc lint --fix rules/                 # apply the fixes marked [*]
    fuzzyc lint --diff rules/                # show them, change nothing
    fuzzyc lint --statistics                 # one line per rule: how often it fired
    fuzzyc lint --explain FZ211

Folders are searched recursively, skipping .git, .venv, build, dist, node_modules, ... (the
default excludes), what .gitignore ignores, and --exclude GLOB (and ``exclude`` in the
configuration). Exit status: 0 when nothing at error level is found (warnings and infos do not
fail; --exit-zero: findings never fail), 1 when something is (a file that does not parse
included), 2 for a usage error or a file that cannot be read. With --diff: 1 when there is
something to fix. Configuration: [tool.fuzzyc] in the nearest pyproject.toml (an unknown key is
an error); suppressions: '# noqa: CODE reason' on a line, '# fuzzyc: noqa: CODE reason' for a
file. The rules are documented in docs/lint-rules.md.
"""

from __future__ import annotations

import argparse
import difflib
import sys
from collections import Counter
from typing import Any

from ..atomic import write_text
from ._common import EXIT_CLEAN, EXIT_FINDINGS, EXIT_USAGE, plural

NAME = "lint"
HELP = "check that rule bases cover their inputs and that their rules agree"


def _codes(value: str) -> list[str]:
    return [c for c in (p.strip() for p in value.split(",")) if c]


def _globs(value: str) -> list[str]:
    return [g for g in (p.strip() for p in value.split(",")) if g]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("paths", nargs="*", metavar="PATH",
                   help=".fz files or folders (default: the current folder)")
    p.add_argument("--output-format", "--format", dest="format",
                   choices=("text", "json", "sarif", "github"), default="text",
                   help="report format (default: text)")
    p.add_argument("--json", dest="format", action="store_const", const="json",
                   help="the same as --output-format json")
    p.add_argument("--select", type=_codes, action="extend", metavar="CODES",
                   help="comma-separated codes or prefixes to run (replaces the configuration's)")
    p.add_argument("--extend-select", type=_codes, action="extend", metavar="CODES",
                   help="comma-separated codes or prefixes to run in addition")
    p.add_argument("--ignore", type=_codes, action="extend", metavar="CODES",
                   help="comma-separated codes or prefixes to skip (added to the configuration's)")
    p.add_argument("--exclude", type=_globs, action="extend", default=[], metavar="GLOBS",
                   help="skip files and folders matching these globs (besides the defaults)")
    p.add_argument("--epsilon", type=float, metavar="EPS",
                   help="ε of the coverage checks (default 0.5 or the configuration's)")
    p.add_argument("--fix", action="store_true",
                   help="apply the fixes marked [*] in place (atomically, comments kept)")
    p.add_argument("--diff", action="store_true",
                   help="print the fixes as a unified diff and change nothing")
    p.add_argument("--statistics", action="store_true",
                   help="print how often each rule fired instead of the findings")
    p.add_argument("--exit-zero", action="store_true",
                   help="exit 0 even when there are error-level findings")
    p.add_argument("-o", "--output", metavar="FILE", help="write the report to FILE (atomically)")
    p.add_argument("--explain", metavar="CODE", help="print the documentation of one rule")


def _error(message: str) -> int:
    print(f"fuzzyc lint: {message}", file=sys.stderr)
    return EXIT_USAGE


def run(args: argparse.Namespace) -> int:
    from ..lint import ConfigError, lint_files
    from ..lint.config import config_for
    from ..lint.registry import CHECKS

    if args.explain:
        code = args.explain.strip().upper()
        chk = CHECKS.get(code)
        if chk is None:
            return _error(f"unknown rule code '{args.explain}'")
        print(f"{chk.code} {chk.name} ({chk.severity})\n\n{chk.summary}\n\n{chk.body}")
        return EXIT_CLEAN
    paths = args.paths or ["."]
    try:
        files = lint_files(paths, exclude=args.exclude)
        configs = {f: config_for(f).with_options(args.select, args.ignore, args.epsilon,
                                                 args.extend_select) for f in files}
    except ConfigError as err:
        print(f"fuzzyc lint: {err.render()}", file=sys.stderr)
        return EXIT_USAGE
    if not files:
        print(f"fuzzyc lint: warning: no .fz files under {', '.join(paths)}", file=sys.stderr)
    if args.diff:
        return _diff(files, configs)
    fixed = _fix(files, configs) if args.fix else Counter()
    return _report(args, files, configs, fixed)


def _fixed_text(path: str, config: Any) -> tuple[str, str, int] | None:
    """(old text, fixed text, fixes applied) of one file; None if it cannot be read."""
    from ..errors import FuzzyError
    from ..lint.fixes import fix_text
    from ..parser import read_text

    from ..chain.load import is_chain_text

    try:
        text = read_text(path)
    except FuzzyError:
        return None  # reported as FZ104 by the lint that follows
    if is_chain_text(text):  # no automatic fixes for chain files (yet)
        return None
    result = fix_text(text, path, config=config)
    return text, result.text, len(result.applied)


def _diff(files: list[str], configs: dict[str, Any]) -> int:
    count = 0
    for path in files:
        got = _fixed_text(path, configs[path])
        if got is None or got[0] == got[1]:
            continue
        count += got[2]
        sys.stdout.writelines(difflib.unified_diff(
            got[0].splitlines(keepends=True), got[1].splitlines(keepends=True),
            fromfile=f"{path} (original)", tofile=f"{path} (fixed)"))
    print(f"Would fix {plural(count, 'finding')}." if count else "No fixes available.",
          file=sys.stderr)
    return EXIT_FINDINGS if count else EXIT_CLEAN


def _fix(files: list[str], configs: dict[str, Any]) -> Counter[str]:
    """Apply the fixes in place; how many were applied per file."""
    done: Counter[str] = Counter()
    for path in files:
        got = _fixed_text(path, configs[path])
        if got is None or got[0] == got[1]:
            continue
        write_text(path, got[1], keep_mode=True)
        done[path] = got[2]
    return done


def _report(args: argparse.Namespace, files: list[str], configs: dict[str, Any],
            fixed: Counter[str]) -> int:
    from .. import __version__
    from ..lint import all_checks, lint_file
    from ..lint.render import RENDERERS, statistics

    from ..chain.lint import lint_chain_file
    from ..chain.load import is_chain_file

    # a chain file: its systems and connections (imported files listed here lint on their own)
    found = [d for f in files for d in (lint_chain_file(f, config=configs[f], skip=files)
                                        if is_chain_file(f) else lint_file(f, config=configs[f]))]
    fixable = _fixable(found)
    if args.statistics:
        report = statistics(found, fixable=fixable, fmt=args.format)
    else:
        report = RENDERERS[args.format](found, rules=list(all_checks()), tool_version=__version__,
                                        fixable=fixable, fixed=sum(fixed.values()))
    if args.output:
        write_text(args.output, report)  # a FuzzyFileError (exit 2) when it cannot be written
    else:
        sys.stdout.write(report)
    if any(d.code == "FZ104" for d in found):
        return EXIT_USAGE
    if args.exit_zero:
        return EXIT_CLEAN
    return EXIT_FINDINGS if any(d.is_error for d in found) else EXIT_CLEAN


def _fixable(found: list[Any]) -> set[tuple[Any, ...]]:
    """The findings ``--fix`` can fix, by (path, line, column, code)."""
    from ..errors import FuzzyError
    from ..lint import parse
    from ..chain.load import is_chain_text
    from ..lint.fixes import for_diagnostic, for_error
    from ..parser import read_text

    out: set[tuple[Any, ...]] = set()
    by_path: dict[str, list[Any]] = {}
    for d in found:
        by_path.setdefault(d.path or "", []).append(d)
    for path, diags in by_path.items():
        try:
            text = read_text(path)
        except FuzzyError:
            continue
        if is_chain_text(text):
            continue
        try:
            system = parse(text, path)
        except FuzzyError as err:
            if for_error(text, err.located(path, text)):
                out.update(fix_key(d) for d in diags if d.is_parse_error)
            continue
        out.update(fix_key(d) for d in diags if for_diagnostic(text, system, d))
    return out


def fix_key(d: Any) -> tuple[Any, ...]:
    return (d.path, d.span.line, d.span.column, d.code)
