"""Robotino 2 kinematics, pose, and drive limits.

Sources (see ``paper/robotino-facts.md`` §1; A2 = REC/Festo OpenRobotino API2):

* wheel radius rw = 0.040 m, centre-to-wheel rb = 0.132 m, gear 16:1
  (A2 ``controld2.conf``, ``OmniDriveModel.h``);
* inverse kinematics ``OmniDriveModel::project`` in motor rpm::

      k  = 60·gear / (2π·rw)                 (3819.7 rpm per m/s)
      mᵢ = k·(−sinθᵢ·vx + cosθᵢ·vy + rb·ω),  θ = 60°, 180°, 300°

  which is the paper's eq. (1) at φ = 0 (the paper's P(φ) maps *world* velocities;
  with robot-frame velocities the φ dependence moves into a rotation, see
  :func:`paper_matrix`);
* forward kinematics ``unproject`` is the exact inverse (eq. (2));
* odometry (A2 ``controld2/Odometry.cpp``): Euler step, heading first, φ wrapped
  to [−π, π);
* acceleration limits 0.4 m/s² and 180 °/s² (A2 ``controld3.conf``).

Frames: world x, y with φ counter-clockwise; robot frame x forward, y left;
SI units throughout (m, s, rad, motor rpm for wheel speeds).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple, cast

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

#: Wheel mounting angles θᵢ (rad) that make the per-wheel formula equal to ``project``.
WHEEL_ANGLES: tuple[float, float, float] = (
    math.radians(60.0),
    math.radians(180.0),
    math.radians(300.0),
)

_SQRT3_2 = math.sqrt(3.0) / 2.0
_TWO_PI = 2.0 * math.pi


def wrap_angle(a: float) -> float:
    """Wrap an angle to [−π, π), as the Robotino odometry does."""
    return (a + math.pi) % _TWO_PI - math.pi


@dataclass(frozen=True, slots=True)
class Pose:
    """World pose: x, y in m, phi in rad (counter-clockwise)."""

    x: float
    y: float
    phi: float


class Velocity(NamedTuple):
    """Robot-frame velocity: vx forward (m/s), vy left (m/s), omega CCW (rad/s)."""

    vx: float
    vy: float
    omega: float


@dataclass(frozen=True, slots=True)
class RobotParams:
    """Geometry and drive limits of the simulated robot (Robotino 2 defaults).

    ``max_motor_rpm``: no Festo datasheet maximum was found; 3000 rpm is the
    Robotino 3 ``maxrpm`` default (A2 ``controld3/IOCom.cpp``). With gear 16 and
    rw 0.040 m it gives a wheel rim speed of 3000/16·2π·0.040/60 = 0.785 m/s, a
    plausible top speed for Robotino 2. ``None`` disables the limit.

    ``max_accel`` (m/s²) and ``max_angular_accel`` (rad/s²) are the controld3
    ramps 0.4 m/s² and 180 °/s²; ``None`` disables them.

    ``body_radius`` 0.18 m is the URDF collision cylinder (Expertinos
    ``robotino.urdf``); IR sensors sit on it and the bumper is its circle. Other Robotino
    sources give 0.20 m and 0.225 m (the bumper ring's outer edge); we keep the URDF figure
    and make it a parameter (``[robot] body_radius`` in a scenario, a sweep can draw it).

    ``accel_frame``: where the acceleration ramp measures the velocity change. ``"body"``
    (default, what controld3 does on the motor set-points): Δ of the robot-frame (vx, vy, ω)
    between periods, so a robot that turns while driving at constant robot-frame velocity is
    not limited although its world velocity rotates. ``"world"``: Δ of the world-frame
    velocity — the previous velocity is first rotated back by the last period's turn ω·T —
    which bounds the physical (inertial) acceleration of the body; the ramped command is then
    saturated again because the rotated one may lie outside the wheel-speed hexagon.
    """

    wheel_radius: float = 0.040  # rw, m (A2 controld2.conf)
    base_radius: float = 0.132  # rb, centre to wheel, m (A2 controld2.conf)
    gear: float = 16.0  # motor turns per wheel turn (A2 controld2.conf)
    body_radius: float = 0.18  # m (URDF collision cylinder)
    max_motor_rpm: float | None = 3000.0  # see class docstring
    max_accel: float | None = 0.4  # m/s² (A2 controld3.conf)
    max_angular_accel: float | None = math.pi  # 180 °/s² (A2 controld3.conf)
    wheel_angles: tuple[float, float, float] = field(default=WHEEL_ANGLES)
    accel_frame: str = "body"  # "body" or "world", see the class docstring

    def __post_init__(self) -> None:
        for name in ("wheel_radius", "base_radius", "gear", "body_radius"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"RobotParams.{name} must be > 0, got {getattr(self, name)!r}")
        for name in ("max_motor_rpm", "max_accel", "max_angular_accel"):
            v = getattr(self, name)
            if v is not None and not v > 0.0:
                raise ValueError(f"RobotParams.{name} must be > 0 or None, got {v!r}")
        if self.accel_frame not in ("body", "world"):
            raise ValueError(f"RobotParams.accel_frame must be 'body' or 'world', got {self.accel_frame!r}")

    @property
    def k(self) -> float:
        """Motor rpm per m/s of wheel rim speed: k = 60·gear/(2π·rw)."""
        return 60.0 * self.gear / (_TWO_PI * self.wheel_radius)

    @property
    def max_rim_speed(self) -> float | None:
        """Wheel rim speed (m/s) at ``max_motor_rpm``, or None if unlimited."""
        return None if self.max_motor_rpm is None else self.max_motor_rpm / self.k

    def inverse_matrix(self) -> FloatArray:
        """3×3 J with m = J·(vx, vy, ω): rows k·(−sinθᵢ, cosθᵢ, rb) (motor rpm)."""
        th = np.asarray(self.wheel_angles)
        j = np.column_stack([-np.sin(th), np.cos(th), np.full(3, self.base_radius)])
        return cast(FloatArray, self.k * j)

    def forward_matrix(self) -> FloatArray:
        """3×3 F = J⁻¹ with (vx, vy, ω) = F·m (paper eq. (2), A2 ``unproject``)."""
        return np.asarray(np.linalg.inv(self.inverse_matrix()), dtype=np.float64)


def inverse_kinematics(v: Velocity | tuple[float, float, float], params: RobotParams) -> tuple[float, float, float]:
    """Robot-frame (vx, vy, ω) → motor speeds (m1, m2, m3) in rpm (A2 ``project``).

    m1 = k(−√3/2·vx + ½vy + rb·ω), m2 = k(−vy + rb·ω), m3 = k(√3/2·vx + ½vy + rb·ω).
    Scalar math on purpose: this runs once per simulation step and numpy's per-call
    overhead on 3-vectors is larger than the arithmetic.
    """
    vx, vy, w = v
    k = params.k
    rw = params.base_radius * w
    if params.wheel_angles == WHEEL_ANGLES:
        return (
            k * (-_SQRT3_2 * vx + 0.5 * vy + rw),
            k * (-vy + rw),
            k * (_SQRT3_2 * vx + 0.5 * vy + rw),
        )
    m = params.inverse_matrix() @ np.array([vx, vy, w])
    return (float(m[0]), float(m[1]), float(m[2]))


def forward_kinematics(m: tuple[float, float, float], params: RobotParams) -> Velocity:
    """Motor speeds (rpm) → robot-frame (vx, vy, ω) (A2 ``unproject``, paper eq. (2)).

    vx = (m3 − m1)/(√3·k), vy = (m1 + m3 − 2·m2)/(3k), ω = (m1 + m2 + m3)/(3·k·rb).
    """
    m1, m2, m3 = m
    k = params.k
    if params.wheel_angles == WHEEL_ANGLES:
        return Velocity(
            (m3 - m1) / (math.sqrt(3.0) * k),
            (m1 + m3 - 2.0 * m2) / (3.0 * k),
            (m1 + m2 + m3) / (3.0 * k * params.base_radius),
        )
    v = params.forward_matrix() @ np.array([m1, m2, m3])
    return Velocity(float(v[0]), float(v[1]), float(v[2]))


def paper_matrix(phi: float, params: RobotParams) -> FloatArray:
    """Paper eq. (1): P(φ) with rows (−sin(φ+φᵢ), cos(φ+φᵢ), R).

    Maps *world-frame* (ẋ, ẏ, φ̇) to wheel rim speeds Vᵢ (m/s); motor rpm = k·Vᵢ.
    At φ = 0 it equals ``inverse_matrix()/k``; in general P(φ)·ẋ_w = J/k·Rot(−φ)·ẋ_w.
    """
    a = phi + np.asarray(params.wheel_angles)
    return np.column_stack([-np.sin(a), np.cos(a), np.full(3, params.base_radius)])


def world_to_robot(vx_w: float, vy_w: float, phi: float) -> tuple[float, float]:
    """Rotate a world-frame planar vector into the robot frame: Rot(−φ)·v."""
    c, s = math.cos(phi), math.sin(phi)
    return c * vx_w + s * vy_w, -s * vx_w + c * vy_w


def robot_to_world(vx: float, vy: float, phi: float) -> tuple[float, float]:
    """Rotate a robot-frame planar vector into the world frame: Rot(φ)·v."""
    c, s = math.cos(phi), math.sin(phi)
    return c * vx - s * vy, s * vx + c * vy


def odometry_step(pose: Pose, v: Velocity | tuple[float, float, float], dt: float) -> Pose:
    """One Euler step as A2 ``Odometry.cpp``: heading first, then position.

    φ ← wrap(φ + ω·dt); x ← x + (cosφ·vx − sinφ·vy)·dt; y ← y + (sinφ·vx + cosφ·vy)·dt.
    The kinematic simulator uses this step for the true pose too (no slip), so the
    odometry equals the ground truth.
    """
    vx, vy, w = v
    phi = wrap_angle(pose.phi + w * dt)
    c, s = math.cos(phi), math.sin(phi)
    return Pose(pose.x + (c * vx - s * vy) * dt, pose.y + (s * vx + c * vy) * dt, phi)


class LimitResult(NamedTuple):
    """Output of :func:`apply_limits`: executed motor rpm and which limits acted."""

    motors: tuple[float, float, float]
    saturated: bool
    accel_limited: bool


def saturate_wheels(m: tuple[float, float, float], params: RobotParams) -> tuple[tuple[float, float, float], bool]:
    """Scale all three motor speeds by one factor so that max|mᵢ| ≤ max_motor_rpm.

    Kinematics are linear, so a common factor keeps the direction of (vx, vy, ω)
    (the robot follows the same path, only slower) — unlike per-wheel clipping.
    """
    lim = params.max_motor_rpm
    if lim is None:
        return m, False
    peak = max(abs(m[0]), abs(m[1]), abs(m[2]))
    if peak <= lim:
        return m, False
    f = lim / peak
    return (m[0] * f, m[1] * f, m[2] * f), True


def apply_limits(
    m_cmd: tuple[float, float, float],
    m_prev: tuple[float, float, float],
    dt: float,
    params: RobotParams,
) -> LimitResult:
    """Wheel-speed saturation, then the acceleration ramp.

    The ramp bounds the body-frame change Δv = F·(m − m_prev) by ‖(Δvx, Δvy)‖ ≤
    max_accel·dt and |Δω| ≤ max_angular_accel·dt using one common factor s ∈ (0, 1]:
    m = m_prev + s·(m_sat − m_prev). The result lies on the segment between two
    points of the convex wheel-limit set, so it never needs re-saturation, and the
    direction of the velocity change is kept.
    """
    m_sat, saturated = saturate_wheels(m_cmd, params)
    a_lin, a_ang = params.max_accel, params.max_angular_accel
    if a_lin is None and a_ang is None:
        return LimitResult(m_sat, saturated, False)
    d = (m_sat[0] - m_prev[0], m_sat[1] - m_prev[1], m_sat[2] - m_prev[2])
    dv = forward_kinematics(d, params)
    s = 1.0
    if a_lin is not None:
        n = math.hypot(dv.vx, dv.vy)
        if n > a_lin * dt:
            s = a_lin * dt / n
    if a_ang is not None:
        n = abs(dv.omega)
        if n > a_ang * dt:
            s = min(s, a_ang * dt / n)
    if s >= 1.0:
        return LimitResult(m_sat, saturated, False)
    m = (m_prev[0] + s * d[0], m_prev[1] + s * d[1], m_prev[2] + s * d[2])
    return LimitResult(m, saturated, True)
