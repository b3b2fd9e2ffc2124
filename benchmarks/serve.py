"""fuzzyc serve: how long a surface update takes after an edit, in the real browser.

    python benchmarks/serve.py [--edits N] [--file rules/avoidance.fz]

Starts ``fuzzyc serve`` (its own process, as a user runs it) on a copy of the file, opens the
page in headless Debian Chromium (Playwright), and makes N edits: each replaces a membership
function's parameter with a new number (one input event, as a paste; every text new to the
server, whose caches would answer a repeated one for free), after a pause, as a person edits:
the previous edit's diagnostics are in. For each edit the page records the time from the edit
to the new surface on the canvas, split into the debounce wait, the /api/view round trip and the drawing; this prints the
distribution. Then the server-side parts of one view, in this process: loading the text, curves,
probe, surface and the JSON size of each. The machine's load matters: ``uptime`` is printed.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

import numpy as np

from fuzzydsl.serve import chromium, views

ROOT = Path(__file__).resolve().parents[1]


def _quantiles(xs: list[float]) -> str:
    q = statistics.quantiles(xs, n=10) if len(xs) > 1 else xs * 9
    return (f"min {min(xs):6.1f}  median {statistics.median(xs):6.1f}  p90 {q[8]:6.1f}  "
            f"max {max(xs):6.1f} ms")


def _start(path: Path) -> tuple[subprocess.Popen[bytes], str]:
    port = chromium.free_port()
    proc = subprocess.Popen([sys.executable, "-m", "fuzzydsl.cli", "serve", str(path), "--port",
                             str(port), "--no-browser"], stderr=subprocess.PIPE)
    url = f"http://127.0.0.1:{port}/"
    deadline = time.monotonic() + 60
    while True:
        try:
            urllib.request.urlopen(url + "api/files", timeout=1).read()
            return proc, url
        except OSError:
            if time.monotonic() > deadline or proc.poll() is not None:
                proc.kill()
                raise SystemExit("fuzzyc serve did not start") from None
            time.sleep(0.1)


def browser_edits(path: Path, edits: int) -> None:
    text = path.read_text()
    lines = text.splitlines()
    # the first triangle's middle parameter, set to a new value by each edit: every text is one
    # the server has not seen (its caches hold recent texts, a repeated text would be free)
    row = next(i for i, ln in enumerate(lines) if "triangle(" in ln)
    args = lines[row].index("triangle(") + len("triangle(")
    col = lines[row].index(",", args) + 2  # 0-based start of the second number
    low, peak, high = (float(a) for a in lines[row][args:lines[row].index(")", args)].split(","))
    values = [f"{v:.6f}" for v in np.linspace(peak, low, edits + 2)[1:-1]]
    assert all(low < float(v) < high for v in values)  # the triangle stays ordered
    current = len(lines[row][col:lines[row].index(",", col)])
    proc, url = _start(path)
    try:
        with chromium.browser() as b:
            loads = []
            for _ in range(3):
                page = b.new_page(viewport={"width": 1400, "height": 1000})
                page.goto(url)
                page.wait_for_selector("body[data-ready='1']", timeout=30000)
                loads.append(float(page.evaluate("fz.times.firstLoad")))
                page.close()
            page = b.new_page(viewport={"width": 1400, "height": 1000})
            page.goto(url)
            page.wait_for_selector("body[data-ready='1']", timeout=30000)
            for k, value in enumerate(values):
                page.evaluate("""([line, col, n]) => { const v = fz.editor.view;
                    const at = v.state.doc.line(line).from + col;
                    v.dispatch({selection: {anchor: at, head: at + n}}); v.focus(); }""",
                              [row + 1, col, current])
                before = page.evaluate("document.body.dataset.analysed")
                page.keyboard.insert_text(value)  # one edit (as a paste), the number replaced
                current = len(value)
                page.wait_for_function(f"fz.times.editToSurface.length >= {k + 1}",
                                       timeout=20000)
                page.wait_for_function(f"document.body.dataset.analysed !== '{before}'",
                                       timeout=20000)
                page.wait_for_timeout(300)
            assert page.evaluate("fz.editor.getText()").splitlines()[row][col:].startswith(
                values[-1])
            times = [float(t) for t in page.evaluate("fz.times.editToSurface")]
            phases = page.evaluate("fz.times.phases")
    finally:
        proc.terminate()
        proc.wait(10)
    debounce = int(page_constant("DEBOUNCE_MS"))
    print(f"first load of the page (3 loads): {', '.join(f'{t:.0f}' for t in loads)} ms")
    print(f"edit -> surface drawn, {len(times)} edits in Chromium (debounce {debounce} ms "
          "included):")
    print(f"  total     {_quantiles(times)}")
    for part in ("debounce", "server", "draw"):
        print(f"  {part:9} {_quantiles([float(p[part]) for p in phases])}")
    under = sum(t < 200 for t in times)
    print(f"  under 200 ms: {under}/{len(times)}")


def page_constant(name: str) -> str:
    src = (Path(views.__file__).parent / "static" / "app.js").read_text()
    line = next(ln for ln in src.splitlines() if ln.startswith(f"const {name} ="))
    return line.split("=")[1].split(";")[0].strip()


def server_parts(path: Path, repeat: int = 7) -> None:
    text, name = path.read_text(), str(path)
    sys_ = views.system(text, name)
    x, y, out = sys_.inputs[0].name, sys_.inputs[1].name, sys_.outputs[0].name

    def fresh() -> None:
        for fn in (views._parsed, views._load, views._engine, views.diagnostics):
            fn.cache_clear()  # type: ignore[attr-defined]

    parts = {
        "load (parse + validate)": lambda: views.system(text, name),
        "curves": lambda: views.curves(text, name),
        "probe": lambda: views.probe(text, name, {}),
        "surface 41x41": lambda: views.surface(text, name, x, y, out, {}, 41),
        "view (all of it)": lambda: views.view(text, name, {}, {"x": x, "y": y, "output": out}),
        "diagnostics (lint)": lambda: views.diagnostics(text, name),
    }
    print(f"server side, in this process, best of {repeat} ({path.name}):")
    for label, fn in parts.items():
        cold, warm = [], []
        for _ in range(repeat):
            fresh()
            if label not in ("load (parse + validate)", "view (all of it)",
                             "diagnostics (lint)"):
                views.system(text, name)  # the view loads once; time the part alone
            t0 = time.perf_counter()
            result = fn()
            cold.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            fn()
            warm.append(time.perf_counter() - t0)
        size = len(json.dumps(result)) if not hasattr(result, "inputs") else 0
        print(f"  {label:24} {1000 * min(cold):6.1f} ms (cached {1000 * min(warm):5.2f} ms)"
              + (f"  JSON {size / 1024:5.1f} KiB" if size else ""))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--edits", type=int, default=30)
    ap.add_argument("--file", type=Path, default=ROOT / "rules" / "avoidance.fz")
    args = ap.parse_args()
    print("uptime:", os.getloadavg())
    if chromium.executable() is None:
        raise SystemExit("no chromium on PATH (apt-get install chromium)")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / args.file.name
        shutil.copy(args.file, path)
        server_parts(path)
        browser_edits(path, args.edits)


if __name__ == "__main__":
    main()
