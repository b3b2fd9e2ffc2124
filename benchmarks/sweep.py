"""Lockstep simulation throughput: robot-steps/s batched vs one run at a time, same runs.

    python benchmarks/sweep.py [--runs N] [--controller NAME]

Free space (LUT-backed ``straight``, the default) and obstacle scenes (``best``, ray casting; its
avoidance rules on the engine — called one point at a time, because the engine's batched
results depend on the batch in the last bits — and on the generated C), each run both ways in
this process; prints robot-steps/s and the ratio. Seeded. The machine's load average matters:
print it beside the numbers (``uptime``).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from fuzzydsl.sim import Pose, Run, RunConfig, SensorModel, make_batch_controller, simulate_runs
from fuzzydsl.sim.world import Circle, World


def free_runs(n: int, rng: np.random.Generator) -> list[Run]:
    out = []
    for _ in range(n):
        d, b = rng.uniform(0.5, 6.0), rng.uniform(-math.pi, math.pi)
        out.append(Run(Pose(0, 0, 0), Pose(d * math.cos(b), d * math.sin(b), rng.uniform(-math.pi, math.pi))))
    return out


def obstacle_runs(n: int, rng: np.random.Generator) -> list[Run]:
    out = []
    for _ in range(n):
        d, b = rng.uniform(2.0, 4.0), rng.uniform(-math.pi, math.pi)
        ux, uy = math.cos(b), math.sin(b)
        obst = tuple(Circle(s * d * ux - o * uy, s * d * uy + o * ux, 0.15)
                     for s, o in ((0.4, rng.uniform(0.25, 0.4)), (0.7, -rng.uniform(0.25, 0.4))))
        out.append(Run(Pose(0, 0, 0), Pose(d * ux, d * uy, 0.0), World(obst), RunConfig(max_steps=1500),
                       SensorModel(noise=0.005), seed=int(rng.integers(2**62))))
    return out


def measure(name: str, runs: list[Run], single: int, params: dict | None = None) -> None:
    params = params or {}
    t = time.perf_counter()
    res = simulate_runs(make_batch_controller(name, params), runs)
    tb = time.perf_counter() - t
    steps = sum(m.steps for m, _ in res)
    t = time.perf_counter()
    s_steps = 0
    for r in runs[:single]:
        (m, _), = simulate_runs(make_batch_controller(name, params), [r])
        s_steps += m.steps
    ts = time.perf_counter() - t
    b_rate, s_rate = steps / tb, s_steps / ts
    label = name + (f" {params}" if params else "")
    print(f"{label:34s} {len(runs):6d} runs  batched {tb:7.2f} s  {b_rate:10.3g} robot-steps/s   "
          f"one at a time ({single} runs) {s_rate:9.3g} robot-steps/s   ratio {b_rate / s_rate:6.1f}x")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10_000)
    ap.add_argument("--obstacle-runs", type=int, default=1_000)
    ap.add_argument("--single", type=int, default=20, help="runs timed one at a time")
    ap.add_argument("--controller", default="straight")
    a = ap.parse_args()
    rng = np.random.default_rng(2026)
    measure(a.controller, free_runs(a.runs, rng), a.single)
    scenes = obstacle_runs(a.obstacle_runs, rng)
    measure("best", scenes, a.single)  # avoidance rules on the engine, one point at a time
    measure("best", scenes, a.single, {"backend": "native"})  # avoidance rules by the generated C


if __name__ == "__main__":
    main()
