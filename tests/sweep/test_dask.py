"""The dask executor on a real LocalCluster (worker processes, TCP on 127.0.0.1)."""

import os
import signal

import pytest

distributed = pytest.importorskip("distributed")

from fuzzydsl.sweep.executor import execute  # noqa: E402
from fuzzydsl.sweep.results import sort_rows  # noqa: E402
from fuzzydsl.sweep.loading import parse_spec  # noqa: E402

from .test_sweep import rows_of, same_rows  # noqa: E402

# short runs (targets within 1 m, one small scene): the test is about scheduling, not control
SPEC = """
seed = 9
[[controllers]]
name = "best"
[[controllers]]
name = "pi"
[[families]]
kind = "targets"
runs = 4
distance = [300.0, 800.0]
[[families]]
kind = "scenes"
runs = 1
distance = [1500.0, 1500.0]
obstacles = [1, 1]
size = [100.0, 100.0]
offset = [-300.0, 300.0]
[perturbation]
ir_noise = 0.005
latency = [0.0, 0.1]
[simulation]
max_time = 30.0
"""


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  protocol="tcp", dashboard_address=None, silence_logs=40) as c:
        yield c


def test_dask_rows_equal_in_process_rows(cluster):
    spec = parse_spec(SPEC, "spec.toml")
    same_rows(rows_of(spec, chunk_size=100), rows_of(spec, scheduler=cluster.scheduler_address, chunk_size=2))


def test_a_killed_worker_loses_and_duplicates_no_run(cluster):
    spec = parse_spec(SPEC.replace("runs = 4", "runs = 8"), "spec.toml")
    with distributed.Client(cluster.scheduler_address) as client:
        pids = list(client.run(os.getpid).values())
    rows, killed = [], False
    for chunk in execute(spec, scheduler=cluster.scheduler_address, chunk_size=1):
        rows.extend(chunk)
        if not killed:
            os.kill(pids[0], signal.SIGKILL)  # mid-sweep: most chunks are still queued or running
            killed = True
    keys = [(r["controller"], r["run"]) for r in rows]
    assert killed and len(keys) == len(set(keys)) == 2 * 9
    same_rows(sort_rows(rows, ["best", "pi"]), rows_of(spec, chunk_size=100))
