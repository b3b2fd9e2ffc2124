"""The classical PI of the paper (eqs. (3), (5), (6), (9)): one-run and batched, registered as
``pi``."""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator

from .batch_api import BatchObservation, Out, State, errors, to_robot
from .controllers import Command, Controller, Observation, Triple, register_controller, triple
from .registry import register_batch_controller
from .robot import RobotParams, world_to_robot


class PIParams(BaseModel):
    """Parameters of :class:`PIController` (SI; gains per axis x, y, φ).

    Defaults: kp = 1.0 1/s on x, y, φ; ki = 0.02 1/s². The plant is an integrator,
    so the closed loop per axis is s² + Kp·s + Ki; Ki ≪ Kp²/4 keeps it overdamped
    and the slow integral mode small (≈ Ki/Kp² of the error at which the loop leaves
    saturation). v_max = 0.3 m/s (a typical Robotino cruising speed, well under the
    0.785 m/s rim limit) and omega_max = 1.0 rad/s (the ``robotino_node`` default cap).
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    kp: Triple = Field(default=(1.0, 1.0, 1.0), description="proportional gains (x, y, phi), 1/s")
    ki: Triple = Field(default=(0.02, 0.02, 0.02), description="integral gains (x, y, phi), 1/s^2")
    v_max: float = Field(default=0.3, gt=0, description="linear speed cap, m/s")
    omega_max: float = Field(default=1.0, gt=0, description="angular speed cap, rad/s")

    @field_validator("kp", "ki", mode="before")
    @classmethod
    def _expand(cls, v: Any) -> Triple:
        t = triple(v)
        if any(g < 0 for g in t):
            raise ValueError("gains must be >= 0")
        return t


class PIController:
    """Classical discrete PI on the world-frame pose error, paper eqs. (3), (6), (9).

    With e(k) = pose − target (eq. (3), angle wrapped to [−π, π)) and sampling period T:

        u(k) = Kp·e(k) + Ki·T·Σ_{j≤k} e(j)          (eq. (9), per axis)
        (Vx, Vy, Ω)_world = −u(k)                      (eq. (6))
        (vx, vy) = Rot(−φ)·(Vx, Vy),  ω = Ω             (robot frame; P(φ) of eq. (5))

    Saturation: the planar part is scaled as a vector to ‖(Vx, Vy)‖ ≤ v_max, so the
    robot keeps heading straight at the target; |Ω| ≤ omega_max.

    Anti-windup (conditional integration): the sum of an axis is updated only while that
    axis' output is not saturated — x and y share the vector saturation, φ has its own.
    During a long saturated approach the integral therefore stays at its last value
    (zero on a fresh run) and only acts near the target, which avoids the overshoot a
    wound-up integrator would cause. The world→robot rotation uses the current heading
    φ(k); the heading-first odometry then applies it at φ(k+1), a lag of ω·T (≤ 2.9° at
    the defaults) that the feedback absorbs.
    """

    def __init__(self, params: PIParams | None = None) -> None:
        self.p = params or PIParams()
        self._sum = [0.0, 0.0, 0.0]

    @classmethod
    def from_params(cls, params: Mapping[str, Any], robot: RobotParams) -> PIController:
        return cls(PIParams.model_validate(dict(params)))

    def reset(self) -> None:
        self._sum = [0.0, 0.0, 0.0]

    def __call__(self, obs: Observation) -> Command:
        ex, ey, ephi = obs.error
        kp, ki, T = self.p.kp, self.p.ki, obs.dt
        s = self._sum
        # Tentative sums including e(k) (eq. (9) sums j = 1..k).
        sx, sy, sp = s[0] + ex, s[1] + ey, s[2] + ephi
        vx_w = -(kp[0] * ex + ki[0] * T * sx)
        vy_w = -(kp[1] * ey + ki[1] * T * sy)
        w = -(kp[2] * ephi + ki[2] * T * sp)
        n = math.hypot(vx_w, vy_w)
        if n > self.p.v_max:
            f = self.p.v_max / n
            vx_w, vy_w = vx_w * f, vy_w * f
        else:
            s[0], s[1] = sx, sy
        if abs(w) > self.p.omega_max:
            w = math.copysign(self.p.omega_max, w)
        else:
            s[2] = sp
        vx, vy = world_to_robot(vx_w, vy_w, obs.phi)
        return Command(vx, vy, w, 0)


class BatchPI(State):
    """:class:`~fuzzydsl.sim.controllers.PIController` for n runs."""

    _fields = ("sum",)

    def __init__(self, p: PIParams) -> None:
        self.p = p
        self.sum = np.zeros((0, 3))

    def reset(self, n: int) -> None:
        self.sum = np.zeros((n, 3))

    def __call__(self, obs: BatchObservation) -> Out:
        ex, ey, ephi = errors(obs)
        kp, ki, T = self.p.kp, self.p.ki, obs.dt
        s = self.sum
        sx, sy, sp = s[:, 0] + ex, s[:, 1] + ey, s[:, 2] + ephi
        vx_w = -(kp[0] * ex + ki[0] * T * sx)
        vy_w = -(kp[1] * ey + ki[1] * T * sy)
        w = -(kp[2] * ephi + ki[2] * T * sp)
        n = np.hypot(vx_w, vy_w)
        sat = n > self.p.v_max
        f = np.where(sat, self.p.v_max / np.where(sat, n, 1.0), 1.0)
        vx_w, vy_w = np.where(sat, vx_w * f, vx_w), np.where(sat, vy_w * f, vy_w)
        s[:, 0] = np.where(sat, s[:, 0], sx)
        s[:, 1] = np.where(sat, s[:, 1], sy)
        wsat = np.abs(w) > self.p.omega_max
        w = np.where(wsat, np.copysign(self.p.omega_max, w), w)
        s[:, 2] = np.where(wsat, s[:, 2], sp)
        vx, vy = to_robot(vx_w, vy_w, obs.phi)
        return vx, vy, w, np.zeros(obs.n, dtype=np.int64)


@register_controller("pi")
def _make_pi(params: Mapping[str, Any], robot: RobotParams) -> Controller:
    return PIController.from_params(params, robot)


@register_batch_controller("pi")
def _batch_pi(params: Mapping[str, Any], robot: RobotParams) -> BatchPI:
    return BatchPI(PIParams.model_validate(dict(params)))
