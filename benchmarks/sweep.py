"""Lockstep simulation throughput: robot-steps/s batched vs one run at a time, same runs.

    python benchmarks/sweep.py [--runs N] [--obstacle-runs N] [--single K] [--controller NAME]

Free space (LUT-backed ``straight``, the default) and obstacle scenes (``best``, ray casting; its
avoidance rules on the engine, one engine call per step for the whole batch, and on the generated
C), each measured three ways in this process on the same runs: the lockstep loop on all runs at
once; the one-run loop that ``fuzzyc simulate`` takes (``single.py``, one-run controllers) on the
first K runs; and the lockstep loop with a batch of one on the same K runs (what ``fuzzyc
simulate`` did before single.py, and still does with ``--batched``). Prints robot-steps/s and the
ratios. Seeded. The machine's load average matters: it is printed beside the numbers.
"""

from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np

from fuzzydsl.sim import (Pose, RobotParams, Run, RunConfig, SensorModel, make_batch_controller, make_controller,
                          simulate_runs)
from fuzzydsl.sim.single import simulate_one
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
    robot = RobotParams()
    t = time.perf_counter()
    o_steps = 0
    for r in runs[:single]:
        ctrl = make_controller(name, params, robot)
        ctrl.reset()
        m, _ = simulate_one(ctrl, r, robot, record=True)  # as fuzzyc simulate, which records
        o_steps += m.steps
    to = time.perf_counter() - t
    t = time.perf_counter()
    s_steps = 0
    for r in runs[:single]:
        (m, _), = simulate_runs(make_batch_controller(name, params), [r], record=True)
        s_steps += m.steps
    ts = time.perf_counter() - t
    b_rate, o_rate, s_rate = steps / tb, o_steps / to, s_steps / ts
    label = name + (f" {params}" if params else "")
    print(f"{label:34s} {len(runs):6d} runs batched {tb:7.2f} s {b_rate:9.3g} robot-steps/s | "
          f"{single} runs one at a time: one-run loop {o_rate:9.3g}/s, batch of one {s_rate:9.3g}/s | "
          f"batched/one-run {b_rate / o_rate:5.1f}x, one-run/batch-of-one {o_rate / s_rate:5.1f}x")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10_000)
    ap.add_argument("--obstacle-runs", type=int, default=1_000)
    ap.add_argument("--single", type=int, default=20, help="runs timed one at a time")
    ap.add_argument("--controller", default="straight")
    a = ap.parse_args()
    rng = np.random.default_rng(2026)
    print(f"load average {' '.join(f'{x:.1f}' for x in os.getloadavg())} on {os.cpu_count()} cores")
    measure(a.controller, free_runs(a.runs, rng), a.single)
    scenes = obstacle_runs(a.obstacle_runs, rng)
    measure("best", scenes, a.single)  # avoidance rules on the engine
    measure("best", scenes, a.single, {"backend": "native"})  # avoidance rules by the generated C


if __name__ == "__main__":
    main()
