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
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Callable, Literal, TypeVar, Union

from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, ValidationError

from .controllers import Controller, make_controller
from .robot import Pose, RobotParams
from .batch import BatchController, Perturbation, Run, RunConfig, SensorModel
from .sensors import IRSensorArray
from .world import Circle, Polygon, World

_T = TypeVar("_T")


MM = 1e-3


# ------------------------------------------------------------------ errors
@dataclass(frozen=True, slots=True)
class ScenarioIssue:
    """One problem: dotted key (e.g. ``obstacles[1].radius``), message, 1-based line or None."""

    key: str
    message: str
    line: int | None = None
    col: int | None = None


class ScenarioError(ValueError):
    """A user error in a scenario file.

    ``str()`` gives one ``file:line:col: key: message`` line per issue, followed by the source
    line and a caret under the key when the text is known.
    """

    def __init__(self, source: str, issues: list[ScenarioIssue], text: str | None = None) -> None:
        self.source = source
        self.issues = issues
        src_lines = (text if text is not None else _source_text(source)).splitlines()
        lines: list[str] = []
        for i in issues:
            if i.line and i.line <= len(src_lines):
                raw = src_lines[i.line - 1]
                col = i.col or _col_of(raw, i.key)
                lines.append(f"{source}:{i.line}:{col}: {i.key}: {i.message}")
                lines.append("    " + raw.rstrip())
                lines.append("    " + " " * (col - 1) + "^")
            elif i.line:
                lines.append(f"{source}:{i.line}:1: {i.key}: {i.message}")
            else:
                lines.append(f"{source}: {i.key}: {i.message}" if i.key else f"{source}: {i.message}")
        head = "cannot read scenario" if issues and not issues[0].key else "invalid scenario"
        super().__init__(head + "\n  " + "\n  ".join(lines))


def _col_of(line: str, key: str) -> int:
    """1-based column of the key's last name in ``line`` (of its value for a list item), else
    the first non-blank character."""
    name = re.sub(r"\[\d+\]$", "", key).rsplit(".", 1)[-1] if key else ""
    if name and not name.startswith("<"):
        m = re.search(r"(?<![A-Za-z0-9_])" + re.escape(name) + r"(?![A-Za-z0-9_])", line)
        if m:
            return m.start() + 1
    return len(line) - len(line.lstrip()) + 1


# ------------------------------------------------------------------ schema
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

    def make_batch_controller(self, params: RobotParams | None = None) -> BatchController:
        """``[controller]`` in its batched form (a one-run controller wrapped if it has none)."""
        robot = params or self.robot_params()
        from .batch_controllers import make_batch_controller

        return self._located(lambda: make_batch_controller(self.controller.name,
                                                           self.controller.params, robot))

    def make_controller(self, params: RobotParams | None = None) -> Controller:
        """Build ``[controller]`` via the registry; bad names/params become ScenarioError."""
        return self._located(lambda: make_controller(self.controller.name, self.controller.params,
                                                     params or self.robot_params()))

    def _located(self, build: Callable[[], _T]) -> _T:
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
    _TEXTS[source] = text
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
        raise ScenarioError(source, _issues(e, data, text)) from None
    sc._source = source
    _TEXTS[source] = text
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


# Source texts by name, so controller-parameter errors found later can still cite lines.
_TEXTS: dict[str, str] = {}


def _source_text(source: str) -> str:
    return _TEXTS.get(source, "")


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


def _issues(err: ValidationError, data: dict[str, Any], text: str, prefix: tuple[Any, ...] = (),
            tag: str = "type") -> list[ScenarioIssue]:
    out: list[ScenarioIssue] = []
    for e in err.errors(include_url=False):
        loc = _data_loc(data, prefix + tuple(e["loc"]))
        if e["type"] in ("union_tag_invalid", "union_tag_not_found"):
            loc += (tag,)  # the discriminator key itself is what is wrong
        key = _dotted(loc) or "<top level>"
        msg = e["msg"]
        if e["type"] == "extra_forbidden":
            parent = tuple(p for p in loc[:-1] if isinstance(p, str))
            model = _ALLOWED.get(parent)
            if model is None and parent == ("obstacles",):
                model = CircleSpec if _get(data, loc[:-1]).get("type") == "circle" else PolygonSpec
            msg = "unknown key"
            if model is not None:
                msg += f" (allowed: {', '.join(model.model_fields)})"
        elif e["type"] == "missing":
            msg = "required key is missing"
        elif "input" in e and e["type"] not in ("value_error", "union_tag_invalid"):
            msg += f" (got {e['input']!r})"
        out.append(ScenarioIssue(key, msg, _line_of(text, loc)))
    return out


def _get(data: Any, loc: tuple[Any, ...]) -> Any:
    for p in loc:
        data = data[p]
    return data


def _data_loc(data: Any, loc: tuple[Any, ...]) -> tuple[Any, ...]:
    """Drop pydantic's union tags ('circle', 'polygon') that are not keys of the data."""
    out: list[Any] = []
    node = data
    for i, p in enumerate(loc):
        if isinstance(node, dict) and p in node:
            node = node[p]
            out.append(p)
        elif isinstance(node, list) and isinstance(p, int) and 0 <= p < len(node):
            node = node[p]
            out.append(p)
        elif isinstance(node, dict) and isinstance(p, str) and i + 1 < len(loc):
            continue  # a union tag inserted by pydantic
        else:
            out.append(p)  # a missing key: keep it so the message names it
            node = None
    return tuple(out)


def _dotted(loc: tuple[Any, ...]) -> str:
    s = ""
    for p in loc:
        s += f"[{p}]" if isinstance(p, int) else (f".{p}" if s else str(p))
    return s


_HEADER = re.compile(r"^\s*(\[\[?)\s*([^\]]+?)\s*\]\]?")
_KEY = re.compile(r"^\s*([A-Za-z0-9_\-.\"' ]+?)\s*=")


def _line_of(text: str, loc: tuple[Any, ...]) -> int | None:
    """1-based line where ``loc`` (or its nearest present ancestor) is written, else None.

    A light scan, not a TOML parser: it tracks ``[table]``/``[[array]]`` headers and
    ``key =`` lines, which covers the files this project writes.
    """
    if not text:
        return None
    lines: dict[tuple[Any, ...], int] = {}
    table: tuple[Any, ...] = ()
    counts: dict[tuple[str, ...], int] = {}
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0]
        h = _HEADER.match(line)
        if h:
            parts = tuple(x.strip().strip("\"'") for x in h.group(2).split("."))
            if h.group(1) == "[[":
                i = counts.get(parts, 0)
                counts[parts] = i + 1
                table = parts + (i,)
            else:
                # [obstacles.x] style sub-tables of the last array element are not used here.
                table = parts
            lines.setdefault(table, n)
            continue
        k = _KEY.match(line)
        if k:
            parts = tuple(x.strip().strip("\"'") for x in k.group(1).split("."))
            lines.setdefault(table + parts, n)
    for end in range(len(loc), 0, -1):
        if loc[:end] in lines:
            return lines[loc[:end]]
    return None
