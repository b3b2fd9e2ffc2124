"""Compiled backends against the engine: numpy lookup table and generated C, in one run.

    python benchmarks/compile.py                       # rules/fuzzy_pi.fz and rules/avoidance.fz
    python benchmarks/compile.py --points 200000 --time 0.5
    python benchmarks/compile.py rules/angular_pi.fz

For each system: the reference engine (batch), the numpy LookupTable (``fuzzydsl.load_lut``
interface, batch), and the generated C built with ``cc -O2 -shared -fPIC`` and timed through its
batch entry point ``fz_<sys>_eval_batch`` (one ctypes call for all points, so the ctypes overhead
is amortised): exact mode in double and float, lut mode in double and float (the default grid of
``fuzzyc compile``). Beside exact double, in the same run: the baseline (the C that
``codegen/`` held at ``--baseline`` REF, the commit before the sparse firing; skipped without
git), the same generator with ``firing="dense"`` (every rule strength written out), and, for
Table 1 and the avoidance base, the hand-written kernels ``benchmarks/limits/*_limit.c``
(checked against the engine before they are timed): limits, written by hand from everything
known about the one system (the avoidance kernel also looks up the 2^5 outputs of the points
where no sensor has a fractional degree). The machine's load (``os.getloadavg``) is printed before and
after: on a shared machine compare the ratios of one run, not the absolute numbers. Points are uniform over each input's range (fixed seed); for a table
larger than 2 MiB, C lut is also timed on a random walk (the locality of a control loop). Every
number is
the best of several runs within the time budget. Ratios are speed-ups over the engine.

Goals (issue 5): numpy LUT ≥ 1.5e7 points/s in batch; C lut ≤ 15 ns per evaluation; (issue 19)
C exact double ≤ 80 ns per evaluation for the Table 1 system (rules/fuzzy_pi.fz), ≤ 100 ns for
rules/avoidance.fz.
"""

from __future__ import annotations

import argparse
import ctypes
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Callable

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import fuzzydsl  # noqa: E402
from fuzzydsl.compile.c import generate_c, write_c  # noqa: E402
from fuzzydsl.compile.lut import LookupTable, compile_lut, load_lut  # noqa: E402
from fuzzydsl.compile.lut_firing import FiringTable, compile_firing  # noqa: E402

SYSTEMS = ["rules/fuzzy_pi.fz", "rules/avoidance.fz"]
BASELINE = "75fabc0"  # main before the sparse firing (issue 19): its codegen/ is the baseline
LIMITS = {"fuzzy_pi": ROOT / "benchmarks" / "limits" / "fuzzy_pi_limit.c",
          "avoidance": ROOT / "benchmarks" / "limits" / "avoidance_limit.c"}
CFLAGS = ["-std=c99", "-O2", "-shared", "-fPIC"]


def best_time(run: Callable[[], object], budget: float) -> float:
    """Best wall time of ``run`` over at least 3 runs within ``budget`` seconds (after a warm-up)."""
    run()
    best, spent, runs = float("inf"), 0.0, 0
    while runs < 3 or spent < budget:
        t = time.perf_counter()
        run()
        dt = time.perf_counter() - t
        best, spent, runs = min(best, dt), spent + dt, runs + 1
    return best


def build_c(system: fuzzydsl.System, real: str, mode: str,
            table: LookupTable | FiringTable | None, work: Path, cc: str) -> tuple[ctypes.CDLL, str]:
    files = generate_c(system, float_type=real, mode=mode, table=table)
    form = table.meta.get("form", "output") if table is not None else ""
    d = work / f"{system.name}-{real}-{mode}{form}"
    write_c(files, d)
    c = next(n for n in files if n.endswith(".c"))
    so = d / "lib.so"
    subprocess.run([cc, *CFLAGS, str(d / c), "-o", str(so), "-lm"], check=True)
    return ctypes.CDLL(str(so)), c[:-2]


def build_files(files: dict[str, str], d: Path, cc: str, entry: str) -> Callable[..., object]:
    """Build the .c of ``files`` (written into d) as a shared library; its batch entry point."""
    d.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        (d / name).write_text(text, encoding="utf-8")
    c = next(n for n in files if n.endswith(".c"))
    so = d / "lib.so"
    subprocess.run([cc, *CFLAGS, str(d / c), "-o", str(so), "-lm"], check=True)
    fn: Callable[..., object] = ctypes.CDLL(str(so))[entry]
    return fn


def baseline_files(cname: str, ref: str) -> dict[str, str] | None:
    """The generated pair codegen/ held at git ref ``ref``, or None (no git, no such file)."""
    files = {}
    for ext in ("h", "c"):
        try:
            files[f"{cname}.{ext}"] = subprocess.run(
                ["git", "-C", str(ROOT), "show", f"{ref}:codegen/{cname}.{ext}"], check=True,
                capture_output=True, text=True).stdout
        except (OSError, subprocess.CalledProcessError):
            return None
    return files


def load() -> str:
    return "load average " + ", ".join(f"{v:.2f}" for v in os.getloadavg())


def walk(system: fuzzydsl.System, n: int) -> np.ndarray:
    """(n, n_inputs) points of a reflected random walk, steps of 0.5% of each range."""
    rng = np.random.default_rng(1)
    lo = np.array([v.low for v in system.inputs])
    hi = np.array([v.high for v in system.inputs])
    steps = rng.normal(0.0, 0.005, (n, len(lo))) * (hi - lo)
    x = (lo + hi) / 2 + np.cumsum(steps, axis=0) - lo
    span = hi - lo
    x = np.abs((x + span) % (2 * span) - span)  # reflect into [0, span]
    pts: np.ndarray = lo + x
    return pts


def bench_system(path: str, n: int, budget: float, work: Path, cc: str | None,
                 baseline: str) -> list[tuple[str, str, float]]:
    system = fuzzydsl.load(ROOT / path)
    rng = np.random.default_rng(0)
    pts = {v.name: rng.uniform(v.low, v.high, n) for v in system.inputs}
    rows = []
    engine = system.engine
    n_engine = min(n, 200_000)
    sub = {k: v[:n_engine] for k, v in pts.items()}
    t = best_time(lambda: engine.evaluate(sub), budget)
    rows.append(("engine (numpy, exact)", n_engine / t))

    t0 = time.perf_counter()
    table = compile_lut(system)
    compile_s = time.perf_counter() - t0
    lut_path = work / f"{system.name}.npz"
    table.save(lut_path)
    lut = load_lut(lut_path)
    t = best_time(lambda: lut.evaluate(pts), budget)
    grid = "x".join(str(k) for k in lut.size)
    rows.append((f"numpy LUT (grid {grid}, {lut.nbytes / 2**20:.1f} MiB)", n / t))
    # --form firing (issue 19): the rules' strengths on simplices, the exact output stage
    firing = compile_firing(system)
    fpath = work / f"{system.name}-firing.npz"
    firing.save(fpath)
    fire = load_lut(fpath)
    m = min(n, 200_000)
    sub_f = {k: v[:m] for k, v in pts.items()}
    t = best_time(lambda: fire.evaluate(sub_f), budget)
    fgrid = "x".join(str(k) for k in firing.size)
    rows.append((f"numpy firing table (grid {fgrid}, {firing.nbytes / 2**20:.1f} MiB)", m / t))

    if cc is not None:
        for real, mode in (("double", "exact"), ("float", "exact"), ("double", "lut"),
                           ("float", "lut")):
            lib, cname = build_c(system, real, mode, table if mode == "lut" else None, work, cc)
            dtype = np.float32 if real == "float" else np.float64
            X = np.ascontiguousarray(np.stack([pts[v.name] for v in system.inputs], axis=1),
                                     dtype=dtype)
            Y = np.empty((n, len(system.outputs)), dtype=dtype)
            fn = lib[f"fz_{cname}_eval_batch"]
            args = (X.ctypes.data_as(ctypes.c_void_p), Y.ctypes.data_as(ctypes.c_void_p),
                    ctypes.c_long(n))
            if (real, mode) == ("double", "exact"):
                rows += side_by_side(system, cname, fn, X, n, budget, work, cc, baseline, engine)
                continue
            t = best_time(lambda: fn(*args), budget)
            rows.append((f"C {mode}, {real} (-O2)", n / t))
            if mode == "lut" and real == "double":
                libf, cnf = build_c(system, real, mode, firing, work, cc)
                fnf = libf[f"fz_{cnf}_eval_batch"]
                t = best_time(lambda: fnf(*args), budget)
                rows.append(("C lut --form firing, double (-O2)", n / t))
            if mode == "lut" and table.nbytes > 2**21:
                # a table larger than the caches: random points miss on most corners; a control
                # loop's inputs move a little per step, which this random walk imitates
                Xw = np.ascontiguousarray(walk(system, n), dtype=dtype)
                argw = (Xw.ctypes.data_as(ctypes.c_void_p), Y.ctypes.data_as(ctypes.c_void_p),
                        ctypes.c_long(n))
                t = best_time(lambda: fn(*argw), budget)
                rows.append((f"C {mode}, {real} (-O2), random walk", n / t))
    print(f"\n{path}: {len(system.inputs)} inputs, {len(system.outputs)} outputs, "
          f"{len(system.rules)} rules; {n:,} points; LUT compiled in {compile_s:.1f} s, "
          f"recorded max error " + ", ".join(
              f"{o} {100 * e / (h - l):.2g}%" for o, e, l, h in
              zip(lut.output_names, lut.max_error, lut.out_low, lut.out_high)) + " of range; "
          f"firing table ({firing.nbytes / 2**20:.1f} MiB) " + ", ".join(
              f"{o} {100 * e / (h - l):.2g}%" for o, e, l, h in
              zip(firing.output_names, firing.max_error, firing.out_low, firing.out_high)) +
          f" ({firing.meta['error']['kind']})")
    base = rows[0][1]
    ours = next((r for nm, r in rows if nm == "C exact, double (-O2)"), None)
    w = max(len(r[0]) for r in rows)
    print(f"  {'backend':<{w}}  {'points/s':>12}  {'ns/eval':>9}  {'vs engine':>9}  "
          f"{'ours/this':>9}")
    for name, rate in rows:
        rel = f"{ours / rate:>9.2f}" if ours is not None and name.startswith("C exact, double") \
            else f"{'':>9}"
        print(f"  {name:<{w}}  {rate:>12.3g}  {1e9 / rate:>9.1f}  {rate / base:>8.0f}x  {rel}")
    return [(path, name, rate) for name, rate in rows]


def interleaved(runs: list[Callable[[], object]], budget: float) -> list[float]:
    """Best wall time of each run, taken in turns (a, b, c, a, b, c, ...) so that a change of
    the machine's load hits all of them alike."""
    for run in runs:
        run()
    best = [float("inf")] * len(runs)
    spent, rounds = 0.0, 0
    while rounds < 5 or spent < budget * len(runs):
        for k, run in enumerate(runs):
            t = time.perf_counter()
            run()
            dt = time.perf_counter() - t
            best[k], spent = min(best[k], dt), spent + dt
        rounds += 1
    return best


def side_by_side(system: fuzzydsl.System, cname: str, ours: Callable[..., object], X: np.ndarray,
                 n: int, budget: float, work: Path, cc: str, baseline: str,
                 engine: object) -> list[tuple[str, float]]:
    """Exact double, timed in turns with the baseline's C, the dense firing and the limit
    kernel (each first checked against the engine)."""
    entry = f"fz_{cname}_eval_batch"
    kernels: list[tuple[str, Callable[..., object]]] = [("C exact, double (-O2)", ours)]
    old = baseline_files(cname, baseline)
    if old is not None:
        kernels.append((f"C exact, double, baseline {baseline}",
                        build_files(old, work / f"{cname}-baseline", cc, entry)))
    dense = generate_c(system, float_type="double", mode="exact", firing="dense")
    kernels.append(("C exact, double, dense firing",
                    build_files(dense, work / f"{cname}-dense", cc, entry)))
    limit = LIMITS.get(system.name)
    if limit is not None:
        files = {"limit.c": limit.read_text(encoding="utf-8")}
        files.update({h.name: h.read_text(encoding="utf-8") for h in limit.parent.glob("*.h")})
        fn = build_files(files, work / f"{cname}-limit", cc, "fz_limit_eval_batch")
        kernels.append(("C exact, double, hand-written kernel", fn))
    Y = np.empty((n, len(system.outputs)))
    m = min(n, 20_000)
    want = engine.evaluate({v.name: X[:m, i] for i, v in enumerate(system.inputs)})  # type: ignore[attr-defined]
    args = (X.ctypes.data_as(ctypes.c_void_p), Y.ctypes.data_as(ctypes.c_void_p),
            ctypes.c_long(n))
    timed: list[tuple[str, Callable[[], object]]] = []
    for name, fn in kernels:
        fn(*args)
        worst = max(float(np.max(np.abs(Y[:m, k] - want[v.name])) / (v.high - v.low))
                    for k, v in enumerate(system.outputs))
        if worst > 1e-9:  # a kernel that computes something else measures nothing
            print(f"  {name}: differs from the engine by {worst:.3g} of the range: not timed")
            continue
        timed.append((name, lambda fn=fn: fn(*args)))  # type: ignore[misc]
    best = interleaved([run for _, run in timed], budget)
    return [(name, n / t) for (name, _), t in zip(timed, best)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("systems", nargs="*", default=SYSTEMS)
    ap.add_argument("--points", type=int, default=2_000_000, help="points per batch")
    ap.add_argument("--time", type=float, default=1.0, help="seconds per measurement")
    ap.add_argument("--baseline", default=BASELINE,
                    help=f"git ref whose codegen/ C is the baseline (default {BASELINE})")
    args = ap.parse_args()
    print(load())
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        print("no C compiler found: C rows skipped")
    with tempfile.TemporaryDirectory(prefix="fz-bench-") as tmp:
        results = []
        for path in args.systems:
            results += bench_system(path, args.points, args.time, Path(tmp), cc,
                                    args.baseline)
    print(f"\n{load()}")
    print("\ngoals:")
    for path, name, rate in results:
        goal = None
        if name.startswith("numpy LUT"):
            goal = ("≥ 1.5e7 points/s", rate >= 1.5e7)
        elif name.startswith("C lut") and "walk" not in name and "firing" not in name:
            goal = ("≤ 15 ns/eval", 1e9 / rate <= 15)
        elif name == "C exact, double (-O2)" and path.endswith("fuzzy_pi.fz"):
            goal = ("≤ 80 ns/eval", 1e9 / rate <= 80)
        elif name == "C exact, double (-O2)" and path.endswith("avoidance.fz"):
            goal = ("≤ 100 ns/eval", 1e9 / rate <= 100)
        if goal:
            print(f"  {path:<20} {name:<40} {goal[0]:<18} {'met' if goal[1] else 'NOT met'}")


if __name__ == "__main__":
    main()
