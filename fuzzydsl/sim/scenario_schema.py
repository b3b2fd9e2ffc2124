"""The pydantic schema of scenario files (paper units: mm, degrees); see :mod:`.scenario`."""

from __future__ import annotations

from typing import Annotated, Any, Literal, Union

from pydantic import BaseModel, ConfigDict, Field


class _Strict(BaseModel):
    # strict: TOML already yields typed values, so "3500" (a string) is a mistake, not a number.
    # allow_inf_nan=False: an infinite tolerance "settles" at once and a NaN obstacle is never
    # hit; neither is a scenario anyone means to write.
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)


class StartSpec(_Strict):
    x: float = 0.0
    y: float = 0.0
    phi: float = 0.0


class TargetSpec(_Strict):
    x: float
    y: float
    phi: float


class CircleSpec(_Strict):
    type: Literal["circle"]
    x: float
    y: float
    radius: float = Field(gt=0)
    name: str | None = None


class PolygonSpec(_Strict):
    type: Literal["polygon"]
    vertices: list[Annotated[list[float], Field(min_length=2, max_length=2)]] = Field(min_length=3)
    name: str | None = None


ObstacleSpec = Annotated[Union[CircleSpec, PolygonSpec], Field(discriminator="type")]


class ToleranceSpec(_Strict):
    position: float = Field(default=5.0, gt=0)
    angle: float = Field(default=0.5, gt=0)
    speed: float = Field(default=10.0, gt=0)
    rate: float = Field(default=1.0, gt=0)


class SimulationSpec(_Strict):
    dt: float = Field(default=0.05, gt=0)
    max_time: float = Field(default=300.0, gt=0)
    max_steps: int | None = Field(default=None, ge=0)
    stop_on_bumper: bool = True
    stall_time: float = Field(default=5.0, ge=0)
    tolerance: ToleranceSpec = ToleranceSpec()
    # which loop runs a single scenario: the fast one-run loop, or the sweep's lockstep loop (a
    # sweep's failure files say "batched", so that replaying one gives the sweep's floats exactly)
    loop: Literal["single", "batched"] = "single"


class SensorSpec(_Strict):
    noise: bool = False
    noise_sigma: float = Field(default=0.005, ge=0, le=1)
    rays: int = Field(default=5, ge=1, le=64)
    aperture: float = Field(default=10.0, ge=0, lt=180)
    seed: int = Field(default=0, ge=0, lt=2**64)


class PerturbationSpec(_Strict):
    wheel_radius_error: Annotated[list[Annotated[float, Field(gt=-0.5, lt=0.5)]], Field(min_length=3, max_length=3)] = \
        Field(default_factory=lambda: [0.0, 0.0, 0.0])
    latency: float = Field(default=0.0, ge=0, le=10)
    start_error: Annotated[list[float], Field(min_length=3, max_length=3)] = Field(default_factory=lambda: [0.0, 0.0, 0.0])


class RobotSpec(_Strict):
    wheel_radius: float = Field(default=40.0, gt=0)
    base_radius: float = Field(default=132.0, gt=0)
    gear: float = Field(default=16.0, gt=0)
    body_radius: float = Field(default=180.0, gt=0)
    max_motor_rpm: float = Field(default=3000.0, gt=0)
    max_accel: float = Field(default=400.0, gt=0)
    max_angular_accel: float = Field(default=180.0, gt=0)
    limit_wheel_speed: bool = True
    limit_acceleration: bool = True
    accel_frame: Literal["body", "world"] = "body"


class ControllerSpec(_Strict):
    name: str = "pi"
    params: dict[str, Any] = Field(default_factory=dict)
