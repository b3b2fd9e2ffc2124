"""The commands on chain files: lint's FZ6xx findings (located, selectable, noqa), eval's
points and tables, compile's outputs, check's JSON; a one-system file whose line starts with
'import' or 'chain' (a term so named) is still one system; the example highlights without
error tokens and completes its keywords."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from pygments.token import Error

import fuzzydsl
from fuzzydsl import chain
from fuzzydsl.highlight import FzLexer

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "chains" / "avoid_nav.fz"

TWO = """system a {}
input x [0, 1] { lo hi = partition(triangle) }
output y [-2, 2] default 0 { lo hi = partition(triangle) }
output z [0, 1] default 0 { lo hi = partition(triangle) }
rules { if x is lo then y is lo, z is lo  if x is hi then y is hi, z is hi }

system b {}
input x [0, 1] out_of_range error { lo hi = partition(triangle) }
input w [0, 2] { lo hi = partition(triangle) }
output y [0, 1] default 0 { lo hi = partition(triangle) }
rules { if x is lo and w is lo then y is lo  if x is hi or w is hi then y is hi }

chain c {
    input u -> a.x, b.w
    a.y -> b.x
    b.y -> output out
}
"""


def fz(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "fuzzydsl.cli", *args], capture_output=True,
                          text=True)


def _at(text: str, piece: str, nth: int = 0) -> tuple[int, int]:
    i = -1
    for _ in range(nth + 1):
        i = text.index(piece, i + 1)
    line = text[:i].count("\n") + 1
    return line, i - text[:i].rfind("\n")


def test_lint_reports_the_connections_where_they_are_written(tmp_path: Path) -> None:
    p = tmp_path / "c.fz"
    p.write_text(TWO)
    r = fz("lint", "--format", "json", str(p))
    found = {(d["code"], d["severity"], d["line"], d["column"]) for d in json.loads(r.stdout)}
    assert ("FZ601", "error", *_at(TWO, "b.x")) in found  # b.x refuses: an error
    assert ("FZ602", "warning", *_at(TWO, "b.w")) in found
    assert ("FZ603", "info", *_at(TWO, "c {")) in found
    assert r.returncode == 1
    r = fz("lint", "--format", "json", "--ignore", "FZ601", str(p))
    assert "FZ601" not in r.stdout and r.returncode == 0
    p.write_text(TWO.replace("    a.y -> b.x\n", "    a.y -> b.x  # noqa: FZ601 on purpose\n"))
    assert "FZ601" not in fz("lint", "--format", "json", str(p)).stdout


def test_lint_of_the_example_is_clean_and_names_each_system() -> None:
    r = fz("lint", str(EXAMPLE))
    assert r.returncode == 0 and "All checks passed" in r.stdout, r.stdout + r.stderr


def test_eval_points_json_and_table(tmp_path: Path) -> None:
    ch = chain.load(EXAMPLE)
    point = dict(e=0.4, d=1.5, IR1=2.3, IR2=0.3, IR3=0.3, IR8=0.3, IR9=1.2)
    want = chain.evaluate(ch, point)
    r = fz("eval", str(EXAMPLE), *(f"{k}={v}" for k, v in point.items()), "--json")
    doc = json.loads(r.stdout)
    assert doc["outputs"] == pytest.approx(want, rel=0, abs=0)
    assert set(doc["systems"]) == {"heading", "avoid", "blend"}
    assert doc["systems"]["blend"]["w"] == doc["outputs"]["w"]
    csv = tmp_path / "in.csv"
    csv.write_text("e,IR1\n0.4,2.3\n-1,0.1\n")
    r = fz("eval", str(EXAMPLE), "--csv", str(csv), "d=1.5", "IR2=0.3", "IR3=0.3", "IR8=0.3",
           "IR9=1.2")
    rows = r.stdout.splitlines()
    assert rows[0] == "w,vx,vy"
    assert [float(x) for x in rows[1].split(",")] == [want["w"], want["vx"], want["vy"]]
    r = fz("eval", str(EXAMPLE), "e=0.4")
    assert r.returncode == 2 and "missing inputs" in r.stderr


def test_compile_writes_one_table_and_one_c_function(tmp_path: Path) -> None:
    r = fz("compile", str(EXAMPLE), "--target", "lut", "--grid", "4", "-o",
           str(tmp_path / "t.npz"), "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["chain"] == "avoid_nav" and doc["error_kind"] == "estimate"
    table = fuzzydsl.load_lut(tmp_path / "t.npz")
    assert table.input_names == chain.load(EXAMPLE).input_names
    r = fz("compile", str(EXAMPLE), "--target", "c", "-o", str(tmp_path / "c"))
    assert r.returncode == 0, r.stderr
    names = sorted(p.name for p in (tmp_path / "c").iterdir())
    assert "avoid_nav.c" in names and "avoid_nav_blend.c" in names and len(names) == 8
    assert "void fz_avoid_nav_eval(" in (tmp_path / "c" / "avoid_nav.h").read_text()
    r = fz("compile", str(EXAMPLE), "--target", "c", "--float", "fixed", "-o",
           str(tmp_path / "f"))
    assert r.returncode == 2 and "not available for a chain" in r.stderr
    assert not (tmp_path / "f").exists()


def test_check_json(tmp_path: Path) -> None:
    r = fz("check", "--json", str(EXAMPLE))
    (doc,) = json.loads(r.stdout)
    assert doc["ok"] and doc["chain"] == "avoid_nav" and doc["order"][-1] == "blend"


def test_a_term_called_import_or_chain_keeps_a_file_one_system(tmp_path: Path) -> None:
    text = ("system s {}\ninput x [0, 1] {\nimport = triangle(0, 0, 1)\nchain = triangle(0, 1, 1)\n}"
            "\noutput y [0, 1] default 0 { as b = partition(triangle) }\n"
            "rules {\nif x is import then y is as\nif x is chain then y is b\n}\n")
    assert not chain.is_chain_text(text)
    p = tmp_path / "s.fz"
    p.write_text(text)
    assert fuzzydsl.load(p).evaluate({"x": 0.25})["y"] == pytest.approx(
        fuzzydsl.loads(text).evaluate({"x": 0.25})["y"])
    assert fz("check", str(p)).stdout.startswith(f"{p}: system s:")


def test_the_example_highlights_and_completes() -> None:
    text = EXAMPLE.read_text(encoding="utf-8")
    assert not [t for t in FzLexer().get_tokens(text) if t[0] in Error]
    from fuzzydsl.lsp.complete import complete

    assert {"chain", "import"} <= {i.label for i in complete("", None)}


def test_docs_show_both_forms_and_each_loads() -> None:
    import re

    docs = (ROOT / "docs" / "language.md").read_text(encoding="utf-8")
    snippets = [s for s in re.findall(r"```fz\n(.*?)\n```", docs, re.S) if chain.is_chain_text(s)]
    assert len(snippets) >= 2 and any("import" in s for s in snippets)
    for s in snippets:
        ch = chain.loads(s, str(ROOT / "docs" / "language.md"))
        pts = {n: np.linspace(v.low, v.high, 7) for n, v in ch.input_variables.items()}
        assert all(np.all(np.isfinite(x)) for x in chain.evaluate(ch, pts).values())


def test_the_two_tuners_are_the_paper_tuners_side_by_side(tmp_path: Path) -> None:
    ch = chain.load(ROOT / "examples" / "chains" / "two_tuners.fz")
    pi = fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz")
    ang = fuzzydsl.load(ROOT / "rules" / "angular_pi.fz")
    rng = np.random.default_rng(5)
    pts = {n: rng.uniform(v.low, v.high, 200) for n, v in ch.input_variables.items()}
    got = chain.evaluate(ch, pts)
    x = pi.evaluate({"e": pts["ex"], "ed": pts["edx"]})
    y = pi.evaluate({"e": pts["ey"], "ed": pts["edy"]})
    w = ang.evaluate({"e": pts["ephi"], "de": pts["dephi"], "d": pts["d"]})
    for name, want in (("dKp_x", x["dKp"]), ("dKi_x", x["dKi"]), ("dKp_y", y["dKp"]),
                       ("dKi_y", y["dKi"]), ("KpW", w["KpW"]), ("KiW", w["KiW"])):
        np.testing.assert_array_equal(got[name], want)
    r = fz("compile", str(ROOT / "examples" / "chains" / "two_tuners.fz"), "--target", "c",
           "-o", str(tmp_path))
    assert r.returncode == 0, r.stderr
    assert {"two_tuners_tune_x.c", "two_tuners_tune_y.c"} <= {p.name for p in tmp_path.iterdir()}


def test_the_language_server_reports_a_chain_files_own_findings(tmp_path: Path) -> None:
    from fuzzydsl.lsp.analysis import analyse

    p = tmp_path / "c.fz"
    p.write_text(TWO)
    codes = {f.code for f in analyse(TWO, str(p)).findings}
    assert {"FZ601", "FZ602", "FZ603"} <= codes
    bad = TWO.replace("a.y -> b.x", "a.y -> q.x")
    (finding,) = analyse(bad, str(p)).findings
    assert finding.code == "FZ102" and bad[finding.start:finding.end] == "q"
