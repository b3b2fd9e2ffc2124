"""One differential run over a batch of generated systems: every check, every backend.

``run_batch(seeds, checks, workdir)`` generates each system (``generate.seeded``; the system is
renamed ``g<seed>`` so that a batch links into one C library), loads it, and runs the checks
named in ``checks`` (default: all of ``CHECKS``). Each system gets a ``Case``: its spec and text,
its failures, and what a backend refused (with the reason), plus counts for the summary.
"""

from __future__ import annotations

import tempfile
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

from . import check_c, check_engine, check_interop, check_lut, check_peers, check_spec
from .failures import Failure
from .generate import seeded
from .points import points as test_points
from .reference import Reference
from .spec import SystemSpec, render

CHECKS = ("spec", "engine", "c", "lut", "interop", "peer")


@dataclass
class Case:
    seed: int
    spec: SystemSpec
    text: str
    system: Any = None
    points: list[dict[str, float]] = field(default_factory=list)
    failures: list[Failure] = field(default_factory=list)
    refused: dict[str, str] = field(default_factory=dict)
    n_points: int = 0
    seconds: float = 0.0


def make_case(seed: int, spec: SystemSpec | None = None) -> Case:
    spec = spec or seeded(seed).with_(name=f"g{seed}")
    return Case(seed, spec, render(spec))


def load(case: Case) -> bool:
    from fuzzydsl.loading import loads

    try:
        case.system = loads(case.text, f"g{case.seed}.fz", validate=False)
    except Exception as exc:  # noqa: BLE001 - a valid text the parser refuses is the finding
        case.failures.append(Failure("load", "refused" if hasattr(exc, "render") else "exception",
                                     f"{type(exc).__name__}: {str(exc).splitlines()[0]}"))
        return False
    return True


def run_cases(cases: list[Case], checks: Iterable[str] = CHECKS, workdir: Path | None = None,
              points: list[dict[str, float]] | None = None, lut_every: int = 1,
              reals: tuple[str, ...] = ("double", "float"), c_every: int = 1) -> list[Case]:
    """Run the checks on prepared cases (``points`` overrides every case's test points; ``reals``
    the C float types built; ``lut_every`` k: the LUT check on every k-th seed only)."""
    checks = set(checks)
    warnings.simplefilter("ignore")  # numpy's overflow warnings on nasty ranges are not findings
    live: list[Case] = []
    for case in cases:
        t0 = time.perf_counter()
        if case.system is None and not case.failures and not load(case):
            continue
        if case.system is None:
            continue
        case.points = (test_points(case.system, case.seed) if points is None else
                       [{v.name: p[v.name] for v in case.system.inputs} for p in points])
        case.n_points = len(case.points)
        if "spec" in checks:
            case.failures += check_spec.check(case.spec, case.system)
        if "engine" in checks:
            try:
                expected = check_engine.reference_results(Reference(case.system), case.points)
                case.failures += check_engine.check(case.system, case.points, expected)
            except Exception as exc:  # noqa: BLE001 - the reference itself failing is a bug here
                case.failures.append(Failure("reference", "exception",
                                             f"{type(exc).__name__}: {exc}"))
        if "lut" in checks and case.seed % lut_every == 0:
            fs, said = check_lut.check(case.system, case.points, case.seed)
            case.failures += fs
            if said:
                case.refused["lut"] = said
            if case.seed % (2 * lut_every) == 0:  # the firing table, on every other one
                fs, said = check_lut.check(case.system, case.points, case.seed, form="firing")
                case.failures += fs
                if said:
                    case.refused["lut firing"] = said
        if "interop" in checks:
            fs, refused = check_interop.check(case.system, case.points)
            case.failures += fs
            case.refused.update(refused)
        case.seconds += time.perf_counter() - t0
        live.append(case)
    with_c = [c for c in live if c.seed % c_every == 0]
    if "c" in checks and with_c and check_c.CC is not None:
        live_all, live = live, with_c
        with tempfile.TemporaryDirectory(dir=workdir) as d:
            for real in reals:
                t0 = time.perf_counter()
                built, fails, refused = check_c.build([(str(c.seed), c.system) for c in live],
                                                      real, Path(d))
                by_key = {str(c.seed): c for c in live}
                for key, f in fails:
                    by_key[key].failures.append(f)
                for key, why in refused.items():
                    by_key[key].refused[f"c-{real}"] = why
                results = check_c.evaluate(built, {k: by_key[k].points for k in built})
                for key, b in built.items():
                    case = by_key[key]
                    against = None
                    if real == "float":
                        against = _float_system(case)
                        if against is None:
                            case.refused["c-float-check"] = "the float-rounded system does not load"
                            continue
                    case.failures += check_c.check(b, case.points, results[key], against)
                share = (time.perf_counter() - t0) / len(live)
                for c in live:
                    c.seconds += share
        live = live_all
    if "peer" in checks and live and check_peers.available() is None:
        t0 = time.perf_counter()
        jobs, owner = [], {}
        for c in live:
            job, why = check_peers.prepare(str(c.seed), c.system, c.points)
            if why:
                c.refused["peer"] = why
            else:
                jobs.append(job)
                owner[job["key"]] = (c, job)
        if jobs:
            results = check_peers.run(jobs)
            for key, (c, job) in owner.items():
                check_peers.ROUNDED.clear()
                check_peers.SUBNORMAL.clear()
                c.failures += check_peers.check(c.system, job, results[key])
                if check_peers.ROUNDED:
                    # not failures: the exact reference sided with us (check_peers docstring)
                    c.refused["peer-rounding"] = ("pyfuzzylite off where the exact reference "
                                                  "on its grid agrees with fuzzydsl")
                if check_peers.SUBNORMAL:
                    c.refused["peer-subnormal"] = ("pyfuzzylite fired rules whose strength is "
                                                   "below 2^-1022, which fuzzydsl defines as "
                                                   "not fired")
        share = (time.perf_counter() - t0) / len(live)
        for c in live:
            c.seconds += share
    return cases


def _float_system(case: Case) -> Any:
    from fuzzydsl.loading import loads

    try:
        return loads(render(check_c.float_spec(case.spec)), validate=False)
    except Exception:  # noqa: BLE001 - rounding to float can make a legal system illegal
        return None


def run_batch(seeds: Iterable[int], checks: Iterable[str] = CHECKS,
              workdir: Path | None = None, lut_every: int = 1, c_every: int = 1) -> list[Case]:
    return run_cases([make_case(s) for s in seeds], checks, workdir, lut_every=lut_every,
                     c_every=c_every)


def _batch_job(args: tuple[list[int], tuple[str, ...], int, int]) -> list[Case]:
    seeds, checks, lut_every, c_every = args
    cases = run_batch(seeds, checks, lut_every=lut_every, c_every=c_every)
    for c in cases:
        c.system = None  # the model caches its engine (thread-local scratch): not picklable
    return cases


def run_parallel(seeds: Iterable[int], checks: Iterable[str] = CHECKS, jobs: int | None = None,
                 batch: int = 25, lut_every: int = 1, c_every: int = 1) -> list[Case]:
    """``run_batch`` over ``jobs`` processes (default: the CPU count, at most 4); the cases come
    back in seed order, without their loaded models."""
    import os
    from concurrent.futures import ProcessPoolExecutor

    seeds = list(seeds)
    jobs = jobs or max(1, min(4, os.cpu_count() or 1))
    chunks = [seeds[i:i + batch] for i in range(0, len(seeds), batch)]
    args = [(c, tuple(checks), lut_every, c_every) for c in chunks]
    if jobs == 1 or len(chunks) == 1:
        return [case for a in args for case in _batch_job(a)]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        return [case for part in pool.map(_batch_job, args) for case in part]
