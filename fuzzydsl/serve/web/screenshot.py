"""The README's picture of ``fuzzyc serve``, taken in the real browser (headless Debian Chromium
through Playwright, as the browser tests do):

    python fuzzydsl/serve/web/screenshot.py [-o docs/images/fuzzyc-serve.png]

Serves a copy of ``rules/avoidance.fz``, shows its system block, the surface of the turn rate
over the two diagonal sensors, and puts the probe's sliders where an obstacle is ahead and to
the left (so several rules fire); waits for every panel and writes the PNG.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
from pathlib import Path

from fuzzydsl.serve import chromium

ROOT = Path(__file__).resolve().parents[3]
POINT = {"IR1": 0.95, "IR2": 1.2, "IR3": 0.4, "IR8": 0.3, "IR9": 0.6}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", type=Path, default=ROOT / "docs" / "images" /
                    "fuzzyc-serve.png")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "avoidance.fz"
        shutil.copy(ROOT / "rules" / "avoidance.fz", path)
        with chromium.serving(path) as url, chromium.browser() as browser:
            page = browser.new_page(viewport={"width": 1360, "height": 860})
            page.goto(url)
            page.wait_for_selector("body[data-ready='1']", timeout=30000)
            page.wait_for_selector("body[data-analysed]", timeout=30000)
            # the editor at the system block (the file opens with its long header comment)
            page.evaluate("""() => { const v = fz.editor.view, d = v.state.doc;
                const at = d.toString().indexOf('system avoidance');
                v.dispatch({selection: {anchor: at}, scrollIntoView: true});
                v.scrollDOM.scrollTop = v.lineBlockAt(at).top; }""")
            page.select_option("#sx", "IR9")
            page.select_option("#sy", "IR2")
            page.select_option("#sout", "Omegaob")
            before = page.get_attribute("#surface", "data-drawn")
            for name, value in POINT.items():
                page.locator(f"#sliders input[data-input='{name}']").fill(str(value))
            page.wait_for_function(
                f"document.getElementById('surface').dataset.drawn !== '{before}'",
                timeout=30000)
            page.wait_for_function("document.querySelectorAll('#rules li').length > 0")
            page.wait_for_timeout(300)  # the last slider's probe answer drawn
            args.output.parent.mkdir(parents=True, exist_ok=True)
            tmp_png = args.output.with_suffix(".tmp.png")
            page.screenshot(path=str(tmp_png))
            tmp_png.replace(args.output)  # never a half-written picture
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
