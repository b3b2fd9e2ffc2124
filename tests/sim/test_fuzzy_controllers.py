"""The paper's fuzzy controllers: eqs. (7)-(9), the Table 2/3 findings, our best controller
(the rule-based navigator of sim/rule_nav.py)."""

import math
from pathlib import Path

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.sim import Observation, Pose, RunConfig, Velocity, compute_metrics, load_scenario, make_controller, run_scenario, simulate
from fuzzydsl.sim.avoidance import Avoidance, AvoidanceParams
from fuzzydsl.sim.fuzzy_pi import FuzzyPI, FuzzyPIParams
from fuzzydsl.sim.rulebases import ANGULAR_POINTS, RULES_DIR, load_rule_base
from fuzzydsl.sim.tuned_pi import TunedPI
from fuzzydsl.sim.reproduce import run_set

SCENARIOS = Path(__file__).resolve().parents[2] / "examples" / "scenarios"


@pytest.fixture(scope="module")
def table2():
    return {round(math.degrees(r.trajectory.target.phi)): r.metrics for r in run_set("table2").runs}


@pytest.fixture(scope="module")
def table3():
    return {round(math.degrees(r.trajectory.target.phi)): r.metrics for r in run_set("table3").runs}


@pytest.fixture(scope="module")
def best():
    return run_set("best").runs


def obs(phi=0.0, x=0.0, y=0.0, ir=None, k=0, target=(3.5, 2.0, 0.0)):
    return Observation(k, k * 0.05, 0.05, x, y, phi, *target, np.full(9, 0.31) if ir is None else ir, False,
                       Velocity(0.0, 0.0, 0.0))


class Const:
    """A rule base stub returning fixed outputs."""

    def __init__(self, **out):
        self.out = out
        self.calls = []

    def evaluate(self, inputs):
        self.calls.append(dict(inputs))
        return dict(self.out)


# ------------------------------------------------------------------ building blocks
def test_tuned_pi_is_eqs_7_to_9():
    # Kp = Kp0 + dKp, Ki = Ki0 + dKi; u = Kp·e + T·Σ Ki·e; the sum only grows on commit.
    a = TunedPI(kp0=0.8, ki0=0.06, e_scale=1.0, ed_scale=0.3)
    u = a.output(-2.0, 0.05, dkp=0.1, dki=-0.02)
    assert (a.kp, a.ki) == pytest.approx((0.9, 0.04))
    assert u == pytest.approx(0.9 * -2.0 + 0.04 * 0.05 * -2.0)
    a.commit(False)
    assert a.integral == 0.0  # saturated: conditional integration keeps the old sum
    a.output(-2.0, 0.05, 0.1, -0.02)
    a.commit(True)
    assert a.integral == pytest.approx(0.04 * 0.05 * -2.0)
    assert a.rate(-1.9, 0.05) == pytest.approx(2.0)
    # Gains never go negative whatever the tuner says.
    a.output(1.0, 0.05, dkp=-5.0, dki=-5.0)
    assert (a.kp, a.ki) == (0.0, 0.0)


def test_fuzzy_pi_feeds_normalised_error_and_rate_to_the_tuner():
    tuner = Const(dKp=0.0, dKi=0.0)
    c = FuzzyPI(FuzzyPIParams(), tuner=tuner)
    c.reset()
    c(obs(x=0.0, y=0.0, phi=0.0, target=(0.5, -3.0, math.pi / 2)))
    ex, ey, ephi = tuner.calls
    assert ex == {"e": -0.5, "ed": 0.0}  # e = (x − x_d)/1 m
    assert ey == {"e": 1.0, "ed": 0.0}  # saturated to [−1, 1]
    assert ephi["e"] == pytest.approx(-0.5)  # −π/2 over π


def test_robot_coupling_sends_the_world_velocity_unrotated():
    tuner = Const(dKp=0.0, dKi=0.0)
    o = obs(phi=math.radians(60), target=(3.5, 0.0, math.radians(60)))
    robot = FuzzyPI(FuzzyPIParams(coupling="robot"), tuner=tuner)(o)
    world = FuzzyPI(FuzzyPIParams(coupling="world"), tuner=tuner)(o)
    assert robot.vx == pytest.approx(0.3) and robot.vy == pytest.approx(0.0)  # +x in the robot frame
    assert world.vx == pytest.approx(0.3 * 0.5) and world.vy == pytest.approx(-0.3 * math.sqrt(3) / 2)


def test_grid_backend_is_the_compiled_lut_and_agrees_with_the_engine():
    from fuzzydsl.compile.lut import LookupTable

    rng = np.random.default_rng(1)
    for fz, n in (("fuzzy_pi.fz", 41), ("angular_pi.fz", ANGULAR_POINTS)):
        system = fuzzydsl.load(RULES_DIR / fz)
        grid = load_rule_base(fz, "grid", n)
        assert isinstance(grid, LookupTable) and grid is load_rule_base(fz, "lut", n)
        # every breakpoint of the terms (multiples of 1/3 on e, ed; 0.5 on d) is a node
        for v in system.inputs:
            bps = {p for t in v.terms for p in t.params if v.low < p < v.high}
            assert all(np.abs(grid.axis(v.name) - p).min() < 1e-12 for p in bps), (fz, v.name)
        pts = {v.name: rng.uniform(v.low, v.high, 500) for v in system.inputs}
        exact = system.evaluate(pts)
        batch = grid.evaluate(pts)
        for o in system.outputs:
            # one scalar point per call, as a control step calls it (the table's scalar path)
            got = np.array([grid.evaluate({k: float(v[i]) for k, v in pts.items()})[o.name] for i in range(500)])
            np.testing.assert_allclose(got, batch[o.name], rtol=0, atol=1e-12 * (o.high - o.low))
            err = np.abs(got - np.asarray(exact[o.name])) / (o.high - o.low)
            # The centroid surface has creases where rules switch, which a multilinear grid
            # rounds off: at most a few % of the range there, far less on average.
            assert err.max() < 0.06 and err.mean() < 0.004, (fz, o.name, err.max(), err.mean())


@pytest.mark.parametrize("name", ["fuzzy_pi", "two_fuzzy_pi", "best"])
def test_engine_and_grid_backends_give_the_same_trajectory(name):
    sc = load_scenario(SCENARIOS / "target_3500_2000_phi40.toml")
    params = {"backend": "engine"}  # best: the nav rule bases (its avoidance base is on the engine already)
    a = run_scenario(sc, make_controller(name, {}, sc.robot_params()))
    b = run_scenario(sc, make_controller(name, params, sc.robot_params()))
    n = min(a.n, b.n)
    dev = np.hypot(a.x[:n] - b.x[:n], a.y[:n] - b.y[:n]).max()
    assert dev < 0.03  # 3 cm over a 4-5 m run
    assert compute_metrics(a).travelled == pytest.approx(compute_metrics(b).travelled, rel=0.01)


def test_avoidance_takes_over_above_0_7_volt_only():
    goal = make_controller("pi", {})
    rules = Const(Vxob=0.1, Vyob=-0.2, Omegaob=0.5)
    av = Avoidance(AvoidanceParams(), goal, rules)
    av.reset()
    ir = np.full(9, 0.31)
    free = av(obs(ir=ir))
    assert free.mode == 0 and not rules.calls
    ir[8] = 0.69  # IR9 just under the paper's threshold
    assert av(obs(ir=ir)).mode == 0
    ir[8] = 0.71
    cmd = av(obs(ir=ir))
    assert cmd.mode == 1 and (cmd.vx, cmd.vy, cmd.omega) == pytest.approx((0.1, -0.2, 0.5))
    assert set(rules.calls[-1]) == {"IR1", "IR2", "IR3", "IR8", "IR9"} and rules.calls[-1]["IR9"] == 0.71
    ir[:] = 0.31
    ir[4] = 2.0  # IR5 looks backwards: not one of the paper's five
    assert av(obs(ir=ir)).mode == 0


def test_blended_avoidance_fades_in_and_out():
    av = Avoidance(AvoidanceParams(blend=True, blend_from=0.5, release=1.0), make_controller("pi", {}),
                   Const(Vxob=0.0, Vyob=0.0, Omegaob=0.0))
    av.reset()
    ir = np.full(9, 0.31)
    ir[0] = 0.6
    assert 0.0 < av.weight(ir, 0.05) < 1.0
    ir[0] = 0.8
    av.w = av.weight(ir, 0.05)
    assert av.w == 1.0
    ir[0] = 0.31
    assert av.weight(ir, 0.05) == pytest.approx(0.95)  # releases at 1 per second


# ------------------------------------------------------------------ the paper's findings
def test_table2_trend_single_fuzzy_pi_travels_farther_as_the_final_angle_grows(table2):
    lengths = [table2[a].travelled for a in (0, 20, 40, 60, 80)]
    assert all(b > a for a, b in zip(lengths, lengths[1:])), lengths
    assert lengths[0] < 1.02 * table2[0].straight  # at 0° it drives (nearly) straight
    assert lengths[4] > 3 * table2[80].straight  # and at 80° it spirals (paper: 15.4 m for 4.0 m)
    # Measured at rest, not when a 20 mm / 2° band is first crossed: the section-3 controller
    # ends within a few cm of the target but does not settle within 5 mm / 0.5° at every angle
    # (its tuned Kp falls to ~0 near zero error); whatever it does, it ends near the target.
    assert all(m.reason in ("settled", "stalled") and m.position_error < 0.05 for m in table2.values())


def test_table3_two_controllers_shorten_the_path(table2, table3):
    for a in (40, 60, 80):
        assert table3[a].travelled < table2[a].travelled, a
    assert all(m.reason in ("settled", "stalled") and m.position_error < 0.05 for m in table3.values())


def test_the_coupling_is_what_bends_the_path():
    # Same controller, the world-frame output rotated properly: the 80° run is straight.
    sc = load_scenario(SCENARIOS / "target_3500_2000_phi80.toml")
    m = compute_metrics(run_scenario(sc, make_controller("fuzzy_pi", {"coupling": "world"})))
    assert m.position_error < 0.05 and m.travelled < 1.02 * m.straight


# ------------------------------------------------------------------ beating the paper
def test_best_meets_its_bounds_on_the_targets_and_quadrants(best):
    free = [r for r in best if not r.obstacles]
    assert len(free) == 9
    for r in free:
        m = r.metrics
        assert m.reached, r.scenario
        assert abs(m.angle_error_deg) <= 0.5, r.scenario
        assert m.travelled <= 1.01 * m.straight, r.scenario


def test_best_passes_the_obstacle_scenarios_with_5_cm_clearance(best):
    obst = [r for r in best if r.obstacles]
    assert len(obst) == 3
    for r in obst:
        m = r.metrics
        assert m.reached and m.collisions == 0 and m.min_clearance >= 0.05, (r.scenario, m)


def test_paper_avoidance_passes_the_obstacle_scenarios_without_collision():
    for r in run_set("obstacles").runs:
        assert r.metrics.reached and r.metrics.collisions == 0, r.scenario


def test_best_with_noisy_sensors():
    # 0.5 % IR noise (Webots Sharp model) must not break the obstacle runs.
    from fuzzydsl.sim.scenario import SensorSpec

    for f in ("obstacles_two_2500_2000_phi30.toml", "obstacles_three_2500_2000_phi30.toml"):
        base = load_scenario(SCENARIOS / f)
        sc = base.model_copy(update={"sensors": SensorSpec(noise=True, seed=3)})
        m = compute_metrics(run_scenario(sc, make_controller("best", {})))
        assert m.reached and m.collisions == 0 and m.min_clearance >= 0.05, f


def test_straight_controller_handles_a_pure_rotation():
    tr = simulate(make_controller("straight", {}), Pose(0, 0, 0), Pose(0, 0, math.radians(90)),
                  config=RunConfig(max_steps=600))
    assert tr.reached


def test_lut_backend_gives_the_engine_trajectory():
    sc = load_scenario(SCENARIOS / "target_3500_2000_phi40.toml")
    a = run_scenario(sc, make_controller("two_fuzzy_pi", {"backend": "engine"}, sc.robot_params()))
    b = run_scenario(sc, make_controller("two_fuzzy_pi", {"backend": "lut"}, sc.robot_params()))
    n = min(a.n, b.n)
    assert np.hypot(a.x[:n] - b.x[:n], a.y[:n] - b.y[:n]).max() < 0.03
