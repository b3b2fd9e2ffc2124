"""The engine against pyfuzzylite 8.0.6 on the same sampling, through the isolated peers venv.

pyfuzzylite needs numpy < 2, so it runs in ``.peers/venv`` (``bash peers/setup.sh``) and gets
FLL text and points as JSON (``peer_eval.py``). Both sides use the same samples: every Mamdani
output on fuzzylite's midpoint grid at ``RESOLUTION`` cells, ``Engine(system,
resolution=RESOLUTION, grid="midpoint")`` here and ``to_fll(system, resolution=RESOLUTION)``
there. Tolerances (``scale`` = range width, or |value| when larger):
- centroid, mom, som, lom, Sugeno: 1e-9 · scale (same samples, same sums);
- bisector: one cell, range / RESOLUTION: we take the first cell whose running sum reaches half,
  fuzzylite the cell whose running sum is closest to half (tests/test_peers.py), which can be the
  neighbour;
- where fuzzylite says no rule fired (NaN with its default switched off), our ``fallback`` must be
  True, and False elsewhere.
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


def check(system: Any, job: dict, result: dict) -> list[Failure]:
    from fuzzydsl.engine import Engine

    if "error" in result:
        return [Failure("peer", "fuzzylite-error", result["error"][:300])]
    engine = Engine(system, resolution=RESOLUTION, grid="midpoint")
    cols = {n: np.asarray(v, dtype=float) for n, v in job["points"].items()}
    ev = engine.evaluate(cols, firing=True)
    fails = []
    for o in system.outputs:
        theirs = np.array([np.nan if v is None else v for v in result["outputs"][o.name]])
        ours = np.asarray(ev[o.name])
        fb = np.asarray(ev.fallback[o.name])
        d = system.defuzzifier_of(o)
        width = o.high - o.low
        tol = width / RESOLUTION if (d == "bisector" and not o.is_sugeno) else TOL * np.maximum(
            width, np.abs(ours))
        nothing = np.isnan(theirs)
        bad_fire = nothing != fb
        bad_value = ~nothing & ~fb & ~(np.abs(ours - np.where(nothing, 0, theirs)) <= tol)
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
