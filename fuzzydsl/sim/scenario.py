"""Scenario files: TOML in the paper's units (mm, degrees), validated with pydantic v2.

Schema (every table optional except ``[target]``; unknown keys are errors)::

    name = "target_3500_2000_phi40"        # optional
    description = "Table 2/3, 40 deg"      # optional

    [start]                 # default (0, 0, 0)
    x = 0.0                 # mm
    y = 0.0                 # mm
    phi = 0.0               # deg, counter-clockwise

    [target]                # required
    x = 3500.0              # mm
    y = 2000.0              # mm
    phi = 40.0              # deg, desired final angle

    [[obstacles]]           # any number
    type = "circle"
    x = 810.0               # mm, centre
    y = 920.0
    radius = 150.0          # mm

    [[obstacles]]
    type = "polygon"
    vertices = [[0, 0], [300, 0], [300, 300], [0, 300]]   # mm

    [simulation]
    dt = 0.05               # s, control period T (default 0.05)
    max_time = 300.0        # s (default 300) — or max_steps = 6000 (wins if given)
    stop_on_bumper = true

    stall_time = 5.0        # s at rest outside the tolerance ends the run (0: never)
    loop = "single"         # or "batched": the sweep's lockstep loop, bit for bit a sweep's row

    [simulation.tolerance]  # the run ends when the robot has settled at the target:
    position = 5.0          # mm (default 5)
    angle = 0.5             # deg (default 0.5)
    speed = 10.0            # mm/s, executed speed below this (default 10)
    rate = 1.0              # deg/s, executed turn rate below this (default 1)

    [sensors]
    noise = false           # Gaussian IR noise on/off
    noise_sigma = 0.005     # relative σ when on (Webots table: 0.5 % of the output)
    rays = 5                # rays per sensor's beam cone (1: the single-ray model)
    aperture = 10.0         # deg, full cone (see fuzzydsl.sim.batch.DEFAULT_APERTURE)
    seed = 0                # seed of the run's noise

    [perturbation]          # departures from the nominal robot, all default 0
    wheel_radius_error = [0.0, 0.0, 0.0]   # relative error of each true wheel radius
    latency = 0.0           # s between a command and its execution (whole periods)
    start_error = [0.0, 0.0, 0.0]          # mm, mm, deg added to [start]

    [robot]                 # overrides of RobotParams, paper units
    wheel_radius = 40.0     # mm
    base_radius = 132.0     # mm
    gear = 16.0
    body_radius = 180.0     # mm
    max_motor_rpm = 3000.0
    max_accel = 400.0       # mm/s^2
    max_angular_accel = 180.0  # deg/s^2
    limit_wheel_speed = true
    limit_acceleration = true
    accel_frame = "body"    # or "world": where the ramp measures the change (RobotParams)

    [controller]
    name = "pi"             # a name registered with register_controller
    [controller.params]     # free-form, passed verbatim (SI units) to the factory
    kp = [1.0, 1.0, 1.0]

Errors are raised as :class:`ScenarioError`, whose message names the file, the line
(found by scanning the TOML text for the key) and the dotted key.
"""

from __future__ import annotations

import math
import re
import sys

if sys.version_info >= (3, 11):
    import tomllib
else:  # the tomli backport, a dependency on 3.10
    import tomli as tomllib
from pathlib import Path
from typing import Any, Callable, TypeVar

from pydantic import BaseModel, Field, PrivateAttr, ValidationError

from .controllers import Controller, make_controller
from .robot import Pose, RobotParams
from .runs import Perturbation, Run, RunConfig, SensorModel
from .scenario_errors import ScenarioError, ScenarioIssue, _issues, _line_of, _source_text, remember_text
from .scenario_schema import (CircleSpec, ControllerSpec, ObstacleSpec, PerturbationSpec, PolygonSpec, RobotSpec,
                              SensorSpec, SimulationSpec, StartSpec, TargetSpec, ToleranceSpec, _Strict)
from .sensors import IRSensorArray
from .world import Circle, Polygon, World

__all__ = ["Scenario", "ScenarioError", "ScenarioIssue", "SensorSpec", "SimulationSpec", "load_scenario",
           "parse_scenario", "_issues", "_line_of"]

_T = TypeVar("_T")
MM = 1e-3


class Scenario(_Strict):
    """A validated scenario; conversion helpers return SI objects for the simulator."""

    name: str | None = None
    description: str | None = None
    start: StartSpec = StartSpec()
    target: TargetSpec
    obstacles: list[ObstacleSpec] = Field(default_factory=list)
    simulation: SimulationSpec = SimulationSpec()
    sensors: SensorSpec = SensorSpec()
    robot: RobotSpec = RobotSpec()
    perturbation: PerturbationSpec = PerturbationSpec()
    controller: ControllerSpec = ControllerSpec()
    _source: str = PrivateAttr(default="<scenario>")

    @property
    def source(self) -> str:
        return self._source

    # -------------------------------------------------------------- builders
    def start_pose(self) -> Pose:
        """The start the robot really has: [start] plus perturbation.start_error."""
        e = self.perturbation.start_error
        return Pose((self.start.x + e[0]) * MM, (self.start.y + e[1]) * MM, math.radians(self.start.phi + e[2]))

    def target_pose(self) -> Pose:
        return Pose(self.target.x * MM, self.target.y * MM, math.radians(self.target.phi))

    def world(self) -> World:
        obs: list[Circle | Polygon] = []
        for o in self.obstacles:
            if isinstance(o, CircleSpec):
                obs.append(Circle(o.x * MM, o.y * MM, o.radius * MM))
            else:
                obs.append(Polygon(tuple((vx * MM, vy * MM) for vx, vy in o.vertices)))
        return World(tuple(obs))

    def robot_params(self) -> RobotParams:
        r = self.robot
        return RobotParams(
            wheel_radius=r.wheel_radius * MM,
            base_radius=r.base_radius * MM,
            gear=r.gear,
            body_radius=r.body_radius * MM,
            max_motor_rpm=r.max_motor_rpm if r.limit_wheel_speed else None,
            max_accel=r.max_accel * MM if r.limit_acceleration else None,
            max_angular_accel=math.radians(r.max_angular_accel) if r.limit_acceleration else None,
            accel_frame=r.accel_frame,
        )

    def run_config(self) -> RunConfig:
        s = self.simulation
        steps = s.max_steps if s.max_steps is not None else math.ceil(s.max_time / s.dt - 1e-9)
        t = s.tolerance
        return RunConfig(
            dt=s.dt,
            max_steps=steps,
            pos_tol=t.position * MM,
            ang_tol=math.radians(t.angle),
            settle_speed=t.speed * MM,
            settle_omega=math.radians(t.rate),
            stall_time=s.stall_time or None,
            stop_on_bumper=s.stop_on_bumper,
        )

    def sensor_array(self, params: RobotParams | None = None) -> IRSensorArray:
        """The legacy one-ray sensor object (kept for callers of ``IRSensorArray``)."""
        return IRSensorArray(params or self.robot_params(), noise=self.sensors.noise,
                             seed=self.sensors.seed, noise_rel_sigma=self.sensors.noise_sigma)

    def sensor_model(self) -> SensorModel:
        s = self.sensors
        return SensorModel(rays=s.rays, aperture=math.radians(s.aperture), noise=s.noise_sigma if s.noise else 0.0)

    def to_run(self) -> Run:
        """The SI run the simulator takes (everything but the robot and the controller)."""
        p = self.perturbation
        cfg = self.run_config()
        return Run(
            start=self.start_pose(),
            target=self.target_pose(),
            world=self.world(),
            config=cfg,
            sensors=self.sensor_model(),
            perturbation=Perturbation(tuple(p.wheel_radius_error), int(round(p.latency / cfg.dt))),  # type: ignore[arg-type]
            seed=self.sensors.seed,
        )

    def make_controller(self, params: RobotParams | None = None) -> Controller:
        """Build ``[controller]`` via the registry; bad names/params become ScenarioError."""
        return self.located(lambda: make_controller(self.controller.name, self.controller.params,
                                                     params or self.robot_params()))

    def located(self, build: Callable[[], _T]) -> _T:
        """``build()``, with a bad ``[controller]`` name or params as a located ScenarioError."""
        text = _source_text(self._source)
        try:
            return build()
        except KeyError as e:
            loc: tuple[Any, ...] = ("controller", "name")
            raise ScenarioError(self._source, [ScenarioIssue("controller.name", str(e.args[0]), _line_of(text, loc))]) from None
        except ValidationError as e:
            issues = _issues(e, {"controller": {"params": self.controller.params}}, text, prefix=("controller", "params"))
            raise ScenarioError(self._source, issues) from None
        except (TypeError, ValueError) as e:
            loc = ("controller", "params")
            raise ScenarioError(self._source, [ScenarioIssue("controller.params", str(e), _line_of(text, loc))]) from None


# ------------------------------------------------------------------ loading
def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as e:
        raise ScenarioError(str(p), [ScenarioIssue("", e.strerror or str(e))]) from None
    return parse_scenario(text, source=str(p))


def parse_scenario(text: str, source: str = "<string>") -> Scenario:
    """Validate scenario TOML ``text``; ``source`` names it in error messages."""
    remember_text(source, text)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        m = re.search(r"line (\d+)", str(e))
        c = re.search(r"column (\d+)", str(e))
        raise ScenarioError(source, [ScenarioIssue("<toml>", str(e), int(m.group(1)) if m else None,
                                                   int(c.group(1)) if c else None)]) from None
    try:
        sc = Scenario.model_validate(data)
    except ValidationError as e:
        raise ScenarioError(source, _issues(e, data, text, allowed=_ALLOWED, obstacle_models=(CircleSpec, PolygonSpec))) from None
    sc._source = source
    remember_text(source, text)
    _check_poses(sc, text)
    return sc


def _check_poses(sc: Scenario, text: str) -> None:
    # A start or target inside an obstacle is a typo in the file, not a test case.
    w, r = sc.world(), sc.robot.body_radius * MM
    issues = [
        ScenarioIssue(
            which,
            f"pose ({p.x:g}, {p.y:g}) mm: the robot body (radius {sc.robot.body_radius:g} mm) overlaps an obstacle",
            _line_of(text, (which,)),
        )
        for which, p in (("start", sc.start), ("target", sc.target))
        if w.in_contact(p.x * MM, p.y * MM, r)
    ]
    if issues:
        raise ScenarioError(sc.source, issues)


_ALLOWED: dict[tuple[str, ...], type[BaseModel]] = {
    (): Scenario,
    ("start",): StartSpec,
    ("target",): TargetSpec,
    ("simulation",): SimulationSpec,
    ("simulation", "tolerance"): ToleranceSpec,
    ("sensors",): SensorSpec,
    ("robot",): RobotSpec,
    ("perturbation",): PerturbationSpec,
    ("controller",): ControllerSpec,
}
