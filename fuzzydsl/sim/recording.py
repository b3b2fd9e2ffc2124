"""Trajectory buffers of a lockstep batch (steps × runs) and one run's :class:`Trajectory` cut
from them; shared by the numpy and the C step of :mod:`~fuzzydsl.sim.batch`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .metrics import Metrics
from .robot import RobotParams
from .runs import Run
from .sensors import N_IR
from .trajectory import MODE_STOPPED, Trajectory

FloatArray = npt.NDArray[np.float64]


@dataclass(slots=True)
class Rec:
    """Trajectory buffers (steps, runs, ...) when recording is on."""

    pose: FloatArray
    vel: FloatArray
    cmd: FloatArray
    wheel: FloatArray
    ir: FloatArray
    bump: npt.NDArray[np.bool_]
    mode: npt.NDArray[np.int64]
    sat: npt.NDArray[np.bool_]
    acc: npt.NDArray[np.bool_]

    @classmethod
    def zeros(cls, steps: int, n: int) -> Rec:
        return cls(np.zeros((steps, n, 3)), np.zeros((steps, n, 3)), np.zeros((steps, n, 3)),
                   np.zeros((steps, n, 3)), np.zeros((steps, n, N_IR)), np.zeros((steps, n), bool),
                   np.zeros((steps, n), np.int64), np.zeros((steps, n), bool), np.zeros((steps, n), bool))


def trajectory(rec: Rec, i: int, end: int, run: Run, params: RobotParams, m: Metrics, dt: float) -> Trajectory:
    """Run i's record up to its last step ``end`` (that row: at rest, mode stopped)."""
    n = end + 1
    mode = rec.mode[:n, i].copy()
    mode[n - 1] = MODE_STOPPED
    vel = rec.vel[:n, i].copy()
    vel[n - 1] = 0.0
    cmd = rec.cmd[:n, i].copy()
    cmd[n - 1] = 0.0
    wheel = rec.wheel[:n, i].copy()
    wheel[n - 1] = 0.0
    sat = rec.sat[:n, i].copy()
    acc = rec.acc[:n, i].copy()
    sat[n - 1] = acc[n - 1] = False
    return Trajectory(
        t=np.arange(n, dtype=np.float64) * dt, x=rec.pose[:n, i, 0].copy(), y=rec.pose[:n, i, 1].copy(), phi=rec.pose[:n, i, 2].copy(),
        vx=vel[:, 0], vy=vel[:, 1], omega=vel[:, 2], cmd_vx=cmd[:, 0], cmd_vy=cmd[:, 1], cmd_omega=cmd[:, 2],
        wheel_rpm=wheel, ir=rec.ir[:n, i].copy(), bumper=rec.bump[:n, i].copy(), mode=mode, saturated=sat,
        accel_limited=acc, reason=m.reason, start=run.start, target=run.target, config=run.config, params=params,  # type: ignore[arg-type]
        world=run.world, metrics=m,
    )
