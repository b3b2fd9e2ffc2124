"""Robotino IR distance sensors (Sharp GP2Y0A41SK0F) and the bumper.

Geometry (``paper/robotino-facts.md`` §2): 9 sensors, sensor i (0-based; IR1 is i = 0)
points at 40°·i counter-clockwise from straight ahead (A2 ``DistanceSensor.cpp``).
They are mounted on the body circle, radius ``RobotParams.body_radius`` (0.18 m, the
URDF cylinder), and the distance is measured from the sensor along its heading.

Distance → voltage: the Webots ``SharpGP2Y0A41SK0F.proto`` table, linear interpolation.

* Beyond 0.40 m (and when nothing is hit) the output is the 0.40 m value,
  :data:`FLOOR_VOLTAGE` = 0.31 V: continuous, and what np.interp's end clamp gives.
* Closer than 0.03 m the output is clamped to the 0.03 m value 3.03 V. The real sensor
  folds back (voltage falls again under ~4 cm, facts §2); we do not model that because
  with sensors on the body circle an object that close is about to trigger the bumper,
  and a monotone reading keeps avoidance controllers well-behaved. Festo rates the
  sensor for 4–30 cm; readings under 4 cm are outside its spec either way.
* Optional noise: Gaussian with σ = 0.5 % of the output value (Webots noise column
  0.005, facts §2), drawn from a seeded ``numpy.random.Generator``.

Voltage → distance: the OpenRobotino API table (A2 ``DistanceSensorImpl.hpp``),
see :func:`voltage_to_distance`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from .robot import RobotParams
from .world import World

FloatArray = npt.NDArray[np.float64]

N_IR = 9
#: Sensor headings in the robot frame (rad): 40°·i, IR1 (i = 0) straight ahead.
IR_HEADINGS: FloatArray = np.deg2rad(40.0 * np.arange(N_IR))

#: Webots Sharp GP2Y0A41SK0F lookup table: distance (m) → voltage (V).
WEBOTS_DISTANCE_M: FloatArray = np.array(
    [0.03, 0.035, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.10, 0.12, 0.14, 0.16, 0.18, 0.20, 0.25, 0.30, 0.35, 0.40]
)
WEBOTS_VOLTAGE_V: FloatArray = np.array(
    [3.03, 2.78, 2.72, 2.33, 2.01, 1.76, 1.55, 1.40, 1.25, 1.04, 0.92, 0.82, 0.73, 0.66, 0.53, 0.42, 0.37, 0.31]
)
#: Output when nothing is within 0.40 m of the sensor.
FLOOR_VOLTAGE: float = float(WEBOTS_VOLTAGE_V[-1])
#: Beyond this distance the reading is the floor; rays are cast no further.
MAX_RANGE_M: float = float(WEBOTS_DISTANCE_M[-1])

#: OpenRobotino API table (V, m), A2 ``DistanceSensorImpl.hpp``; clamped outside.
API_VOLTAGE_V: FloatArray = np.array([0.30, 0.39, 0.41, 0.50, 0.75, 0.80, 0.95, 1.05, 1.30, 1.40, 1.55, 1.80, 2.35, 2.55])
API_DISTANCE_M: FloatArray = np.array([0.41, 0.35, 0.30, 0.25, 0.18, 0.16, 0.14, 0.12, 0.10, 0.09, 0.08, 0.07, 0.05, 0.04])


def distance_to_voltage(d: npt.ArrayLike) -> FloatArray:
    """Sensor distance (m) → voltage (V), Webots table, linear interpolation.

    ``inf`` (no hit) and anything beyond 0.40 m give :data:`FLOOR_VOLTAGE`; under 0.03 m
    gives 3.03 V (no fold-back, see module docstring).
    """
    d = np.asarray(d, dtype=float)
    d = np.where(np.isfinite(d), d, MAX_RANGE_M)
    return np.interp(d, WEBOTS_DISTANCE_M, WEBOTS_VOLTAGE_V)


def voltage_to_distance(v: npt.ArrayLike) -> FloatArray:
    """Voltage (V) → distance (m) as the OpenRobotino API computes it.

    Linear interpolation in the API table; below 0.30 V → 0.41 m, above 2.55 V → 0.04 m
    (``rec/utils/linearapproximator.h`` clamps at the ends). E.g. 0.7 V → 0.194 m.
    """
    return np.asarray(np.interp(np.asarray(v, dtype=float), API_VOLTAGE_V, API_DISTANCE_M), dtype=np.float64)


@dataclass(slots=True)
class IRSensorArray:
    """The 9 IR sensors: pose → distances → voltages (optionally noisy).

    ``read`` reuses preallocated buffers for the ray origins and directions; the
    returned voltage array is a fresh array the caller may keep.
    """

    params: RobotParams = field(default_factory=RobotParams)
    noise: bool = False
    seed: int | None = 0
    noise_rel_sigma: float = 0.005  # Webots noise column: σ = 0.5 % of output
    headings: FloatArray = field(default_factory=lambda: IR_HEADINGS.copy())
    rng: np.random.Generator = field(init=False, repr=False)
    _origins: FloatArray = field(init=False, repr=False)
    _dirs: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.rng = np.random.default_rng(self.seed)
        n = len(self.headings)
        self._origins = np.empty((n, 2))
        self._dirs = np.empty((n, 2))

    def reset(self, seed: int | None = None) -> None:
        """Restart the noise stream (from ``seed`` or the configured one)."""
        self.rng = np.random.default_rng(self.seed if seed is None else seed)

    def rays(self, x: float, y: float, phi: float) -> tuple[FloatArray, FloatArray]:
        """World-frame ray origins (on the body circle) and unit directions, each (9, 2)."""
        a = self.headings + phi
        np.cos(a, out=self._dirs[:, 0])
        np.sin(a, out=self._dirs[:, 1])
        np.multiply(self._dirs, self.params.body_radius, out=self._origins)
        self._origins[:, 0] += x
        self._origins[:, 1] += y
        return self._origins, self._dirs

    def distances(self, world: World, x: float, y: float, phi: float) -> FloatArray:
        """Distance (m) from each sensor to the first obstacle, ``inf`` beyond 0.40 m."""
        if not world.anything_within(x, y, self.params.body_radius + MAX_RANGE_M):
            return np.full(len(self.headings), np.inf)
        o, d = self.rays(x, y, phi)
        return world.raycast(o, d, MAX_RANGE_M)

    def read(self, world: World, x: float, y: float, phi: float) -> FloatArray:
        """The 9 voltages (V), index i = sensor IR(i+1)."""
        if not world.anything_within(x, y, self.params.body_radius + MAX_RANGE_M):
            v = np.full(len(self.headings), FLOOR_VOLTAGE)  # common case: skip ray casting
        else:
            v = distance_to_voltage(world.raycast(*self.rays(x, y, phi), MAX_RANGE_M))
        if self.noise:
            v = v * (1.0 + self.noise_rel_sigma * self.rng.standard_normal(v.shape[0]))
            np.maximum(v, 0.0, out=v)
        return v


def bumper(world: World, x: float, y: float, params: RobotParams) -> bool:
    """Bumper contact (A2 ``Bumper::value``): the body circle touches an obstacle."""
    return world.in_contact(x, y, params.body_radius)


def ir_index(number: int) -> int:
    """RobotinoView sensor number (1..9) → array index (0..8); heading 40°·(number − 1)."""
    if not 1 <= number <= N_IR:
        raise ValueError(f"IR sensor number must be 1..{N_IR}, got {number}")
    return number - 1

