"""The long differential run: ``python -m tests.fuzz --systems 10000 --out fuzz-failures``.

Generates systems from consecutive seeds, runs every check (``run.CHECKS``) in batches on
``--jobs`` processes, and writes into ``--out``:
- one minimal ``.fz`` per failure (per system and kind of failure), shrunk by ``shrink.py``, its
  first lines comments with the one-line reason, the point and the seed;
- ``failures.jsonl``: every failure found (before shrinking), one JSON object a line;
- ``summary.json`` / ``summary.txt``: systems, points, failures by category, refusals, time.
Deterministic for given seeds. Shrinking has a budget per failure (``--shrink-seconds``) and a
cap of shrunk reproducers per category (``--shrink-cap``); beyond the cap, the reproducer is the
generated system as it is, and its header says so.
"""

from __future__ import annotations

import argparse
import collections
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from .failures import Failure
from .run import CHECKS, Case, make_case, run_batch, run_cases
from .shrink import shrink
from .spec import SystemSpec, render

FAMILY = {"engine": "engine", "reference": "engine", "c-double": "c", "c-float": "c",
          "lut": "lut", "fis": "interop", "fcl": "interop", "fll": "interop", "peer": "peer",
          "spec": "spec", "load": "spec"}
NEEDS_OWN_POINTS = ("lut",)


def predicate(seed: int, f: Failure) -> Any:
    """spec → does it still fail the same way (same check, category and output)?"""
    family = FAMILY.get(f.check, f.check)
    reals = (f.check[2:],) if f.check.startswith("c-") else ("double", "float")

    def fails(spec: SystemSpec) -> bool:
        case = make_case(seed, spec)
        pts = None if (f.point is None or family in NEEDS_OWN_POINTS) else [f.point]
        if pts is not None and spec.inputs and not all(v.name in f.point for v in spec.inputs):
            return False
        run_cases([case], (family,), points=pts, reals=reals)
        return any(g.check == f.check and g.category == f.category and
                   (f.output is None or g.output == f.output) for g in case.failures)

    return fails


def parser(spec: SystemSpec) -> Any:
    from fuzzydsl.loading import loads

    try:
        return loads(render(spec), validate=False)
    except Exception:  # noqa: BLE001
        return None


def reproducer(spec: SystemSpec, f: Failure, seed: int, note: str) -> str:
    head = [f"# {f.line()}", f"# seed {seed}: python -m tests.fuzz --start {seed} --systems 1",
            f"# {note}"]
    if f.point is not None:
        head.append(f"# point: {json.dumps({k: f.point[k] for k in f.point})}")
    return "\n".join(head) + "\n" + render(spec)


_SHRUNK: dict[str, int] = {}  # per worker process: shrunk reproducers per category


def work(seeds: list[int], out: str, shrink_seconds: float, cap: int, checks: tuple[str, ...],
         lut_every: int, c_every: int) -> dict[str, Any]:
    t0 = time.perf_counter()
    shrunk_so_far = _SHRUNK
    cases = run_batch(seeds, checks, lut_every=lut_every, c_every=c_every)
    rows, written = [], []
    counts: collections.Counter[str] = collections.Counter()
    refusals: collections.Counter[str] = collections.Counter()
    points = 0
    for case in cases:
        points += case.n_points
        for k, why in case.refused.items():
            refusals[f"{k}: {why[:100]}"] += 1
        seen: set[tuple[str, str, str]] = set()
        for f in case.failures:
            counts[f.key] += 1
            rows.append({"seed": case.seed, **f.to_json()})
            sig = (f.check, f.category, f.output or "")
            if sig in seen:
                continue
            seen.add(sig)
            spec, note = case.spec, "not shrunk"
            if shrunk_so_far.get(f.key, 0) < cap:
                spec, calls = shrink(case.spec, predicate(case.seed, f), parser,
                                     seconds=shrink_seconds)
                note = f"shrunk with {calls} checks"
                shrunk_so_far[f.key] = shrunk_so_far.get(f.key, 0) + 1
            else:
                note = f"not shrunk: {cap} reproducers of {f.key} already shrunk in this process"
            name = f"{f.key.replace('/', '_')}-{case.seed}-{len(written)}.fz"
            (Path(out) / name).write_text(reproducer(spec, f, case.seed, note), encoding="utf-8")
            written.append(name)
    return {"seeds": seeds, "systems": len(cases), "points": points, "counts": counts,
            "refusals": refusals, "rows": rows, "written": written,
            "failing_systems": sum(1 for c in cases if c.failures),
            "seconds": time.perf_counter() - t0}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tests.fuzz", description=__doc__.split("\n")[0])
    ap.add_argument("--systems", type=int, default=10_000)
    ap.add_argument("--start", type=int, default=0, help="first seed")
    ap.add_argument("--out", default="fuzz-failures", help="folder for reproducers and summary")
    ap.add_argument("--jobs", type=int, default=2, help="worker processes")
    ap.add_argument("--batch", type=int, default=25, help="systems per batch (one C build)")
    ap.add_argument("--checks", default=",".join(CHECKS), help="subset of " + ",".join(CHECKS))
    ap.add_argument("--lut-every", type=int, default=1, help="LUT check on every k-th seed")
    ap.add_argument("--c-every", type=int, default=1, help="C checks on every k-th seed")
    ap.add_argument("--max-minutes", type=float, default=None,
                    help="stop starting new batches after this long (the summary says how far)")
    ap.add_argument("--shrink-seconds", type=float, default=20.0)
    ap.add_argument("--shrink-cap", type=int, default=25,
                    help="shrunk reproducers per failure category and worker")
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    checks = tuple(c for c in a.checks.split(",") if c)
    seeds = list(range(a.start, a.start + a.systems))
    batches = [seeds[i:i + a.batch] for i in range(0, len(seeds), a.batch)]
    t0 = time.perf_counter()
    total: dict[str, Any] = {"systems": 0, "points": 0, "failing_systems": 0}
    counts: collections.Counter[str] = collections.Counter()
    refusals: collections.Counter[str] = collections.Counter()
    written = 0
    with open(out / "failures.jsonl", "w", encoding="utf-8") as log, \
            ProcessPoolExecutor(max_workers=a.jobs) as pool:
        pending = list(batches)
        futs = set()
        n = 0
        stopped = False
        while pending or futs:
            while pending and len(futs) < 2 * a.jobs and not stopped:
                futs.add(pool.submit(work, pending.pop(0), str(out), a.shrink_seconds,
                                     a.shrink_cap, checks, a.lut_every, a.c_every))
            if a.max_minutes is not None and time.perf_counter() - t0 > 60 * a.max_minutes:
                stopped = True
                pending = []
            if not futs:
                break
            fut = next(as_completed(futs))
            futs.discard(fut)
            n += 1
            r = fut.result()
            for k in ("systems", "points", "failing_systems"):
                total[k] += r[k]
            counts.update(r["counts"])
            refusals.update(r["refusals"])
            written += len(r["written"])
            for row in r["rows"]:
                log.write(json.dumps(row) + "\n")
            log.flush()
            el = time.perf_counter() - t0
            print(f"[{n}/{len(batches)}] {total['systems']} systems, {total['points']} points, "
                  f"{total['failing_systems']} failing, {written} reproducers, {el:.0f} s",
                  flush=True)
    elapsed = time.perf_counter() - t0
    summary = {"command": " ".join(["python -m tests.fuzz", *(argv or sys.argv[1:])]),
               "stopped_early": stopped,
               "seeds": [a.start, a.start + a.systems - 1], "checks": list(checks),
               **total, "reproducers": written, "seconds": round(elapsed, 1),
               "failures_by_category": dict(counts.most_common()),
               "refusals": dict(refusals.most_common())}
    (out / "summary.json").write_text(json.dumps(summary, indent=2), encoding="utf-8")
    lines = [f"{summary['command']}: {total['systems']} systems, {total['points']} points, "
             f"{total['failing_systems']} systems with failures, {written} reproducers, "
             f"{elapsed:.0f} s", "", "failures by category:"]
    lines += [f"  {v:7d}  {k}" for k, v in counts.most_common()]
    lines += ["", "refusals (not failures):"] + [f"  {v:7d}  {k}" for k, v in refusals.most_common()]
    (out / "summary.txt").write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines))
    return 1 if counts else 0
