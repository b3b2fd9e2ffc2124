"""Lockstep simulation: batched = one at a time (bit for bit), batched controllers = the one-run
classes, continuous clearance, beam cones, perturbations, scenario inf/NaN refusal."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzydsl.sim import (
    Perturbation,
    Pose,
    RobotParams,
    Run,
    RunConfig,
    SensorModel,
    make_batch_controller,
    make_controller,
    simulate_runs,
)
from fuzzydsl.sim.batch import BatchObservation, ScalarBatch
from fuzzydsl.sim.scene import Scene
from fuzzydsl.sim.scenario import ScenarioError, parse_scenario
from fuzzydsl.sim.world import Circle, Polygon, World


def same(a, b) -> bool:
    """Every field identical, bit for bit (NaN equal to NaN)."""
    da, db = a.as_dict(), b.as_dict()
    return da.keys() == db.keys() and all(
        (isinstance(v, float) and math.isnan(v) and math.isnan(db[k])) or v == db[k] and
        (not isinstance(v, float) or math.copysign(1, v) == math.copysign(1, db[k])) for k, v in da.items())


def random_runs(rng: np.random.Generator, n: int, max_steps: int = 400) -> list[Run]:
    runs = []
    for i in range(n):
        d, b = rng.uniform(0.5, 3.0), rng.uniform(-math.pi, math.pi)
        tx, ty = d * math.cos(b), d * math.sin(b)
        obst: list = []
        for _ in range(int(rng.integers(0, 4))):
            s = rng.uniform(0.3, 0.7)
            cx, cy = s * tx + rng.normal(0, 0.3), s * ty + rng.normal(0, 0.3)
            if math.hypot(cx, cy) < 0.5 or math.hypot(cx - tx, cy - ty) < 0.5:
                continue
            if rng.random() < 0.5:
                obst.append(Circle(cx, cy, rng.uniform(0.05, 0.2)))
            else:
                h = rng.uniform(0.05, 0.15)
                obst.append(Polygon(((cx - h, cy - h), (cx + h, cy - h), (cx + h, cy + h), (cx - h, cy + h))))
        runs.append(Run(
            start=Pose(0.0, 0.0, rng.uniform(-math.pi, math.pi)),
            target=Pose(tx, ty, rng.uniform(-math.pi, math.pi)),
            world=World(tuple(obst)),
            config=RunConfig(max_steps=int(rng.integers(50, max_steps))),
            sensors=SensorModel(rays=int(rng.integers(1, 6)), aperture=math.radians(rng.uniform(0, 20)),
                                noise=float(rng.choice([0.0, 0.005, 0.02]))),
            perturbation=Perturbation(tuple(rng.normal(0, 0.01, 3)), int(rng.integers(0, 3))),
            seed=int(rng.integers(0, 2**63)),
        ))
    return runs


@pytest.mark.parametrize("name", ["best", "two_fuzzy_pi", "pi"])
def test_batched_equals_one_at_a_time_bit_for_bit(name):
    rng = np.random.default_rng(14)
    runs = random_runs(rng, 12)
    params = RobotParams(accel_frame=str(rng.choice(["body", "world"])))
    together = simulate_runs(make_batch_controller(name, {}, params), runs, params)
    for run, (m, _) in zip(runs, together):
        (alone, _), = simulate_runs(make_batch_controller(name, {}, params), [run], params)
        assert same(alone, m), (alone, m)


def test_recorded_trajectory_is_the_same_run():
    rng = np.random.default_rng(3)
    runs = random_runs(rng, 4)
    ctrl = make_batch_controller("best", {})
    a = simulate_runs(ctrl, runs, record=True)
    b = simulate_runs(make_batch_controller("best", {}), runs, record=False)
    for (ma, tr), (mb, _) in zip(a, b):
        assert tr is not None and tr.n == ma.steps + 1
        assert same(ma, mb)
        # the online path length is the recorded poses' path length
        assert ma.travelled == pytest.approx(float(np.hypot(np.diff(tr.x), np.diff(tr.y)).sum()), rel=1e-12, abs=1e-12)
        assert (ma.final_x, ma.final_y) == (tr.x[-1], tr.y[-1])


@pytest.mark.parametrize("name", ["pi", "fuzzy_pi", "two_fuzzy_pi", "straight", "best", "avoidance"])
def test_batched_controllers_follow_the_one_run_classes(name):
    # Same observations into both forms, step by step (a fixed random walk of poses and IR).
    rng = np.random.default_rng(7)
    n, steps = 6, 60
    params = {"coupling": "lag"} if name == "fuzzy_pi" else {}
    batch = make_batch_controller(name, params)
    batch.reset(n)
    ones = [make_controller(name, params) for _ in range(n)]
    for c in ones:
        c.reset()
    ref = ScalarBatch(lambda: None)
    ref.ctrls = ones
    x, y, phi = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n)
    tx, ty, tp = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n)
    for k in range(steps):
        ir = np.where(rng.random((n, 9)) < 0.3, rng.uniform(0.3, 3.0, (n, 9)), 0.31)
        obs = BatchObservation(k, k * 0.05, 0.05, x, y, phi, tx, ty, tp, ir, np.zeros(n, bool), np.zeros((n, 3)))
        got, want = batch(obs), ref(obs)
        for g, w in zip(got, want):
            np.testing.assert_allclose(g, w, rtol=1e-9, atol=1e-9)
        x, y, phi = x + 0.05 * got[0], y + 0.05 * got[1], phi + 0.05 * got[2]


def test_finished_runs_drop_out_and_keep_their_own_numbers():
    # A run that settles at once (start = target) next to long ones: 0 steps, metrics at the start.
    runs = [Run(Pose(1, 1, 0.5), Pose(1, 1, 0.5)), Run(Pose(0, 0, 0), Pose(2, 0, 0))]
    (m0, _), (m1, _) = simulate_runs(make_batch_controller("best", {}), runs)
    assert m0.reason == "settled" and m0.steps == 0 and m0.travelled == 0.0
    assert m1.steps > 100


def test_continuous_clearance_sees_between_samples():
    # A thin wall the robot would jump over between two samples is still a collision.
    rng = np.random.default_rng(0)
    for _ in range(200):
        ax, ay, bx, by = rng.uniform(-1, 1, 4)
        w = World((Circle(*rng.uniform(-1, 1, 2), rng.uniform(0.01, 0.3)),
                   Polygon(tuple(map(tuple, rng.uniform(-1, 1, (3, 2)))))))
        sc = Scene.of([w])
        got = sc.segment_clearance(np.array([ax]), np.array([ay]), np.array([bx]), np.array([by]))[0]
        t = np.linspace(0, 1, 20001)
        pts = np.column_stack([ax + t * (bx - ax), ay + t * (by - ay)])
        dense = w.clearance(pts).min()
        # outside: the exact minimum, at most the dense samples' and within a sample spacing of
        # it; a segment into an obstacle: <= 0 (depth only at the ends)
        step = math.hypot(bx - ax, by - ay) / 20000
        if dense > 0:
            assert got <= dense + 1e-12 and got >= dense - step - 1e-9
        else:
            assert got <= 0.0


def test_beam_cone_sees_a_post_between_two_single_rays():
    # A thin post 15° off IR1's axis, 0.2 m from the sensor: one ray misses it, a 45° cone does not.
    body = RobotParams().body_radius
    a = math.radians(15)
    post = Circle(body + 0.2 * math.cos(a), 0.2 * math.sin(a), 0.01)
    run = lambda model: Run(Pose(0, 0, 0), Pose(0, 0, 0), World((post,)), RunConfig(max_steps=0), model)  # noqa: E731
    from fuzzydsl.sim.batch import FLOOR_VOLTAGE  # noqa: F401
    seen = {}
    for rays, ap in ((1, 0.0), (9, math.radians(45))):
        (m, tr), = simulate_runs(make_batch_controller("pi", {}), [run(SensorModel(rays, ap))], record=True)
        seen[rays] = tr.ir[0]
    assert seen[1][0] == pytest.approx(0.31) and seen[9][0] > 0.5


def test_wheel_radius_error_makes_odometry_drift():
    p = RobotParams()
    base = Run(Pose(0, 0, 0), Pose(2, 0, 0), config=RunConfig(stall_time=2.0))
    bent = Run(Pose(0, 0, 0), Pose(2, 0, 0), config=RunConfig(stall_time=2.0),
               perturbation=Perturbation((0.02, 0.0, 0.0)))
    (m0, _), (m1, _) = simulate_runs(make_batch_controller("pi", {}), [base, bent], p)
    assert m0.reached and not m1.reached and m1.position_error > 0.005


def test_latency_delays_the_first_motion():
    (m, tr), = simulate_runs(make_batch_controller("pi", {}), [Run(Pose(0, 0, 0), Pose(1, 0, 0),
                             config=RunConfig(max_steps=10), perturbation=Perturbation(latency=3))], record=True)
    assert np.all(tr.vx[:3] == 0.0) and tr.vx[3] > 0.0


@pytest.mark.parametrize("frame", ["body", "world"])
def test_acceleration_limit_holds_in_its_frame(frame):
    p = RobotParams(accel_frame=frame)
    (m, tr), = simulate_runs(make_batch_controller("best", {}), [Run(Pose(0, 0, 0), Pose(2, 1, 2.5))], p, record=True)
    dt = 0.05
    vx, vy, w = tr.vx[:-1], tr.vy[:-1], tr.omega[:-1]
    if frame == "body":
        dv = np.hypot(np.diff(vx, prepend=0), np.diff(vy, prepend=0))
    else:
        ph = tr.phi[1:]
        wx, wy = np.cos(ph) * vx - np.sin(ph) * vy, np.sin(ph) * vx + np.cos(ph) * vy
        dv = np.hypot(np.diff(wx, prepend=0), np.diff(wy, prepend=0))
    # body: exact; world: the limit uses the last turn ω·T, the record the executed one
    assert dv.max() <= p.max_accel * dt * (1 + 1e-9) + (0 if frame == "body" else 2e-3)


SCEN = """
[target]
x = 1000.0
y = 0.0
phi = 0.0
{extra}
"""


@pytest.mark.parametrize("extra, key, line", [
    ("[simulation.tolerance]\nposition = inf", "simulation.tolerance.position", 7),
    ("[simulation.tolerance]\nangle = nan", "simulation.tolerance.angle", 7),
    ("[[obstacles]]\ntype = \"circle\"\nx = nan\ny = 0.0\nradius = 100.0", "obstacles[0].x", 8),
    ("[[obstacles]]\ntype = \"polygon\"\nvertices = [[0, 0], [1, inf], [2, 0]]", "obstacles[0].vertices", 8),
])
def test_infinite_tolerance_and_nan_obstacles_are_located_errors(extra, key, line):
    with pytest.raises(ScenarioError) as ei:
        parse_scenario(SCEN.format(extra=extra), source="s.toml")
    msg = str(ei.value)
    assert f"s.toml:{line}:1: {key}" in msg and "finite" in msg and "^" in msg


@settings(max_examples=30, deadline=None)
@given(st.floats(allow_nan=False, allow_infinity=False, min_value=-50, max_value=50),
       st.floats(min_value=0.001, max_value=0.5))
def test_noise_is_a_pure_function_of_seed_step_channel(seed_f, sigma):
    from fuzzydsl.sim.noise import standard_normal

    seeds = np.array([abs(int(seed_f * 1e6)), 7, 2**63 + 5], dtype=np.uint64)
    a = standard_normal(seeds, 11, 9)
    b = standard_normal(seeds[::-1].copy(), 11, 9)[::-1]
    assert np.array_equal(a, b) and np.isfinite(a).all()
    assert not np.array_equal(a, standard_normal(seeds, 12, 9))
