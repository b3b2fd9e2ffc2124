"""Run metrics, measured at the pose where the run stopped (the settled pose if it settled).

* path length (``travelled``): Σ ‖p(k+1) − p(k)‖ of the true positions (m);
* straight-line distance: ‖target − start‖ (m), 4.031 m for (3500, 2000) mm;
* path ratio: path length / straight line; distance error %: 100·(ratio − 1) (Table 2's figure);
* angle error: desired − final angle, wrapped (Table 2: desired 0°, final 4.2° → −4.2°);
* position error: ‖final − target‖ (m);
* time to settle: the time of the settled stop (NaN if the run did not settle);
* min clearance: smallest gap between the body circle and any obstacle over the whole swept
  path (continuous: every step's segment, not only the sampled poses; m, < 0 overlap);
* collisions: contact events (rising edges of the bumper, which is the swept body touching);
* peak wheel rpm: largest executed |motor speed|; peak accelerations: largest world-frame
  change of the executed planar velocity per period (m/s²) and of the rate (rad/s²).

The lockstep simulator (:mod:`~fuzzydsl.sim.batch`) accumulates these while it runs and stores
them on the trajectory; :func:`compute_metrics` returns those, or recomputes what the arrays of
a hand-made trajectory allow.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .robot import wrap_angle

if TYPE_CHECKING:
    from .batch import Trajectory


@dataclass(frozen=True, slots=True)
class Metrics:
    """Summary of one run (SI units; the ``*_deg`` fields in degrees)."""

    reason: str
    reached: bool  # settled at the target
    steps: int
    time: float
    time_to_settle: float
    travelled: float
    straight: float
    path_ratio: float
    distance_error_pct: float
    final_x: float
    final_y: float
    final_phi_deg: float
    position_error: float
    angle_error_deg: float
    min_clearance: float
    collisions: int
    contact_steps: int
    peak_wheel_rpm: float
    peak_accel: float
    peak_angular_accel: float

    @property
    def settled(self) -> bool:
        return self.reached

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def travelled_distance(x: np.ndarray, y: np.ndarray) -> float:
    """Path length Σ √(Δx² + Δy²) (m)."""
    return float(np.hypot(np.diff(x), np.diff(y)).sum())


def compute_metrics(traj: Trajectory) -> Metrics:
    """The metrics of a trajectory: the simulator's own, else recomputed from its arrays
    (clearance then only at the samples)."""
    if traj.metrics is not None:
        return traj.metrics
    s, g = traj.start, traj.target
    travelled = travelled_distance(traj.x, traj.y)
    straight = math.hypot(g.x - s.x, g.y - s.y)
    fx, fy, fphi = float(traj.x[-1]), float(traj.y[-1]), float(traj.phi[-1])
    if traj.world.empty:
        min_clear = math.inf
    else:
        pts = np.column_stack([traj.x, traj.y])
        min_clear = float(traj.world.body_clearance(pts, traj.params.body_radius).min())
    b = traj.bumper.astype(np.int8)
    rising = int(b[0]) + int((np.diff(b) == 1).sum())
    dt = traj.config.dt
    return Metrics(
        reason=traj.reason,
        reached=traj.reached,
        steps=traj.n - 1,
        time=float(traj.t[-1]),
        time_to_settle=float(traj.t[-1]) if traj.reached else math.nan,
        travelled=travelled,
        straight=straight,
        path_ratio=travelled / straight if straight > 0 else math.nan,
        distance_error_pct=100.0 * (travelled - straight) / straight if straight > 0 else math.nan,
        final_x=fx,
        final_y=fy,
        final_phi_deg=math.degrees(fphi),
        position_error=math.hypot(fx - g.x, fy - g.y),
        angle_error_deg=math.degrees(wrap_angle(g.phi - fphi)),
        min_clearance=min_clear,
        collisions=rising,
        contact_steps=int(b.sum()),
        peak_wheel_rpm=float(np.abs(traj.wheel_rpm).max()) if traj.n else 0.0,
        peak_accel=float(np.hypot(np.diff(traj.vx, prepend=0.0), np.diff(traj.vy, prepend=0.0))[:-1].max() / dt)
        if traj.n > 1 else 0.0,
        peak_angular_accel=float(np.abs(np.diff(traj.omega, prepend=0.0))[:-1].max() / dt) if traj.n > 1 else 0.0,
    )
