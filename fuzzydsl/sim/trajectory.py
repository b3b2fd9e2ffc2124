"""The record of one run: one row per control period, true poses (see :class:`Trajectory`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from .metrics import Metrics
from .robot import Pose, RobotParams
from .runs import RunConfig, StopReason
from .world import World

FloatArray = npt.NDArray[np.float64]

@dataclass(slots=True)
class Trajectory:
    """Record of one run; one row per step k = 0..n−1 (t = k·dt), true poses.

    Row k holds the pose at t_k, the IR voltages and bumper read there, and the command and
    velocity issued at t_k and applied over [t_k, t_k+1]. The last row is the final pose; its
    velocities are 0 and its mode is :data:`MODE_STOPPED`. ``vx, vy, omega`` are the executed
    (after limits, true radii) robot-frame velocities; ``cmd_*`` what the controller asked;
    ``wheel_rpm`` (n, 3) the executed motor speeds; ``ir`` (n, 9) voltages.
    """

    t: FloatArray
    x: FloatArray
    y: FloatArray
    phi: FloatArray
    vx: FloatArray
    vy: FloatArray
    omega: FloatArray
    cmd_vx: FloatArray
    cmd_vy: FloatArray
    cmd_omega: FloatArray
    wheel_rpm: FloatArray
    ir: FloatArray
    bumper: npt.NDArray[np.bool_]
    mode: npt.NDArray[np.int64]
    saturated: npt.NDArray[np.bool_]
    accel_limited: npt.NDArray[np.bool_]
    reason: StopReason
    start: Pose
    target: Pose
    config: RunConfig
    params: RobotParams
    world: World = field(default_factory=World)
    metrics: Metrics | None = None

    @property
    def reached(self) -> bool:
        return self.reason == "settled"

    @property
    def n(self) -> int:
        return int(self.t.shape[0])

    @property
    def final(self) -> Pose:
        return Pose(float(self.x[-1]), float(self.y[-1]), float(self.phi[-1]))


#: ``mode`` value of the last trajectory row, where the robot has stopped.
MODE_STOPPED = -1
REASONS: tuple[StopReason, ...] = ("settled", "contact", "stalled", "time_limit")
