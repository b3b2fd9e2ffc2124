"""Generated C (exact mode, double and float) against the engine.

Build: every system of a batch is generated (``generate_c``) into its own directory, and all the
``.c`` files go to ONE compiler run that links one shared library (static helpers stay private to
their file; public symbols carry the system's unique name), with the flags CI uses:
``-std=c99 -Wall -Wextra -Werror -pedantic -O2``. When that run fails, each file is compiled
alone to name the systems at fault (each is then a ``c-build`` failure with the compiler's first
diagnostic) and the rest are linked again. A ``CompileError`` from the generator is a refusal with
a reason, which the language allows; any other exception is a failure.

Compare (``scale`` = the output's range width, or |engine value| when larger: Sugeno):
- double: |C − engine| ≤ 1e-9 · scale at every point;
- float: the float C holds every number of the system (ranges, parameters, weights, defaults,
  coefficients) as a float, so it is compared with the engine on that system: the spec with
  every number rounded to float (``float_spec``), evaluated at the point rounded to float, and
  |C − engine| ≤ 1e-4 · scale. (Against the double system a point exactly on a rounded foot
  would be a jump, not an error of the C.)
- out_of_range = error: where the engine raises, ``fz_<sys>_check`` returns the 1-based index of
  an offending input and every output is the no-rule value.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import threading
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .failures import Failure

CC = os.environ.get("CC") or shutil.which("gcc") or shutil.which("cc")
CFLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2", "-fPIC"]
TOL = {"double": 1e-9, "float": 1e-4}
JOBS = max(1, min(4, os.cpu_count() or 1))


@dataclass
class Built:
    system: Any
    cname: str
    real: str
    so: str


WORKER = Path(__file__).with_name("c_worker.py")


def evaluate(built: dict[str, Built], pts: dict[str, list[dict[str, float]]]
             ) -> dict[str, dict[str, Any]]:
    """key → {"values", "check"} (or {"crash": message}) from ``c_worker.py`` child processes,
    one per library, restarted after a crash without the job that crashed it."""
    import json
    import sys
    import tempfile

    by_lib: dict[str, list[dict[str, Any]]] = {}
    for key, b in built.items():
        names = [v.name for v in b.system.inputs]
        by_lib.setdefault(b.so, []).append({
            "key": key, "so": b.so, "cname": b.cname, "real": b.real,
            "n_out": len(b.system.outputs), "points": [[p[n] for n in names] for p in pts[key]]})

    def run(jobs: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
        out: dict[str, dict[str, Any]] = {}
        while jobs:
            with tempfile.TemporaryDirectory() as d:
                src, dst = Path(d) / "jobs.json", Path(d) / "out.json"
                src.write_text(json.dumps(jobs))
                r = subprocess.run([sys.executable, str(WORKER), str(src), str(dst)],
                                   capture_output=True, text=True)
                got = json.loads(dst.read_text()) if dst.exists() else {}
            done = {k: v for k, v in got.items() if "values" in v}
            out.update(done)
            if r.returncode == 0:
                break
            crashed = next((k for k, v in got.items() if "values" not in v), jobs[0]["key"])
            out[crashed] = {"crash": f"the C library crashed (exit {r.returncode}): "
                                     f"{r.stderr.strip()[-300:]}"}
            jobs = [j for j in jobs if j["key"] not in out]
        return out

    results: dict[str, dict[str, Any]] = {}
    with ThreadPoolExecutor(max_workers=max(1, min(JOBS, len(by_lib)))) as pool:
        for part in pool.map(run, by_lib.values()):
            results.update(part)
    return results


def _first_diagnostic(stderr: str) -> str:
    for line in stderr.splitlines():
        if "error:" in line or "warning:" in line:
            return line.split(": ", 1)[-1].strip()[:300]
    return stderr.strip().splitlines()[0][:300] if stderr.strip() else "compiler failed"


def build(items: list[tuple[str, Any]], real: str, workdir: Path
          ) -> tuple[dict[str, Built], list[tuple[str, Failure]], dict[str, str]]:
    """Build every (key, system) for one float type. Returns (built, failures, refusals)."""
    from fuzzydsl.compile.c import generate_c, write_c
    from fuzzydsl.compile.errors import CompileError

    fails: list[tuple[str, Failure]] = []
    refused: dict[str, str] = {}
    sources: dict[str, tuple[Path, str]] = {}
    for key, system in items:
        d = workdir / f"{key}-{real}"
        try:
            files = generate_c(system, float_type=real, mode="exact")
        except CompileError as exc:
            refused[key] = str(exc).splitlines()[0]
            continue
        except Exception as exc:  # noqa: BLE001 - the finding
            fails.append((key, Failure(f"c-{real}", "exception",
                                       f"generate_c: {type(exc).__name__}: {exc}")))
            continue
        write_c(files, d)
        c = next(n for n in files if n.endswith(".c"))
        sources[key] = (d / c, c[:-2])
    if not sources:
        return {}, fails, refused
    if CC is None:
        raise RuntimeError("no C compiler")
    # compilation dominates: one compiler run per core, each building one library of its share
    keys = list(sources)
    n = max(1, min(JOBS, len(keys)))
    chunks = [keys[i::n] for i in range(n)]
    with ThreadPoolExecutor(max_workers=n) as pool:
        results = list(pool.map(lambda c: _build_chunk(c, sources, workdir), chunks))
    built: dict[str, Built] = {}
    systems = dict(items)
    for libs, chunk_fails in results:
        fails.extend((k, Failure(f"c-{real}", "build", msg, extra=extra))
                     for k, msg, extra in chunk_fails)
        for key, (so, cname) in libs.items():
            built[key] = Built(systems[key], cname, real, so)
    return built, fails, refused


def _build_chunk(keys: list[str], sources: dict[str, tuple[Path, str]], workdir: Path
                 ) -> tuple[dict[str, tuple[Any, str]], list[tuple[str, str, dict[str, Any]]]]:
    good = {k: sources[k] for k in keys}
    fails: list[tuple[str, str, dict[str, Any]]] = []
    so = workdir / f"lib{keys[0]}-{len(keys)}-{threading.get_ident()}.so"
    r = _link(list(good.values()), so)
    if r.returncode != 0:
        for key, (src, _) in list(good.items()):
            one = subprocess.run([str(CC), *CFLAGS, "-c", str(src), "-o", os.devnull],
                                 capture_output=True, text=True)
            if one.returncode != 0:
                fails.append((key, _first_diagnostic(one.stderr), {"stderr": one.stderr[-4000:]}))
                del good[key]
        if not good:
            return {}, fails
        r = _link(list(good.values()), so)
        if r.returncode != 0:  # a clash between files (e.g. duplicate public names)
            fails.extend((key, "link: " + _first_diagnostic(r.stderr), {}) for key in good)
            return {}, fails
    return {key: (str(so), cname) for key, (_, cname) in good.items()}, fails


def _link(sources: list[tuple[Path, str]], so: Path) -> subprocess.CompletedProcess[str]:
    assert CC is not None
    return subprocess.run([CC, *CFLAGS, "-shared", *[str(s) for s, _ in sources], "-o", str(so),
                           "-lm"], capture_output=True, text=True)


def float_spec(spec: Any) -> Any:
    """The spec with every number rounded to the nearest float (what ``--float float`` holds)."""
    from dataclasses import replace

    from .spec import PartitionSpec, RuleSpec, TermSpec

    f = lambda x: float(np.float32(x)) if x is not None else None  # noqa: E731

    def formula(text: str | None) -> str | None:  # the numbers inside a function term's formula
        import re

        if text is None:
            return None
        return re.sub(r"(?<![\w.])(\d+\.?\d*(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?)",
                      lambda m: repr(f(float(m.group()))), text)

    def var(v: Any) -> Any:
        items = tuple(it if isinstance(it, PartitionSpec) else
                      replace(it, params=tuple(f(p) for p in it.params),
                              formula=formula(it.formula)) for it in v.items)
        lo, hi = f(v.low), f(v.high)
        if not lo < hi:  # a range narrower than a float: keep the doubles
            lo, hi = v.low, v.high
        d = None if v.default is None else min(max(f(v.default), lo), hi)
        return replace(v, low=lo, high=hi, items=items, default=d)

    blocks = tuple(tuple(replace(r, weight=f(r.weight)) if isinstance(r, RuleSpec) else r
                         for r in b) for b in spec.blocks)
    return replace(spec, inputs=tuple(var(v) for v in spec.inputs),
                   outputs=tuple(var(v) for v in spec.outputs), blocks=blocks)


def check(built: Built, pts: list[dict[str, float]], result: dict[str, Any],
          against: Any = None) -> list[Failure]:
    """``result`` from ``evaluate``; ``against``: the system the engine evaluates (float C: the
    float-rounded system)."""
    from fuzzydsl import FuzzyValueError

    if "crash" in result:
        return [Failure(f"c-{built.real}", "crash", result["crash"])]
    system = against if against is not None else built.system
    names = [v.name for v in system.inputs]
    dtype = np.float32 if built.real == "float" else np.float64
    X = np.array([[p[n] for n in names] for p in pts], dtype=np.float64).astype(dtype)
    X64 = X.astype(np.float64)
    fails: list[Failure] = []
    got = np.asarray(result["values"], dtype=np.float64)
    checks = result["check"]
    tol = TOL[built.real]
    fallback = [o.default if o.default is not None else 0.5 * (o.low + o.high)
                for o in system.outputs]
    for i in range(X.shape[0]):
        point = {n: float(X64[i, k]) for k, n in enumerate(names)}
        try:
            want = system.engine.evaluate(point)
        except FuzzyValueError:
            k = checks[i]
            bad = [j + 1 for j, v in enumerate(system.inputs)
                   if not v.low <= point[v.name] <= v.high]
            if k not in bad:
                fails.append(Failure(f"c-{built.real}", "error-mode",
                                     f"fz_check returned {k}; out-of-range inputs {bad}",
                                     point=point))
            for j, o in enumerate(system.outputs):
                # the no-rule value as the C computes it (float: the mid-range in float), so
                # within the value tolerance
                if not abs(got[i, j] - fallback[j]) <= tol * max(o.high - o.low, abs(fallback[j])):
                    fails.append(Failure(f"c-{built.real}", "error-mode",
                                         f"rejected input: output {float(got[i, j])!r}, no-rule value "
                                         f"{fallback[j]!r}", o.name, point))
            continue
        except Exception:  # noqa: BLE001 - the engine check reports it
            continue
        for j, o in enumerate(system.outputs):
            w = float(want[o.name])
            scale = max(o.high - o.low, abs(w))
            if not np.isfinite(got[i, j]) or abs(got[i, j] - w) > tol * scale:
                fails.append(Failure(f"c-{built.real}", "value",
                                     f"C {float(got[i, j])!r}, engine {w!r} (|diff| "
                                     f"{abs(got[i, j] - w):.3g} > {tol:g}·{scale:.3g})",
                                     o.name, point, w, float(got[i, j]),
                                     construct=_construct(system, o), tie=_tie(system, point)))
    return fails


def _tie(system: Any, point: dict[str, float]) -> str:
    """The reference's tie label at the point: the engine decides sampled near-ties on exact
    values (``fuzzydsl.defuzz.ties``), the C in its own arithmetic, so a C value that differs
    there is labelled like the engine's own ties (it still fails)."""
    from .failures import tie_note
    from .reference import Reference

    try:
        r = Reference(system).evaluate(point)
    except Exception:  # noqa: BLE001 - out of range, or the reference check reports it
        return ""
    return tie_note(r.near, r.ties)


def _construct(system: Any, o: Any) -> str:
    return "sugeno" if o.is_sugeno else system.defuzzifier_of(o)
