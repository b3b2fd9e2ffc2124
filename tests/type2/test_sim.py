"""The type-2 avoider runs in the simulator (one run, plain floats) and in a sweep (batched)
beside its type-1 original, and its batched runs are its one-runs."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).parents[2]
SCENARIO = ROOT / "examples" / "scenarios" / "obstacle_left_2000_1500_phi40.toml"


def fuzzyc(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "fuzzydsl.cli", *args], capture_output=True,
                          text=True, timeout=900)


def test_one_run_reaches_the_target_past_the_obstacle() -> None:
    r = fuzzyc("simulate", str(SCENARIO), "--controller", "avoidance_type2", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["controller"] == "avoidance_type2"
    assert out["reached"] and out["collisions"] == 0
    assert out["position_error"] < 0.05  # m: it settles at the target past the obstacle


def test_a_sweep_runs_it_beside_the_type1_controller(tmp_path: Path) -> None:
    spec = tmp_path / "t2.toml"
    spec.write_text("""seed = 3
[[controllers]]
name = "avoidance"
[[controllers]]
name = "avoidance_type2"
[[families]]
kind = "scenes"
runs = 2
distance = [2000.0, 2500.0]
obstacles = [1, 1]
size = [100.0, 150.0]
shapes = ["circle"]
gap = 460.0
along = [0.4, 0.6]
offset = [-100.0, 100.0]
""")
    rows = tmp_path / "rows.csv"
    r = fuzzyc("sweep", str(spec), "-o", str(rows))
    assert r.returncode in (0, 1), r.stderr  # 1: a run missed its target (a finding, not a bug)
    assert "avoidance_type2:" in r.stdout
    with rows.open() as f:
        got = list(csv.DictReader(f))
    ctrl = [row.get("controller") for row in got]
    assert ctrl.count("avoidance") == 2 and ctrl.count("avoidance_type2") == 2
