"""The one-run controller interface and the registry of controllers by name.

A controller is any object with ``reset()`` and ``__call__(obs) -> Command``; the
runner calls ``reset()`` once, then the controller once per control period with an
:class:`Observation`. Controllers register by name with :func:`register_controller`, so
scenario files can select them (``[controller] name = "..."``); a batched form registers under
the same name with :func:`~fuzzydsl.sim.registry.register_batch_controller`. The built-in
controllers, one module each, are listed in :mod:`~fuzzydsl.sim.builtin`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Mapping, NamedTuple, Protocol, runtime_checkable

import numpy as np
import numpy.typing as npt

from .robot import RobotParams, Velocity, wrap_angle

FloatArray = npt.NDArray[np.float64]


class Command(NamedTuple):
    """Robot-frame velocity command and a controller-defined mode flag.

    vx forward and vy left in m/s, omega counter-clockwise in rad/s. ``mode`` is
    recorded in the trajectory (e.g. 0 = go to goal, 1 = avoiding an obstacle).
    """

    vx: float
    vy: float
    omega: float
    mode: int = 0


@dataclass(frozen=True, slots=True)
class Observation:
    """What a controller sees at step k (time t = k·dt), SI units.

    ``ir`` holds the 9 IR voltages (index i = sensor IR(i+1), heading 40°·i);
    ``velocity`` is the robot-frame velocity executed over the previous period
    (after limits), which is what the wheel encoders would report.
    """

    k: int
    t: float
    dt: float
    x: float
    y: float
    phi: float
    target_x: float
    target_y: float
    target_phi: float
    ir: FloatArray
    bumper: bool
    velocity: Velocity

    @property
    def error(self) -> tuple[float, float, float]:
        """Paper eq. (3): (x − x_d, y − y_d, wrap(φ − φ_d)), world frame."""
        return (self.x - self.target_x, self.y - self.target_y, wrap_angle(self.phi - self.target_phi))

    @property
    def distance(self) -> float:
        """Paper eq. (10): d = √((x_d − x)² + (y_d − y)²)."""
        return math.hypot(self.target_x - self.x, self.target_y - self.y)


@runtime_checkable
class Controller(Protocol):
    """Interface every controller implements."""

    def reset(self) -> None:
        """Forget all internal state (integrators, filters, previous errors)."""

    def __call__(self, obs: Observation) -> Command:
        """Return the robot-frame command for this control period."""


# ---------------------------------------------------------------- registry
ControllerFactory = Callable[[Mapping[str, Any], RobotParams], Controller]
CONTROLLERS: dict[str, ControllerFactory] = {}


def register_controller(name: str) -> Callable[[ControllerFactory], ControllerFactory]:
    """Decorator: make ``factory(params, robot)`` available under ``name``."""

    def deco(factory: ControllerFactory) -> ControllerFactory:
        if name in CONTROLLERS and CONTROLLERS[name] is not factory:
            raise ValueError(f"controller {name!r} is already registered")
        CONTROLLERS[name] = factory
        return factory

    return deco


def make_controller(name: str, params: Mapping[str, Any] | None = None, robot: RobotParams | None = None) -> Controller:
    """Build a registered controller. Raises KeyError for an unknown name and
    pydantic ``ValidationError``/``ValueError`` for bad parameters."""
    try:
        factory = CONTROLLERS[name]
    except KeyError:
        raise KeyError(f"unknown controller {name!r}; known: {', '.join(sorted(CONTROLLERS)) or 'none'}") from None
    return factory(dict(params or {}), robot or RobotParams())


Triple = tuple[float, float, float]


def triple(v: float | list[float] | tuple[float, ...]) -> Triple:
    """A number or three numbers (x, y, φ) as a triple."""
    if isinstance(v, (int, float)):
        return (float(v), float(v), float(v))
    if len(v) != 3:
        raise ValueError(f"expected a number or 3 numbers (x, y, phi), got {len(v)}")
    return (float(v[0]), float(v[1]), float(v[2]))
