"""best (the rule-based navigator, also registered as rules_best): its one-run and batch forms
agree, its rule files are the committed tuned ones, and its rules do the work (replacing their
outputs with constants makes it measurably worse)."""

from __future__ import annotations

from pathlib import Path

import pytest

import fuzzydsl
from fuzzydsl.sim import load_scenario, make_batch_controller, make_controller, run_scenario
from fuzzydsl.sim.batch import simulate_runs
from fuzzydsl.sim.metrics import compute_metrics
from fuzzydsl.sweep.executor import execute
from fuzzydsl.sweep.loading import parse_spec

ROOT = Path(__file__).resolve().parents[2]

ABLATION = """\
seed = 77
[[controllers]]
name = "best"
[[controllers]]
name = "best"
label = "ablated"
params = { ablate = true }
[[families]]
kind = "targets"
runs = 8
[[families]]
kind = "scenes"
runs = 4
distance = [3000.0, 4000.0]
obstacles = [1, 3]
size = [100.0, 200.0]
gap = 460.0
along = [0.2, 0.8]
offset = [-600.0, 600.0]
[perturbation]
ir_noise = 0.005
[simulation]
max_time = 60.0
"""


def test_one_run_and_batch_agree() -> None:
    sc = load_scenario(ROOT / "examples" / "scenarios" / "obstacle_left_2000_1500_phi40.toml")
    robot = sc.robot_params()
    one = compute_metrics(run_scenario(sc, make_controller("best", {}, robot)))
    (m, _), = simulate_runs(make_batch_controller("best", {}, robot), [sc.to_run()], robot)
    assert one.as_dict() == m.as_dict()
    assert m.reached and m.collisions == 0


def test_rule_outputs_replaced_by_constants_do_worse() -> None:
    rows = [r for chunk in execute(parse_spec(ABLATION)) for r in chunk]
    ok = {c: sum(r["success"] for r in rows if r["controller"] == c) for c in ("best", "ablated")}
    assert ok["best"] >= 11  # of 12
    assert ok["ablated"] <= ok["best"] // 2


@pytest.mark.parametrize("name", ["nav_speed.fz", "nav_heading.fz"])
def test_committed_rule_files_are_lint_clean_and_keep_the_start_comments(name: str) -> None:
    from fuzzydsl.lint import lint

    tuned = (ROOT / "rules" / name).read_text(encoding="utf-8")
    start = (ROOT / "examples" / "tune" / name.replace(".fz", ".start.fz")).read_text(encoding="utf-8")
    assert not [d for d in lint(fuzzydsl.loads(tuned)) if d.is_error]
    assert [ln[ln.index("#"):] for ln in tuned.splitlines() if "#" in ln] == \
        [ln[ln.index("#"):] for ln in start.splitlines() if "#" in ln]


def test_best_is_the_rule_based_navigator_and_the_geometric_one_is_kept() -> None:
    from fuzzydsl.sim.avoidance import BatchAvoidance
    from fuzzydsl.sim.ir_memory import BatchIRMemory
    from fuzzydsl.sim.rule_nav import BatchRuleNav

    b = make_batch_controller("best", {})
    assert isinstance(b, BatchIRMemory) and isinstance(b.inner, BatchAvoidance)
    assert isinstance(b.inner.goal, BatchRuleNav)
    g = make_batch_controller("best_geometric", {})
    assert isinstance(g, BatchAvoidance) and not isinstance(g.goal, BatchRuleNav)


def test_default_gains_are_the_tuned_ones() -> None:
    # examples/tune/navigation.report.txt is the committed report of the run that wrote
    # rules/nav_*.fz; the gains it tuned are the controller's defaults
    import re

    from fuzzydsl.sim.rule_nav import RuleNavParams

    report = (ROOT / "examples" / "tune" / "navigation.report.txt").read_text(encoding="utf-8")
    gains = dict(re.findall(r"(\w+) = ([-+0-9.e]+)", report.split("gains:", 1)[1].splitlines()[0]))
    assert set(gains) == {"turn_from", "finish"}
    p = RuleNavParams()
    assert (p.turn_from, p.finish) == (float(gains["turn_from"]), float(gains["finish"]))
