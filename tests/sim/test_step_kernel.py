"""The lockstep step in C (sim/step_kernel.c) = the numpy step, bit for bit, and the C table
interpolation = the table's own: on random runs and tables, not on cases chosen to pass."""

import contextlib
import math
import os
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzydsl.compile.lut import LookupTable
from fuzzydsl.sim import RobotParams, make_batch_controller, simulate_runs, step_native
from fuzzydsl.sim.lut_native import table_kernel
from fuzzydsl.sim.rulebases import ANGULAR_POINTS, load_rule_base
from fuzzydsl.sim.runs import wrap

sys.path.insert(0, str(Path(__file__).parent))
from test_batch import random_runs, same  # noqa: E402

lib = step_native.load()
pytestmark = pytest.mark.skipif(lib is None, reason="no C compiler: the numpy step runs")

@contextlib.contextmanager
def _threads(value: str):
    old = os.environ.get("FUZZYDSL_SIM_THREADS")
    os.environ["FUZZYDSL_SIM_THREADS"] = f"{value},1" if value else ""  # one robot per thread allowed
    try:
        yield
    finally:
        if old is None:
            del os.environ["FUZZYDSL_SIM_THREADS"]
        else:
            os.environ["FUZZYDSL_SIM_THREADS"] = old


FIELDS = ("t", "x", "y", "phi", "vx", "vy", "omega", "cmd_vx", "cmd_vy", "cmd_omega", "wheel_rpm", "ir",
          "bumper", "mode", "saturated", "accel_limited")


def identical(a: np.ndarray, b: np.ndarray) -> bool:
    """Same values and, for floats, same signs of zero (NaN equal to NaN)."""
    if a.shape != b.shape or not np.array_equal(a, b, equal_nan=a.dtype.kind == "f"):
        return False
    return a.dtype.kind != "f" or bool(np.array_equal(np.signbit(a), np.signbit(b)))


def test_the_c_step_is_what_simulate_runs_takes_by_default(monkeypatch):
    from fuzzydsl.sim import batch_native

    called = []
    real = batch_native.simulate
    monkeypatch.setattr(batch_native, "simulate", lambda *a, **k: called.append(1) or real(*a, **k))
    rng = np.random.default_rng(1)
    simulate_runs(make_batch_controller("pi", {}), random_runs(rng, 2, 60))
    assert called


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), name=st.sampled_from(["best", "pi", "straight", "two_fuzzy_pi"]),
       frame=st.sampled_from(["body", "world"]), rpm=st.sampled_from([None, 3000.0, 900.0]),
       accel=st.sampled_from([(0.4, math.pi), (None, math.pi), (0.4, None), (None, None)]),
       body=st.sampled_from([0.18, 0.2, 0.225]), threads=st.sampled_from(["", "2", "3"]))
def test_c_step_equals_numpy_step_bit_for_bit(seed, name, frame, rpm, accel, body, threads):
    rng = np.random.default_rng(seed)
    runs = random_runs(rng, int(rng.integers(1, 9)), 300)
    params = RobotParams(accel_frame=frame, max_motor_rpm=rpm, max_accel=accel[0], max_angular_accel=accel[1],
                         body_radius=body)
    a = simulate_runs(make_batch_controller(name, {}, params), runs, params, record=True, kernel="numpy")
    with _threads(threads):  # the C's per-robot loops split between threads
        b = simulate_runs(make_batch_controller(name, {}, params), runs, params, record=True, kernel="c")
    for (ma, ta), (mb, tb) in zip(a, b):
        assert same(ma, mb), (ma, mb)
        for f in FIELDS:
            assert identical(getattr(ta, f), getattr(tb, f)), f


def test_c_step_equals_numpy_step_on_settling_runs():
    # free-space runs long enough to settle (the random scenes above mostly time out or touch)
    from fuzzydsl.sim import Pose, Run

    rng = np.random.default_rng(5)
    runs = [Run(Pose(0, 0, rng.uniform(-3, 3)), Pose(*rng.uniform(-3, 3, 2), rng.uniform(-3, 3)))
            for _ in range(6)]
    a = simulate_runs(make_batch_controller("straight", {}), runs, kernel="numpy")
    b = simulate_runs(make_batch_controller("straight", {}), runs, kernel="c")
    assert {m.reason for m, _ in a} == {"settled"}
    assert all(same(ma, mb) for (ma, _), (mb, _) in zip(a, b))


def test_wrap_fast_paths_equal_numpy():
    two_pi = 2 * math.pi
    edges = [0.0, -0.0, math.pi, -math.pi, two_pi, -two_pi, 2 * two_pi, 3 * math.pi, -3 * math.pi]
    near = [np.nextafter(v, s) for v in edges for s in (-np.inf, np.inf)]
    rng = np.random.default_rng(0)
    a = np.concatenate([edges, near, rng.uniform(-30, 30, 20000), rng.uniform(-4, 4, 20000),
                        [np.inf, -np.inf, np.nan, 1e300, -1e300]]).astype(np.float64)
    out = np.empty_like(a)
    lib.fz_sim_wrap(a.shape[0], a.ctypes.data, out.ctypes.data)
    with np.errstate(invalid="ignore"):  # inf % 2π is NaN in both
        assert identical(out, wrap(a))


def _random_table(rng: np.random.Generator, d: int) -> LookupTable:
    size = [int(rng.integers(2, 9)) for _ in range(d)]
    low = rng.uniform(-2, 0, d)
    high = low + rng.uniform(0.5, 3, d)
    axes = []
    for lo, hi, n in zip(low, high, size):
        if rng.random() < 0.5:
            axes.append(np.linspace(lo, hi, n))
        else:
            inner = np.sort(rng.uniform(lo, hi, n - 2))
            axes.append(np.concatenate([[lo], inner, [hi]]))
    k = int(rng.integers(1, 4))
    values = rng.normal(0, 1, (*size, k))
    return LookupTable(values, low, high, np.ones(d, bool), tuple(f"x{i}" for i in range(d)),
                       tuple(f"y{j}" for j in range(k)), np.full(k, -5.0), np.full(k, 5.0), np.zeros(k),
                       axes=axes)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), d=st.integers(1, 5))
def test_c_table_interpolation_is_the_tables_own(seed, d):
    rng = np.random.default_rng(seed)
    t = _random_table(rng, d)
    kern = table_kernel(t)
    assert kern is not None
    n = 500
    X = np.stack([rng.uniform(lo, hi, n) for lo, hi in zip(t.low, t.high)])
    for i in range(d):  # on nodes and at the ends, where the cell search has its edge cases
        X[i, :60] = t.axes[i][rng.integers(0, len(t.axes[i]), 60)]
        X[i, 60:70], X[i, 70:80] = t.low[i], t.high[i]
    assert identical(kern(X), t.evaluate_array(X))


@pytest.mark.parametrize("name, points", [("fuzzy_pi.fz", 41), ("angular_pi.fz", ANGULAR_POINTS)])
def test_c_table_interpolation_on_the_shipped_tuners(name, points):
    t = load_rule_base(name, "lut", points)
    rng = np.random.default_rng(2)
    X = np.stack([rng.uniform(lo, hi, 20000) for lo, hi in zip(t.low, t.high)])
    kern = table_kernel(t)
    assert kern is not None and identical(kern(X), t.evaluate_array(X))


def _numpy_form(ctrl):
    """The same controller with its C step switched off (``best_geometric`` holds ``straight``
    as goal; ``best`` is the rule-based navigator since issue 15, with no C step)."""
    goal = getattr(ctrl, "goal", ctrl)
    assert goal.native is not None
    goal.native = None
    return ctrl


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), turn_from=st.sampled_from([0.0, 0.5, 0.9]),
       finish=st.sampled_from([0.85, 0.3, 1.0]))
def test_c_straight_controller_equals_numpy_step_by_step(seed, turn_from, finish):
    from fuzzydsl.sim.batch_api import BatchObservation

    rng = np.random.default_rng(seed)
    n, params = 7, {"turn_from": turn_from, "finish": finish}
    c, ref = make_batch_controller("straight", params), _numpy_form(make_batch_controller("straight", params))
    c.reset(n)
    ref.reset(n)
    x, y, phi = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n)
    tx, ty, tp = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n)
    tx[0], ty[0] = x[0], y[0]  # at the target from the start: d = 0, d0 = 0
    tx[1], ty[1] = x[1] + 4e-4, y[1]  # a start distance under 1 mm
    for k in range(80):
        hold = rng.random(n) < 0.2
        c.hold, ref.hold = hold.copy(), hold.copy()
        obs = BatchObservation(k, k * 0.05, 0.05, x.copy(), y.copy(), phi.copy(), tx, ty, tp, np.full((n, 9), 0.31),
                               np.zeros(n, bool), np.zeros((n, 3)))
        got, want = c(obs), ref(obs)
        for g, w in zip(got, want):
            assert identical(np.asarray(g), np.asarray(w)), k
        for a, b in ((c.lin, ref.lin), (c.ang.pi, ref.ang.pi)):
            assert all(identical(np.asarray(getattr(a, f)), np.asarray(getattr(b, f))) for f in a._fields)
        assert all(identical(np.asarray(getattr(c, f)), np.asarray(getattr(ref, f))) for f in c._fields)
        x = x + 0.05 * got[0] + rng.normal(0, 0.01, n)
        y = y + 0.05 * got[1] + rng.normal(0, 0.01, n)
        phi = phi + 0.05 * got[2]
        if k == 40:  # runs drop out of the batch
            keep = rng.random(n) < 0.7
            keep[:2] = True
            c.keep(keep)
            ref.keep(keep)
            x, y, phi, tx, ty, tp = (a[keep] for a in (x, y, phi, tx, ty, tp))
            n = int(keep.sum())


@pytest.mark.parametrize("name", ["straight", "best_geometric"])
def test_runs_with_the_c_controller_equal_runs_with_the_numpy_one(name):
    rng = np.random.default_rng(11)
    runs = random_runs(rng, 8, 400)
    a = simulate_runs(make_batch_controller(name, {}), runs)
    b = simulate_runs(_numpy_form(make_batch_controller(name, {})), runs, kernel="numpy")
    assert all(same(ma, mb) for (ma, _), (mb, _) in zip(a, b))


class _Seen:
    """An inner controller that keeps the IR voltages it was given."""

    def reset(self, n):
        self.ir = None

    def keep(self, mask):
        pass

    def __call__(self, obs):
        self.ir = obs.ir
        z = np.zeros(obs.n)
        return z, z, z, np.zeros(obs.n, dtype=np.int64)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), points=st.integers(1, 12), n=st.integers(1, 9),
       threads=st.sampled_from(["", "2", "4"]))
def test_c_ir_memory_equals_numpy_form_step_by_step(seed, points, n, threads):
    from fuzzydsl.sim.batch_api import BatchObservation
    from fuzzydsl.sim.ir_memory import SEEN_VOLTAGE, BatchIRMemory

    rng = np.random.default_rng(seed)
    c, ref = BatchIRMemory(_Seen(), 0.18, points), BatchIRMemory(_Seen(), 0.18, points)
    assert c.native is not None
    ref.native = None
    c.reset(n)
    ref.reset(n)
    x, y, phi = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(-4, 4, n)
    for k in range(40):
        # readings: the floor (with noise under it too), hits, the memory threshold itself, the
        # API table's ends and beyond
        ir = rng.choice([0.31, 0.29, SEEN_VOLTAGE, 0.30, 2.55, 3.1], (n, 9))
        ir = np.where(rng.random((n, 9)) < 0.5, rng.uniform(0.25, 3.1, (n, 9)), ir)
        obs = BatchObservation(k, k * 0.05, 0.05, x.copy(), y.copy(), phi.copy(), x, y, phi, ir,
                               np.zeros(n, bool), np.zeros((n, 3)))
        with _threads(threads):
            step_native.set_threads(lib)
            c(obs)
        step_native.set_threads(lib)
        ref(obs)
        assert identical(c.inner.ir, ref.inner.ir), k
        for f in ("px", "py", "valid", "slot"):
            assert identical(getattr(c, f), getattr(ref, f)), (k, f)
        x, y = x + rng.normal(0, 0.05, n), y + rng.normal(0, 0.05, n)
        phi = phi + rng.normal(0, 0.5, n)
        if k == 20 and n > 1:  # runs drop out
            keep = rng.random(n) < 0.6
            keep[0] = True
            c.keep(keep)
            ref.keep(keep)
            x, y, phi, n = x[keep], y[keep], phi[keep], int(keep.sum())


def test_runs_with_the_c_ir_memory_equal_runs_with_the_numpy_one():
    rng = np.random.default_rng(12)
    runs = random_runs(rng, 10, 400)
    a = make_batch_controller("best", {})
    b = make_batch_controller("best", {})
    b.native = None
    ra, rb = simulate_runs(a, runs), simulate_runs(b, runs, kernel="numpy")
    assert all(same(ma, mb) for (ma, _), (mb, _) in zip(ra, rb))


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_c_sensing_equals_numpy_with_obstacles_at_the_edge_of_range(seed):
    # The C skips the rays of a sensor whose obstacles all lie beyond its range or outside its
    # cone of rays: circles placed around the range limit (within microns to millimetres of
    # it, either side) and within range, by a robot that turns on the spot, so every sensor's
    # cone sweeps past them.
    from fuzzydsl.sim import Pose, Run, RunConfig, SensorModel
    from fuzzydsl.sim.sensors import MAX_RANGE_M
    from fuzzydsl.sim.world import Circle, World

    rng = np.random.default_rng(seed)
    runs = []
    for _ in range(4):
        obst = []
        for _ in range(int(rng.integers(1, 4))):
            rad, b = rng.uniform(0.02, 0.2), rng.uniform(-math.pi, math.pi)
            dist = 0.18 + MAX_RANGE_M + rad + rng.choice([-1, 1]) * 10.0 ** rng.uniform(-7, -2.5)
            if rng.random() < 0.5:  # well within range: the cones sweep past it (their edges)
                dist = rng.uniform(0.18 + rad + 0.01, 0.18 + MAX_RANGE_M)
            obst.append(Circle(dist * math.cos(b), dist * math.sin(b), rad))
        runs.append(Run(Pose(0, 0, 0), Pose(0, 0, rng.uniform(-3, 3)), World(tuple(obst)), RunConfig(max_steps=120),
                        SensorModel(rays=int(rng.integers(1, 6)), aperture=math.radians(rng.uniform(0, 20)))))
    a = simulate_runs(make_batch_controller("straight", {}), runs, record=True, kernel="numpy")
    b = simulate_runs(make_batch_controller("straight", {}), runs, record=True, kernel="c")
    for (ma, ta), (mb, tb) in zip(a, b):
        assert same(ma, mb)
        assert identical(ta.ir, tb.ir)


def test_hypot_comparison_fast_path_equals_numpy():
    # hypot(a, b) <= t decided from a*a + b*b where that is certain: at t within ulps of hypot
    # (both sides), at t = hypot exactly, tiny and huge magnitudes, zeros, inf and NaN
    rng = np.random.default_rng(4)
    n = 40000
    a = rng.normal(0, 1, n) * 10.0 ** rng.uniform(-160, 160, n)
    b = np.where(rng.random(n) < 0.1, 0.0, rng.normal(0, 1, n) * 10.0 ** rng.uniform(-160, 160, n))
    b = np.where(rng.random(n) < 0.3, a * rng.uniform(-2, 2, n), b)
    h = np.hypot(a, b)
    steps = rng.integers(-4, 5, n)
    t = h.copy()
    for i in range(n):
        for _ in range(abs(int(steps[i]))):
            t[i] = np.nextafter(t[i], np.inf if steps[i] > 0 else -np.inf)
    t = np.where(rng.random(n) < 0.2, h * rng.uniform(0.5, 2, n), t)
    special = np.array([0.0, -0.0, np.inf, -np.inf, np.nan, 1e-320, 1e308])
    a = np.concatenate([a, np.repeat(special, 49)])
    b = np.concatenate([b, np.tile(np.repeat(special, 7), 7)])
    t = np.concatenate([t, np.tile(special, 49)])
    out = np.empty(a.shape[0], dtype=np.uint8)
    lib.fz_sim_hypot_le(a.shape[0], a.ctypes.data, b.ctypes.data, t.ctypes.data, out.ctypes.data)
    assert np.array_equal(out.astype(bool), np.hypot(a, b) <= t)


def _three_call(monkeypatch):
    """Switch off the whole-step C loop: the controller then runs by the step's three calls."""
    from fuzzydsl.sim.straight import BatchStraight

    monkeypatch.setattr(BatchStraight, "lockstep_kernel", lambda self: None)


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), frame=st.sampled_from(["body", "world"]),
       rpm=st.sampled_from([None, 3000.0, 900.0]),
       accel=st.sampled_from([(0.4, math.pi), (None, math.pi), (0.4, None), (None, None)]),
       params=st.sampled_from([{}, {"turn_from": 0.5}, {"finish": 0.3, "kp0": 2.0}]),
       threads=st.sampled_from(["", "1", "2", "3"]))
def test_whole_step_c_loop_equals_numpy_step(seed, frame, rpm, accel, params, threads):
    # random scenes with obstacles, noise, wheel-radius error (odometry off the true pose),
    # latency, mixed stop rules; and free-space runs that settle
    from fuzzydsl.sim import Pose, Run

    rng = np.random.default_rng(seed)
    runs = random_runs(rng, int(rng.integers(1, 12)), 500)
    runs += [Run(Pose(0, 0, rng.uniform(-3, 3)), Pose(*rng.uniform(-3, 3, 2), rng.uniform(-3, 3)))
             for _ in range(int(rng.integers(0, 5)))]
    robot = RobotParams(accel_frame=frame, max_motor_rpm=rpm, max_accel=accel[0], max_angular_accel=accel[1])
    order_a: list = []
    order_b: list = []
    a = simulate_runs(make_batch_controller("straight", params, robot), runs, robot, kernel="numpy",
                      on_finish=lambda i, m: order_a.append((i, m.steps)))
    with _threads(threads):  # the C loop's robots split between threads (none: its default)
        b = simulate_runs(make_batch_controller("straight", params, robot), runs, robot,
                          on_finish=lambda i, m: order_b.append((i, m.steps)))
    assert all(same(ma, mb) for (ma, _), (mb, _) in zip(a, b))
    assert order_a == order_b


def test_whole_step_c_loop_is_taken_and_equals_the_three_call_step(monkeypatch):
    calls = []
    real = lib.fz_sim_run_straight
    monkeypatch.setattr(lib, "fz_sim_run_straight", lambda *a: calls.append(1) or real(*a))
    rng = np.random.default_rng(8)
    runs = random_runs(rng, 10, 300)
    fused = simulate_runs(make_batch_controller("straight", {}), runs)
    assert calls
    n_calls = len(calls)
    _three_call(monkeypatch)
    three = simulate_runs(make_batch_controller("straight", {}), runs)
    assert len(calls) == n_calls  # switched off
    assert all(same(ma, mb) for (ma, _), (mb, _) in zip(fused, three))
    # recording takes the three calls too (the trajectory needs every step's arrays)
    simulate_runs(make_batch_controller("straight", {}), runs[:2], record=True)
    assert len(calls) == n_calls


def _error(runs, **kw):
    try:
        simulate_runs(make_batch_controller("straight", {}), runs, **kw)
    except Exception as e:  # noqa: BLE001  (the numpy step's own error, whatever its type)
        return f"{type(e).__name__}: {e}"
    return None


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # the overflow, in numpy's step
@pytest.mark.parametrize("threads", ["1", "2"])
@pytest.mark.parametrize("bad", ["nan_target", "overflow"])
def test_whole_step_c_loop_fails_as_the_numpy_step_does(bad, threads):
    # a non-finite observation (the C hands the step back) and a finite one whose command is
    # not finite (the C stops at it): the same error, naming the same run and step
    from fuzzydsl.sim import Pose, Run

    rng = np.random.default_rng(9)
    runs = random_runs(rng, 5, 200)
    if bad == "nan_target":
        runs.insert(2, Run(Pose(0, 0, 0), Pose(1.0, float("nan"), 0.0)))
    else:
        runs.insert(3, Run(Pose(1e308, 0, 0), Pose(-1e308, 0.0, 0.0)))
    want = _error(runs, kernel="numpy")
    assert want is not None and ("non-finite command" in want or "NaN" in want)
    with _threads(threads):  # two: the threaded block is undone and run again on one thread
        assert _error(runs) == want


@pytest.mark.parametrize("threads", ["1", "2"])
def test_whole_step_c_loop_hands_a_non_finite_observation_to_the_step_by_step_loop(threads):
    # a run with a NaN target that ends at once (time limit 0): the C refuses its observation,
    # the step-by-step loop drops it before the controller sees it, and the others carry on;
    # on two threads the other share's block is undone first
    from fuzzydsl.sim import Pose, Run, RunConfig

    rng = np.random.default_rng(10)
    # four runs that end at step 0 among eight: enough for both loops to drop them at once
    runs = random_runs(rng, 4, 300) + [Run(Pose(1, 1, 0.5), Pose(1, 1, 0.5)) for _ in range(3)]
    runs.insert(5, Run(Pose(0, 0, 0), Pose(1.0, float("nan"), 0.0), config=RunConfig(max_steps=0)))
    a = simulate_runs(make_batch_controller("straight", {}), runs, kernel="numpy")
    with _threads(threads):
        b = simulate_runs(make_batch_controller("straight", {}), runs)
    assert a[5][0].reason == "time_limit"
    assert all(same(ma, mb) for (ma, _), (mb, _) in zip(a, b))


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), points=st.integers(1, 48))
def test_c_ir_recall_on_sector_borders_equals_numpy(seed, points):
    # remembered points exactly on, and within a few ulps to micro-radians of, the sector borders
    # (where the C's sector test hands over to atan2), at the robot's centre, inside the body,
    # at the range limit; repeated distances (ties of the nearest)
    from fuzzydsl.sim.batch_api import BatchObservation
    from fuzzydsl.sim.ir_memory import _SECTOR, BatchIRMemory
    from fuzzydsl.sim.sensors import MAX_RANGE_M

    rng = np.random.default_rng(seed)
    n = 6
    c, ref = BatchIRMemory(_Seen(), 0.18, points), BatchIRMemory(_Seen(), 0.18, points)
    ref.native = None
    c.reset(n)
    ref.reset(n)
    x, y, phi = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(-math.pi, math.pi, n)
    phi[0] = 0.0
    border = (rng.integers(-9, 10, (n, points)) + 0.5) * _SECTOR + phi[:, None]
    off = rng.choice([0.0, 1e-16, -1e-16, 1e-13, -1e-13, 1e-11, -1e-11, 1e-6, 0.3], (n, points))
    ang = border + off
    dist = rng.choice([0.0, 0.05, 0.18, 0.3, 0.18 + MAX_RANGE_M, 0.58, 0.6], (n, points))
    dist = np.where(rng.random((n, points)) < 0.5, rng.uniform(0, 0.7, (n, points)), dist)
    for m in (c, ref):
        m.px[:] = x[:, None] + dist * np.cos(ang)
        m.py[:] = y[:, None] + dist * np.sin(ang)
        m.valid[:] = rng.random((n, points)) < 0.9 if m is c else c.valid
    ir = np.full((n, 9), 0.3)
    obs = BatchObservation(0, 0.0, 0.05, x, y, phi, x, y, phi, ir, np.zeros(n, bool), np.zeros((n, 3)))
    assert identical(c._recall_c(obs, ir), np.maximum(ir, ref.recalled(obs)))
