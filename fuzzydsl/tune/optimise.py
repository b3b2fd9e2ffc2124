"""CMA-ES over the normalised parameters, one batched evaluation per generation, checkpointed.

Each parameter is mapped to [0, 1] by its bounds (so one step size fits all), CMA-ES (the
``cma`` package) samples within those bounds, and the population is handed to the
:class:`~fuzzydsl.tune.objective.Evaluator` at once. The run is seeded (``cma``'s own seed and
the numpy state it draws from are saved in every checkpoint), so a tune resumed from a
checkpoint continues exactly as the uninterrupted one would.
"""

from __future__ import annotations

import pickle
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..atomic import write_bytes
from .objective import REJECTED, Evaluator
from .spec import Problem


@dataclass
class History:
    """Per generation: best and median cost; the best vector and cost seen so far."""

    best: list[float] = field(default_factory=list)
    median: list[float] = field(default_factory=list)
    rejected: list[int] = field(default_factory=list)
    best_x: list[float] | None = None
    best_cost: float = float("inf")
    start_cost: float | None = None


@dataclass
class State:
    es: Any
    history: History
    rng_state: Any


def _to_unit(problem: Problem, x: list[float]) -> list[float]:
    lo, hi = problem.bounds
    return [(v - a) / (b - a) for v, a, b in zip(x, lo, hi)]


def to_values(problem: Problem, u: Any) -> list[float]:
    lo, hi = problem.bounds
    return [a + float(min(1.0, max(0.0, v))) * (b - a) for v, a, b in zip(u, lo, hi)]


def new_state(problem: Problem) -> State:
    import cma

    o = problem.spec.optimiser
    opts = {"bounds": [0.0, 1.0], "popsize": o.popsize, "seed": problem.spec.seed + 1,  # cma: 0 = time
            "verbose": -9, "maxiter": o.generations, "tolfun": 0.0, "tolx": 0.0, "tolfunhist": 0.0,
            "tolstagnation": 10**9, "tolflatfitness": 10**9}
    np.random.seed(problem.spec.seed)
    es = cma.CMAEvolutionStrategy(_to_unit(problem, problem.x0), o.sigma, opts)
    return State(es, History(), np.random.get_state())


def save(state: State, path: Path) -> None:
    write_bytes(path, pickle.dumps(state))


def load(path: Path) -> State:
    with open(path, "rb") as f:
        st = pickle.load(f)
    if not isinstance(st, State):
        raise ValueError(f"{path}: not a fuzzyc tune checkpoint")
    return st


Progress = Callable[[int, History], None]


def optimise(problem: Problem, ev: Evaluator, state: State, checkpoint: Path | None = None,
             progress: Progress | None = None) -> State:
    """Run the remaining generations; on KeyboardInterrupt the state holds the best so far
    (the interrupted generation is dropped, the checkpoint is the last finished one)."""
    h = state.history
    if h.start_cost is None:
        h.start_cost = ev.costs([problem.x0])[0]
        h.best_x, h.best_cost = list(problem.x0), h.start_cost
    while len(h.best) < problem.spec.optimiser.generations:
        np.random.set_state(state.rng_state)
        us = state.es.ask()
        xs = [to_values(problem, u) for u in us]
        costs = ev.costs(xs)  # Ctrl-C here: the state is still that of the last generation
        state.es.tell(us, costs)
        state.rng_state = np.random.get_state()
        ok = [c for c in costs if c < REJECTED]
        h.best.append(min(costs))
        h.median.append(float(np.median(ok)) if ok else REJECTED)
        h.rejected.append(len(costs) - len(ok))
        k = int(np.argmin(costs))
        if costs[k] < h.best_cost:
            h.best_cost, h.best_x = costs[k], xs[k]
        if checkpoint is not None:
            save(state, checkpoint)
        if progress:
            progress(len(h.best), h)
    return state
