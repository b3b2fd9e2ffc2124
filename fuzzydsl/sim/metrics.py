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

Both loops (:mod:`~fuzzydsl.sim.single`, :mod:`~fuzzydsl.sim.batch`) accumulate these while it runs and stores
them on the trajectory; :func:`compute_metrics` returns those, or recomputes what the arrays of
a hand-made trajectory allow.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from .robot import Pose, wrap_angle

if TYPE_CHECKING:
    import numpy.typing as npt

    from .robot import RobotParams
    from .runs import RunConfig
    from .world import World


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


class _Ends(Protocol):
    @property
    def start(self) -> Pose: ...

    @property
    def target(self) -> Pose: ...


def measured(run: _Ends, reason: str, steps: int, dt: float, pose: tuple[float, float, float], path: float,
             min_clear: float, collisions: int, contact_steps: int, peak_rpm: float, peak_acc: float,
             peak_wacc: float) -> Metrics:
    """The one place a :class:`Metrics` is built: the run's figures at the pose where it stopped
    (``steps`` periods of ``dt``), from what the simulator accumulated on the way."""
    s, g = run.start, run.target
    straight = math.hypot(g.x - s.x, g.y - s.y)
    fx, fy, fphi = float(pose[0]), float(pose[1]), float(pose[2])
    path = float(path)
    settled = reason == "settled"
    return Metrics(
        reason=reason,
        reached=settled,
        steps=steps,
        time=steps * dt,
        time_to_settle=steps * dt if settled else math.nan,
        travelled=path,
        straight=straight,
        path_ratio=path / straight if straight > 0 else math.nan,
        distance_error_pct=100.0 * (path - straight) / straight if straight > 0 else math.nan,
        final_x=fx,
        final_y=fy,
        final_phi_deg=math.degrees(fphi),
        position_error=math.hypot(fx - g.x, fy - g.y),
        angle_error_deg=math.degrees(wrap_angle(g.phi - fphi)),
        min_clearance=float(min_clear),
        collisions=int(collisions),
        contact_steps=int(contact_steps),
        peak_wheel_rpm=float(peak_rpm),
        peak_accel=float(peak_acc),
        peak_angular_accel=float(peak_wacc),
    )


class Recorded(Protocol):
    """What :func:`compute_metrics` reads of a recorded run (a :class:`~.trajectory.Trajectory`)."""

    x: npt.NDArray[np.float64]
    y: npt.NDArray[np.float64]
    phi: npt.NDArray[np.float64]
    vx: npt.NDArray[np.float64]
    vy: npt.NDArray[np.float64]
    omega: npt.NDArray[np.float64]
    wheel_rpm: npt.NDArray[np.float64]
    bumper: npt.NDArray[np.bool_]
    start: Pose
    target: Pose
    config: RunConfig
    params: RobotParams
    world: World
    metrics: Metrics | None

    @property
    def reason(self) -> str: ...

    @property
    def n(self) -> int: ...


def compute_metrics(traj: Recorded) -> Metrics:
    """The metrics of a trajectory: the simulator's own, else recomputed from its arrays
    (clearance then only at the samples)."""
    if traj.metrics is not None:
        return traj.metrics
    if traj.world.empty:
        min_clear = math.inf
    else:
        pts = np.column_stack([traj.x, traj.y])
        min_clear = float(traj.world.body_clearance(pts, traj.params.body_radius).min())
    b = traj.bumper.astype(np.int8)
    dt = traj.config.dt
    long = traj.n > 1
    acc = np.hypot(np.diff(traj.vx, prepend=0.0), np.diff(traj.vy, prepend=0.0))[:-1]
    wacc = np.abs(np.diff(traj.omega, prepend=0.0))[:-1]
    return measured(
        traj, traj.reason, traj.n - 1, dt, (float(traj.x[-1]), float(traj.y[-1]), float(traj.phi[-1])),
        travelled_distance(traj.x, traj.y), min_clear, int(b[0]) + int((np.diff(b) == 1).sum()), int(b.sum()),
        float(np.abs(traj.wheel_rpm).max()) if traj.n else 0.0,
        float(acc.max() / dt) if long else 0.0, float(wacc.max() / dt) if long else 0.0)
