"""fuzzyc reproduce and fuzzyc simulate: the sets, the paper's numbers beside ours, JSON, errors."""

import csv
import json
import math
import time
from pathlib import Path

import pytest

from fuzzydsl.cli import main
from fuzzydsl.sim.reproduce import PAPER_TABLE2, PAPER_TABLE3, SETS, format_result, result_json, run_set

SCENARIOS = Path(__file__).resolve().parents[2] / "examples" / "scenarios"
TARGET40 = str(SCENARIOS / "target_3500_2000_phi40.toml")


def test_paper_numbers_are_the_printed_tables():
    # Table 2 and Table 3 of the paper, travelled distance (m) at 0, 20, 40, 60, 80 deg.
    assert [r.travelled for r in PAPER_TABLE2.values()] == [4.041, 4.155, 4.742, 6.159, 15.361]
    assert [r.travelled for r in PAPER_TABLE3.values()] == [4.047, 4.111, 4.203, 4.496, 8.258]
    assert [r.final_deg for r in PAPER_TABLE2.values()] == [4.2, 18.1, 40.3, 57.9, 76.7]
    assert [r.final_deg for r in PAPER_TABLE3.values()] == [5.3, 17.74, 44.1, 61.75, 82]
    assert set(SETS) == {"table2", "table3", "quadrants", "obstacles", "best"}


def test_table3_runs_in_seconds_and_prints_beside_the_paper():
    t0 = time.perf_counter()
    res = run_set("table3")
    assert time.perf_counter() - t0 < 10.0
    text = format_result(res)
    assert "4.203" in text and "8.258" in text  # the paper's numbers
    assert "paper" in text and "ours" in text
    d = result_json(res)
    assert d["set"] == "table3" and d["controller"] == "two_fuzzy_pi" and len(d["runs"]) == 5
    r = d["runs"][2]
    assert r["desired_phi_deg"] == pytest.approx(40) and r["paper"]["travelled"] == 4.203
    json.dumps(d)  # serialisable (no inf/nan objects)


def test_reproduce_cli_json_and_plot(tmp_path, capsys):
    out = tmp_path / "q.png"
    assert main(["reproduce", "quadrants", "--json", "--plot", str(out), "--no-progress"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert len(d["runs"]) == 4 and all(r["reached"] for r in d["runs"])
    assert {(math.copysign(1, r["target_x"]), math.copysign(1, r["target_y"])) for r in d["runs"]} == {
        (1, 1), (-1, 1), (-1, -1), (1, -1)}
    assert out.stat().st_size > 10_000 and not list(tmp_path.glob(".*"))


def test_reproduce_best_exits_zero_when_every_bound_holds(capsys):
    assert main(["reproduce", "best", "--no-progress"]) == 0
    assert "12/12 runs within our bounds" in capsys.readouterr().out


def test_reproduce_with_another_controller(capsys):
    assert main(["reproduce", "table3", "--controller", "best", "--no-progress"]) == 0
    assert "controller: best" in capsys.readouterr().out


def test_simulate_json_fields(capsys):
    assert main(["simulate", TARGET40, "--controller", "best", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    for key in ("final_x", "final_y", "final_phi_deg", "error_x", "error_y", "position_error", "angle_error_deg",
                "travelled", "straight", "time", "min_clearance", "collisions", "reached", "reason"):
        assert key in d, key
    assert d["reached"] is True and d["reason"] == "settled" and d["controller"] == "best"
    assert d["straight"] == pytest.approx(4.0311, abs=1e-4)
    assert abs(d["angle_error_deg"]) <= 0.5 and d["position_error"] <= 0.005
    assert d["min_clearance"] is None and d["collisions"] == 0  # no obstacles: no clearance


def test_simulate_text_csv_and_plot(tmp_path, capsys):
    sc = str(SCENARIOS / "obstacle_left_2000_1500_phi40.toml")
    traj, fig = tmp_path / "t.csv", tmp_path / "f.png"
    assert main(["simulate", sc, "--controller", "avoidance", "--csv", str(traj), "--plot", str(fig)]) == 0
    text = capsys.readouterr().out
    for word in ("final pose", "travelled", "straight line", "clearance", "collision", "time"):
        assert word in text
    rows = list(csv.DictReader(traj.open()))
    assert rows[0]["t"] == "0.0000" and "ir9" in rows[0] and any(r["mode"] == "1" for r in rows)
    assert fig.stat().st_size > 10_000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.png", "t.csv"]  # no temporary files left


def test_simulate_param_override(capsys):
    # exit 1: the section-3 controller stalls ~3 cm off (it never settles within 5 mm)
    assert main(["simulate", TARGET40, "--controller", "fuzzy_pi", "--param", "coupling=\"world\"", "--json"]) in (0, 1)
    d = json.loads(capsys.readouterr().out)
    assert d["travelled"] < 1.02 * d["straight"] and d["reason"] in ("settled", "stalled")


@pytest.mark.parametrize(
    "argv, message",
    [
        (["simulate", "BAD", "--json"], "bad.toml:3:1: target.y"),
        (["simulate", "/no/such/file.toml"], "No such file"),
        (["simulate", TARGET40, "--controller", "nope"], "unknown controller 'nope'"),
        (["simulate", TARGET40, "--controller", "fuzzy_pi", "--param", "kp0=abc"], "kp0"),
        (["simulate", TARGET40, "--param", "novalue"], "KEY=VALUE"),
        (["simulate", TARGET40, "--csv", "/no/such/dir/t.csv"], "does not exist"),
        (["reproduce", "table2", "--controller", "nope", "--no-progress"], "unknown controller 'nope'"),
    ],
)
def test_bad_input_is_one_clean_message(argv, message, tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('[target]\nx = 1000.0\ny = "a"\nphi = 0.0\n')
    argv = [str(bad) if a == "BAD" else a for a in argv]
    # the one exit-code rule: an invalid scenario is a bad file (1); the rest are usage errors or
    # unreadable input (2)
    assert main(argv) == (1 if "BAD" in argv or str(bad) in argv else 2)
    cap = capsys.readouterr()
    assert message in cap.err and "Traceback" not in cap.err and cap.out == ""


def test_progress_bar_only_on_a_terminal():
    import io

    from fuzzydsl.sim.reproduce import progress_bar

    class Tty(io.StringIO):
        def isatty(self):
            return True

    tty, pipe = Tty(), io.StringIO()
    for stream in (tty, pipe):
        show = progress_bar(stream)
        show(0, 2, "a")
        show(1, 2, "b")
        show(2, 2, "done")
    assert "[############............] 1/2 b" in tty.getvalue() and pipe.getvalue() == ""


def test_reproduce_prints_the_stop_rule_and_the_modelled_mechanism(capsys):
    assert main(["reproduce", "table2", "--no-progress"]) in (0, 1)
    text = capsys.readouterr().out
    assert "settled within 5 mm and 0.5°" in text and "figures are taken at that pose" in text
    assert "without eq. (5)'s rotation P(φ)" in text and "0° column" in text
