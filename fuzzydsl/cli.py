"""fuzzyc: the command line. Each subcommand is a module in ``fuzzydsl/commands/``.

A command module defines ``NAME``, ``HELP``, ``add_arguments(parser)`` and ``run(args) -> int``;
it is found by name, so adding a command touches no other file. User errors (``FuzzyError``)
print as ``path:line:col: message`` with the source line and a caret and never as a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys
import warnings
from types import ModuleType
from typing import Sequence

from . import __version__, commands
from .commands._common import EXIT_CODES_HELP, EXIT_USAGE, exit_status, gather_lists
from .errors import FuzzyError


def _command_modules() -> list[ModuleType]:
    mods = []
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda i: i.name):
        if info.name.startswith("_"):
            continue
        mod = importlib.import_module(f"{commands.__name__}.{info.name}")
        if hasattr(mod, "NAME") and hasattr(mod, "run"):
            mods.append(mod)
    return mods


def build_parser() -> tuple[argparse.ArgumentParser, dict[str, ModuleType],
                          dict[str, argparse.ArgumentParser]]:
    parser = argparse.ArgumentParser(
        prog="fuzzyc", description="Compile, lint, evaluate and simulate .fz fuzzy rule bases.",
        epilog=EXIT_CODES_HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"fuzzyc {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    found: dict[str, ModuleType] = {}
    subparsers: dict[str, argparse.ArgumentParser] = {}
    for mod in _command_modules():
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=getattr(mod, "__doc__", None),
                           epilog=EXIT_CODES_HELP,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        mod.add_arguments(p)
        p.list_flags = tuple(getattr(mod, "LIST_FLAGS", ()))  # type: ignore[attr-defined]
        found[mod.NAME] = mod
        subparsers[mod.NAME] = p
    return parser, found, subparsers


def parse(argv: Sequence[str] | None, parser: argparse.ArgumentParser,
          subparsers: dict[str, argparse.ArgumentParser]) -> argparse.Namespace:
    """Parse the command line; options and positionals may come in any order after the command
    (``fuzzyc eval FILE --json e=0.3`` as well as ``fuzzyc eval FILE e=0.3 --json``)."""
    words = list(sys.argv[1:] if argv is None else argv)
    command = next((w for w in words if not w.startswith("-")), None)
    if command in subparsers:  # NAME=VALUE list flags take one word each (see _common)
        at = words.index(command) + 1
        flags = getattr(subparsers[command], "list_flags", ())
        words = words[:at] + gather_lists(words[at:], flags)
    args, extra = parser.parse_known_args(words)
    if extra and args.command in subparsers:
        # argparse stops a subcommand's positionals at the first option; re-read the
        # subcommand's words intermixed (it cannot do that across the subparsers boundary)
        command = args.command
        rest = words[words.index(command) + 1:]
        try:
            args = subparsers[command].parse_intermixed_args(rest)
        except TypeError:  # arguments argparse cannot intermix: report the extras as usual
            parser.parse_args(words)
        args.command = command
    elif extra:
        parser.parse_args(words)  # exits with argparse's usage message
    return args


def _show_warning(message: Warning | str, category: type[Warning], filename: str, lineno: int,
                  file: object = None, line: str | None = None) -> None:
    """fuzzydsl's own warnings (clamped inputs, lossy imports) as one ``fuzzyc: warning:`` line;
    any other warning as Python shows it."""
    from .inputs import FuzzyRangeWarning
    from .loading import FuzzyImportWarning

    if issubclass(category, (FuzzyRangeWarning, FuzzyImportWarning)):
        print(f"fuzzyc: warning: {message}", file=sys.stderr)
    else:
        _python_show_warning(message, category, filename, lineno, file, line)  # type: ignore[arg-type]


_python_show_warning = warnings.showwarning


def main(argv: Sequence[str] | None = None) -> int:
    warnings.showwarning = _show_warning
    parser, found, subparsers = build_parser()
    args = parse(argv, parser, subparsers)
    if not getattr(args, "command", None):
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    try:
        return int(found[args.command].run(args) or 0)
    except FuzzyError as err:
        print(err.render(), file=sys.stderr)
        return exit_status(err)
    except KeyboardInterrupt:
        print("fuzzyc: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
    except Exception as exc:  # a bug, not a user error: say so briefly
        if os.environ.get("FUZZYC_DEBUG"):
            raise
        print(f"fuzzyc: internal error: {type(exc).__name__}: {exc} "
              "(set FUZZYC_DEBUG=1 for the traceback and please report it)", file=sys.stderr)
        return 3


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
