"""Engine throughput: points per second, one point at a time and in batches.

    python benchmarks/engine.py                  # rules/fuzzy_pi.fz and rules/avoidance.fz
    python benchmarks/engine.py --sizes 1,1000 --time 0.2
    python benchmarks/engine.py --no-peers       # ours only
    python benchmarks/engine.py --clock cpu      # CPU time: steadier on a shared machine

Rows, in one run: the reference engine (exact centroid, then 101 samples), the same engine with
``backend="c"`` (the generated C through ctypes, the engine's input checks in front; skipped
with the reason where no C compiler exists), the peers, and for Table 1 two *limits*, each
checked against the engine before it is timed: ``benchmarks/limits/table1_numpy.py``, numpy
written for that one system (4 candidate rules from the segment of each input, the
inclusion–exclusion closed form of the centroid), the bound for the "exact" row; and the
hand-written C kernel ``benchmarks/limits/fuzzy_pi_limit.c`` called through ctypes on packed
points, the bound for the "backend=c" row. The ratio lines say ours / limit.
The machine's load average is printed with the table: on a shared machine only the ratios of
one run mean anything.

The peers (pyfuzzylite 8.0.6, scikit-fuzzy 0.5.0) run in their own venv (``bash peers/setup.sh``;
they need numpy < 2) through ``benchmarks/peers.py``, in the same run, on the FLL export of the
same system (``tests/reference/<system>.fll``) at centroid resolution 100. Their 1e5 column for
scikit-fuzzy is extrapolated from 1e3 (marked ``~``): its array mode loops per point.

Each implementation is a function ``(system_path, points, batch, budget) -> points/s`` registered
in IMPLEMENTATIONS; ``points`` maps input name → float64 array. With ``batch`` 1 it evaluates the
points one call each, otherwise all of them in one batch call. Adding a peer (pyfuzzylite,
scikit-fuzzy) is one more function and one more entry; the table and the ratios against the
baseline (the first entry) need no change. Points are uniform over each input's range, fixed seed.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from types import ModuleType
from typing import Callable

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SYSTEMS = ["rules/fuzzy_pi.fz", "rules/avoidance.fz"]
SINGLE_POINTS = 2000  # points evaluated one call each for the "1" column

Points = dict[str, np.ndarray]
Implementation = Callable[[Path, Points, int, float], float]


CLOCK: Callable[[], float] = time.perf_counter  # --clock cpu: time.process_time


def measure(run: Callable[[], object], n_points: int, budget: float) -> float:
    """Best points/s over repeated runs within ``budget`` seconds (at least 3 runs)."""
    run()  # warm-up: builds the engine, fills caches
    best = float("inf")
    spent, runs = 0.0, 0
    while runs < 3 or spent < budget:
        t0 = CLOCK()
        run()
        dt = CLOCK() - t0
        best, spent, runs = min(best, dt), spent + dt, runs + 1
    return n_points / best


def _fuzzydsl(resolution: int | str | None) -> Implementation:
    def bench(path: Path, points: Points, batch: int, budget: float) -> float:
        import fuzzydsl
        from fuzzydsl.engine import Engine

        engine = Engine(fuzzydsl.load(path), resolution=resolution)  # type: ignore[arg-type]
        n = len(next(iter(points.values())))
        if batch == 1:
            single = [{k: float(v[i]) for k, v in points.items()} for i in range(n)]
            return measure(lambda: [engine.evaluate(p) for p in single], n, budget)
        return measure(lambda: engine.evaluate(points), n, budget)

    return bench


def _native(path: Path, points: Points, batch: int, budget: float) -> float:
    import fuzzydsl
    from fuzzydsl.engine import Engine

    engine = Engine(fuzzydsl.load(path), backend="c")
    n = len(next(iter(points.values())))
    if batch == 1:
        single = [{k: float(v[i]) for k, v in points.items()} for i in range(n)]
        return measure(lambda: [engine.evaluate(p) for p in single], n, budget)
    return measure(lambda: engine.evaluate(points), n, budget)


IMPLEMENTATIONS: dict[str, Implementation] = {
    "fuzzydsl exact": _fuzzydsl("exact"),
    "fuzzydsl sampled 101": _fuzzydsl(101),
    "fuzzydsl backend=c": _native,
}


def _limits() -> ModuleType:
    """benchmarks/limits/table1_numpy.py (the numpy limit for Table 1), imported by path."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("table1_numpy",
                                                  ROOT / "benchmarks" / "limits" / "table1_numpy.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def c_limit(n: int) -> Callable[[Points], object] | None:
    """benchmarks/limits/fuzzy_pi_limit.c built with the system C compiler and called through
    ctypes on the points (packed as its (e, ed) structs, clamped by the kernel): what the C
    backend's Python side could reach. None without a C compiler."""
    import ctypes
    import shutil
    import subprocess
    import tempfile

    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        return None
    d = Path(tempfile.mkdtemp(prefix="fz-limit-"))
    so = d / "liblimit.so"
    subprocess.run([cc, "-std=c99", "-O2", "-fPIC", "-shared", "-o", str(so),
                    str(ROOT / "benchmarks" / "limits" / "fuzzy_pi_limit.c")], check=True)
    fn = ctypes.CDLL(str(so)).fz_limit_eval_batch
    fn.restype = None
    fn.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_long]

    def run(p: Points) -> object:
        xin = np.empty((n, 2))
        xin[:, 0], xin[:, 1] = p["e"], p["ed"]
        out = np.empty((n, 2))
        fn(xin.ctypes.data, out.ctypes.data, n)
        return {"dKp": out[:, 0], "dKi": out[:, 1]}

    return run


def limit_rows(rel: str, sizes: list[int], points: dict[int, Points], budget: float
               ) -> dict[str, dict[int, float]]:
    """points/s per batch size of the Table 1 limits (Table 1 only): the numpy kernel
    (benchmarks/limits/table1_numpy.py) and the hand-written C through ctypes, each checked
    against the engine to 1e-9 of each range before it is timed."""
    if Path(rel).stem != "fuzzy_pi":
        return {}
    import fuzzydsl

    system = fuzzydsl.load(ROOT / rel)
    table1 = _limits().table1
    rows: dict[str, dict[int, float]] = {"limit: numpy kernel": {}, "limit: hand C, ctypes": {}}
    for n in sizes:
        if n == 1:
            continue
        p = points[n]
        want = system.evaluate(p)
        c_run = c_limit(n)
        kernels: dict[str, Callable[[], object]] = {
            "limit: numpy kernel": lambda: dict(zip(("dKp", "dKi"), table1(p["e"], p["ed"])))}
        if c_run is not None:
            kernels["limit: hand C, ctypes"] = lambda: c_run(p)
        for name, run in kernels.items():
            got = run()
            assert isinstance(got, dict)
            for out, width in (("dKp", 0.6), ("dKi", 0.12)):
                err = float(np.max(np.abs(got[out] - want[out])))
                if err > 1e-9 * width:
                    raise AssertionError(f"the Table 1 {name} is wrong: {out} off by {err:g}")
            rows[name][n] = measure(run, n, budget)
    return {k: v for k, v in rows.items() if v}


PEER_RESOLUTION = 100  # the resolution DESIGN.md measured the peers at


def peer_rows(rel: str, sizes: list[int], budget: float) -> dict[str, list[str | float]]:
    """pyfuzzylite's and scikit-fuzzy's points/s for the same system, from benchmarks/peers.py."""
    import sys

    sys.path.insert(0, str(ROOT))
    from benchmarks.peers import peer_rates

    fll = ROOT / "tests" / "reference" / f"{Path(rel).stem}.fll"
    if not fll.exists():
        return {}
    data = peer_rates(fll, PEER_RESOLUTION, budget=budget)["peers"]
    key = {1: "one", 1000: "batch_1e3", 100000: "batch_1e5"}
    rows: dict[str, list[str | float]] = {}
    for peer, rates in data.items():
        cells: list[str | float] = []
        for n in sizes:
            value = rates.get(key.get(n, ""))
            mark = "~" if key.get(n) in rates.get("extrapolated", []) else ""
            cells.append(f"{mark}{value:.3g}" if value is not None else "-")
        rows[f"{peer} {rates.get('version', '')} r{PEER_RESOLUTION}"] = cells
        rows[f"{peer} {rates.get('version', '')} r{PEER_RESOLUTION}"].append(
            {n: rates.get(key.get(n, "")) for n in sizes})  # raw numbers, for the ratios
    return rows


def make_points(path: Path, n: int, seed: int = 1) -> Points:
    """n points uniform over the inputs' ranges (SINGLE_POINTS of them for the one-at-a-time run)."""
    import fuzzydsl

    system = fuzzydsl.load(path)
    rng = np.random.default_rng(seed)
    size = SINGLE_POINTS if n == 1 else n
    return {v.name: rng.uniform(v.low, v.high, size) for v in system.inputs}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1,1000,100000", help="batch sizes, comma-separated")
    ap.add_argument("--time", type=float, default=0.5, help="seconds per measurement")
    ap.add_argument("--only", help="run implementations whose name contains this")
    ap.add_argument("--no-peers", action="store_true", help="skip pyfuzzylite and scikit-fuzzy")
    ap.add_argument("--clock", choices=["wall", "cpu"], default="wall",
                    help="cpu: this process's CPU time (steadier on a loaded machine; ours only, "
                         "the peers always report wall time)")
    args = ap.parse_args()
    global CLOCK
    CLOCK = time.process_time if args.clock == "cpu" else time.perf_counter
    sizes = [int(float(s)) for s in args.sizes.split(",")]
    impls = {k: v for k, v in IMPLEMENTATIONS.items() if not args.only or args.only in k}
    head = f"{'system':<14} {'implementation':<24}" + "".join(f"{_label(n):>20}" for n in sizes)
    print(head)
    print("-" * len(head))
    for rel in SYSTEMS:
        path = ROOT / rel
        if not path.exists():
            print(f"{Path(rel).stem:<14} (missing: {rel}, skipped)")
            continue
        points = {n: make_points(path, n) for n in sizes}
        baseline: dict[int, float] = {}
        rates: dict[str, dict[int, float]] = {}
        for k, (name, bench) in enumerate(impls.items()):
            cells = []
            try:
                for n in sizes:
                    rate = bench(path, points[n], n, args.time)
                    baseline.setdefault(n, rate)
                    rates.setdefault(name, {})[n] = rate
                    cells.append(_rate(rate) + ("" if k == 0 else f" ({rate / baseline[n]:.2g}x)"))
            except Exception as exc:  # e.g. no C compiler for the c backend: say so, go on
                print(f"{Path(rel).stem:<14} {name:<24} (not run: {exc})")
                continue
            print(f"{Path(rel).stem:<14} {name:<24}" + "".join(f"{c:>20}" for c in cells))
        limits = limit_rows(rel, sizes, points, args.time)
        for label, limit in limits.items():
            cells = [f"{_rate(limit[n])} ({limit[n] / baseline[n]:.2g}x)" if n in limit else "-"
                     for n in sizes]
            print(f"{Path(rel).stem:<14} {label:<24}" + "".join(f"{c:>20}" for c in cells))
        for ours, label in (("fuzzydsl exact", "limit: numpy kernel"),
                            ("fuzzydsl backend=c", "limit: hand C, ctypes")):
            lim, got = limits.get(label, {}), rates.get(ours, {})
            line = ", ".join(f"{_label(n)}: {got[n] / lim[n]:.2f}" for n in sizes
                             if n in lim and n in got)
            if line:
                print(f"{'':<14} {ours.split()[-1] + ' / ' + label[7:]:<24} {line}")
        if args.no_peers:
            continue
        try:
            peers = peer_rows(rel, sizes, args.time)
        except (OSError, Exception) as exc:  # no venv, or a peer failed: say so, keep ours
            print(f"{Path(rel).stem:<14} (peers not run: {exc})")
            continue
        fastest: dict[int, float] = {}
        for name, cells in peers.items():
            raw = cells.pop()
            shown = []
            for n, c in zip(sizes, cells):
                r = raw.get(n) if isinstance(raw, dict) else None
                if r:
                    fastest[n] = max(fastest.get(n, 0.0), r)
                    shown.append(f"{c} ({r / baseline[n]:.2g}x)")
                else:
                    shown.append(str(c))
            print(f"{Path(rel).stem:<14} {name:<24}" + "".join(f"{c:>20}" for c in shown))
        if fastest:
            line = ", ".join(f"{_label(n)}: {baseline[n] / fastest[n]:.0f}x" for n in sizes
                             if n in fastest)
            print(f"{'':<14} {'ours / fastest peer':<24} {line}")
    import os

    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    print(f"\nload average (1, 5, 15 min): {load} on {os.cpu_count()} CPUs")
    print("points/s, best of repeated runs; 'single' = one evaluate() call per point; "
          "(Nx) = ratio to the first row of the same system; ~ = extrapolated")


def _label(n: int) -> str:
    return "1 (single)" if n == 1 else f"batch {n:.0e}".replace("e+0", "e")


def _rate(r: float) -> str:
    return f"{r:.3g}"


if __name__ == "__main__":
    main()
