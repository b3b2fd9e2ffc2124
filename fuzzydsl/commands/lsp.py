"""Run the .fz language server over stdio (for editors: see editors/README.md).

Diagnostics from the parser and the linter while you type, hover on a variable or term,
completion of names and keywords in context, go to definition, find references, rename a term
or variable everywhere (rules, table heads, labels and cells), document formatting (fuzzyc fmt)
and quick fixes for lint findings that have an obvious one. Needs pygls 2 (pip install pygls).
"""

from __future__ import annotations

import argparse

NAME = "lsp"
HELP = "run the .fz language server over stdio"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--stdio", action="store_true",
                   help="talk over stdin/stdout (the default and only transport; accepted "
                        "because editors pass it)")
    p.add_argument("--debounce", type=float, default=0.3, metavar="SECONDS",
                   help="pause after the last keystroke before diagnostics run (default 0.3)")


def run(args: argparse.Namespace) -> int:
    from ..extras import require

    require("pygls", "fuzzyc lsp")
    from ..lsp.server import main

    main(debounce=args.debounce)
    return 0
