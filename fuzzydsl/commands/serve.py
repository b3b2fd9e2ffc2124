"""Serve a designer for .fz rule bases in the browser: edit with live diagnostics, see the
membership functions and a control surface, probe the rules, save, download compiled output.

    fuzzyc serve rules/avoidance.fz
    fuzzyc serve rules/ --port 8765

It binds to 127.0.0.1 unless --host says otherwise, and reads and writes only the file given
(or the .fz files directly in the folder given). Needs the [serve] extra (Starlette, uvicorn).
"""

from __future__ import annotations

import argparse
import sys

NAME = "serve"
HELP = "edit, plot and probe a rule base in the browser (needs the [serve] extra)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("path", metavar="FILE.fz|DIR", nargs="?", default=".",
                   help="the .fz file or the folder of .fz files to serve (default: .)")
    p.add_argument("--port", type=int, default=8765, help="port (default 8765; 0: any free)")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1)")
    p.add_argument("--no-browser", action="store_true", help="do not open a browser")
    p.add_argument("--scenarios", metavar="FILE.toml|DIR", action="append", default=[],
                   help="scenario files for the drive panel (repeatable; a folder's *.toml); "
                   "a served folder's own *.toml are offered too")


def run(args: argparse.Namespace) -> int:
    try:
        import uvicorn

        from ..serve.app import create_app
    except ImportError as exc:
        print(f"fuzzyc serve: needs the [serve] extra ({exc.name} is missing): "
              "pip install 'fuzzydsl[serve]'", file=sys.stderr)
        return 2
    from ..serve.files import ServeFileError

    try:
        app = create_app(args.path, scenarios=args.scenarios)
    except ServeFileError as err:
        print(f"fuzzyc serve: {err.message}", file=sys.stderr)
        return 2
    url = f"http://{args.host}:{args.port}/"
    print(f"fuzzyc serve: {url} (Ctrl-C to stop)", file=sys.stderr)
    if not args.no_browser and args.port:
        import threading
        import webbrowser

        threading.Timer(0.8, lambda: webbrowser.open(url)).start()
    uvicorn.run(app, host=args.host, port=args.port, log_level="warning")
    return 0
