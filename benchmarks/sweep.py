"""Lockstep simulation throughput: robot-steps/s batched vs one run at a time, same runs.

    python benchmarks/sweep.py [--runs N] [--obstacle-runs N] [--single K] [--controller NAME]

Free space (LUT-backed ``straight``, the default) and obstacle scenes (``best``, ray casting; its
avoidance rules on the engine, one engine call per step for the whole batch, and on the generated
C), each measured in this process on the same runs: the lockstep loop on all runs at once with
its step in C (the default where a C compiler exists) and in numpy; the one-run loop that
``fuzzyc simulate`` takes (``single.py``, one-run controllers) on the first K runs; and the
lockstep loop with a batch of one on the same K runs (what ``fuzzyc simulate --batched`` does,
bit for bit the batch's numbers). Prints robot-steps/s and the ratios, by the wall clock and by
this process's CPU time: the machine is shared, and the load average (printed before and after)
inflates the wall clock, not the CPU time. For ``straight`` the "C step" is whole steps in C
(sensing, controller, actuation: ``fz_sim_run_straight``); ``best``'s controller stays in Python
around its rule bases, with its IR memory in C. Building the controller (compiling its rule bases
into lookup tables, once per process) is timed apart and counted in the "whole sweep" time.
"""

from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np

from fuzzydsl.sim import (Pose, RobotParams, Run, RunConfig, SensorModel, make_batch_controller, make_controller,
                          simulate_runs)
from fuzzydsl.sim import step_native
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


class Clock:
    """Wall and CPU seconds of a block."""

    def __enter__(self) -> "Clock":
        self.w, self.c = time.perf_counter(), time.process_time()
        return self

    def __exit__(self, *exc: object) -> None:
        self.wall, self.cpu = time.perf_counter() - self.w, time.process_time() - self.c


def measure(name: str, runs: list[Run], single: int, params: dict | None = None) -> None:
    params = params or {}
    label = name + (f" {params}" if params else "")
    with Clock() as build:
        ctrl = make_batch_controller(name, params)
    with Clock() as tb:
        res = simulate_runs(ctrl, runs)
    steps = sum(m.steps for m, _ in res)
    with Clock() as tn:
        res_np = simulate_runs(make_batch_controller(name, params), runs, kernel="numpy")
    differ = sum(repr(a.as_dict()) != repr(b.as_dict()) for (a, _), (b, _) in zip(res, res_np))  # repr: NaN = NaN
    robot = RobotParams()
    o_steps = 0
    with Clock() as to:
        for r in runs[:single]:
            one = make_controller(name, params, robot)
            one.reset()
            m, _ = simulate_one(one, r, robot, record=True)  # as fuzzyc simulate, which records
            o_steps += m.steps
    s_steps = 0
    with Clock() as ts:
        for r in runs[:single]:
            (m, _), = simulate_runs(make_batch_controller(name, params), [r], record=True)
            s_steps += m.steps
    print(f"{label}: {len(runs)} runs, {steps} robot-steps; controller built in {build.wall:.2f} s; "
          f"whole sweep {build.wall + tb.wall:.2f} s wall; C and numpy step: {differ} runs differ")
    for clock, what in ((lambda c: c.wall, "wall"), (lambda c: c.cpu, "cpu ")):
        b, n, o, s1 = steps / clock(tb), steps / clock(tn), o_steps / clock(to), s_steps / clock(ts)
        print(f"  {what}: batched C step {b:9.3g} robot-steps/s ({clock(tb):6.2f} s), numpy step {n:9.3g}/s | "
              f"{single} runs one at a time: one-run loop {o:9.3g}/s, batch of one {s1:9.3g}/s | "
              f"batched/one-run {b / o:6.1f}x, batched/batch-of-one {b / s1:6.1f}x, C/numpy step {b / n:4.1f}x")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10_000)
    ap.add_argument("--obstacle-runs", type=int, default=1_000)
    ap.add_argument("--single", type=int, default=20, help="runs timed one at a time")
    ap.add_argument("--controller", default="straight")
    a = ap.parse_args()
    rng = np.random.default_rng(2026)
    print(f"load average {' '.join(f'{x:.1f}' for x in os.getloadavg())} on {os.cpu_count()} cores; "
          f"step kernel: {'C' if step_native.load() is not None else 'numpy (no C compiler)'}; "
          f"C threads: {os.environ.get('FUZZYDSL_SIM_THREADS') or '1 (FUZZYDSL_SIM_THREADS unset)'}")
    measure(a.controller, free_runs(a.runs, rng), a.single)
    scenes = obstacle_runs(a.obstacle_runs, rng)
    measure("best", scenes, a.single)  # avoidance rules on the engine
    measure("best", scenes, a.single, {"backend": "native"})  # avoidance rules by the generated C
    print(f"load average {' '.join(f'{x:.1f}' for x in os.getloadavg())} at the end")


if __name__ == "__main__":
    main()
