"""The sweep spec: TOML, validated with pydantic, errors located like the scenario files'.

    seed = 1                      # the sweep's seed; run i draws from SeedSequence([seed, i])

    [[controllers]]               # any number; default: best
    name = "best"                 # a registered controller
    label = "best"                # optional, how it is named in the output
    params = {}                   # [controller.params] of a scenario (SI units)

    [[families]]
    kind = "targets"              # random targets in free space
    runs = 200
    distance = [500.0, 6000.0]    # mm
    bearing = [-180.0, 180.0]     # deg, direction of the target seen from the start
    heading = [-180.0, 180.0]     # deg, desired final angle
    start_heading = [0.0, 0.0]    # deg

    [[families]]
    kind = "scenes"               # random obstacles around the straight path
    runs = 100
    distance = [2000.0, 5000.0]
    obstacles = [1, 4]            # how many
    size = [100.0, 300.0]         # mm, radius (circles) or half side (squares)
    shapes = ["circle", "square"]
    gap = 460.0                   # mm, smallest free gap between any two obstacles; at least
                                  # the robot's diameter, which makes every scene passable
    along = [0.2, 0.8]            # placement: fraction of the straight path ...
    offset = [-400.0, 400.0]      # ... and lateral offset from it (mm)

    [[families]]
    kind = "scenarios"            # scenario files as they are: a folder or a list of files
    path = "examples/scenarios"   # "paper" = the paper's twelve
    repeat = 1

    [perturbation]                # drawn per run (all families); defaults: none
    ir_noise = 0.005              # relative σ of the IR noise (0 = off)
    wheel_radius_error = 0.0      # σ of each wheel's relative radius error
    latency = [0.0, 0.0]          # s, uniform
    start_error = [0.0, 0.0]      # σ of the start position (mm) and heading (deg) error

    [simulation]                  # as in a scenario file (tolerance, max_time, dt, ...)

    [robot]                       # as in a scenario file, for every run (scenario files too)
    body_radius = 200.0           # mm; also the clearance kept at start and target when
                                  # placing obstacles, and the gap's lower bound
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, model_validator

from ..sim.scenario import SimulationSpec
from ..sim.scenario_schema import RobotSpec
from ..sim.spec_files import SpecFileError

from .. import data

#: The paper's scenarios (shipped with the project as package data).
PAPER_DIR = data.scenarios_dir()
BODY_RADIUS_MM = 180.0


class SpecError(SpecFileError):
    """A user error in a sweep spec (``path:line:col: key: message`` + the line and a caret)."""

    kind = "sweep spec"


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)


Range = Annotated[list[float], Field(min_length=2, max_length=2)]
IntRange = Annotated[list[int], Field(min_length=2, max_length=2)]


def _ordered(r: list[float], name: str) -> None:
    if r[0] > r[1]:
        raise ValueError(f"{name}: the range [{r[0]:g}, {r[1]:g}] is reversed")


class ControllerEntry(_Strict):
    name: str = "best"
    label: str | None = None
    params: dict[str, Any] = Field(default_factory=dict)

    @property
    def title(self) -> str:
        return self.label or self.name


#: A ``.fz`` file given as a controller takes the place of the rule base with the same
#: interface (input names) in this built-in controller, under this parameter.
FZ_SLOTS: tuple[tuple[frozenset[str], str, str], ...] = (
    (frozenset({"e", "ed"}), "fuzzy_pi", "tuner"),
    (frozenset({"e", "de", "d"}), "two_fuzzy_pi", "angular"),
    (frozenset({"IR1", "IR2", "IR3", "IR8", "IR9"}), "avoidance", "rules"),
)


def controller_from_fz(path: str) -> ControllerEntry:
    """``--controller my_tuner.fz``: the built-in controller whose rule base has its inputs."""
    import fuzzydsl

    system = fuzzydsl.load(path)  # a FuzzyError (located) for a bad file
    names = frozenset(v.name for v in system.inputs)
    for ins, ctrl, param in FZ_SLOTS:
        if names == ins:
            return ControllerEntry(name=ctrl, label=Path(path).stem, params={param: str(Path(path).resolve())})
    known = "; ".join(f"({', '.join(sorted(i))}) for {c}.{p}" for i, c, p in FZ_SLOTS)
    raise ValueError(f"{path}: inputs ({', '.join(sorted(names))}) match no controller's rule base; known: {known}")


class TargetsFamily(_Strict):
    kind: Literal["targets"]
    runs: int = Field(ge=1, le=10_000_000)
    distance: Range = Field(default_factory=lambda: [500.0, 6000.0])
    bearing: Range = Field(default_factory=lambda: [-180.0, 180.0])
    heading: Range = Field(default_factory=lambda: [-180.0, 180.0])
    start_heading: Range = Field(default_factory=lambda: [0.0, 0.0])

    @model_validator(mode="after")
    def _check(self) -> TargetsFamily:
        for n in ("distance", "bearing", "heading", "start_heading"):
            _ordered(getattr(self, n), n)
        if self.distance[0] < 0:
            raise ValueError("distance must be >= 0")
        return self


_SHAPES: tuple[Literal["circle", "square"], ...] = ("circle", "square")


class ScenesFamily(_Strict):
    kind: Literal["scenes"]
    runs: int = Field(ge=1, le=10_000_000)
    distance: Range = Field(default_factory=lambda: [2000.0, 5000.0])
    bearing: Range = Field(default_factory=lambda: [-180.0, 180.0])
    heading: Range = Field(default_factory=lambda: [-180.0, 180.0])
    obstacles: IntRange = Field(default_factory=lambda: [1, 4])
    size: Range = Field(default_factory=lambda: [100.0, 300.0])
    shapes: list[Literal["circle", "square"]] = Field(default_factory=lambda: list(_SHAPES), min_length=1)
    gap: float = Field(default=460.0, gt=0)
    along: Range = Field(default_factory=lambda: [0.2, 0.8])
    offset: Range = Field(default_factory=lambda: [-400.0, 400.0])

    @model_validator(mode="after")
    def _check(self) -> ScenesFamily:
        for n in ("distance", "bearing", "heading", "size", "along", "offset"):
            _ordered(getattr(self, n), n)
        if self.obstacles[0] > self.obstacles[1] or self.obstacles[0] < 0:
            raise ValueError(f"obstacles: [{self.obstacles[0]}, {self.obstacles[1]}] is not a count range")
        if self.size[0] <= 0:
            raise ValueError("size must be > 0")
        return self


class ScenariosFamily(_Strict):
    kind: Literal["scenarios"]
    path: str | list[str] = "paper"
    repeat: int = Field(default=1, ge=1, le=100_000)


Family = Annotated[Union[TargetsFamily, ScenesFamily, ScenariosFamily], Field(discriminator="kind")]


class PerturbationDist(_Strict):
    ir_noise: float = Field(default=0.0, ge=0, le=1)
    wheel_radius_error: float = Field(default=0.0, ge=0, le=0.1)
    latency: Range = Field(default_factory=lambda: [0.0, 0.0])
    start_error: Range = Field(default_factory=lambda: [0.0, 0.0])

    @model_validator(mode="after")
    def _check(self) -> PerturbationDist:
        _ordered(self.latency, "latency")
        if self.latency[0] < 0 or min(self.start_error) < 0:
            raise ValueError("latency and start_error must be >= 0")
        return self


class SweepSpec(_Strict):
    seed: int = Field(default=0, ge=0, lt=2**63)
    controllers: list[ControllerEntry] = Field(default_factory=lambda: [ControllerEntry()], min_length=1)
    families: list[Family] = Field(min_length=1)
    perturbation: PerturbationDist = PerturbationDist()
    simulation: SimulationSpec = SimulationSpec()
    sensors: dict[str, Any] = Field(default_factory=dict)
    robot: RobotSpec | None = None
    _source: str = PrivateAttr(default="<spec>")
    _base: Path = PrivateAttr(default_factory=Path.cwd)

    @property
    def source(self) -> str:
        return self._source

    @property
    def base(self) -> Path:
        return self._base

    @property
    def body_radius_mm(self) -> float:
        """The robot's body radius the runs use (mm): ``[robot] body_radius``, else the default."""
        return self.robot.body_radius if self.robot is not None else BODY_RADIUS_MM

    def robot_overrides(self) -> dict[str, Any]:
        """The ``[robot]`` keys the spec sets, as a scenario's ``[robot]`` table."""
        return self.robot.model_dump(exclude_unset=True) if self.robot is not None else {}


def spec_for_folder(folder: str | Path, controllers: list[str]) -> SweepSpec:
    """``fuzzyc sweep DIR/``: every scenario file in the folder, once per controller."""
    spec = SweepSpec(controllers=[ControllerEntry(name=c) for c in controllers] or [ControllerEntry()],
                     families=[ScenariosFamily(kind="scenarios", path=str(folder))])
    spec._source = str(folder)
    return spec


def deg(x: float) -> float:
    return math.radians(x)
