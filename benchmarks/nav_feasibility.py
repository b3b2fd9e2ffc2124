"""Which obstacle scenes of a sweep allow a path with clearance >= 5 cm (and >= 0) at all?

    python benchmarks/nav_feasibility.py examples/tune/navigation_validation.toml [--csv val.csv]
        [--margin 0.05] [--step 0.01] [--controller best]

Every scene of the spec's ``scenes`` families is built exactly as ``fuzzyc sweep`` builds it
(``fuzzydsl.sweep.families.build`` and the scenario schema, same seed, same run index), and
``fuzzydsl.sim.feasibility.path_exists`` decides, for margin 0 (contact-free) and the given margin,
whether start and target are connected in the free configuration space (every obstacle grown by
body radius + margin) on a grid of the given step, halved where a gap lies within about a step of
the limit; each verdict is a proof either way (surely free cells 4-connected, or no 8-connected
chain of possibly free cells), else "undecided". Also counted: start or target within the margin,
and scenes where two obstacles are closer than 2(r + margin) (the narrowest gap, exact for circles
and convex polygons): there the margin means going around them, not through.

With ``--csv`` (the sweep's rows), each scene run of the controller that failed the issue-15 goals
(not settled without contact, a collision, or min clearance below the margin) is classed by the
verdicts of its scene: the goal is out of reach there only if the margin is geometrically impossible.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

from fuzzydsl.sim.feasibility import Feasibility, path_exists
from fuzzydsl.sim.world import Circle, World
from fuzzydsl.sim.scenario import Scenario
from fuzzydsl.sweep.families import build, family_sizes
from fuzzydsl.sweep.loading import load_spec


def scenes(spec_path: str) -> list[tuple[int, int, Scenario]]:
    """(run index, obstacle count, scenario) of every run of the spec's scenes families."""
    spec = load_spec(spec_path)
    out = []
    first = 0
    for f, size in zip(spec.families, family_sizes(spec)):
        if f.kind == "scenes":
            for i in range(first, first + size):
                d, drawn = build(spec, i)
                out.append((i, int(drawn["obstacles"]), Scenario.model_validate(d)))
        first += size
    return out


def narrowest_gap(world: World) -> float:
    """Smallest free distance between two obstacles (m; inf with fewer than two). Exact for circles
    and convex polygons: circle–x is the centre's clearance minus the radius, and two disjoint
    convex polygons are nearest at a vertex of one of them."""
    best = math.inf
    obs = world.obstacles
    for a in range(len(obs)):
        for b in range(len(obs)):
            if a == b:
                continue
            other = World((obs[b],))
            o = obs[a]
            if isinstance(o, Circle):
                best = min(best, float(other.clearance(np.array([[o.x, o.y]]))[0]) - o.r)
            else:
                best = min(best, float(other.clearance(np.asarray(o.vertices, dtype=float)).min()))
    return best


def decide(sc: Scenario, margin: float, step: float) -> Feasibility:
    run = sc.to_run()
    r = sc.robot_params().body_radius
    return path_exists(run.world, (run.start.x, run.start.y), (run.target.x, run.target.y), r, margin, step)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("spec")
    ap.add_argument("--csv", help="the sweep's CSV, to class each failure of --controller")
    ap.add_argument("--controller", default="best")
    ap.add_argument("--margin", type=float, default=0.05, help="m (default 0.05)")
    ap.add_argument("--step", type=float, default=0.01, help="m, the first grid step (default 0.01)")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    verdict: dict[int, tuple[str, str]] = {}
    gap: dict[int, float] = {}
    r_body = 0.0
    ends_close = 0
    by_count: Counter[tuple[int, str]] = Counter()
    steps: Counter[float] = Counter()
    for i, n, sc in scenes(a.spec):
        free = decide(sc, 0.0, a.step)
        keep = decide(sc, a.margin, a.step)
        verdict[i] = (free.verdict, keep.verdict)
        gap[i] = narrowest_gap(sc.to_run().world)
        r_body = sc.robot_params().body_radius
        ends_close += min(keep.start_clearance, keep.target_clearance) < a.margin
        by_count[(n, keep.verdict)] += 1
        steps[keep.step] += 1
    total = len(verdict)
    cm = f"{a.margin * 100:g} cm"
    print(f"{a.spec}: {total} obstacle scenes, grid from {a.step * 1000:g} mm "
          f"({', '.join(f'{k}: {s * 1000:g} mm' for s, k in sorted(steps.items(), reverse=True))}), "
          f"{time.perf_counter() - t0:.0f} s")
    for name, j in (("contact-free (clearance >= 0)", 0), (f"clearance >= {cm}", 1)):
        c = Counter(v[j] for v in verdict.values())
        print(f"  path with {name:32s} feasible {c['feasible']}, impossible {c['infeasible']}, "
              f"undecided {c['undecided']}")
    print(f"  start or target itself within {cm} of an obstacle: {ends_close}")
    limit = 2 * (r_body + a.margin)
    narrow = sum(g < limit for g in gap.values())
    print(f"  scenes with two obstacles closer than 2(r + margin) = {limit * 1000:g} mm (a gap to go around, "
          f"not through): {narrow}")
    counts = sorted({n for n, _ in by_count})
    print(f"  {cm} impossible by obstacle count: " +
          ", ".join(f"{n}: {by_count[(n, 'infeasible')]}/{sum(by_count[(n, v)] for v in ('feasible', 'infeasible', 'undecided'))}"
                    for n in counts))
    if a.csv:
        with open(a.csv, newline="", encoding="utf-8") as fh:
            rows = [r for r in csv.DictReader(fh) if r["controller"] == a.controller and r["kind"] == "scenes"]
        classes: Counter[str] = Counter()
        narrow_fail = 0
        print(f"\n  failures of {a.controller} in {a.csv} (scene runs: {len(rows)}):")
        print(f"  {'run':>6} {'obst':>4} {'reason':>10} {'collisions':>10} {'min_clear mm':>12} {'gap mm':>7}   "
              f"{'path >= 0':>10} {'path >= ' + cm:>14}")
        for r in rows:
            clear = float(r["min_clearance"])
            bad = r["success"] != "True" or int(r["collisions"]) > 0 or not clear >= a.margin
            if not bad:
                continue
            i = int(r["run"])
            v0, v1 = verdict[i]
            classes[f"{cm} {'feasible' if v1 == 'feasible' else v1}"] += 1
            narrow_fail += gap[i] < limit
            print(f"  {i:6d} {r['obstacles']:>4} {r['reason']:>10} {r['collisions']:>10} "
                  f"{clear * 1000 if math.isfinite(clear) else clear:12.1f} {gap[i] * 1000:7.0f}   {v0:>10} {v1:>14}")
        print("  classes: " + (", ".join(f"{k}: {v}" for k, v in sorted(classes.items())) or "no failures"))
        print(f"  failures in a scene with two obstacles closer than {limit * 1000:g} mm: {narrow_fail} "
              f"(of {narrow} such scenes)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
