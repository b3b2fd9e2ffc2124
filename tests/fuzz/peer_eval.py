"""Runs inside the isolated peers venv (``.peers/venv``, pyfuzzylite 8.0.6, numpy < 2): evaluates
FLL engines at given points and prints the raw outputs. Never imports fuzzydsl.

    .peers/venv/bin/python tests/fuzz/peer_eval.py JOBS.json OUT.json
    .peers/venv/bin/python tests/fuzz/peer_eval.py --serve   (one JSON job list per stdin line,
                                                              one JSON result per stdout line)

JOBS.json: ``[{"key": ..., "fll": text, "points": {input: [x, ...]}}, ...]``. OUT.json:
``{key: {"outputs": {output: [y, ...]}}}`` with NaN (as null) where no rule fired (the FLL
default is switched off so that "nothing fired" stays visible), or ``{"error": message}``.
"""

from __future__ import annotations

import json
import math
import sys
import warnings


def run(job: dict) -> dict:
    import fuzzylite as fl
    import numpy as np

    engine = fl.FllImporter().from_string(job["fll"])
    for rb in engine.rule_blocks:
        for rule in rb.rules:
            if not rule.is_loaded():
                return {"error": f"rule not loaded: {rule.text}"}
    for ov in engine.output_variables:
        ov.default_value = float("nan")
    n = len(next(iter(job["points"].values())))
    if job.get("sequence"):
        # one point at a time, in order: activation methods other than General refuse vectors,
        # and lock-previous carries each value to the next point
        series: dict = {ov.name: [] for ov in engine.output_variables}
        for k in range(n):
            for iv in engine.input_variables:
                iv.value = float(job["points"][iv.name][k])
            engine.process()
            for ov in engine.output_variables:
                x = float(np.take(ov.value, -1))
                series[ov.name].append(None if math.isnan(x) else x)
        return {"outputs": series}
    for iv in engine.input_variables:
        iv.value = np.asarray(job["points"][iv.name], dtype=float)
    engine.process()
    out = {}
    for ov in engine.output_variables:
        v = np.broadcast_to(np.asarray(ov.value, dtype=float), (n,))
        out[ov.name] = [None if math.isnan(x) else float(x) for x in v]
    return {"outputs": out}


def main(jobs_path: str, out_path: str) -> None:
    warnings.simplefilter("ignore")
    with open(jobs_path, encoding="utf-8") as fh:
        jobs = json.load(fh)
    results = {}
    for job in jobs:
        try:
            results[job["key"]] = run(job)
        except Exception as exc:  # noqa: BLE001 - reported back, per system
            results[job["key"]] = {"error": f"{type(exc).__name__}: {exc}"}
    with open(out_path, "w", encoding="utf-8") as fh:
        json.dump(results, fh)


def serve() -> None:
    """Answer job lists line by line: importing pyfuzzylite once saves ~1 s per call."""
    warnings.simplefilter("ignore")
    for line in sys.stdin:
        results = {}
        for job in json.loads(line):
            try:
                results[job["key"]] = run(job)
            except Exception as exc:  # noqa: BLE001
                results[job["key"]] = {"error": f"{type(exc).__name__}: {exc}"}
        sys.stdout.write(json.dumps(results) + "\n")
        sys.stdout.flush()


if __name__ == "__main__":
    if sys.argv[1:] == ["--serve"]:
        serve()
    else:
        main(sys.argv[1], sys.argv[2])
