"""Cost of a population: candidates → texts → (rejected | cost), one batched evaluation per generation.

A candidate is a vector of parameter values. It becomes the rule files' texts (only the moved
numbers rewritten, :func:`fuzzydsl.tune.params.apply`) and the controller's gains; it is
**rejected** (cost ``REJECTED``, never written) when a text does not load (a triangle out of
order, a term leaving its universe) or the linter finds an error in it (coverage lost, rules
contradicting each other; linted when an input term or a rule weight moved, the only numbers
that decide those).

Sweep cost of one run (weights from the spec, ``Weights``)::

    failure·[not success] + collision·[contact] + path_ratio·(ratio − 1 on obstacle-free runs)
    + time·t + angle_error·|Δφ|° + position_error·|Δp| + clearance·max(0, margin − clearance)

averaged over the family. Data cost: the mean over outputs of the mean squared error on the rows.
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from ..errors import FuzzyError
from ..model import System
from .params import apply
from .spec import DataObjective, Problem, SweepObjective, Table, Weights, read_csv

REJECTED = 1e9
Row = dict[str, Any]


@dataclass(frozen=True)
class Candidate:
    texts: dict[str, str]  # file key → text
    gains: dict[str, float]
    systems: dict[str, System] | None  # None: rejected
    reason: str = ""


def realise(problem: Problem, x: Sequence[float]) -> Candidate:
    """The texts and gains of vector ``x``, loaded and linted."""
    import fuzzydsl
    from ..lint import lint

    texts, gains = {}, {}
    for f in problem.files:
        sel = [(p, xi) for (k, p), xi in zip(problem.params, x) if k == f.key]
        texts[f.key] = apply(f.text, [p for p, _ in sel], [xi for _, xi in sel])
    for (k, p), xi in zip(problem.params, x):
        if k == "gains":
            gains[p.path[len("gains."):]] = float(f"{xi:.6g}")
    systems = {}
    for f in problem.files:
        try:
            s = fuzzydsl.loads(texts[f.key], str(f.path))
        except FuzzyError as e:
            return Candidate(texts, gains, None, str(e).splitlines()[0])
        if not _may_change_coverage(problem, f.key, f.system):
            systems[f.key] = s
            continue
        errs = [d for d in lint(s, text=texts[f.key]) if d.is_error]
        if errs:
            return Candidate(texts, gains, None, f"{errs[0].code} {errs[0].message}")
        systems[f.key] = s
    return Candidate(texts, gains, systems)


def _may_change_coverage(problem: Problem, key: str, system: System) -> bool:
    """Whether a candidate of this file needs the linter: only input terms and rule weights decide
    coverage and consistency; an output's numbers can only break what loading already checks
    (order, universe)."""
    inputs = {v.name for v in system.inputs}
    return any(k == key and (p.path.startswith("rules[") or p.path.split(".")[0] in inputs)
               for k, p in problem.params)


# ------------------------------------------------------------------ data
def data_cost(system: System, table: Table) -> float:
    out = system.evaluate({k: np.asarray(v) for k, v in table.inputs.items()})
    errs = [float(np.mean((np.asarray(out[k], dtype=float).reshape(-1) - np.asarray(v)) ** 2))
            for k, v in table.outputs.items()]
    return float(np.mean(errs))


def rms(system: System, table: Table) -> dict[str, float]:
    out = system.evaluate({k: np.asarray(v) for k, v in table.inputs.items()})
    return {k: math.sqrt(float(np.mean((np.asarray(out[k], dtype=float).reshape(-1) - np.asarray(v)) ** 2)))
            for k, v in table.outputs.items()}


# ------------------------------------------------------------------ sweep
def run_cost(r: Row, w: Weights) -> float:
    c = w.failure * (not r["success"]) + w.collision * (r["collisions"] > 0)
    if r.get("obstacles", 0) == 0 and math.isfinite(r["path_ratio"]):
        c += w.path_ratio * max(0.0, r["path_ratio"] - 1.0)
    c += w.time * r["time"] + w.angle_error * abs(r["angle_error_deg"]) + w.position_error * r["position_error"]
    clear = r["min_clearance"]
    if math.isfinite(clear):
        c += w.clearance * max(0.0, w.margin - clear)
    return float(c)


class Evaluator:
    """Evaluates populations of one problem; holds the work folder for the candidates' files."""

    def __init__(self, problem: Problem, workers: int = 0, scheduler: str | None = None) -> None:
        self.problem = problem
        self.workers, self.scheduler = workers, scheduler
        self._tmp = tempfile.TemporaryDirectory(prefix="fuzzyc-tune-")
        self._n = 0
        obj = problem.spec.objective
        if isinstance(obj, DataObjective):
            self.table = read_csv(problem.spec.resolve_path(obj.csv), problem.files[0].system)

    def close(self) -> None:
        self._tmp.cleanup()

    def costs(self, xs: Sequence[Sequence[float]]) -> list[float]:
        cands = [realise(self.problem, x) for x in xs]
        obj = self.problem.spec.objective
        if isinstance(obj, DataObjective):
            key = self.problem.files[0].key
            return [data_cost(c.systems[key], self.table) if c.systems else REJECTED for c in cands]
        live = [i for i, c in enumerate(cands) if c.systems]
        out = [REJECTED] * len(cands)
        if live:
            rows = self.sweep([cands[i] for i in live], obj.sweep, obj.runs)
            for j, i in enumerate(live):
                rs = rows[j]
                out[i] = float(np.mean([run_cost(r, obj.weights) for r in rs])) if rs else REJECTED
        return out

    def controller_params(self, cand: Candidate) -> dict[str, Any]:
        """The controller's parameters for ``cand``: fixed ones, gains, and its files (written to
        the work folder under fresh names, so no cache ever mistakes one candidate for another)."""
        obj = self.problem.spec.objective
        assert isinstance(obj, SweepObjective)
        params: dict[str, Any] = {**obj.params, **cand.gains}
        for f in self.problem.files:
            self._n += 1
            p = Path(self._tmp.name) / f"c{self._n:07d}_{f.path.name}"
            p.write_text(cand.texts[f.key], encoding="utf-8")
            assert f.slot is not None
            params[f.slot] = str(p)
        return params

    def sweep(self, cands: Sequence[Candidate], sweep_path: str, runs: int | None = None,
              on_rows: Callable[[int], None] | None = None) -> list[list[Row]]:
        """One sweep with one controller entry per candidate; rows per candidate, in run order."""
        from ..sweep.executor import execute
        from ..sweep.loading import load_spec
        from ..sweep.spec import ControllerEntry

        obj = self.problem.spec.objective
        assert isinstance(obj, SweepObjective)
        spec = load_spec(self.problem.spec.resolve_path(sweep_path))
        if runs is not None:
            spec = _first_runs(spec, runs)
        entries = [ControllerEntry(name=obj.controller, label=f"cand{k}", params=self.controller_params(c))
                   for k, c in enumerate(cands)]
        spec = spec.model_copy(update={"controllers": entries})
        got: dict[str, list[Row]] = {e.title: [] for e in entries}
        for rows in execute(spec, workers=self.workers, scheduler=self.scheduler):
            for r in rows:
                got[r["controller"]].append(r)
            if on_rows:
                on_rows(len(rows))
        return [sorted(got[e.title], key=lambda r: r["run"]) for e in entries]


def _first_runs(spec: Any, runs: int) -> Any:
    """The spec with its families cut so that it holds ``runs`` runs in total, in the same
    proportions (each family keeps at least one run); runs keep their seeds per index."""
    from ..sweep.families import family_sizes

    sizes = family_sizes(spec)
    total = sum(sizes)
    if runs >= total:
        return spec
    fams = []
    for f, n in zip(spec.families, sizes):
        k = max(1, round(n * runs / total))
        fams.append(f.model_copy(update={"runs": k}) if hasattr(f, "runs") else f)
    return spec.model_copy(update={"families": fams})
