"""End to end in a real headless Chromium (Debian's ``chromium``, driven by Playwright's Python
API; never a downloaded browser): the real uvicorn server on a free port, the page, typing,
a slider, saving. Screenshots of each state go to ``out/serve/``; the page's first load and
the surface update after an edit are printed (measured, not asserted)."""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import Iterator

import pytest

import fuzzydsl

ROOT = Path(__file__).resolve().parents[2]
SHOTS = Path(os.environ.get("FUZZYC_SERVE_SHOTS", ROOT / "out" / "serve"))

sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
uvicorn = pytest.importorskip("uvicorn", reason="fuzzyc serve needs the [serve] extra")

from fuzzydsl.lint import fixes as quickfix  # noqa: E402
from fuzzydsl.serve import chromium  # noqa: E402

if chromium.executable() is None:
    pytest.skip("no chromium on PATH (apt-get install chromium; .ci/run installs it)",
                allow_module_level=True)


@pytest.fixture
def server(tmp_path: Path) -> Iterator[tuple[str, Path]]:
    path = tmp_path / "avoidance.fz"
    shutil.copy(ROOT / "rules" / "avoidance.fz", path)
    with chromium.serving(path) as url:
        yield url, path


@pytest.fixture
def browser() -> Iterator[object]:
    with chromium.browser() as b:
        yield b


def _shot(page: object, name: str) -> None:
    SHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SHOTS / f"{name}.png"), full_page=True)  # type: ignore[attr-defined]


def _select(page: object, line: int, column: int, length: int) -> None:
    """Put the editor's selection on line:column (1-based) for ``length`` characters."""
    page.evaluate("""([line, col, len]) => { const v = fz.editor.view;
        const at = v.state.doc.line(line).from + col - 1;
        v.dispatch({selection: {anchor: at, head: at + len}, scrollIntoView: true}); v.focus(); }""",
                  [line, column, length])  # type: ignore[attr-defined]


def test_edit_probe_and_save_in_chromium(server: tuple[str, Path], browser: object) -> None:
    url, path = server
    page = browser.new_page(viewport={"width": 1400, "height": 1000})  # type: ignore[attr-defined]
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(url)
    page.wait_for_selector("body[data-ready='1']", timeout=30000)
    first_load = page.evaluate("fz.times.firstLoad")
    page.wait_for_selector("#mfs canvas[data-variable='IR1']")
    assert page.locator("#sliders input[type=range]").count() == 5
    _shot(page, "1-loaded")

    # a misspelt term: the diagnostic is on the line typed, a squiggle with the message on hover
    text = path.read_text()
    lines = text.splitlines()
    row = next(i for i, ln in enumerate(lines) if ln.strip().startswith("if ") and " is Far " in ln)
    col = lines[row].index(" is Far ") + len(" is ") + 1
    drawn = page.get_attribute("#surface", "data-drawn")
    _select(page, row + 1, col, 3)
    page.keyboard.type("Farr")
    item = page.wait_for_selector(f"#diagnostics li[data-line='{row + 1}']", timeout=10000)
    assert "'Farr'" in item.inner_text() and item.get_attribute("class") == "error"
    assert page.is_visible("#stale")  # the panels keep the last valid version
    assert page.get_attribute("#surface", "data-drawn") == drawn
    page.hover(".cm-lintRange-error")
    page.wait_for_selector(".cm-tooltip-lint", timeout=5000)
    assert "Farr" in page.inner_text(".cm-tooltip-lint")
    _shot(page, "2-diagnostic")

    # fix it again: the panels follow, and the surface update after the edit is timed
    _select(page, row + 1, col, 4)
    page.keyboard.type("Far")
    page.wait_for_function("fz.times.editToSurface.length >= 1 && !fz.editAt", timeout=10000)
    page.wait_for_function("!document.querySelector('#diagnostics li.error')", timeout=10000)
    assert not page.is_visible("#stale")
    edit_to_surface = page.evaluate("fz.times.editToSurface[fz.times.editToSurface.length-1]")

    # drag the IR1 slider: the fired rules and the outputs are the engine's
    slider = page.locator("#sliders input[data-input='IR1']")
    box = slider.bounding_box()
    page.mouse.move(box["x"] + 4, box["y"] + box["height"] / 2)
    page.mouse.down()
    page.mouse.move(box["x"] + box["width"] * 0.62, box["y"] + box["height"] / 2, steps=8)
    page.mouse.up()
    point = page.evaluate("fz.point")
    assert point["IR1"] > 1.0  # it moved from the middle-of-range start towards 62 %
    system = fuzzydsl.loads(page.evaluate("fz.editor.getText()"))
    expected = system.engine.evaluate(point, firing=True)
    for name in ("Vxob", "Vyob", "Omegaob"):
        page.wait_for_function(
            "([id, v]) => { const e = document.getElementById(id); "
            "return e && Math.abs(+e.dataset.value - v) <= 1e-12 * (1 + Math.abs(v)); }",
            arg=[f"out-{name}", expected[name]], timeout=10000)
    fired = {int(li.get_attribute("data-index")): float(li.get_attribute("data-strength"))
             for li in page.query_selector_all("#rules li")}
    want = {r: float(w) for r, w in enumerate(expected.firing) if w > 0}
    assert fired.keys() == want.keys() and fired == pytest.approx(want, abs=1e-12)
    _shot(page, "3-probe")

    # save: the file on disk is the editor's text
    page.click(".cm-content")  # the focus is on the slider after the drag
    page.keyboard.press("Control+End")
    page.keyboard.type("\n# tuned in the browser\n")
    page.click("#save")
    page.wait_for_function("document.getElementById('status').textContent.startsWith('saved')",
                           timeout=10000)
    assert path.read_text() == page.evaluate("fz.editor.getText()")
    assert path.read_text().endswith("# tuned in the browser\n")
    _shot(page, "4-saved")

    # a second tab that loaded before another save is refused with "changed on disk"
    other = browser.new_page()  # type: ignore[attr-defined]
    other.goto(url)
    other.wait_for_selector("body[data-ready='1']", timeout=30000)
    page.click(".cm-content")
    page.keyboard.press("Control+End")
    page.keyboard.type("# second save\n")
    page.evaluate("document.getElementById('status').textContent = ''")
    page.click("#save")
    page.wait_for_function("document.getElementById('status').textContent.startsWith('saved')",
                           timeout=10000)
    assert path.read_text().endswith("# second save\n")
    saved = path.read_text()
    other.evaluate("fz.editor.setText(fz.editor.getText() + '# from the other tab\\n')")
    other.click("#save")
    other.wait_for_function("document.getElementById('status').textContent.includes('changed on disk')",
                            timeout=10000)
    # the linter's answer on the edited text comes after the refusal and must not erase it
    other.wait_for_function("() => window.fz && fz.editor && "
                            "fz.analysed === fz.editor.getText()",
                            timeout=10000)
    assert "changed on disk" in other.inner_text("#status")
    assert path.read_text() == saved
    _shot(other, "5-second-tab-refused")
    # drive the paper's left-obstacle scenario with the editor's rule base to its end
    page.select_option("#scenario", "obstacle_left_2000_1500_phi40")
    page.click("#drive")
    page.wait_for_selector("#world[data-done='1']", timeout=120000)
    # played to the last sample; the status names the simulator's own stop reason
    run = page.evaluate("[run.data.reason, run.frame, run.data.t.length]")
    assert run[1] == run[2] - 1
    assert page.inner_text("#drive-status").startswith(f"avoidance: {run[0]} after")
    page.locator("#world").scroll_into_view_if_needed()
    _shot(page, "6-drive")
    assert errors == []
    print(f"\nfuzzyc serve in Chromium: first load {first_load:.0f} ms; one surface update "
          f"after an edit {edit_to_surface:.0f} ms (debounce included; the distribution: "
          f"python benchmarks/serve.py); screenshots in {SHOTS}")


def _open(browser: object, url: str, errors: list[str]) -> object:
    page = browser.new_page(viewport={"width": 1400, "height": 1000})  # type: ignore[attr-defined]
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(url)
    page.wait_for_selector("body[data-ready='1']", timeout=30000)
    return page


def test_quick_fix_and_sugeno_probe_in_chromium(tmp_path: Path, browser: object) -> None:
    from .conftest import SMALL

    folder = tmp_path / "served"
    folder.mkdir()
    # an astral character before the finding: the page's offsets are UTF-16 units
    text = "# 🤖 tuned by hand\n" + SMALL.replace("output y [0, 10] default 5 {",
                                                "output y [0, 10] {")
    (folder / "a_small.fz").write_text(text)
    shutil.copy(ROOT / "tests" / "systems" / "s12_sugeno_linear.fz", folder / "b_sugeno.fz")
    errors: list[str] = []
    with chromium.serving(folder) as url:
        page = _open(browser, url, errors)
        line = text.splitlines().index("output y [0, 10] {") + 1
        page.wait_for_selector(f"#diagnostics li[data-code='FZ505'][data-line='{line}']",
                               timeout=10000)
        # the squiggle's tooltip offers the linter's fixes as buttons; the first adds the default
        page.hover(".cm-lintRange-warning, .cm-lintRange-info, .cm-lintRange-error")
        button = page.wait_for_selector(".cm-tooltip-lint .cm-diagnosticAction", timeout=5000)
        assert button.inner_text().startswith("Add 'default 5'")
        _shot(page, "7-quick-fix")
        button.click()
        assert page.evaluate("fz.editor.getText()") == quickfix.fix_text(text).text
        page.wait_for_function("!document.querySelector(\"#diagnostics li[data-code='FZ505']\")",
                               timeout=10000)
        assert page.inner_text("#lint-status").startswith("ok") or "finding" in page.inner_text(
            "#lint-status")

        # the Sugeno file: each term's value and weight, which average to the engine's output
        page.select_option("#file", "b_sugeno.fz")
        page.wait_for_selector("#outputs ul.spikes li", timeout=10000)
        point = {"x": 1.3, "y": -0.2}
        page.evaluate("(p) => { Object.assign(fz.point, p); }", point)
        page.locator("#sliders input[data-input='x']").fill(str(point["x"]))
        page.locator("#sliders input[data-input='y']").fill(str(point["y"]))
        engine = fuzzydsl.loads((folder / "b_sugeno.fz").read_text()).engine
        expected = engine.evaluate(point)
        for name in ("f", "g"):
            page.wait_for_function(
                "([id, v]) => { const e = document.getElementById(id); "
                "return e && Math.abs(+e.dataset.value - v) <= 1e-12 * (1 + Math.abs(v)); }",
                arg=[f"out-{name}", expected[name]], timeout=10000)
        spikes = page.evaluate("""() => [...document.querySelectorAll('#outputs .out')].map(
            (d) => [...d.querySelectorAll('ul.spikes li')].map(
                (li) => [+li.dataset.z, +li.dataset.weight]))""")
        z, w = (sum(zi * wi for zi, wi in spikes[0]), sum(wi for _, wi in spikes[0]))
        assert z / w == pytest.approx(expected["f"], rel=1e-9)  # weighted_average
        assert sum(zi * wi for zi, wi in spikes[1]) == pytest.approx(expected["g"], rel=1e-9)
        _shot(page, "8-sugeno-probe")
        # a value typed outside x's range [0, 4]: marked clamped, the output the engine's at 4
        page.locator("#sliders input[data-value-of='x']").fill("7.5")
        page.locator("#sliders input[data-value-of='x']").dispatch_event("change")
        page.wait_for_selector("#sliders input.val.clamped[data-value-of='x']", timeout=10000)
        at_edge = engine.evaluate({"x": 4.0, "y": point["y"]})["f"]
        page.wait_for_function(
            "(v) => Math.abs(+document.getElementById('out-f').dataset.value - v) <= 1e-12 * (1 + Math.abs(v))",
            arg=at_edge, timeout=10000)
        assert "clamps it to 4" in page.get_attribute("#sliders input[data-value-of='x']", "title")
        assert not page.is_visible("#sliders input.val.clamped[data-value-of='y']")
    assert errors == []


def test_scenario_files_in_the_drive_panel(tmp_path: Path, browser: object) -> None:
    folder = tmp_path / "served"
    folder.mkdir()
    shutil.copy(ROOT / "rules" / "avoidance.fz", folder / "avoidance.fz")
    scenario = (ROOT / "examples" / "scenarios" / "target_3500_2000_phi0.toml").read_text()
    bad = scenario.replace("[target]", "[target]\nspeed = 3", 1)
    (folder / "bad.toml").write_text(bad)
    (folder / "mine.toml").write_text(scenario)
    errors: list[str] = []
    with chromium.serving(folder) as url:
        page = _open(browser, url, errors)
        page.wait_for_selector("#scenario option[value='file:bad.toml']", state="attached",
                               timeout=10000)
        page.select_option("#scenario", "file:bad.toml")
        page.click("#drive")
        page.wait_for_selector("#drive-error:not([hidden])", timeout=30000)
        line = bad.splitlines().index("speed = 3") + 1
        shown = page.inner_text("#drive-error")
        assert f"bad.toml:{line}:1: target.speed" in shown
        assert "speed = 3" in shown and "^" in shown
        page.locator("#drive-error").scroll_into_view_if_needed()
        _shot(page, "9-scenario-error")
        page.select_option("#scenario", "file:mine.toml")
        page.click("#drive")
        page.wait_for_selector("#world[data-done='1']", timeout=120000)
        assert page.is_hidden("#drive-error")
        assert page.inner_text("#drive-status").startswith("avoidance: ")
        assert page.evaluate("run.data.scenario") == "mine.toml"
    assert errors == []
