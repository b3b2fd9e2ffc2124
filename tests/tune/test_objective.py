"""Candidates that break order or coverage are rejected (never written), and the sweep cost
of a run is the weighted sum the spec documents (hand-computed rows)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from fuzzydsl.tune.objective import REJECTED, Evaluator, realise, run_cost
from fuzzydsl.tune.spec import Problem, Weights, parse_problem

SYSTEM = """\
system gap "two terms that overlap on [0.4, 0.6]" {
    defuzzifier = weighted_average
}

input x [0, 1] {
    lo = trapezoid(0, 0, 0.4, 0.6)
    hi = trapezoid(0.4, 0.6, 1, 1)
}

output z [0, 1] default 0 {
    a = constant(0.2)
    b = constant(0.8)
}

rules {
    if x is lo then z is a
    if x is hi then z is b
}
"""

SPEC = """\
[[rules]]
path = "gap.fz"

[objective]
kind = "data"
csv = "rows.csv"

[[params]]
path = "x.lo.d"
tie = false

[[params]]
path = "x.lo.c"
tie = false

[[params]]
path = "z.a.a"
"""


@pytest.fixture()
def problem(tmp_path: Path) -> Problem:
    (tmp_path / "gap.fz").write_text(SYSTEM)
    (tmp_path / "rows.csv").write_text("x,z\n0,0.2\n1,0.8\n")
    return parse_problem(SPEC, str(tmp_path / "spec.toml"), tmp_path)


def test_start_is_accepted(problem: Problem) -> None:
    assert realise(problem, problem.x0).systems is not None


def test_order_broken_is_rejected(problem: Problem) -> None:
    c = realise(problem, [0.3, 0.35, 0.2])  # lo = trapezoid(0, 0, 0.35, 0.3): c > d
    assert c.systems is None
    ev = Evaluator(problem)
    try:
        assert ev.costs([[0.3, 0.35, 0.2]]) == [REJECTED]
        assert ev.costs([problem.x0])[0] < REJECTED
    finally:
        ev.close()


def test_coverage_broken_is_rejected(problem: Problem) -> None:
    c = realise(problem, [0.2, 0.1, 0.2])  # lo ends at 0.2, hi starts at 0.4: nothing covers (0.2, 0.4)
    assert c.systems is None
    assert "FZ2" in c.reason


def test_run_cost_is_the_documented_sum() -> None:
    w = Weights(failure=10, collision=20, path_ratio=5, time=0.01, angle_error=0.5, position_error=200,
                clearance=50, margin=0.05)
    ok = {"success": True, "collisions": 0, "obstacles": 0, "path_ratio": 1.01, "time": 12.0,
          "angle_error_deg": -0.2, "position_error": 0.002, "min_clearance": math.inf}
    assert run_cost(ok, w) == pytest.approx(5 * 0.01 + 0.01 * 12 + 0.5 * 0.2 + 200 * 0.002)
    hit = {"success": False, "collisions": 1, "obstacles": 2, "path_ratio": 1.5, "time": 3.0,
           "angle_error_deg": 10.0, "position_error": 1.0, "min_clearance": 0.0}
    # an obstacle run's path ratio is not charged (the detour is the point)
    assert run_cost(hit, w) == pytest.approx(10 + 20 + 0.03 + 5 + 200 + 50 * 0.05)
