"""The tuning spec: TOML, validated with pydantic, every error located (``path:line:col`` + caret).

    seed = 15                          # CMA-ES seed (and nothing else: sweeps carry their own)

    [[rules]]                          # the rule file(s) to tune
    path = "nav_speed.start.fz"        # relative to the spec
    tuned = "../../rules/nav_speed.fz" # where the tuned file goes (-o overrides for one file)
    slot = "speed"                     # the controller parameter that takes this file (sweeps)

    [[params]]                         # what may move (see fuzzydsl/tune/params.py for paths)
    path = "speed:d.Near.c"            # FILE:PATH, FILE = a [[rules]] slot or file stem; the
    lo = 0.05                          #   prefix may be left out when there is one file
    hi = 1.0                           # bounds: default the variable's universe, never beyond
    tie = true                         # move equal numbers of the same variable together

    [[params]]
    path = "gains.omega_max"           # a controller parameter (sweep objective); lo and hi needed
    lo = 0.5
    hi = 2.0

    [optimiser]
    popsize = 8
    generations = 10
    sigma = 0.25                       # initial step, as a fraction of each parameter's range

    [objective]                        # kind = "sweep" ...
    kind = "sweep"
    sweep = "navigation_train.toml"    # a sweep spec: families, perturbation, simulation
    controller = "rule_best"
    params = {}                        # fixed controller parameters
    [objective.weights]                # cost per run, averaged: see objective.py
    failure = 10.0

    [objective]                        # ... or kind = "data"
    kind = "data"
    csv = "fit.csv"                    # header = the system's input and output names

    [validation]                       # held out: never seen by the optimiser
    sweep = "navigation_validation.toml"   # or csv = "fit_validation.csv"
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, PrivateAttr

from ..errors import FuzzyError
from ..model import System
from ..sim.scenario_errors import ScenarioIssue, _line_of
from ..sim.spec_files import SpecFileError, read_spec_text, validated
from .params import Parameter, PathError, resolve


class TuneSpecError(SpecFileError):
    """A user error in a tuning spec (``path:line:col: key: message`` + the line and a caret)."""

    kind = "tuning spec"


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class RulesEntry(_Strict):
    path: str
    tuned: str | None = None
    slot: str | None = None


class ParamEntry(_Strict):
    path: str
    lo: float | None = None
    hi: float | None = None
    tie: bool = True
    x0: float | None = None


class Optimiser(_Strict):
    method: Literal["cma"] = "cma"
    popsize: int = Field(default=8, ge=2, le=10_000)
    generations: int = Field(default=10, ge=1, le=100_000)
    sigma: float = Field(default=0.25, gt=0, le=1)


class Weights(_Strict):
    """Cost of one run (averaged over the family); see :mod:`fuzzydsl.tune.objective`."""

    failure: float = Field(default=10.0, ge=0)      # not settled, or touched an obstacle
    collision: float = Field(default=20.0, ge=0)    # any contact
    path_ratio: float = Field(default=1.0, ge=0)    # (travelled / straight − 1), obstacle-free runs
    time: float = Field(default=0.01, ge=0)         # per second of run time
    angle_error: float = Field(default=0.1, ge=0)   # per degree at the final pose
    position_error: float = Field(default=10.0, ge=0)  # per metre at the final pose
    clearance: float = Field(default=50.0, ge=0)    # per metre below the margin
    margin: float = Field(default=0.05, ge=0)       # m


class SweepObjective(_Strict):
    kind: Literal["sweep"]
    sweep: str
    controller: str
    params: dict[str, Any] = Field(default_factory=dict)
    weights: Weights = Weights()
    runs: int | None = Field(default=None, ge=1)     # the first N runs of the family only


class DataObjective(_Strict):
    kind: Literal["data"]
    csv: str


Objective = Annotated[Union[SweepObjective, DataObjective], Field(discriminator="kind")]


class Validation(_Strict):
    sweep: str | None = None
    csv: str | None = None


class TuneSpec(_Strict):
    seed: int = Field(default=0, ge=0, lt=2**31)
    rules: list[RulesEntry] = Field(min_length=1)
    params: list[ParamEntry] = Field(min_length=1)
    optimiser: Optimiser = Optimiser()
    objective: Objective
    validation: Validation = Validation()
    _source: str = PrivateAttr(default="<spec>")
    _base: Path = PrivateAttr(default_factory=Path.cwd)

    @property
    def source(self) -> str:
        return self._source

    @property
    def base(self) -> Path:
        return self._base

    def resolve_path(self, p: str) -> Path:
        q = Path(p)
        return q if q.is_absolute() else self._base / q


@dataclass(frozen=True)
class RuleFile:
    """One rule file of the tune: where it is, its text, its model, its controller slot."""

    key: str
    path: Path
    text: str
    system: System
    tuned: Path | None
    slot: str | None


@dataclass(frozen=True)
class Problem:
    """A checked spec: the files, the parameters (file key + :class:`Parameter`, or a gain)."""

    spec: TuneSpec
    files: list[RuleFile]
    params: list[tuple[str, Parameter]]  # file key ("gains" for controller parameters)

    @property
    def x0(self) -> list[float]:
        return [p.x0 for _, p in self.params]

    @property
    def bounds(self) -> tuple[list[float], list[float]]:
        return [p.lo for _, p in self.params], [p.hi for _, p in self.params]


def load_problem(path: str | Path) -> Problem:
    text, base = read_spec_text(path, TuneSpecError)
    return parse_problem(text, str(path), base)


def parse_problem(text: str, source: str = "<spec>", base: Path | None = None) -> Problem:
    spec = validated(TuneSpec, text, source, TuneSpecError)
    spec._source = source
    spec._base = base or Path.cwd()
    return _check(spec, text)


def _issue(text: str, loc: tuple[Any, ...], msg: str) -> ScenarioIssue:
    key = "".join(f"[{p}]" if isinstance(p, int) else ("." if i else "") + p for i, p in enumerate(loc))
    return ScenarioIssue(key, msg, _line_of(text, loc), None)


def _check(spec: TuneSpec, text: str) -> Problem:
    """Everything that can be checked before a single run: files, paths, bounds, CSV columns."""
    import fuzzydsl

    issues: list[ScenarioIssue] = []
    files: list[RuleFile] = []
    for i, r in enumerate(spec.rules):
        fp = spec.resolve_path(r.path)
        try:
            ftext = fp.read_text(encoding="utf-8")
            system = fuzzydsl.loads(ftext, str(fp))
        except OSError as e:
            issues.append(_issue(text, ("rules", i, "path"), f"{fp}: {e.strerror or e}"))
            continue
        except FuzzyError as e:
            issues.append(_issue(text, ("rules", i, "path"), f"{fp}: {e}"))
            continue
        key = r.slot or fp.name.split(".")[0]
        files.append(RuleFile(key, fp, ftext, system, spec.resolve_path(r.tuned) if r.tuned else None, r.slot))
    if issues:
        raise TuneSpecError(spec.source, issues, text)
    by_key = {f.key: f for f in files}
    by_key.update({f.path.name.split(".")[0]: f for f in files if f.path.name.split(".")[0] not in by_key})
    params: list[tuple[str, Parameter]] = []
    seen: set[str] = set()
    fixed = spec.objective.params if isinstance(spec.objective, SweepObjective) else {}
    for i, pe in enumerate(spec.params):
        loc = ("params", i, "path")
        if pe.path in seen:
            issues.append(_issue(text, loc, f"'{pe.path}' is listed twice"))
            continue
        seen.add(pe.path)
        if pe.path.startswith("gains."):
            name = pe.path[len("gains."):]
            if not isinstance(spec.objective, SweepObjective):
                issues.append(_issue(text, loc, "controller gains move only with a sweep objective"))
                continue
            if pe.lo is None or pe.hi is None:
                issues.append(_issue(text, loc, f"gain '{name}' needs lo and hi"))
                continue
            x0 = pe.x0 if pe.x0 is not None else fixed.get(name)
            if not isinstance(x0, (int, float)):
                issues.append(_issue(text, loc, f"gain '{name}' needs a start value: x0, or objective.params.{name}"))
                continue
            params.append(("gains", Parameter(pe.path, (), float(x0), pe.lo, pe.hi)))
        else:
            fkey, _, ppath = pe.path.rpartition(":")
            if not fkey and len(files) > 1:
                issues.append(_issue(text, loc, f"several rule files: write FILE:{ppath} "
                                     f"(FILE one of {', '.join(f.key for f in files)})"))
                continue
            rf = by_key.get(fkey) if fkey else files[0]
            if rf is None:
                issues.append(_issue(text, loc, f"no rule file '{fkey}' (known: {', '.join(f.key for f in files)})"))
                continue
            try:
                par = resolve(rf.system, rf.text, ppath, pe.tie)
            except PathError as e:
                issues.append(_issue(text, loc, f"{rf.path.name}: {e}"))
                continue
            params.append((rf.key, par))
        par = params[-1][1]
        lo = par.lo if pe.lo is None else pe.lo
        hi = par.hi if pe.hi is None else pe.hi
        for name, val in (("lo", pe.lo), ("hi", pe.hi)):
            if val is not None and not par.path.startswith("gains.") and not (par.lo <= val <= par.hi):
                issues.append(_issue(text, ("params", i, name), f"{name} = {val:g} is outside [{par.lo:g}, {par.hi:g}], "
                                     f"the range '{par.path}' can take in its universe"))
        if not lo < hi:
            issues.append(_issue(text, ("params", i, "hi"), f"empty range: lo = {lo:g}, hi = {hi:g}"))
        elif not lo <= par.x0 <= hi:
            issues.append(_issue(text, ("params", i, "lo"), f"the current value {par.x0:g} is outside [{lo:g}, {hi:g}]"))
        params[-1] = (params[-1][0], Parameter(par.path, par.slots, par.x0, lo, hi, par.shift))
    issues += _check_objective(spec, text, files)
    if issues:
        raise TuneSpecError(spec.source, issues, text)
    return Problem(spec, files, params)


def _check_objective(spec: TuneSpec, text: str, files: list[RuleFile]) -> list[ScenarioIssue]:
    out: list[ScenarioIssue] = []
    obj = spec.objective
    if isinstance(obj, DataObjective):
        if len(files) != 1:
            out.append(_issue(text, ("rules",), "a data objective fits exactly one rule file"))
            return out
        for loc, name in ((("objective", "csv"), obj.csv), (("validation", "csv"), spec.validation.csv)):
            if name is None:
                continue
            try:
                read_csv(spec.resolve_path(name), files[0].system)
            except CsvError as e:
                out.append(_issue(text, loc, str(e)))
        if spec.validation.sweep:
            out.append(_issue(text, ("validation", "sweep"), "a data objective validates on a csv, not a sweep"))
    else:
        from ..sim.registry import make_batch_controller
        from ..sweep.loading import load_spec
        from ..sweep.spec import SpecError

        for loc, name in ((("objective", "sweep"), obj.sweep), (("validation", "sweep"), spec.validation.sweep)):
            if name is None:
                continue
            try:
                load_spec(spec.resolve_path(name))
            except SpecError as e:
                out.append(_issue(text, loc, str(e).splitlines()[0]))
        params = dict(obj.params)
        params.update({f.slot: str(f.path) for f in files if f.slot})
        missing = [f.path.name for f in files if not f.slot]
        if missing:
            out.append(_issue(text, ("rules",), f"with a sweep objective every rule file needs a slot "
                                                f"(the controller parameter it feeds): {', '.join(missing)}"))
        try:
            make_batch_controller(obj.controller, params)
        except (KeyError, ValueError, TypeError) as e:
            out.append(_issue(text, ("objective", "controller"), str(e).strip('"')))
        if spec.validation.csv:
            out.append(_issue(text, ("validation", "csv"), "a sweep objective validates on a sweep, not a csv"))
    return out


class CsvError(ValueError):
    """A CSV that does not fit the system: ``path:line:col: message`` + the line and a caret."""


@dataclass(frozen=True)
class Table:
    inputs: dict[str, list[float]]
    outputs: dict[str, list[float]]

    @property
    def rows(self) -> int:
        return len(next(iter(self.inputs.values())))


def _located(path: Path, line: int, col: int, src: str, msg: str) -> CsvError:
    return CsvError(f"{path}:{line}:{col}: {msg}\n    {src}\n    {' ' * (col - 1)}^")


def read_csv(path: Path, system: System) -> Table:
    """The rows of ``path``; its header must name every input and output of ``system`` and no
    other column; every cell a finite number."""
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as e:
        raise CsvError(f"{path}: {e.strerror or e}") from None
    lines = text.splitlines()
    if not lines:
        raise CsvError(f"{path}:1:1: empty file; expected a header row")
    header = next(csv.reader(io.StringIO(lines[0])))
    want_in = [v.name for v in system.inputs]
    want_out = [v.name for v in system.outputs]
    col = 1
    for name in header:
        if name.strip() not in (*want_in, *want_out):
            raise _located(path, 1, col, lines[0], f"column '{name.strip()}' is neither an input nor an output of "
                           f"'{system.name}' (inputs: {', '.join(want_in)}; outputs: {', '.join(want_out)})")
        col += len(name) + 1
    names = [h.strip() for h in header]
    absent = [n for n in (*want_in, *want_out) if n not in names]
    if absent:
        raise _located(path, 1, len(lines[0]) + 1, lines[0], f"missing column(s): {', '.join(absent)}")
    cols: dict[str, list[float]] = {n: [] for n in names}
    for ln, raw in enumerate(lines[1:], start=2):
        if not raw.strip():
            continue
        cells = next(csv.reader(io.StringIO(raw)))
        if len(cells) != len(names):
            raise _located(path, ln, 1, raw, f"{len(cells)} cells, the header has {len(names)}")
        c = 1
        for n, cell in zip(names, cells):
            try:
                x = float(cell)
                if not math.isfinite(x):
                    raise ValueError
            except ValueError:
                raise _located(path, ln, c, raw, f"'{cell.strip()}' is not a finite number") from None
            cols[n].append(x)
            c += len(cell) + 1
    if not cols[names[0]]:
        raise CsvError(f"{path}:2:1: no data rows")
    return Table({n: cols[n] for n in want_in}, {n: cols[n] for n in want_out})
