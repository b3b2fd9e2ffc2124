"""The simulation loop, the classical PI and the metrics (runner, controllers, metrics)."""

import math
import time
from pathlib import Path

import numpy as np
import pytest

from fuzzydsl.sim import (
    MODE_STOPPED,
    Command,
    Controller,
    Observation,
    PIController,
    PIParams,
    Pose,
    RobotParams,
    RunConfig,
    compute_metrics,
    load_scenario,
    make_controller,
    register_controller,
    run_scenario,
    simulate,
)
from fuzzydsl.sim.world import Circle, World

SCENARIOS = Path(__file__).resolve().parents[2] / "examples" / "scenarios"


@pytest.mark.parametrize(
    "target",
    [Pose(3.5, 2.0, math.radians(40)), Pose(-3.5, -2.0, math.radians(10)), Pose(0.5, -1.0, math.radians(-170))],
)
def test_pi_reaches_target_without_obstacles(target):
    tr = simulate(PIController(), Pose(0, 0, 0), target)
    m = compute_metrics(tr)
    assert tr.reached and m.position_error <= 0.005 and abs(m.angle_error_deg) <= 0.5
    # world-frame PI with vector saturation drives a straight line: path ≈ chord
    # (within the 2 cm stop tolerance and the few mm of the acceleration ramp's curve)
    assert abs(m.travelled - m.straight) < 0.03


def test_pi_equations_by_hand():
    # First call, e = (−1, 0, 0), kp 0.5, ki 0.1, T 0.05: u = 0.5·(−1) + 0.1·0.05·(−1)
    # → Vx_world = 0.505; robot at φ = 90° → robot-frame (vx, vy) = (0, −0.505).
    pi = PIController(PIParams(kp=0.5, ki=0.1, v_max=1.0))
    obs = Observation(0, 0.0, 0.05, 0.0, 0.0, math.pi / 2, 1.0, 0.0, math.pi / 2, np.zeros(9), False, (0, 0, 0))
    cmd = pi(obs)
    assert cmd.vx == pytest.approx(0.0, abs=1e-12) and cmd.vy == pytest.approx(-0.505)
    assert cmd.omega == pytest.approx(0.0, abs=1e-12)
    # second call: Σe = −2 → 0.5 + 0.1·0.05·2 = 0.51
    assert pi(obs).vy == pytest.approx(-0.51)
    pi.reset()
    assert pi(obs).vy == pytest.approx(-0.505)


def test_pi_saturation_keeps_direction_and_freezes_integral():
    pi = PIController(PIParams(kp=1.0, ki=1.0, v_max=0.3, omega_max=0.5))
    obs = Observation(0, 0.0, 0.05, 0.0, 0.0, 0.0, 3.0, 4.0, 2.0, np.zeros(9), False, (0, 0, 0))
    for _ in range(50):
        cmd = pi(obs)
    assert math.hypot(cmd.vx, cmd.vy) == pytest.approx(0.3)
    assert cmd.vy / cmd.vx == pytest.approx(4 / 3)  # towards the target
    assert cmd.omega == pytest.approx(0.5)
    assert pi._sum == [0.0, 0.0, 0.0]  # conditional integration: nothing wound up


def test_trajectory_record_shapes_and_conventions():
    tr = simulate(PIController(), Pose(0, 0, 0), Pose(1.0, 0.5, 0.3))
    n = tr.n
    for name in ("t", "x", "y", "phi", "vx", "vy", "omega", "cmd_vx", "bumper", "mode", "saturated"):
        assert getattr(tr, name).shape == (n,)
    assert tr.wheel_rpm.shape == (n, 3) and tr.ir.shape == (n, 9)
    assert tr.t[1] == pytest.approx(0.05)
    assert (tr.x[0], tr.y[0], tr.phi[0]) == (0.0, 0.0, 0.0)
    assert tr.mode[-1] == MODE_STOPPED and tr.vx[-1] == 0.0
    # row k's velocity moves pose k to pose k+1 (heading first)
    k = 10
    phi1 = tr.phi[k] + tr.omega[k] * 0.05
    assert tr.x[k + 1] == pytest.approx(tr.x[k] + (math.cos(phi1) * tr.vx[k] - math.sin(phi1) * tr.vy[k]) * 0.05)
    # first step obeys the 0.4 m/s² ramp: ‖v‖ ≤ 0.02 m/s
    assert math.hypot(tr.vx[0], tr.vy[0]) <= 0.4 * 0.05 + 1e-12 and tr.accel_limited[0]


def test_step_limit_and_wheel_saturation_flag():
    class Fast:
        def reset(self) -> None:
            pass

        def __call__(self, obs: Observation) -> Command:
            return Command(2.0, 0.0, 0.0, mode=3)

    assert isinstance(Fast(), Controller)
    tr = simulate(Fast(), Pose(0, 0, 0), Pose(100, 0, 0), config=RunConfig(max_steps=100))
    assert tr.reason == "time_limit" and tr.n == 101
    assert tr.saturated[-2] and tr.mode[0] == 3
    # top speed is the rim limit along x: |m1| = |m3| = 3000 rpm → vx = 3000/(k·√3/2)
    p = RobotParams()
    assert tr.vx[-2] == pytest.approx(3000 / (p.k * math.sqrt(3) / 2))


def test_bumper_stops_run_and_counts_collision():
    world = World((Circle(1.0, 0.0, 0.2),))
    tr = simulate(PIController(), Pose(0, 0, 0), Pose(2.0, 0, 0), world=world)
    m = compute_metrics(tr)
    assert tr.reason == "contact" and tr.bumper[-1] and m.collisions == 1
    # stopped within one step of first contact at x = 1 − 0.2 − 0.18 = 0.62 m
    assert 0.62 <= tr.x[-1] < 0.62 + 0.3 * 0.05 + 1e-9
    assert m.min_clearance <= 0.0
    # IR1 saw the obstacle coming: at contact its sensor is 0.02 m away → clamped 3.03 V
    assert tr.ir[-1, 0] > 2.5 and np.all(np.diff(tr.ir[-20:, 0]) >= -1e-12)


def test_non_finite_command_is_an_error():
    bad = lambda obs: Command(math.nan, 0.0, 0.0)  # noqa: E731
    bad.reset = lambda: None  # type: ignore[attr-defined]
    with pytest.raises(ValueError, match="non-finite command"):
        simulate(bad, Pose(0, 0, 0), Pose(1, 0, 0))


def test_registry_and_factory():
    @register_controller("test_zero")
    def _zero(params, robot):
        class Zero:
            def reset(self):
                pass

            def __call__(self, obs):
                return Command(0.0, 0.0, 0.0)

        return Zero()

    c = make_controller("test_zero", {})
    assert c(None) == (0.0, 0.0, 0.0, 0)
    with pytest.raises(KeyError, match="unknown controller"):
        make_controller("nope")


def test_metrics_match_table2_definitions():
    tr = simulate(PIController(), Pose(0, 0, 0), Pose(3.5, 2.0, math.radians(20)))
    m = compute_metrics(tr)
    assert m.straight == pytest.approx(4.0311, abs=1e-4)  # √(3.5² + 2²)
    assert m.distance_error_pct == pytest.approx(100 * (m.travelled - m.straight) / m.straight)
    assert m.angle_error_deg == pytest.approx(20 - m.final_phi_deg)
    assert m.collisions == 0 and m.min_clearance == math.inf


def test_shipped_obstacle_scenarios_block_the_straight_path():
    # The PI drives straight; each obstacle scenario must make that run collide or pass
    # within 10 cm, otherwise it would not test avoidance.
    for f in sorted(SCENARIOS.glob("obstacle*.toml")):
        m = compute_metrics(run_scenario(load_scenario(f)))
        assert m.min_clearance < 0.10, f.name


def test_left_obstacle_is_seen_on_the_left():
    tr = run_scenario(load_scenario(SCENARIOS / "obstacle_left_2000_1500_phi40.toml"))
    seen = (tr.ir > 0.7).any(axis=0)  # the paper's 0.7 V "obstacle" threshold
    assert seen[1] and not seen[[0, 7, 8]].any()  # IR2 yes; IR1, IR8, IR9 no


def test_four_metre_run_settles_at_the_default_tolerance():
    # settled: at rest within 5 mm and 0.5° (the scenario's defaults), measured at that pose
    sc = load_scenario(SCENARIOS / "target_3500_2000_phi40.toml")
    tr = run_scenario(sc)
    m = compute_metrics(tr)
    assert tr.reached and m.position_error <= 0.005 and abs(m.angle_error_deg) <= 0.5
    assert math.hypot(tr.vx[-2], tr.vy[-2]) <= 0.01 and abs(tr.omega[-2]) <= math.radians(1.0)
