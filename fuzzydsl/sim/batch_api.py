"""The batched controller interface: what the controllers of N live runs see and return."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np
import numpy.typing as npt

from .controllers import Controller, Observation
from .robot import Velocity
from .runs import wrap

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
Out = tuple[FloatArray, FloatArray, FloatArray, npt.NDArray[np.int64]]

@dataclass(slots=True)
class BatchObservation:
    """What the controllers of the live runs see at step k (arrays over the live runs).

    Poses are odometry poses; ``velocity`` (n, 3) is the odometry velocity of the last period;
    ``ir`` (n, 9) voltages, ``bumper`` (n,) contact flags.
    """

    k: int
    t: float
    dt: float
    x: FloatArray
    y: FloatArray
    phi: FloatArray
    target_x: FloatArray
    target_y: FloatArray
    target_phi: FloatArray
    ir: FloatArray
    bumper: npt.NDArray[np.bool_]
    velocity: FloatArray

    @property
    def n(self) -> int:
        return int(self.x.shape[0])

    @property
    def distance(self) -> FloatArray:
        return np.hypot(self.target_x - self.x, self.target_y - self.y)


class BatchController(Protocol):
    """A controller for n runs at once: state arrays over the runs."""

    def reset(self, n: int) -> None:
        """Start n fresh runs."""

    def __call__(self, obs: BatchObservation) -> Out:
        """Robot-frame (vx, vy, ω) and a mode flag per live run."""

    def keep(self, mask: npt.NDArray[np.bool_]) -> None:
        """Drop the runs where ``mask`` is False (they have finished)."""


class ScalarBatch:
    """Any one-run :class:`~fuzzydsl.sim.controllers.Controller`, one instance per run.

    The fallback for controllers without a batched implementation: correct and deterministic
    (each run's controller only sees its own observations), but one Python call per run and step.
    """

    def __init__(self, factory: Callable[[], Controller]) -> None:
        self.factory = factory
        self.ctrls: list[Controller] = []

    def reset(self, n: int) -> None:
        self.ctrls = [self.factory() for _ in range(n)]
        for c in self.ctrls:
            c.reset()

    def keep(self, mask: npt.NDArray[np.bool_]) -> None:
        self.ctrls = [c for c, m in zip(self.ctrls, mask) if m]

    def __call__(self, obs: BatchObservation) -> Out:
        out = np.zeros((obs.n, 4))
        for i, c in enumerate(self.ctrls):
            v = obs.velocity[i]
            o = Observation(obs.k, obs.t, obs.dt, float(obs.x[i]), float(obs.y[i]), float(obs.phi[i]),
                            float(obs.target_x[i]), float(obs.target_y[i]), float(obs.target_phi[i]),
                            obs.ir[i].copy(), bool(obs.bumper[i]), Velocity(float(v[0]), float(v[1]), float(v[2])))
            cmd = c(o)
            out[i, :3] = (float(cmd[0]), float(cmd[1]), float(cmd[2]))
            out[i, 3] = int(cmd[3]) if len(cmd) > 3 else 0
        return out[:, 0], out[:, 1], out[:, 2], out[:, 3].astype(np.int64)


# ------------------------------------------------------------------ helpers of batched controllers
class State:
    """Named state arrays over the runs; ``keep`` compresses all of them at once."""

    _fields: tuple[str, ...] = ()

    def keep(self, mask: BoolArray) -> None:
        for f in self._fields:
            setattr(self, f, getattr(self, f)[mask])


def to_robot(vx: FloatArray, vy: FloatArray, phi: FloatArray) -> tuple[FloatArray, FloatArray]:
    """World-frame planar vectors into the robot frames of headings ``phi``: Rot(−φ)·v."""
    c, s = np.cos(phi), np.sin(phi)
    return c * vx + s * vy, -s * vx + c * vy


def errors(obs: BatchObservation) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Paper eq. (3) per run: (x − x_d, y − y_d, wrap(φ − φ_d))."""
    return obs.x - obs.target_x, obs.y - obs.target_y, wrap(obs.phi - obs.target_phi)
