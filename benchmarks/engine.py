"""Engine throughput: points per second, one point at a time and in batches.

    python benchmarks/engine.py                  # rules/fuzzy_pi.fz and rules/avoidance.fz
    python benchmarks/engine.py --sizes 1,1000 --time 0.2
    python benchmarks/engine.py --no-peers       # ours only
    python benchmarks/engine.py --clock cpu      # CPU time: steadier on a shared machine

Rows, in one run: the reference engine (exact centroid, then 101 samples), the same engine with
``backend="c"`` (the generated C through ctypes, the engine's input checks in front; skipped
with the reason where no C compiler exists), the peers, and for Table 1 the *limit*: a small
hand-written numpy kernel of that one system (dense firing, per-term max, the inclusion–exclusion
closed form of the centroid; ``table1_limit``), checked against the engine before it is timed.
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


def table1_limit(e: np.ndarray, ed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """rules/fuzzy_pi.fz by hand: (dKp, dKi) at the points (e, ed), exact centroid.

    Seven evenly spaced triangles per variable (shoulders at the ends), min/max, the paper's
    Table 1. At most two output terms overlap, so the aggregate's area and moment are
    Σ_t (clipped term t) − Σ_adjacent (clipped overlap), each a polynomial of its level:
    a symmetric triangle of half-width d clipped at h has area d·h(2 − h) and its centroid at its
    centre; a shoulder has area d·h(1 − h/2) and moment d²(h(1−h)²/2 + 1/6 − a²/2 + a³/3) from
    its vertex (a = 1 − h); an overlap of neighbours is a triangle of height ½ and base d,
    clipped at g = min(h_a, h_b) ≤ ½ it has area d·g(1 − g), centred between them.
    """
    c = np.linspace(-1.0, 1.0, 7)[:, None]
    mu_e = np.maximum(0.0, 1.0 - 3.0 * np.abs(e[None, :] - c))  # (7, N)
    mu_ed = np.maximum(0.0, 1.0 - 3.0 * np.abs(ed[None, :] - c))
    w = np.minimum(mu_e[:, None, :], mu_ed[None, :, :])  # (7, 7, N)
    outs = []
    for table, (lo, hi) in ((_TABLE_KP, (-0.3, 0.3)), (_TABLE_KI, (-0.06, 0.06))):
        d = (hi - lo) / 6.0
        h = np.zeros((7, w.shape[2]))
        for t in range(7):
            h[t] = w[table == t].max(axis=0) if np.any(table == t) else 0.0
        centres = np.linspace(lo, hi, 7)[:, None]
        inner = h[1:6]
        area = np.sum(d * inner * (2.0 - inner), axis=0)
        moment = np.sum(centres[1:6] * d * inner * (2.0 - inner), axis=0)
        for t, sign in ((0, 1.0), (6, -1.0)):
            ht = h[t]
            a = 1.0 - ht
            m = d * d * (ht * a * a / 2.0 + 1.0 / 6.0 - a * a / 2.0 + a ** 3 / 3.0)
            at = d * ht * (1.0 - ht / 2.0)
            area += at
            moment += centres[t, 0] * at + sign * m
        g = np.minimum(np.minimum(h[:-1], h[1:]), 0.5)
        ov = d * g * (1.0 - g)
        area -= np.sum(ov, axis=0)
        moment -= np.sum((centres[:-1] + d / 2.0) * ov, axis=0)
        outs.append(np.divide(moment, area, out=np.zeros_like(area), where=area > 0))
    return outs[0], outs[1]


_NAMES = ["NB", "NM", "NS", "Z", "PS", "PM", "PB"]
_CELLS = """PB/NB PB/NB PM/NM PM/NM PS/NS Z/Z Z/Z
PB/NB PB/NB PM/NM PS/NS PS/NS Z/Z NS/Z
PM/NB PM/NM PM/NS PS/NS PS/Z Z/PS NS/PS
PM/NM PM/NM PS/NS Z/Z NS/PS NM/PM NM/PM
PS/NM PS/NS Z/Z NS/PS NS/PS NM/PM NM/PB
PS/Z Z/Z NS/PS NM/PS NM/PM NM/PB NB/PB
Z/Z Z/Z NM/PS NM/PM NM/PM NB/PB NB/PB"""
_TABLE_KP = np.array([[_NAMES.index(c.split("/")[0]) for c in row.split()]
                      for row in _CELLS.splitlines()])
_TABLE_KI = np.array([[_NAMES.index(c.split("/")[1]) for c in row.split()]
                      for row in _CELLS.splitlines()])


def limit_row(rel: str, sizes: list[int], points: dict[int, Points], budget: float
              ) -> dict[int, float] | None:
    """points/s of ``table1_limit`` per batch size (Table 1 only), after checking it agrees
    with the engine to 1e-9 of each range."""
    if Path(rel).stem != "fuzzy_pi":
        return None
    import fuzzydsl

    system = fuzzydsl.load(ROOT / rel)
    rates: dict[int, float] = {}
    for n in sizes:
        if n == 1:
            continue
        p = points[n]
        want = system.evaluate(p)
        got = table1_limit(p["e"], p["ed"])
        for name, value, width in (("dKp", got[0], 0.6), ("dKi", got[1], 0.12)):
            err = float(np.max(np.abs(value - want[name])))
            if err > 1e-9 * width:
                raise AssertionError(f"the Table 1 limit kernel is wrong: {name} off by {err:g}")
        rates[n] = measure(lambda: table1_limit(p["e"], p["ed"]), n, budget)
    return rates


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
        for k, (name, bench) in enumerate(impls.items()):
            cells = []
            try:
                for n in sizes:
                    rate = bench(path, points[n], n, args.time)
                    baseline.setdefault(n, rate)
                    cells.append(_rate(rate) + ("" if k == 0 else f" ({rate / baseline[n]:.2g}x)"))
            except Exception as exc:  # e.g. no C compiler for the c backend: say so, go on
                print(f"{Path(rel).stem:<14} {name:<24} (not run: {exc})")
                continue
            print(f"{Path(rel).stem:<14} {name:<24}" + "".join(f"{c:>20}" for c in cells))
        limit = limit_row(rel, sizes, points, args.time)
        if limit:
            cells = [f"{_rate(limit[n])} ({limit[n] / baseline[n]:.2g}x)" if n in limit else "-"
                     for n in sizes]
            print(f"{Path(rel).stem:<14} {'limit: hand kernel':<24}" + "".join(f"{c:>20}" for c in cells))
            line = ", ".join(f"{_label(n)}: {baseline[n] / limit[n]:.2f}" for n in sizes if n in limit)
            print(f"{'':<14} {'ours / limit':<24} {line}")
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
