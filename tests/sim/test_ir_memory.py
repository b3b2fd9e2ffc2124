"""sim/ir_memory.py: remembered IR hits never put an obstacle nearer than a real one, they give
back what a beam reads from where it read it, and they fill a blind wedge between two beams."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings, strategies as st

from fuzzydsl.sim.batch_api import BatchObservation
from fuzzydsl.sim.ir_memory import SEEN_VOLTAGE, BatchIRMemory
from fuzzydsl.sim.robot import RobotParams
from fuzzydsl.sim.sensors import FLOOR_VOLTAGE, IRSensorArray, distance_to_voltage
from fuzzydsl.sim.world import Circle, World

R = 0.20


class Spy:
    """A batched controller that records the voltages it is given."""

    def __init__(self) -> None:
        self.seen: list[np.ndarray] = []

    def reset(self, n: int) -> None:
        self.seen = []

    def keep(self, mask: np.ndarray) -> None:
        pass

    def __call__(self, obs: BatchObservation):  # type: ignore[no-untyped-def]
        self.seen.append(obs.ir.copy())
        z = np.zeros(obs.n)
        return z, z, z, np.zeros(obs.n, dtype=np.int64)


def observe(mem: BatchIRMemory, world: World, x: float, y: float, phi: float) -> np.ndarray:
    """One period at pose (x, y, phi): the real reading goes in, the augmented one comes out."""
    ir = IRSensorArray(RobotParams(body_radius=R)).read(world, x, y, phi)
    a = np.array
    mem(BatchObservation(0, 0.0, 0.05, a([x]), a([y]), a([phi]), a([5.0]), a([0.0]), a([0.0]),
                         ir.reshape(1, -1), a([False]), np.zeros((1, 3))))
    spy = mem.inner
    assert isinstance(spy, Spy)
    return spy.seen[-1][0]


poses = st.tuples(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(-math.pi, math.pi))


@settings(max_examples=60, deadline=None)
@given(cx=st.floats(-0.6, 0.6), cy=st.floats(-0.6, 0.6), r=st.floats(0.05, 0.2),
       path=st.lists(poses, min_size=2, max_size=6))
def test_memory_never_reads_nearer_than_the_real_obstacle(cx: float, cy: float, r: float, path: list) -> None:
    world = World((Circle(cx, cy, r),))
    mem = BatchIRMemory(Spy(), R, points=16)
    mem.reset(1)
    for x, y, phi in path:
        gap = math.hypot(cx - x, cy - y) - r - R
        if gap <= 0.0:
            continue  # the body overlaps the obstacle: no pose of a run
        v = observe(mem, world, x, y, phi)
        # the table's inverse (API) and forward (Webots) curves differ by a few mm: 2 cm slack
        assert v.max() <= float(distance_to_voltage(max(gap - 0.02, 0.0))) + 1e-9


def test_from_where_it_read_the_memory_gives_back_the_reading() -> None:
    world = World((Circle(0.45, 0.0, 0.1),))
    mem = BatchIRMemory(Spy(), R)
    mem.reset(1)
    first = observe(mem, world, 0.0, 0.0, 0.0)  # nothing remembered yet: the raw reading
    again = observe(mem, world, 0.0, 0.0, 0.0)
    assert first[0] > SEEN_VOLTAGE
    assert again[0] >= first[0] and abs(again[0] - first[0]) < 0.08


def test_an_obstacle_between_two_beams_stays_seen() -> None:
    # seen straight ahead by IR1, then the robot turns by 20 deg: the obstacle sits between
    # IR1 and IR9 where no beam reaches it, but its sector's reading stays up
    world = World((Circle(0.42, 0.0, 0.06),))
    mem = BatchIRMemory(Spy(), R)
    mem.reset(1)
    seen = observe(mem, world, 0.0, 0.0, 0.0)
    raw = IRSensorArray(RobotParams(body_radius=R)).read(world, 0.0, 0.0, math.radians(20.0))
    turned = observe(mem, world, 0.0, 0.0, math.radians(20.0))
    assert seen[0] > SEEN_VOLTAGE
    assert raw.max() < SEEN_VOLTAGE  # the beams miss it
    assert max(turned[0], turned[8]) > SEEN_VOLTAGE  # the memory does not


def test_without_hits_nothing_changes() -> None:
    mem = BatchIRMemory(Spy(), R)
    mem.reset(1)
    assert np.all(observe(mem, World(()), 0.0, 0.0, 0.0) == FLOOR_VOLTAGE)


@settings(max_examples=40, deadline=None)
@given(readings=st.lists(st.lists(st.floats(0.25, 2.0), min_size=9, max_size=9), min_size=2, max_size=6),
       poses=st.lists(poses, min_size=6, max_size=6))
def test_a_run_reads_the_same_in_any_batch(readings: list, poses: list) -> None:
    """Each run's augmented voltages equal what it gets alone: noisy readings below the floor
    (0.25 V here) stay as they are in a run that remembers nothing, whatever the other runs
    of the batch remember."""
    n = len(readings)
    ir = np.array(readings)
    xs, ys, ph = (np.array([p[i] for p in poses[:n]]) for i in range(3))

    def period(mem: BatchIRMemory, rows: slice) -> np.ndarray:
        k = rows.stop - rows.start
        a = np.asarray
        mem(BatchObservation(0, 0.0, 0.05, a(xs[rows]), a(ys[rows]), a(ph[rows]), np.full(k, 5.0),
                             np.zeros(k), np.zeros(k), ir[rows], np.zeros(k, dtype=bool),
                             np.zeros((k, 3))))
        spy = mem.inner
        assert isinstance(spy, Spy)
        return spy.seen[-1]

    batch = BatchIRMemory(Spy(), R)
    batch.reset(n)
    together = period(batch, slice(0, n))
    for j in range(n):
        alone = BatchIRMemory(Spy(), R)
        alone.reset(1)
        np.testing.assert_array_equal(period(alone, slice(j, j + 1))[0], together[j])
