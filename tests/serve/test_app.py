"""The JSON endpoints of fuzzyc serve through Starlette's TestClient, against hand-computed
values and the CLI's own loader, linter, formatter, engine and compiler."""

from __future__ import annotations

import io
import os
import subprocess
import sys
import warnings
import zipfile
from pathlib import Path
from urllib.parse import unquote

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("starlette", reason="fuzzyc serve needs the [serve] extra")
pytest.importorskip("httpx", reason="Starlette's TestClient needs httpx")

with warnings.catch_warnings():  # Starlette now prefers httpx2; httpx still works
    warnings.simplefilter("ignore")
    from starlette.testclient import TestClient  # noqa: E402

import fuzzydsl  # noqa: E402
from fuzzydsl import fmt, lint  # noqa: E402
from fuzzydsl.serve.app import create_app  # noqa: E402
from fuzzydsl.serve.files import MAX_BYTES  # noqa: E402

from .conftest import SMALL  # noqa: E402



@pytest.fixture
def client(served: Path) -> TestClient:
    return TestClient(create_app(served))


def _text(client: TestClient, name: str) -> dict:
    r = client.get("/api/file", params={"name": name})
    assert r.status_code == 200, r.text
    return r.json()


# --- files ------------------------------------------------------------------------------------


def test_lists_only_the_served_fz_files(served: Path, client: TestClient) -> None:
    (served / "notes.txt").write_text("x")
    assert client.get("/api/files").json() == {"files": ["avoidance.fz", "small.fz"]}
    assert _text(client, "small.fz")["text"] == SMALL


@pytest.mark.parametrize("name", ["../outside.fz", "/etc/passwd", "sub/../small.fz", "",
                                  "link.fz", "notes.txt"])
def test_a_path_from_the_page_is_refused(served: Path, client: TestClient, name: str) -> None:
    outside = served.parent / "outside.fz"
    outside.write_text(SMALL)
    (served / "link.fz").symlink_to(outside)  # a link that leads out of the folder
    (served / "notes.txt").write_text("secret")
    r = client.get("/api/file", params={"name": name})
    assert r.status_code == 403 and "not a file this server serves" in r.json()["error"]
    r = client.post("/api/save", json={"name": name, "text": "x", "version": "", "force": True})
    assert r.status_code == 403
    assert outside.read_text() == SMALL and (served / "notes.txt").read_text() == "secret"


def test_a_single_file_server_serves_only_that_file(served: Path) -> None:
    c = TestClient(create_app(served / "small.fz"))
    assert c.get("/api/files").json() == {"files": ["small.fz"]}
    assert c.get("/api/file", params={"name": "avoidance.fz"}).status_code == 403


def test_binary_oversized_and_deleted_files_are_clear_errors(served: Path,
                                                             client: TestClient) -> None:
    (served / "bin.fz").write_bytes(b"\x7fELF\x00\x01\x02")
    r = client.get("/api/file", params={"name": "bin.fz"})
    assert r.status_code == 415 and "binary" in r.json()["error"]
    (served / "latin.fz").write_bytes("système".encode("latin-1"))
    assert client.get("/api/file", params={"name": "latin.fz"}).status_code == 415
    (served / "big.fz").write_bytes(b"#" * (MAX_BYTES + 1))
    r = client.get("/api/file", params={"name": "big.fz"})
    assert r.status_code == 413 and "5 MB" in r.json()["error"]
    c = TestClient(create_app(served / "small.fz"))
    (served / "small.fz").unlink()
    r = c.get("/api/file", params={"name": "small.fz"})
    assert r.status_code == 410 and "deleted" in r.json()["error"]


def test_a_5mb_paste_is_refused_everywhere(client: TestClient) -> None:
    paste = "#" * (MAX_BYTES + 10)
    for route in ("/api/analyse", "/api/probe", "/api/save", "/api/format"):
        r = client.post(route, json={"text": paste, "name": "small.fz"})
        assert r.status_code == 413, route


def test_save_writes_the_text_atomically_and_keeps_the_mode(served: Path,
                                                             client: TestClient) -> None:
    os.chmod(served / "small.fz", 0o640)
    loaded = _text(client, "small.fz")
    new = SMALL.replace("default 5", "default 4")
    r = client.post("/api/save", json={"name": "small.fz", "text": new,
                                       "version": loaded["version"]})
    assert r.status_code == 200, r.text
    assert (served / "small.fz").read_text() == new
    assert (served / "small.fz").stat().st_mode & 0o777 == 0o640
    assert [p.name for p in served.iterdir() if p.name.startswith(".")] == []  # no temp left
    assert r.json()["version"] == _text(client, "small.fz")["version"]


def test_the_second_tab_is_refused_with_changed_on_disk(served: Path,
                                                         client: TestClient) -> None:
    tab1, tab2 = _text(client, "small.fz"), _text(client, "small.fz")
    first = SMALL.replace("default 5", "default 3")
    saved = client.post("/api/save", json={"name": "small.fz", "text": first,
                                           "version": tab1["version"]})
    assert saved.status_code == 200
    r = client.post("/api/save", json={"name": "small.fz", "text": SMALL + "\n",
                                       "version": tab2["version"]})
    assert r.status_code == 409 and "changed on disk" in r.json()["error"]
    assert (served / "small.fz").read_text() == first
    (served / "small.fz").write_text(first + "# outside\n")  # an edit outside the browser
    r = client.post("/api/save", json={"name": "small.fz", "text": SMALL,
                                       "version": saved.json()["version"]})
    assert r.status_code == 409 and (served / "small.fz").read_text() == first + "# outside\n"


def test_a_text_that_does_not_parse_is_saved_only_when_forced(served: Path,
                                                               client: TestClient) -> None:
    v = _text(client, "small.fz")["version"]
    broken = SMALL.replace("then y is small", "then y is smal")
    r = client.post("/api/save", json={"name": "small.fz", "text": broken, "version": v})
    assert r.status_code == 422 and r.json()["needs_force"] is True
    assert "smal" in r.json()["detail"]
    assert (served / "small.fz").read_text() == SMALL
    r = client.post("/api/save", json={"name": "small.fz", "text": broken, "version": v,
                                       "force": True})
    assert r.status_code == 200 and (served / "small.fz").read_text() == broken


# --- analysis ---------------------------------------------------------------------------------


def test_analyse_gives_the_linters_diagnostics(served: Path, client: TestClient) -> None:
    text = (served / "avoidance.fz").read_text()
    lines = text.splitlines()
    row = next(i for i, line in enumerate(lines) if " is Far " in line and "if " in line)
    col = lines[row].index(" is Far ") + len(" is ") + 1
    bad = "\n".join(lines[:row] + [lines[row].replace(" is Far ", " is Farr ", 1)]
                    + lines[row + 1:]) + "\n"
    got = client.post("/api/analyse", json={"text": bad, "name": "avoidance.fz"}).json()
    assert got["ok"] is False
    [d] = got["diagnostics"]
    assert (d["line"], d["column"], d["end_column"]) == (row + 1, col, col + 4)
    assert "Farr" in d["message"] and d["code"].startswith("FZ1")
    # the same findings as the linter the CLI runs
    expected = lint.lint_text(bad, str(served / "avoidance.fz"))
    assert [(e.code, e.span.line, e.span.column) for e in expected] == \
        [(x["code"], x["line"], x["column"]) for x in got["diagnostics"]]


def test_analyse_gives_witnesses_and_the_variables(client: TestClient) -> None:
    # drop the rule for 'a is hi': high a with low b is covered by no rule (FZ2xx, a witness)
    gap = SMALL.replace("if a is hi or b is hi then y is big", "if b is hi then y is big")
    got = client.post("/api/analyse", json={"text": gap}).json()
    assert got["ok"] is True
    assert [v["name"] for v in got["inputs"]] == ["a", "b"]
    witnessed = [d for d in got["diagnostics"] if d["witness"]]
    assert witnessed, got["diagnostics"]
    sys_ = fuzzydsl.loads(gap)
    for d in witnessed:  # the witness point is one where neither rule fires (much)
        w = sys_.engine.evaluate(d["witness"], firing=True).firing
        assert max(w) <= 0.5


def test_curves_are_the_membership_functions(client: TestClient) -> None:
    got = client.post("/api/curves", json={"text": SMALL}).json()["variables"]
    assert [v["name"] for v in got] == ["a", "b", "y"]
    for v in got:
        xs = np.array(v["xs"])
        lo, hi = (np.array(t["ys"]) for t in v["terms"])
        np.testing.assert_allclose(lo, 1 - xs / 10, atol=1e-6)
        np.testing.assert_allclose(hi, xs / 10, atol=1e-6)


def test_curves_of_a_text_that_does_not_load(client: TestClient) -> None:
    r = client.post("/api/curves", json={"text": "system {"})
    assert r.status_code == 422 and "1:" in r.json()["error"]


def _trapezoid(f: np.ndarray, x: np.ndarray) -> float:
    return float(np.sum((f[1:] + f[:-1]) * np.diff(x)) / 2)


@pytest.fixture(scope="module")
def text_client(tmp_path_factory: pytest.TempPathFactory) -> TestClient:
    """A client for endpoints that only read the posted text (no file state to reset)."""
    folder = tmp_path_factory.mktemp("texts")
    (folder / "small.fz").write_text(SMALL)
    return TestClient(create_app(folder))


@settings(max_examples=40, deadline=None)
@given(a=st.floats(-3, 13), b=st.floats(-3, 13))
def test_probe_matches_the_hand_computed_rule_viewer(text_client: TestClient, a: float,
                                                     b: float) -> None:
    client = text_client
    got = client.post("/api/probe", json={"text": SMALL, "inputs": {"a": a, "b": b}}).json()
    ca, cb = min(max(a, 0), 10) / 10, min(max(b, 0), 10) / 10  # clamp = out_of_range default
    w = [min(1 - ca, 1 - cb), max(ca, cb)]
    assert [r["strength"] for r in got["rules"]] == pytest.approx(w, abs=1e-12)
    lines = SMALL.splitlines()
    assert [r["line"] for r in got["rules"]] == [
        lines.index("    if a is lo and b is lo then y is small") + 1,
        lines.index("    if a is hi or b is hi then y is big") + 1]
    assert got["rules"][1]["text"] == "if a is hi or b is hi then y is big"
    assert got["clamped"] == {"a": not 0 <= a <= 10, "b": not 0 <= b <= 10}
    [y] = got["outputs"]
    xs = np.array(y["xs"])
    agg = np.maximum(np.minimum(w[0], 1 - xs / 10), np.minimum(w[1], xs / 10))
    np.testing.assert_allclose(y["aggregate"], agg, atol=1e-6)
    assert y["value"] == fuzzydsl.loads(SMALL).evaluate({"a": a, "b": b})["y"]
    # the defuzzified value is the centroid of that set (trapezoid rule on 201 samples: the
    # set is piecewise linear with kinks off the grid, so a sampling error ≪ 0.05 remains)
    if agg.sum() > 0:
        assert y["value"] == pytest.approx(_trapezoid(agg * xs, xs) / _trapezoid(agg, xs), abs=0.05)


def test_probe_fills_missing_inputs_and_rejects_bad_ones(client: TestClient) -> None:
    got = client.post("/api/probe", json={"text": SMALL, "inputs": {}}).json()
    assert got["inputs"] == {"a": 5.0, "b": 5.0}
    r = client.post("/api/probe", json={"text": SMALL, "inputs": {"a": "many"}})
    assert r.status_code == 400 and "not a number" in r.json()["error"]
    strict = SMALL.replace("    defuzzifier = centroid\n",
                           "    defuzzifier = centroid\n    out_of_range = error\n")
    r = client.post("/api/probe", json={"text": strict, "inputs": {"a": 11}})
    assert r.status_code == 400


def test_surface_is_the_engine_on_the_grid(served: Path, client: TestClient) -> None:
    text = (served / "avoidance.fz").read_text()
    fixed = {"IR1": 0.3, "IR2": 1.7, "IR3": 0.9, "IR8": 0.2, "IR9": 2.5}
    got = client.post("/api/surface", json={"text": text, "x": "IR9", "y": "IR2",
                                            "output": "Omegaob", "fixed": fixed, "n": 7}).json()
    system = fuzzydsl.loads(text)
    assert len(got["xs"]) == len(got["ys"]) == 7 and got["xs"][0] == 0 and got["xs"][-1] == 3.1
    for j, yv in enumerate(got["ys"]):  # rows are y, columns x
        for i, xv in enumerate(got["xs"]):
            expect = system.evaluate({**fixed, "IR9": xv, "IR2": yv})["Omegaob"]
            assert got["z"][j][i] == pytest.approx(expect, abs=1e-9)


@pytest.mark.parametrize("body, word", [
    ({"x": "a", "y": "a", "output": "y"}, "different"),
    ({"x": "a", "y": "nope", "output": "y"}, "no input"),
    ({"x": "a", "y": "b", "output": "nope"}, "no output"),
    ({"x": "a", "y": "b", "output": "y", "n": "many"}, "bad request"),
])
def test_surface_bad_requests(client: TestClient, body: dict, word: str) -> None:
    r = client.post("/api/surface", json={"text": SMALL, **body})
    assert r.status_code == 400 and word in r.json()["error"]


def test_format_is_fuzzyc_fmt(client: TestClient) -> None:
    messy = SMALL.replace("    lo = triangle(0, 0, 10)", "  lo=triangle( 0,0 , 10 )")
    got = client.post("/api/format", json={"text": messy}).json()["text"]
    assert got == fmt.format_text(messy) and got != messy
    assert client.post("/api/format", json={"text": "rules {"}).status_code == 422


def test_bodies_that_are_not_json_objects(client: TestClient) -> None:
    assert client.post("/api/analyse", content=b"{nope").status_code == 400
    assert client.post("/api/analyse", json=[1, 2]).status_code == 400
    assert client.post("/api/analyse", json={"text": 3}).status_code == 400


# --- compile ----------------------------------------------------------------------------------


def _cli(*args: str) -> None:
    subprocess.run([sys.executable, "-m", "fuzzydsl.cli", *args], check=True,
                   capture_output=True)


def test_compile_downloads_equal_fuzzyc_compile(served: Path, client: TestClient,
                                                tmp_path: Path) -> None:
    path = served / "small.fz"
    r = client.post("/api/compile", json={"text": SMALL, "name": "small.fz", "target": "lut"})
    assert r.status_code == 200 and 'filename="t.npz"' in r.headers["content-disposition"]
    _cli("compile", str(path), "--target", "lut", "-o", str(tmp_path / "t.npz"), "--quiet")
    assert r.content == (tmp_path / "t.npz").read_bytes()
    table = fuzzydsl.load_lut(tmp_path / "t.npz")
    assert unquote(r.headers["x-fuzzyc-recorded-error"]) == " ".join(table.summary().split())
    r = client.post("/api/compile", json={"text": SMALL, "name": "small.fz", "target": "c"})
    assert r.status_code == 200
    _cli("compile", str(path), "--target", "c", "-o", str(tmp_path / "c"), "--quiet")
    with zipfile.ZipFile(io.BytesIO(r.content)) as zf:
        assert sorted(zf.namelist()) == sorted(p.name for p in (tmp_path / "c").iterdir())
        for name in zf.namelist():
            assert zf.read(name) == (tmp_path / "c" / name).read_bytes()


def test_compile_errors(client: TestClient) -> None:
    r = client.post("/api/compile", json={"text": SMALL, "target": "wasm"})
    assert r.status_code == 400 and "lut or c" in r.json()["error"]
    assert client.post("/api/compile", json={"text": "x", "target": "lut"}).status_code == 422


# --- the page and the command -----------------------------------------------------------------


def test_the_page_and_its_bundle_are_served_with_no_outside_references(
        client: TestClient) -> None:
    page = client.get("/")
    assert page.status_code == 200 and "/static/editor.js" in page.text
    for asset in ("editor.js", "app.js", "style.css"):
        r = client.get(f"/static/{asset}")
        assert r.status_code == 200 and len(r.content) > 100
        assert "http://" not in r.text.replace("http://www.w3.org", "") or asset == "editor.js"
    assert "https://" not in page.text and "http" not in client.get("/static/app.js").text


def test_the_command_refuses_a_missing_path(tmp_path: Path) -> None:
    r = subprocess.run([sys.executable, "-m", "fuzzydsl.cli", "serve", str(tmp_path / "no.fz"),
                        "--no-browser"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "no such file" in r.stderr and "Traceback" not in r.stderr


def test_the_command_serves_on_127_0_0_1(served: Path) -> None:
    """``fuzzyc serve FILE`` as a user runs it: a real uvicorn on the loopback address only."""
    import socket
    import urllib.request

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = subprocess.Popen([sys.executable, "-m", "fuzzydsl.cli", "serve",
                             str(served / "small.fz"), "--port", str(port), "--no-browser"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        import time

        deadline = time.monotonic() + 30
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/files", timeout=2) as r:
                    assert r.read() == b'{"files":["small.fz"]}'
                break
            except OSError:
                assert proc.poll() is None and time.monotonic() < deadline, proc.stderr
                time.sleep(0.1)
        conns = [c for c in _listening(port)]
        assert conns and all(addr == "127.0.0.1" for addr in conns), conns
    finally:
        proc.terminate()
        proc.wait(10)


def _listening(port: int) -> list[str]:
    """Addresses listening on ``port`` (from /proc/net/tcp*; empty where that is missing)."""
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            rows = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for row in rows:
            local, state = row.split()[1], row.split()[3]
            addr, p = local.split(":")
            if int(p, 16) == port and state == "0A":  # LISTEN
                raw = bytes.fromhex(addr)
                found.append(".".join(str(b) for b in raw[::-1]) if len(raw) == 4 else addr)
    return found


# --- drive ------------------------------------------------------------------------------------


def _simulate(rules: Path, scenario: str) -> dict:
    import json

    r = subprocess.run([sys.executable, "-m", "fuzzydsl.cli", "simulate", scenario,
                        "--controller", "avoidance", "--param", f"rules={json.dumps(str(rules))}",
                        "--json"], capture_output=True, text=True, timeout=300)
    assert r.returncode in (0, 1), r.stderr
    return json.loads(r.stdout)


def test_drive_runs_the_editors_rule_base_as_fuzzyc_simulate_does(served: Path,
                                                                  client: TestClient) -> None:
    scenario = "obstacle_left_2000_1500_phi40"
    text = (served / "avoidance.fz").read_text()
    # an edit the obstacle run notices: Vxob's terms in reverse (Zero is now the fastest)
    edited = text.replace("Zero Forward ForwardBig = partition(triangle)",
                          "ForwardBig Forward Zero = partition(triangle)")
    assert edited != text
    got = client.post("/api/drive", json={"text": edited, "name": "avoidance.fz",
                                          "scenario": scenario}).json()
    assert got["controller"] == "avoidance" and got["obstacles"] == [
        {"circle": [0.81, 0.92, 0.15]}]
    (served / "edited.fz").write_text(edited)
    cli = _simulate(served / "edited.fz", scenario)
    assert got["reason"] == cli["reason"] and got["time"] == cli["time"]
    assert got["final"] == pytest.approx([cli["final_x"], cli["final_y"], cli["final_phi_deg"]],
                                         abs=1e-12)
    assert (got["x"][-1], got["y"][-1]) == pytest.approx(tuple(got["final"][:2]), abs=1e-5)
    assert len(got["t"]) <= 601 and got["t"][0] == 0
    assert (served / "avoidance.fz").read_text() == text  # the served file is not touched
    unedited = _simulate(served / "avoidance.fz", scenario)  # the edit is what was driven
    assert (unedited["final_x"], unedited["final_y"]) != (cli["final_x"], cli["final_y"])


def test_drive_refuses_unknown_scenarios_and_controllers(client: TestClient) -> None:
    r = client.post("/api/drive", json={"text": SMALL, "scenario": "../../etc/passwd"})
    assert r.status_code == 404 and "no built-in scenario" in r.json()["error"]
    r = client.post("/api/drive", json={"text": SMALL, "scenario": "target_3500_2000_phi0",
                                        "controller": "pi"})
    assert r.status_code == 400 and "takes no rule base" in r.json()["error"]
    assert "target_3500_2000_phi0" in client.get("/api/scenarios").json()["scenarios"]


def test_without_the_serve_extra_the_command_says_which_to_install(tmp_path: Path) -> None:
    blocked = """
import sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in ("starlette", "uvicorn"):
            raise ImportError(f"No module named {name!r} (blocked by the test)", name=name)
        return None
sys.meta_path.insert(0, Block())
from fuzzydsl.cli import main
sys.exit(main(sys.argv[1:]))
"""
    (tmp_path / "small.fz").write_text(SMALL)
    r = subprocess.run([sys.executable, "-c", blocked, "serve", str(tmp_path / "small.fz"),
                        "--no-browser"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "fuzzydsl[serve]" in r.stderr and "Traceback" not in r.stderr
