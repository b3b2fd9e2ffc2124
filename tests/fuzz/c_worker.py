"""Calls compiled systems in a child process, so that a crash of generated C (a segfault, an
abort) is a finding about that library instead of the end of the fuzzer.

    python tests/fuzz/c_worker.py JOBS.json OUT.json

JOBS.json: ``[{"key", "so", "cname", "real", "n_out", "points": [[x, ...], ...]}, ...]`` (all
jobs of one library together). OUT.json: ``{key: {"values": [[y, ...], ...], "check": [k, ...]}}``,
written after each job so that the parent knows which one crashed.
"""

from __future__ import annotations

import ctypes
import json
import sys

import numpy as np


def run(job: dict, libs: dict) -> dict:
    lib = libs.setdefault(job["so"], ctypes.CDLL(job["so"]))
    dtype = np.float32 if job["real"] == "float" else np.float64
    X = np.ascontiguousarray(np.asarray(job["points"], dtype=np.float64).astype(dtype))
    Y = np.full((X.shape[0], job["n_out"]), np.nan, dtype=dtype)
    lib[f"fz_{job['cname']}_eval_batch"](X.ctypes.data_as(ctypes.c_void_p),
                                         Y.ctypes.data_as(ctypes.c_void_p),
                                         ctypes.c_long(X.shape[0]))
    check = lib[f"fz_{job['cname']}_check"]
    check.restype = ctypes.c_int
    ks = [int(check(np.ascontiguousarray(X[i:i + 1]).ctypes.data_as(ctypes.c_void_p)))
          for i in range(X.shape[0])]
    return {"values": Y.astype(np.float64).tolist(), "check": ks}


def main(jobs_path: str, out_path: str) -> None:
    with open(jobs_path, encoding="utf-8") as fh:
        jobs = json.load(fh)
    libs: dict = {}
    results: dict = {}
    for job in jobs:
        results[job["key"]] = {"started": True}
        with open(out_path, "w", encoding="utf-8") as fh:
            json.dump(results, fh)
        results[job["key"]] = run(job, libs)
    with open(out_path, "w", encoding="utf-8") as fh:
        json.dump(results, fh)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
