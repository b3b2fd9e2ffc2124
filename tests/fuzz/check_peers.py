"""The engine against pyfuzzylite 8.0.6 on the same sampling, through the isolated peers venv.

pyfuzzylite needs numpy < 2, so it runs in ``.peers/venv`` (``bash peers/setup.sh``) and gets
FLL text and points as JSON (``peer_eval.py``). Both sides use the same samples: every Mamdani
output on fuzzylite's midpoint grid at ``RESOLUTION`` cells, ``Engine(system,
resolution=RESOLUTION, grid="midpoint")`` here and ``to_fll(system, resolution=RESOLUTION)``
there. Tolerances (``scale`` = range width, or |value| when larger):
- centroid, mom, som, lom, Sugeno: 1e-9 · scale (same samples, same sums);
- bisector: we take the first cell whose running sum reaches half (MATLAB's), fuzzylite the mean
  of the cells whose running sum is closest to half: a convention, so our aggregate is reduced
  with fuzzylite's rule (``closest_bisector``) and compared at 1e-9 · scale like the others;
- a value outside the tolerance where the exact reference (tests/fuzz/reference, the same grid,
  fuzzylite's bisector) agrees with us and not with fuzzylite is a near-tie that fuzzylite's
  rounding decided (its samples are computed with other formulas and on (k + ½)·(hi − lo)/N
  instead of our (k + ½)·((hi − lo)/N)): not a failure, listed in ``ROUNDED``;
- where fuzzylite says no rule fired (NaN with its default switched off), our ``fallback`` must be
  True, and False elsewhere, except where every rule fuzzylite fired has a strength below the
  smallest normal double: our language defines such a rule as not fired (docs/language.md,
  ``norms.flush``), fuzzylite lets it fire; a convention, listed in ``SUBNORMAL``.
Systems the FLL exporter refuses are skipped with its reason.
"""

from __future__ import annotations

import re

import json
import subprocess
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from .failures import Failure

ROOT = Path(__file__).resolve().parents[2]
PEER_PYTHON = ROOT / ".peers" / "venv" / "bin" / "python"
RESOLUTION = 100
TOL = 1e-9


def available() -> str | None:
    """None when the peers venv can run pyfuzzylite, else why not."""
    if not PEER_PYTHON.exists():
        return "no peers venv (.peers/venv): run `bash peers/setup.sh`"
    r = subprocess.run([str(PEER_PYTHON), "-c", "import fuzzylite"], capture_output=True, text=True)
    if r.returncode != 0:
        return f"pyfuzzylite does not import in .peers/venv: {r.stderr.strip()[-200:]}"
    return None


def prepare(key: str, system: Any, pts: list[dict[str, float]]) -> tuple[dict | None, str | None]:
    """(job for peer_eval, refusal reason)."""
    from fuzzydsl.interop.fll import to_fll

    inside = [p for p in pts if all(v.low <= p[v.name] <= v.high for v in system.inputs)
              or (system.settings.out_of_range == "clamp"
                  and all(v.out_of_range != "error" for v in system.inputs))]
    if not inside:
        return None, "no test point the engine accepts"
    for v in system.inputs + system.outputs:
        for t in v.terms:
            if t.shape == "function" and re.search(r"\b(min|max)\(", t.formula or ""):
                # fuzzylite 8 calls Python's min/max, which fail on the arrays it evaluates
                return None, "pyfuzzylite 8's Function min/max cannot take arrays"
    try:
        fll = to_fll(system, resolution=RESOLUTION)
    except Exception as exc:  # noqa: BLE001 - the exporter's refusal is its reason
        return None, f"FLL export: {str(exc).splitlines()[0]}"
    names = [v.name for v in system.inputs]
    return {"key": key, "fll": fll, "points": {n: [p[n] for p in inside] for n in names}}, None


_SERVER: subprocess.Popen[str] | None = None


def run(jobs: list[dict]) -> dict[str, Any]:
    """pyfuzzylite's outputs for the jobs, from one long-lived peer process (started on first
    use, restarted if it died)."""
    global _SERVER
    for _ in range(2):
        if _SERVER is None or _SERVER.poll() is not None:
            _SERVER = subprocess.Popen([str(PEER_PYTHON), str(ROOT / "tests" / "fuzz" /
                                                              "peer_eval.py"), "--serve"],
                                       stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        assert _SERVER.stdin is not None and _SERVER.stdout is not None
        try:
            _SERVER.stdin.write(json.dumps(jobs) + "\n")
            _SERVER.stdin.flush()
            line = _SERVER.stdout.readline()
        except (BrokenPipeError, OSError):
            line = ""
        if line:
            return json.loads(line)
        _SERVER = None
    return run_files(jobs)


def run_files(jobs: list[dict]) -> dict[str, Any]:
    """The same through files and a fresh process (the fallback)."""
    with tempfile.TemporaryDirectory() as d:
        src, dst = Path(d) / "jobs.json", Path(d) / "out.json"
        src.write_text(json.dumps(jobs), encoding="utf-8")
        r = subprocess.run([str(PEER_PYTHON), str(ROOT / "tests" / "fuzz" / "peer_eval.py"),
                            str(src), str(dst)], capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"peer_eval failed: {r.stderr[-2000:]}")
        return json.loads(dst.read_text(encoding="utf-8"))


#: (output, point, pyfuzzylite, fuzzydsl) where the exact reference sided with fuzzydsl
ROUNDED: list[tuple[str, dict[str, float], float, float]] = []
#: (output, point) where fuzzylite fired only rules whose strength is subnormal (module doc)
SUBNORMAL: list[tuple[str, dict[str, float]]] = []


def closest_bisector(x: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """fuzzylite 8's bisector on samples x (R,) of aggregates mu (R, N): the mean of the x_k whose
    running sum is closest to half the total, |cumsum/total − ½| minimal (its
    ``Bisector.defuzzify``, the same numpy operations). Ours is MATLAB's, the first x_k whose
    running sum reaches half; the two differ by a cell, or by half a run of zeros where the half
    falls at the start of one, which is a convention, not a defect."""
    area = np.cumsum(mu, axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        dist = np.abs(area / area[-1:] - 0.5)
        at = dist == np.min(dist, axis=0, keepdims=True)
        out: np.ndarray = (x[:, None] * at).sum(axis=0) / at.sum(axis=0)
    return out


def _arbiter(system: Any, arbiter: list[Any]) -> Any:
    """The exact reference on fuzzylite's grid, built on first need."""
    if not arbiter:
        from .reference import Reference

        arbiter.append(Reference(system, grid="midpoint", resolution=RESOLUTION,
                                 bisector="closest"))
    return arbiter[0]


def _only_subnormal(system: Any, output: str, point: dict[str, float], arbiter: list[Any]) -> bool:
    """Whether the rules concluding ``output`` at the point have exact strengths that are all
    below the smallest normal double, some of them positive (what fuzzylite fires and we cut)."""
    from .reference.evaluate import SMALLEST_NORMAL

    try:
        res = _arbiter(system, arbiter).evaluate(point)
    except Exception:  # noqa: BLE001 - the engine check reports reference failures
        return False
    mine = [w for r, w in zip(system.rules, res.uncut)
            if any(c.variable == output for c in r.consequents)]
    return any(w > 0 for w in mine) and all(w < SMALLEST_NORMAL for w in mine)


def check(system: Any, job: dict, result: dict) -> list[Failure]:
    from fuzzydsl.engine import Engine

    if "error" in result:
        return [Failure("peer", "fuzzylite-error", result["error"][:300])]
    engine = Engine(system, resolution=RESOLUTION, grid="midpoint")
    cols = {n: np.asarray(v, dtype=float) for n, v in job["points"].items()}
    ev = engine.evaluate(cols, firing=True)
    fails = []
    arbiter: list[Any] = []  # the exact reference on the same grid, built on first need
    for o in system.outputs:
        theirs = np.array([np.nan if v is None else v for v in result["outputs"][o.name]])
        ours = np.asarray(ev[o.name], dtype=float)
        fb = np.asarray(ev.fallback[o.name])
        d = system.defuzzifier_of(o)
        if d == "bisector" and not o.is_sugeno:
            # fuzzylite's bisector convention applied to our own aggregate (module docstring)
            ours = np.where(fb, ours, closest_bisector(*engine.sampled_aggregate(cols, o.name)))
        width = o.high - o.low
        tol = TOL * np.maximum(width, np.abs(ours))
        nothing = np.isnan(theirs)
        bad_fire = nothing != fb
        bad_value = ~nothing & ~fb & ~(np.abs(ours - np.where(nothing, 0, theirs)) <= tol)
        for j in np.flatnonzero(bad_fire & fb):
            point = {n: float(c[j]) for n, c in cols.items()}
            if _only_subnormal(system, o.name, point, arbiter):
                bad_fire[j] = False
                SUBNORMAL.append((o.name, point))
        for j in np.flatnonzero(bad_value):
            # a near-tie (maximum, half) that fuzzylite's rounding decided one way and the exact
            # evaluation of the same definition on the same grid the other: fuzzylite's rounding
            point = {n: float(c[j]) for n, c in cols.items()}
            _arbiter(system, arbiter)
            try:
                exact = float(arbiter[0].evaluate(point).outputs[o.name].value)
            except Exception:  # noqa: BLE001 - the engine check reports reference failures
                continue
            if abs(ours[j] - exact) <= tol[j] and not abs(theirs[j] - exact) <= tol[j]:
                bad_value[j] = False
                ROUNDED.append((o.name, point, float(theirs[j]), float(ours[j])))
        for kind, bad in (("fired", bad_fire), ("value", bad_value)):
            if np.any(bad):
                j = int(np.argmax(bad))
                point = {n: float(c[j]) for n, c in cols.items()}
                fails.append(Failure("peer", kind, f"fuzzydsl {float(ours[j])!r} (fallback {bool(fb[j])}), "
                                     f"pyfuzzylite {float(theirs[j])!r} ({int(bad.sum())} of {len(bad)} "
                                     "points)", o.name, point, None if nothing[j] else
                                     float(theirs[j]), float(ours[j]),
                                     construct="sugeno" if o.is_sugeno else d))
    return fails
