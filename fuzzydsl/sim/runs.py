"""What defines one run, apart from the controller and the robot: poses, world, loop settings,
sensor model, perturbations and seed (SI units). Shared by the one-run and the lockstep loop."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import numpy.typing as npt

from .robot import Pose
from .world import World

FloatArray = npt.NDArray[np.float64]
StopReason = Literal["settled", "contact", "stalled", "time_limit"]
_TWO_PI = 2.0 * math.pi

#: Default beam cone of one Sharp GP2Y0A41SK0F sensor (full aperture, rad). The Sharp datasheet
#: (sheet OP13008EN, "Distance Measuring Sensor Unit, measuring distance 4 to 30 cm") gives no
#: beam angle, only the 4–30 cm range measured on a 200 × 200 mm reflector; the emitter is a
#: lensed IR LED whose spot grows to roughly 2–3 cm at 30 cm, i.e. a few degrees either side.
#: We take 10° full aperture (±5°) as that order of magnitude — an assumption, not a datasheet
#: figure: set ``sensors.aperture`` from a measurement of your own robot. Checked against
#: ``shared/paper/robotino-facts.md`` §2 (count, headings, range, voltage tables, placement: no
#: beam angle either) and the Webots model of this sensor (``SharpGP2Y0A41SK0F.proto`` sets only
#: the lookup table, so Webots keeps its DistanceSensor default of one ray: ``rays = 1`` here).
DEFAULT_APERTURE = math.radians(10.0)
DEFAULT_RAYS = 5


def wrap(a: FloatArray) -> FloatArray:
    """Elementwise wrap to [−π, π), the same formula as :func:`robot.wrap_angle`."""
    return (a + math.pi) % _TWO_PI - math.pi


@dataclass(frozen=True, slots=True)
class SensorModel:
    """IR model of a run: ``rays`` per sensor spread over ``aperture`` (rad, full cone; one ray
    = the single-ray model), Gaussian noise of relative σ ``noise`` (0.005 = the Webots table's
    noise column) seeded by the run's seed."""

    rays: int = DEFAULT_RAYS
    aperture: float = DEFAULT_APERTURE
    noise: float = 0.0

    def __post_init__(self) -> None:
        if self.rays < 1:
            raise ValueError(f"sensors.rays must be >= 1, got {self.rays}")
        if not (self.aperture >= 0.0 and math.isfinite(self.aperture)):
            raise ValueError(f"sensors.aperture must be finite and >= 0, got {self.aperture}")
        if not (self.noise >= 0.0 and math.isfinite(self.noise)):
            raise ValueError(f"sensors.noise must be finite and >= 0, got {self.noise}")

    def offsets(self) -> FloatArray:
        """Ray directions relative to the sensor axis (rad)."""
        if self.rays == 1:
            return np.zeros(1)
        return np.linspace(-0.5 * self.aperture, 0.5 * self.aperture, self.rays)


@dataclass(frozen=True, slots=True)
class Perturbation:
    """Per-run departures from the nominal robot.

    ``wheel_radius_error``: relative error of each wheel's true radius (0.01 = 1 % larger); the
    encoders and odometry still assume the nominal radius, so the odometry drifts from the true
    pose. ``latency``: control periods between a command and its execution (zero command before).
    The initial pose error of a sweep is applied to ``Run.start`` itself (the robot starts there
    and its odometry knows it), so it needs no field here.
    """

    wheel_radius_error: tuple[float, float, float] = (0.0, 0.0, 0.0)
    latency: int = 0

    def __post_init__(self) -> None:
        if self.latency < 0:
            raise ValueError(f"latency must be >= 0 periods, got {self.latency}")
        if any(not (math.isfinite(e) and e > -1.0) for e in self.wheel_radius_error):
            raise ValueError(f"wheel_radius_error must be finite and > -1, got {self.wheel_radius_error}")


@dataclass(frozen=True, slots=True)
class RunConfig:
    """Loop and stopping settings (SI).

    dt 0.05 s is the Robotino odometry publish period. A run has settled when the true pose is
    within 5 mm and 0.5° of the target and the executed speed is under 1 cm/s and 1°/s — the
    robot is at rest *at* the goal, not passing through a tolerance band. ``stall_time``: at
    rest (same speed bounds) outside the tolerance, without getting 1 mm or 0.05° closer than
    at the last such progress, for this long ends the run as "stalled" (None: never; such runs then go to
    the time limit).
    """

    dt: float = 0.05
    max_steps: int = 6000  # 300 s at dt = 0.05
    pos_tol: float = 0.005  # m
    ang_tol: float = math.radians(0.5)  # rad
    settle_speed: float = 0.01  # m/s
    settle_omega: float = math.radians(1.0)  # rad/s
    stall_time: float | None = 5.0  # s
    stop_on_bumper: bool = True

    def __post_init__(self) -> None:
        for name in ("dt", "pos_tol", "ang_tol", "settle_speed", "settle_omega"):
            v = getattr(self, name)
            if not (v > 0 and math.isfinite(v)):
                raise ValueError(f"{name} must be finite and > 0, got {v}")
        if self.max_steps < 0:
            raise ValueError(f"max_steps must be >= 0, got {self.max_steps}")
        if self.stall_time is not None and not (self.stall_time > 0 and math.isfinite(self.stall_time)):
            raise ValueError(f"stall_time must be finite and > 0 or None, got {self.stall_time}")

    @property
    def stall_steps(self) -> int:
        return 2**62 if self.stall_time is None else max(1, int(math.ceil(self.stall_time / self.dt - 1e-9)))


@dataclass(frozen=True, slots=True)
class Run:
    """Everything that defines one run except the controller and the robot (shared by a batch)."""

    start: Pose
    target: Pose
    world: World = field(default_factory=World)
    config: RunConfig = field(default_factory=RunConfig)
    sensors: SensorModel = field(default_factory=SensorModel)
    perturbation: Perturbation = field(default_factory=Perturbation)
    seed: int = 0
