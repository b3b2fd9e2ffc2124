"""Chunks of runs → result rows, in process, in a local process pool, or on a dask cluster.

A chunk is (spec, controller index, run indices); a worker rebuilds each run from the spec and
its index (:func:`families.build`), simulates the chunk in lockstep, and returns one row per
run. Rows carry their (controller, run) key, so the table does not depend on how the runs were
chunked or scheduled.
"""

from __future__ import annotations

import math
import multiprocessing
import signal
import threading
from typing import Any, Callable, Iterator

from ..sim.batch import simulate_runs
from ..sim.registry import make_batch_controller
from ..sim.scenario import Scenario
from .families import build, total_runs
from .spec import SweepSpec

Row = dict[str, Any]
Chunk = tuple[int, list[int]]


def run_chunk(spec: SweepSpec, ctrl: int, indices: list[int]) -> list[Row]:
    """Simulate runs ``indices`` with controller ``ctrl`` of the spec; one row per run."""
    entry = spec.controllers[ctrl]
    groups: dict[Any, list[tuple[int, Scenario, dict[str, Any]]]] = {}
    for i in indices:
        d, drawn = build(spec, i)
        sc = Scenario.model_validate(d)
        key = (sc.robot_params(), sc.run_config().dt)
        groups.setdefault(key, []).append((i, sc, drawn))
    rows: list[Row] = []
    for (robot, _dt), items in groups.items():
        batch = make_batch_controller(entry.name, entry.params, robot)
        res = simulate_runs(batch, [sc.to_run() for _, sc, _ in items], robot)
        for (i, _sc, drawn), (m, _) in zip(items, res):
            row: Row = {"controller": entry.title, **drawn, **m.as_dict()}
            row["success"] = bool(m.reached and m.collisions == 0)
            rows.append(row)
    return rows


def _run_chunk_args(a: tuple[SweepSpec, int, list[int]]) -> list[Row]:
    return run_chunk(*a)


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _pool(workers: int) -> Any:
    """A spawn pool whose workers ignore SIGINT from their first instruction: an ignored signal
    stays ignored across exec, and Python keeps it so, whereas the initializer runs only once
    a worker has imported everything, and a Ctrl-C during that start printed a worker's
    KeyboardInterrupt traceback."""
    main = threading.current_thread() is threading.main_thread()  # signal() needs the main one
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    try:
        return multiprocessing.get_context("spawn").Pool(workers, initializer=_ignore_sigint)
    finally:
        if main:
            signal.signal(signal.SIGINT, previous)


def _interruptible(results: Any) -> Iterator[list[Row]]:
    """The pool's results, with Ctrl-C raised as KeyboardInterrupt here, between two short
    waits, rather than wherever the main thread happens to be: raised inside the pool's
    condition variable it can leave a lock half-released, and the sweep then ended with
    "release unlocked lock" (exit 2) instead of keeping its rows (seen in CI)."""
    if threading.current_thread() is not threading.main_thread():
        yield from results
        return
    pressed: list[bool] = []
    previous = signal.signal(signal.SIGINT, lambda *_: pressed.append(True))
    try:
        while True:
            if pressed:
                raise KeyboardInterrupt
            try:
                rows = results.next(timeout=0.1)
            except multiprocessing.TimeoutError:
                continue
            except StopIteration:
                return
            yield rows
    finally:
        signal.signal(signal.SIGINT, previous)


def chunks(spec: SweepSpec, size: int) -> list[Chunk]:
    n = total_runs(spec)
    return [(c, list(range(a, min(a + size, n)))) for c in range(len(spec.controllers)) for a in range(0, n, size)]


def execute(spec: SweepSpec, workers: int = 0, scheduler: str | None = None, chunk_size: int = 0,
            on_rows: Callable[[list[Row]], None] | None = None) -> Iterator[list[Row]]:
    """Yield row lists as chunks finish (in any order)."""
    if scheduler:
        yield from _dask(spec, scheduler, chunk_size)
        return
    todo = chunks(spec, chunk_size if chunk_size > 0 else auto_chunk(spec, workers))
    if workers > 1:
        # multiprocessing.Pool rather than concurrent.futures: on Ctrl-C the parent must be able
        # to stop the workers at once (terminate), and the workers ignore SIGINT so that the
        # parent alone decides (it keeps the finished rows).
        pool = _pool(workers)
        try:
            yield from _interruptible(pool.imap_unordered(_run_chunk_args,
                                                          [(spec, c, idx) for c, idx in todo]))
            pool.close()
        except BaseException:
            pool.terminate()
            raise
        finally:
            pool.join()
    else:
        for c, idx in todo:
            yield run_chunk(spec, c, idx)


def auto_chunk(spec: SweepSpec, parallel: int) -> int:
    """Runs per chunk: about four chunks per worker and controller (so that a slow chunk does
    not leave the others idle at the end), as large as that allows, since a batch of runs
    advances in lockstep and per-step costs are shared by the whole batch."""
    return max(1, min(2000, math.ceil(total_runs(spec) / (4 * max(1, parallel)))))


def _dask(spec: SweepSpec, address: str, chunk_size: int) -> Iterator[list[Row]]:
    try:
        from distributed import Client, as_completed as dask_completed
    except ImportError:
        raise RuntimeError("--scheduler needs dask.distributed: pip install 'fuzzydsl[distributed]'") from None
    with Client(address, timeout="10s") as client:  # type: ignore[no-untyped-call]
        if chunk_size <= 0:  # the cluster's own size: its worker threads
            threads = sum(client.nthreads().values())
            chunk_size = auto_chunk(spec, threads)
        todo = chunks(spec, chunk_size)
        futs = [client.submit(run_chunk, spec, c, idx, pure=False, retries=3) for c, idx in todo]
        try:
            for f in dask_completed(futs):  # type: ignore[no-untyped-call]
                yield f.result()
        finally:
            client.cancel(futs)
