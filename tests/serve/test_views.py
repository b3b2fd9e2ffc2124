"""The one-request view, the Sugeno rule viewer and the quick fixes of fuzzyc serve, against the
engine, an independent weighted average, and the linter's own fixes (``fuzzyc lint --fix``)."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("starlette", reason="fuzzyc serve needs the [serve] extra")
pytest.importorskip("httpx", reason="Starlette's TestClient needs httpx")

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    from starlette.testclient import TestClient  # noqa: E402

import fuzzydsl  # noqa: E402
from fuzzydsl.lint import fixes as quickfix  # noqa: E402
from fuzzydsl.serve.app import create_app  # noqa: E402

from .conftest import ROOT, SMALL  # noqa: E402

SUGENO = (ROOT / "tests" / "systems" / "s12_sugeno_linear.fz").read_text()
CONSTANT = (ROOT / "tests" / "systems" / "s11_sugeno_constant.fz").read_text()


@pytest.fixture(scope="module")
def client(tmp_path_factory: pytest.TempPathFactory) -> TestClient:
    folder = tmp_path_factory.mktemp("views")
    (folder / "small.fz").write_text(SMALL)
    return TestClient(create_app(folder))


def test_the_view_is_the_three_panels_in_one_answer(client: TestClient) -> None:
    text = (ROOT / "rules" / "avoidance.fz").read_text()
    point = {"IR1": 0.7, "IR2": 1.1, "IR3": 0.2, "IR8": 2.0, "IR9": 0.95}
    surf = {"x": "IR9", "y": "IR1", "output": "Vyob", "n": 5}
    got = client.post("/api/view", json={"text": text, "inputs": point, "surface": surf}).json()
    assert got["curves"] == client.post("/api/curves", json={"text": text}).json()
    assert got["probe"] == client.post("/api/probe", json={"text": text, "inputs": point}).json()
    alone = client.post("/api/surface", json={"text": text, "fixed": point, **surf}).json()
    assert got["surface"] == alone


def test_the_view_follows_renamed_inputs_and_edited_ranges(client: TestClient) -> None:
    # the page still names 'a' and a point outside the new range: the first inputs are used,
    # the point goes back to the middle as the sliders do
    renamed = SMALL.replace("input a [0, 10]", "input p [0, 4]").replace("if a is", "if p is")
    renamed = renamed.replace("    lo = triangle(0, 0, 10)\n    hi = triangle(0, 10, 10)\n",
                              "    lo = triangle(0, 0, 4)\n    hi = triangle(0, 4, 4)\n", 1)
    got = client.post("/api/view", json={"text": renamed, "inputs": {"p": 9, "b": 3},
                                         "surface": {"x": "a", "y": "b", "output": "y"}}).json()
    assert got["probe"]["inputs"] == {"p": 9.0, "b": 3.0}  # clamp: kept, and shown clamped
    assert got["probe"]["clamped"] == {"p": True, "b": False}
    assert (got["surface"]["x"], got["surface"]["y"]) == ("p", "b")
    # an input that refuses outside values goes back to the middle instead of failing the view
    strict = renamed.replace("input p [0, 4]", "input p [0, 4] out_of_range error")
    got = client.post("/api/view", json={"text": strict, "inputs": {"p": 9, "b": 3}}).json()
    assert got["probe"]["inputs"] == {"p": 2.0, "b": 3.0}
    one_input = ("system one { }\ninput a [0, 1] { lo = triangle(0, 0, 1) }\n"
                 "output y [0, 1] { s = triangle(0, 0, 1) }\nrules { if a is lo then y is s }\n")
    got = client.post("/api/view", json={"text": one_input}).json()
    assert "surface" not in got and got["probe"]["outputs"][0]["name"] == "y"
    assert client.post("/api/view", json={"text": "system {"}).status_code == 422
    assert client.post("/api/view", json={"text": SMALL, "surface": [1]}).status_code == 400


def _weighted(spikes: list[dict], how: str) -> float | None:
    w = np.array([s["weight"] for s in spikes])
    z = np.array([s["z"] for s in spikes])
    if w.sum() == 0:
        return None
    return float((w * z).sum() / w.sum()) if how == "weighted_average" else float((w * z).sum())


@settings(max_examples=60, deadline=None)
@given(x=st.floats(-1, 5), y=st.floats(-1.5, 1.5))
def test_sugeno_probe_spikes_average_to_the_engines_value(client: TestClient, x: float,
                                                          y: float) -> None:
    got = client.post("/api/probe", json={"text": SUGENO, "inputs": {"x": x, "y": y}}).json()
    system = fuzzydsl.loads(SUGENO)
    ev = system.engine.evaluate({"x": x, "y": y}, firing=True)
    cx, cy = min(max(x, 0), 4), min(max(y, -1), 1)
    # z of each term by hand from the file's coefficients (c1·x + c2·y + c0, clamped inputs)
    by_hand = {"a": 2 * cx - cy + 0.5, "b": -3 * cx + 4 * cy + 1, "c": 0.5 * cx + 0.5 * cy - 2}
    w = [float(v) for v in ev.firing]
    # which rules conclude which term, per output (the file's rules block)
    concl = {"f": ["a", "b", "c", "c"], "g": ["a", "b", "c", "a"]}
    for out in got["outputs"]:
        sug = out["sugeno"]
        assert "aggregate" not in out
        assert {s["term"]: s["z"] for s in sug["spikes"]} == pytest.approx(by_hand, abs=1e-12)
        weights = {t: sum(wr for wr, c in zip(w, concl[out["name"]]) if c == t) for t in "abc"}
        assert {s["term"]: s["weight"] for s in sug["spikes"]} == pytest.approx(weights, abs=1e-12)
        assert sug["defuzzifier"] == ("weighted_sum" if out["name"] == "g" else "weighted_average")
        expect = _weighted(sug["spikes"], sug["defuzzifier"])
        if expect is None:
            assert out["fallback"] and out["value"] == 0
        else:
            assert out["value"] == pytest.approx(expect, rel=1e-9, abs=1e-9)
        assert out["value"] == ev[out["name"]]


def test_sugeno_constant_terms(client: TestClient) -> None:
    system = fuzzydsl.loads(CONSTANT)
    point = {v.name: v.low + 0.37 * (v.high - v.low) for v in system.inputs}
    got = client.post("/api/probe", json={"text": CONSTANT, "inputs": point}).json()
    for out in got["outputs"]:
        var = system.output(out["name"])
        assert [s["z"] for s in out["sugeno"]["spikes"]] == [t.params[0] for t in var.terms]
        assert out["value"] == pytest.approx(_weighted(out["sugeno"]["spikes"],
                                                       out["sugeno"]["defuzzifier"]))


# --- quick fixes --------------------------------------------------------------------------------

def _utf16(text: str, offset: int) -> int:
    return len(text[:offset].encode("utf-16-le")) // 2


def _apply_utf16(text: str, edits: list[dict]) -> str:
    """Apply the page's edits (UTF-16 offsets into the original text, as CodeMirror does)."""
    units = text.encode("utf-16-le")
    out, pos = b"", 0
    for e in sorted(edits, key=lambda e: e["from"]):
        out += units[2 * pos:2 * e["from"]] + e["insert"].encode("utf-16-le")
        pos = e["to"]
    return (out + units[2 * pos:]).decode("utf-16-le")


NO_DEFAULT = SMALL.replace("output y [0, 10] default 5 {", "output y [0, 10] {")


@pytest.mark.parametrize("comment", ["", "# 🤖 robot ✓ 𝔉𝔷\n"])
def test_fixes_in_the_page_are_lint_fixes(client: TestClient, comment: str) -> None:
    text = comment + NO_DEFAULT
    diags = client.post("/api/analyse", json={"text": text}).json()["diagnostics"]
    [d] = [d for d in diags if d["code"] == "FZ505"]
    # the squiggle's offsets are the span's, in UTF-16 units
    start = text.index("y [0, 10]")
    assert d["from"] == _utf16(text, start)
    titles = [f["title"] for f in d["fixes"]]
    assert titles[0].startswith("Add 'default 5'") and titles[-1].startswith("Mark as deliberate")
    fixed = _apply_utf16(text, d["fixes"][0]["edits"])
    assert fixed == quickfix.fix_text(text).text  # what fuzzyc lint --fix writes
    assert fuzzydsl.loads(fixed).output("y").default == 5
    noqa = _apply_utf16(text, d["fixes"][-1]["edits"])
    after = client.post("/api/analyse", json={"text": noqa}).json()["diagnostics"]
    assert "FZ505" not in [x["code"] for x in after]


def test_a_short_table_row_has_its_fix(client: TestClient) -> None:
    tabled = SMALL.replace(
        "rules {\n    if a is lo and b is lo then y is small\n    if a is hi or b is hi then y is big\n}",
        "rules {\n    table a \\ b -> y {\n            lo     hi\n        lo  small\n"
        "        hi  big    big\n    }\n}")
    diags = client.post("/api/analyse", json={"text": tabled}).json()["diagnostics"]
    [d] = diags
    assert d["code"].startswith("FZ1") and d["fixes"]
    fixed = _apply_utf16(tabled, d["fixes"][0]["edits"])
    assert fixed == quickfix.fix_text(tabled).text
    fuzzydsl.loads(fixed)


@settings(max_examples=25, deadline=None)
@given(prefix=st.text(st.characters(blacklist_categories=("Cs", "Cc", "Zl", "Zp")), max_size=12))
def test_fix_offsets_hold_for_any_comment_text(client: TestClient, prefix: str) -> None:
    # any printable comment before the finding, astral characters included (2 UTF-16 units);
    # line breaks other than \n, \r\n and \r are the parser's own error (a test of its own)
    text = f"# {prefix}\n" + NO_DEFAULT
    diags = client.post("/api/analyse", json={"text": text}).json()["diagnostics"]
    [d] = [d for d in diags if d["code"] == "FZ505"]
    assert _apply_utf16(text, d["fixes"][0]["edits"]) == quickfix.fix_text(text).text


# --- scenario files in the drive panel -----------------------------------------------------------

SCENARIO = (ROOT / "examples" / "scenarios" / "obstacle_left_2000_1500_phi40.toml").read_text()


def _simulate(rules: Path, scenario: Path) -> dict:
    import json
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-m", "fuzzydsl.cli", "simulate", str(scenario),
                        "--controller", "avoidance", "--param", f"rules={json.dumps(str(rules))}",
                        "--json"], capture_output=True, text=True, timeout=300)
    assert r.returncode in (0, 1), r.stderr
    return json.loads(r.stdout)


def test_a_scenario_file_is_driven_as_fuzzyc_simulate_runs_it(served: Path) -> None:
    # the obstacle moved: a file of the user's, not a built-in one
    moved = SCENARIO.replace("x = 810.0        # mm", "x = 700.0        # mm")
    assert moved != SCENARIO
    (served / "moved.toml").write_text(moved)
    extra = served.parent / "more"
    extra.mkdir()
    (extra / "also.toml").write_text(SCENARIO)
    client = TestClient(create_app(served, scenarios=[extra]))
    listed = client.get("/api/scenarios").json()
    assert listed["files"] == ["also.toml", "moved.toml"]
    assert "obstacle_left_2000_1500_phi40" in listed["scenarios"]
    text = (served / "avoidance.fz").read_text()
    got = client.post("/api/drive", json={"text": text, "name": "avoidance.fz",
                                          "file": "moved.toml"}).json()
    assert got["scenario"] == "moved.toml"
    [obstacle] = got["obstacles"]
    assert obstacle["circle"] == pytest.approx([0.7, 0.92, 0.15], abs=1e-12)  # mm -> m
    cli = _simulate(served / "avoidance.fz", served / "moved.toml")
    assert got["reason"] == cli["reason"] and got["time"] == cli["time"]
    assert got["final"] == pytest.approx([cli["final_x"], cli["final_y"], cli["final_phi_deg"]],
                                         abs=1e-12)


def test_a_bad_scenario_file_is_a_located_error(served: Path) -> None:
    bad = SCENARIO.replace("radius = 150.0   # mm", "radius = \"wide\"   # mm")
    (served / "bad.toml").write_text(bad)
    client = TestClient(create_app(served))
    r = client.post("/api/drive", json={"text": (served / "avoidance.fz").read_text(),
                                        "file": "bad.toml"})
    assert r.status_code == 422
    msg = r.json()["error"]
    line = bad.splitlines().index('radius = "wide"   # mm') + 1
    assert f"bad.toml:{line}:" in msg and 'radius = "wide"' in msg and "^" in msg


@pytest.mark.parametrize("name", ["../outside.toml", "/etc/passwd", "small.fz", "nope.toml"])
def test_scenario_files_only_by_their_listed_name(served: Path, name: str) -> None:
    (served.parent / "outside.toml").write_text(SCENARIO)
    (served / "link.toml").symlink_to(served.parent / "outside.toml")
    client = TestClient(create_app(served))
    assert client.get("/api/scenarios").json()["files"] == []  # the symlink leads out
    r = client.post("/api/drive", json={"text": SMALL, "file": name})
    assert r.status_code == 403 and "not a scenario file" in r.json()["error"]


def test_a_single_file_server_offers_no_folder_scenarios(served: Path) -> None:
    (served / "moved.toml").write_text(SCENARIO)
    client = TestClient(create_app(served / "small.fz"))
    assert client.get("/api/scenarios").json()["files"] == []
    client = TestClient(create_app(served / "small.fz", scenarios=[served / "moved.toml"]))
    assert client.get("/api/scenarios").json()["files"] == ["moved.toml"]


# --- the view's quick validation refuses exactly what loading.loads refuses ------------------------

_NUMBER = __import__("re").compile(r"(?<![\w.])-?\d+(?:\.\d+)?")
_SOURCES = [SMALL, (ROOT / "rules" / "avoidance.fz").read_text(), SUGENO]


def _loads_verdict(text: str) -> str | None:
    from fuzzydsl import loading
    from fuzzydsl.errors import FuzzyError

    try:
        loading.loads(text, "t.fz")
        return None
    except FuzzyError as err:
        return err.render()


@settings(max_examples=60, deadline=None)
@given(source=st.sampled_from(_SOURCES), data=st.data())
def test_the_views_validation_is_loads(source: str, data: st.DataObject) -> None:
    from fuzzydsl.serve import views

    text = source
    spots = list(_NUMBER.finditer(text))
    for _ in range(data.draw(st.integers(1, 3))):  # numbers changed: terms leave their range,
        m = data.draw(st.sampled_from(spots))      # triangles lose their order, ...
        new = data.draw(st.sampled_from(["0", "-1", "1.5", "3", "12", "0.25"]))
        text = text[:m.start()] + new + text[m.end():]
        spots = list(_NUMBER.finditer(text))
    lines = text.splitlines(keepends=True)
    rules = [i for i, ln in enumerate(lines) if ln.strip().startswith("if ")]
    if rules and data.draw(st.booleans()):  # a rule repeated with another conclusion: FZ401
        i = data.draw(st.sampled_from(rules))
        lines.insert(i + 1, lines[i].replace(" is ", " is not ", 1) if data.draw(st.booleans())
                     else lines[i])
        text = "".join(lines)
    sys_, error = views._load(text, "t.fz")
    assert error == _loads_verdict(text)
    assert (sys_ is None) == (error is not None)
