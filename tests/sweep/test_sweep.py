"""fuzzyc sweep: rows independent of chunking and executor, failures replay exactly, spec errors."""

import csv
import json
import math
from pathlib import Path

import pytest

from fuzzydsl.cli import main
from fuzzydsl.sim import compute_metrics, load_scenario, run_scenario
from fuzzydsl.sweep.executor import execute
from fuzzydsl.sweep.report import failure_scenario
from fuzzydsl.sweep.results import sort_rows
from fuzzydsl.sweep.loading import parse_spec
from fuzzydsl.sweep.spec import SpecError

SPEC = """
seed = 5
[[controllers]]
name = "best"
[[controllers]]
name = "pi"
[[families]]
kind = "targets"
runs = 4
distance = [500.0, 1200.0]
[[families]]
kind = "scenes"
runs = 2
distance = [1800.0, 2200.0]
obstacles = [1, 2]
size = [100.0, 150.0]
shapes = ["circle", "square"]
offset = [-600.0, 600.0]
[perturbation]
ir_noise = 0.005
wheel_radius_error = 0.002
latency = [0.0, 0.1]
start_error = [5.0, 1.0]
[simulation]
max_time = 30.0
"""


def rows_of(spec, **kw):
    out = []
    for chunk in execute(spec, **kw):
        out.extend(chunk)
    return sort_rows(out, [c.title for c in spec.controllers])


def same_rows(a, b):
    assert len(a) == len(b)
    for r, s in zip(a, b):
        assert r.keys() == s.keys()
        for k in r:
            v, w = r[k], s[k]
            assert (isinstance(v, float) and math.isnan(v) and math.isnan(w)) or v == w, (k, v, w)


@pytest.fixture(scope="module")
def spec():
    return parse_spec(SPEC, "spec.toml")


@pytest.fixture(scope="module")
def reference(spec):
    return rows_of(spec, chunk_size=100)


def test_rows_do_not_depend_on_chunking_or_process_pool(spec, reference):
    assert len(reference) == 2 * 6 and len({(r["controller"], r["run"]) for r in reference}) == 12
    same_rows(reference, rows_of(spec, chunk_size=1))
    same_rows(reference, rows_of(spec, chunk_size=3, workers=2))


def test_every_failure_replays_exactly_with_fuzzyc_simulate(spec, reference, tmp_path, capsys):
    failed = [r for r in reference if not r["success"]]
    assert failed, "the classical PI hits obstacles: there must be failures to replay"
    for r in failed[:3] + [r for r in reference if r["success"]][:1]:
        p = tmp_path / f"r{r['run']}_{r['controller']}.toml"
        p.write_text(failure_scenario(spec, r))
        m = compute_metrics(run_scenario(load_scenario(p)))
        for k in ("reason", "steps", "final_x", "final_y", "final_phi_deg", "travelled", "min_clearance",
                  "collisions", "peak_wheel_rpm"):
            assert getattr(m, k) == r[k], (k, getattr(m, k), r[k])
        assert main(["simulate", str(p), "--json"]) == (0 if r["reached"] else 1)
        assert json.loads(capsys.readouterr().out)["final_x"] == r["final_x"]


def test_cli_writes_rows_failures_and_plot(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text(SPEC.replace("runs = 4", "runs = 2").replace("runs = 2\ndistance = [1800", "runs = 1\ndistance = [1800"))
    out, fails, fig = tmp_path / "r.csv", tmp_path / "fails", tmp_path / "f.png"
    rc = main(["sweep", str(spec), "-o", str(out), "--failures", str(fails), "--plot", str(fig), "--json"])
    d = json.loads(capsys.readouterr().out)
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == d["runs"] == 2 * 3
    n_fail = sum(r["success"] == "False" for r in rows)
    assert rc == (1 if n_fail else 0) and len(list(fails.glob("*.toml"))) == n_fail
    assert fig.stat().st_size > 10_000


def test_folder_of_scenarios(tmp_path, capsys):
    src = Path(__file__).resolve().parents[2] / "examples" / "scenarios"
    for f in ("target_3500_2000_phi0.toml", "quadrant2_m3500_2000_phi10.toml"):
        (tmp_path / f).write_text((src / f).read_text())
    assert main(["sweep", str(tmp_path), "--controller", "best", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["controllers"][0]["success"] == 2


@pytest.mark.parametrize("text, where, words", [
    ("[[families]]\nkind = \"targets\"\nruns = 0\n", "spec.toml:3:1: families[0].runs", "greater than or equal to 1"),
    ("[[families]]\nkind = \"scenes\"\nruns = 5\ngap = 200.0\n", "spec.toml:4:1: families[0].gap", "no scene would be passable"),
    ("[[families]]\nkind = \"scenes\"\nruns = 5\nobstacles = [9, 9]\nsize = [400.0, 400.0]\noffset = [0.0, 0.0]\n",
     "spec.toml:4:1: families[0].obstacles", "no passable scene"),
    ("[[families]]\nkind = \"targets\"\nruns = 5\ndistance = [500.0, inf]\n", "spec.toml:4:1: families[0].distance", "finite"),
    ("[[families]]\nkind = \"nope\"\nruns = 5\n", "spec.toml:2:1: families[0].kind", "kind"),
    ("seed = 1\n[[families]]\nkind = \"targets\"\nrun = 5\n", "spec.toml:4:1: families[0].run", "unknown key"),
])
def test_bad_spec_is_a_located_error(text, where, words):
    with pytest.raises(SpecError) as ei:
        parse_spec(text, "spec.toml")
    msg = str(ei.value)
    assert where in msg and words in msg and "^" in msg, msg


def test_cli_bad_spec_exit_1_no_output(tmp_path, capsys):
    # a bad file exits 1 under the one exit-code rule (an unreadable one 2)
    spec = tmp_path / "s.toml"
    spec.write_text("[[families]]\nkind = \"targets\"\nruns = -1\n")
    assert main(["sweep", str(spec), "-o", str(tmp_path / "r.csv")]) == 1
    err = capsys.readouterr().err
    assert "s.toml:3:1: families[0].runs" in err and "Traceback" not in err
    assert not (tmp_path / "r.csv").exists()


def test_a_rule_file_as_controller(tmp_path, capsys):
    root = Path(__file__).resolve().parents[2]
    tuner = tmp_path / "my_tuner.fz"
    tuner.write_text((root / "rules" / "fuzzy_pi.fz").read_text())
    spec = tmp_path / "s.toml"
    spec.write_text('[[families]]\nkind = "targets"\nruns = 2\ndistance = [300.0, 600.0]\n[simulation]\nmax_time = 30.0\n')
    main(["sweep", str(spec), "--controller", str(tuner), "--controller", "fuzzy_pi", "--json"])
    d = json.loads(capsys.readouterr().out)
    a, b = d["controllers"]
    # the same rule base under another name: the same figures as the built-in fuzzy_pi
    assert a["controller"] == "my_tuner" and b["controller"] == "fuzzy_pi"
    assert {k: v for k, v in a.items() if k != "controller"} == {k: v for k, v in b.items() if k != "controller"}
    bad = tmp_path / "odd.fz"
    bad.write_text((root / "rules" / "fuzzy_pi.fz").read_text().replace("input ed", "input edd").replace(" ed ", " edd "))
    assert main(["sweep", str(spec), "--controller", str(bad)]) == 2
    assert "inputs (e, edd) match no controller's rule base" in capsys.readouterr().err


def test_parquet_output_holds_the_rows_of_the_csv(spec, reference, tmp_path):
    # The same sweep written both ways by the command; the Parquet file read back with pyarrow has
    # the CSV's columns and, row for row, its values (the CSV writes floats by repr: exact).
    pq = pytest.importorskip("pyarrow.parquet")
    src = tmp_path / "spec.toml"
    src.write_text(SPEC)
    assert main(["sweep", str(src), "-o", str(tmp_path / "r.parquet")]) in (0, 1)
    assert main(["sweep", str(src), "-o", str(tmp_path / "r.csv")]) in (0, 1)
    got = pq.read_table(tmp_path / "r.parquet").to_pylist()
    with open(tmp_path / "r.csv", newline="") as f:
        want = list(csv.DictReader(f))
    assert len(got) == len(want) == len(reference) and list(got[0]) == list(want[0])
    for g, w in zip(got, want):
        for k, v in g.items():
            if isinstance(v, bool):
                assert str(v) == w[k], k
            elif isinstance(v, float):
                assert (math.isnan(v) and w[k] == "nan") or v == float(w[k]), (k, v, w[k])
            else:
                assert str(v) == w[k], (k, v, w[k])
    assert not list(tmp_path.glob(".*.tmp"))
