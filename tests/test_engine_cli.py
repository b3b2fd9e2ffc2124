"""``fuzzyc eval``: points, JSON, firing report, CSV tables, and one-line errors."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

import fuzzydsl
from fuzzydsl.cli import main

ROOT = Path(__file__).resolve().parents[1]
PI = str(ROOT / "rules" / "fuzzy_pi.fz")


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(["eval", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_point_prints_every_output(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(capsys, PI, "e=0.3", "ed=-0.1")
    want = fuzzydsl.load(PI).evaluate({"e": 0.3, "ed": -0.1})
    assert code == 0 and err == ""
    lines = dict(line.split(" = ") for line in out.splitlines())
    assert float(lines["dKp"]) == pytest.approx(want["dKp"], rel=1e-9)
    assert float(lines["dKi"]) == pytest.approx(want["dKi"], rel=1e-9)


def test_json_with_firing_lists_the_rules_that_fired(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, PI, "e=0.3", "ed=-0.1", "--json", "--firing")
    doc = json.loads(out)
    assert code == 0 and set(doc["outputs"]) == {"dKp", "dKi"}
    # e = 0.3 is Z at 0.1 and PS at 0.9 (PS peaks at 1/3); ed = −0.1 is NS at 0.3 and Z at 0.7;
    # min gives the four cells Z/NS 0.1, Z/Z 0.1, PS/NS 0.3, PS/Z 0.7 (rows 3, 4; columns 2, 3)
    # rules are numbered from 1 (as MATLAB's showrule): cell (row, column) is rule 7·row + column + 1
    got = {d["rule"]: d["strength"] for d in doc["firing"]}
    assert got == pytest.approx({7 * 3 + 3: 0.1, 7 * 3 + 4: 0.1, 7 * 4 + 3: 0.3, 7 * 4 + 4: 0.7})
    system = fuzzydsl.load(PI)
    first = doc["firing"][0]
    assert (first["line"], first["column"]) == (system.rules[first["rule"] - 1].span.line,
                                                system.rules[first["rule"] - 1].span.column)
    assert doc["fallback"] == {"dKp": False, "dKi": False}


def test_text_firing_report_has_file_line_col(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, PI, "e=0.3", "ed=-0.1", "--firing")
    assert code == 0 and "4 of 49 rules fired" in out
    assert f"{PI}:" in out and "if e is PS and ed is Z then dKp is NS, dKi is PS" in out


@pytest.mark.parametrize("argv,message", [
    (["e=0.3"], "missing input ed"),
    (["e=0.3", "edd=1"], "did you mean 'ed'?"),
    (["e0.3", "ed=1"], "expected name=value"),
    (["e=fast", "ed=1"], "not a number"),
    (["e=1", "e=2", "ed=1"], "given twice"),
])
def test_bad_points_are_one_line_errors(capsys: pytest.CaptureFixture[str], argv: list[str],
                                        message: str) -> None:
    code, out, err = run(capsys, PI, *argv)
    assert code == 2 and out == "" and message in err  # a usage error (fuzzyc --help)
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_csv_table_in_and_out(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    table = tmp_path / "in.csv"
    table.write_text("e,ed\n0.3,-0.1\n1,1\n-2,0.5\n")
    dest = tmp_path / "out.csv"
    code, out, err = run(capsys, PI, "--csv", str(table), "-o", str(dest), "--keep-inputs")
    assert code == 0 and out == "" and err == ""
    rows = list(csv.DictReader(dest.open()))
    system = fuzzydsl.load(PI)
    assert [r["e"] for r in rows] == ["0.3", "1.0", "-2.0"]
    for r in rows:
        want = system.evaluate({"e": float(r["e"]), "ed": float(r["ed"])})
        assert float(r["dKp"]) == pytest.approx(want["dKp"], abs=1e-15)
        assert float(r["dKi"]) == pytest.approx(want["dKi"], abs=1e-15)
    # to stdout, outputs only; a name=value fixes a column the table lacks
    (tmp_path / "e.csv").write_text("e\n0.3\n")
    code, out, _ = run(capsys, PI, "ed=-0.1", "--csv", str(tmp_path / "e.csv"))
    assert code == 0 and out.splitlines()[0] == "dKp,dKi" and len(out.splitlines()) == 2


@pytest.mark.parametrize("text,message", [
    ("e,ed\n0.3,-0.1\n1,abc\n", "line 3: ed = 'abc' is not a number"),
    ("e,ed\n0.3\n", "line 2: 1 fields, the header has 2"),
    ("e,edd\n0.3,1\n", "column 'edd' is not an input"),
    ("e\n0.3\n", "no column for ed"),
    ("", "empty table"),
    ("e,ed\nnan,0\n", "line 2: e is NaN"),
])
def test_bad_csv_is_one_line_and_writes_nothing(capsys: pytest.CaptureFixture[str],
                                                 tmp_path: Path, text: str, message: str) -> None:
    table = tmp_path / "in.csv"
    table.write_text(text)
    dest = tmp_path / "out.csv"
    dest.write_text("previous results\n")
    code, out, err = run(capsys, PI, "--csv", str(table), "-o", str(dest))
    assert code == 1 and out == "" and message in err and len(err.strip().splitlines()) == 1
    assert dest.read_text() == "previous results\n"  # untouched: all or nothing
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.csv", "out.csv"]  # no temp left


def test_out_of_range_error_mode_reports_the_csv_line(capsys: pytest.CaptureFixture[str],
                                                      tmp_path: Path) -> None:
    fz = tmp_path / "strict.fz"
    fz.write_text("system strict { out_of_range = error }\n"
                  "input a [0, 1] { hi = ramp(0, 1) }\n"
                  "output y [0, 1] { T = triangle(0, 0.5, 1) }\n"
                  "rules { if a is hi then y is T }\n")
    table = tmp_path / "in.csv"
    table.write_text("a\n0.5\n1.5\n")
    code, _, err = run(capsys, str(fz), "--csv", str(table))
    assert code == 1 and "line 3: a = 1.5 is outside its range [0, 1]" in err
    code, _, err = run(capsys, str(fz), "a=1.5")
    assert code == 1 and "'a' = 1.5 is outside its range" in err and "Traceback" not in err


def test_missing_files_exit_2(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, _, err = run(capsys, PI, "--csv", str(tmp_path / "nope.csv"))
    assert code == 2 and "no such file" in err
