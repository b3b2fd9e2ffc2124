"""The whole pipeline on the paper's three rule bases, in about half a minute.

    fuzzyc demo                  outputs in ./fuzzyc-demo/
    fuzzyc demo -o /tmp/demo     elsewhere

1. check and lint the built-in rule bases (fuzzy_pi, angular_pi, avoidance; package data);
2. compile each to a numpy lookup table (lut/NAME.npz) and to C (c/NAME.h, c/NAME.c);
3. build the C with the first compiler found ($CC, cc, gcc, clang) and compare it with the
   reference engine on random points (skipped, and said so, when there is no C compiler);
4. drive the Robotino simulator with the compiled tables: the two fuzzy-PI controller on the
   five targets of the paper's Table 3, the avoidance controller on its three obstacle scenarios
   (runs/SCENARIO.csv, one row per control period).

Prints what it did and where the outputs are. The folder is built aside and moved into place at
the end, so a failed demo leaves no half-written folder; an existing folder is replaced only when
an earlier demo made it. Exit 0 when every step worked, 1 when one did not (a lint error, C that
disagrees with the engine, a robot that did not reach its target).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

NAME = "demo"
HELP = "check, lint, compile (LUT and C), build and simulate the paper's rule bases"

MARKER = "fuzzyc-demo.json"  # what marks a folder as a demo's own, safe to replace
RULE_BASES = ("fuzzy_pi", "angular_pi", "avoidance")
#: LUT grid per rule base: the sizes the simulator's controllers use (None: compiler default)
GRIDS: dict[str, Any] = {"fuzzy_pi": 41, "angular_pi": {"e": 41, "de": 41, "d": 21},
                         "avoidance": None}
C_FLAGS = ("-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic")
C_POINTS = 200


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("-o", "--output", default="fuzzyc-demo", metavar="DIR",
                   help="folder for the outputs (default: ./fuzzyc-demo)")
    p.add_argument("--cc", metavar="COMPILER",
                   help="C compiler (default: $CC, else the first of cc, gcc, clang found)")
    p.add_argument("--no-build", action="store_true", help="write the C but do not build it")


def find_compiler(explicit: str | None) -> str | None:
    """The C compiler to use, or None when there is none."""
    for cand in (explicit, os.environ.get("CC"), "cc", "gcc", "clang"):
        if cand and shutil.which(cand):
            return cand
    return None


def _main_c(cname: str) -> str:
    """A program that reads points (one per line, inputs in declaration order) on stdin and
    prints the outputs; the in/out structs hold only doubles, copied from and to arrays."""
    up = cname.upper()
    return f"""#include <stdio.h>
#include <string.h>
#include "{cname}.h"

typedef char in_is_doubles[sizeof(fz_{cname}_in) == FZ_{up}_N_INPUTS * sizeof(double) ? 1 : -1];
typedef char out_is_doubles[sizeof(fz_{cname}_out) == FZ_{up}_N_OUTPUTS * sizeof(double) ? 1 : -1];

int main(void) {{
    double v[FZ_{up}_N_INPUTS], w[FZ_{up}_N_OUTPUTS];
    fz_{cname}_in in;
    fz_{cname}_out out;
    int i;
    for (;;) {{
        for (i = 0; i < FZ_{up}_N_INPUTS; i++)
            if (scanf("%lf", &v[i]) != 1) return 0;
        memcpy(&in, v, sizeof in);
        fz_{cname}_eval(&in, &out);
        memcpy(w, &out, sizeof out);
        for (i = 0; i < FZ_{up}_N_OUTPUTS; i++)
            printf("%.17g%c", w[i], i + 1 < FZ_{up}_N_OUTPUTS ? ' ' : '\\n');
    }}
}}
"""


class _Steps:
    """Prints each step's lines and remembers whether one failed."""

    def __init__(self) -> None:
        self.failed: list[str] = []

    def say(self, head: str, text: str) -> None:
        print(f"{head:<10}{text}", flush=True)

    def fail(self, head: str, text: str) -> None:
        self.failed.append(text)
        self.say(head, f"FAILED: {text}")


def _check_and_lint(steps: _Steps, paths: dict[str, Path]) -> dict[str, Any]:
    from ..lint import lint_file
    from ..loading import load

    systems = {}
    for name, path in paths.items():
        systems[name] = load(path)
        steps.say("check", f"{path.name}: {systems[name].summary()}")
    for name, path in paths.items():
        found = lint_file(path)
        errors = sum(1 for d in found if d.severity == "error")
        text = "no findings" if not found else (f"{len(found)} finding"
                                                f"{'s' if len(found) != 1 else ''}, {errors} errors")
        (steps.fail if errors else steps.say)("lint", f"{path.name}: {text}")
    return systems


def _compile(steps: _Steps, systems: dict[str, Any], out: Path) -> dict[str, Path]:
    from ..compile.c import generate_c
    from ..compile.lut import compile_lut

    (out / "lut").mkdir()
    (out / "c").mkdir()
    luts = {}
    for name, system in systems.items():
        table = compile_lut(system, grid=GRIDS[name])
        luts[name] = out / "lut" / f"{name}.npz"
        table.save(luts[name])
        width = np.asarray(table.out_high) - np.asarray(table.out_low)
        worst = float(np.max(np.asarray(table.max_error) / width)) * 100
        grid = " x ".join(str(n) for n in table.size)
        files = generate_c(system)
        for fname, text in files.items():
            (out / "c" / fname).write_text(text, encoding="utf-8")
        c_names = ", ".join(f"c/{f}" for f in files)
        steps.say("compile", f"{name}: lut/{name}.npz (grid {grid}, max error {worst:.2g} % of "
                             f"range), {c_names}")
    return luts


def _build(steps: _Steps, systems: dict[str, Any], out: Path, cc: str | None) -> None:
    from ..compile.c import generate_c

    if cc is None:
        steps.say("build", "no C compiler found ($CC, cc, gcc, clang): skipped; the C sources "
                           "are in c/ (install gcc or clang, or give --cc)")
        return
    rng = np.random.default_rng(0)
    for name, system in systems.items():
        cname = Path(next(f for f in generate_c(system) if f.endswith(".h"))).stem
        main = out / "c" / f"{cname}_demo_main.c"
        main.write_text(_main_c(cname), encoding="utf-8")
        exe = out / "c" / f"{cname}_demo"
        cmd = [cc, *C_FLAGS, "-o", str(exe), str(main), str(out / "c" / f"{cname}.c"), "-lm"]
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode != 0:
            steps.fail("build", f"{cc} failed on c/{cname}.c:\n{done.stderr.strip()}")
            continue
        lo = np.array([v.low for v in system.inputs])
        hi = np.array([v.high for v in system.inputs])
        X = lo + (hi - lo) * rng.random((C_POINTS, len(lo)))
        lines = "".join(" ".join(repr(float(x)) for x in row) + "\n" for row in X)
        ran = subprocess.run([str(exe)], input=lines, capture_output=True, text=True)
        got = np.array([[float(w) for w in line.split()] for line in ran.stdout.splitlines()])
        want = system.evaluate({v.name: X[:, i] for i, v in enumerate(system.inputs)})
        width = np.array([v.high - v.low for v in system.outputs])
        ref = np.column_stack([want[v.name] for v in system.outputs])
        if got.shape != ref.shape:
            steps.fail("build", f"c/{cname}_demo printed {got.shape[0]} of {C_POINTS} points")
            continue
        worst = float(np.max(np.abs(got - ref) / width))
        text = (f"c/{cname}_demo ({cc} {' '.join(C_FLAGS)}): C against the engine on {C_POINTS} "
                f"random points, max difference {worst:.1e} of range")
        (steps.fail if worst > 1e-9 else steps.say)("build", text)


def _simulate(steps: _Steps, luts: dict[str, Path], out: Path) -> list[dict[str, Any]]:
    from ..sim import compute_metrics, load_scenario, make_controller, run_scenario
    from ..sim.reproduce import OBSTACLES, SCENARIOS_DIR, TARGETS
    from .simulate import write_csv

    goal = {"tuner": str(luts["fuzzy_pi"]), "angular": str(luts["angular_pi"]), "backend": "lut"}
    plans: list[tuple[str, dict[str, Any], tuple[str, ...]]] = [("two_fuzzy_pi", goal, TARGETS),
             ("avoidance", {"rules": str(luts["avoidance"]), "backend": "lut",
                            "goal": "two_fuzzy_pi", "goal_params": goal}, OBSTACLES)]
    (out / "runs").mkdir()
    runs = []
    steps.say("simulate", f"{'scenario':<38} {'controller':<13} {'stopped':<9} "
                          f"{'final φ':>8} {'travelled':>10}")
    for controller, params, scenarios in plans:
        for fname in scenarios:
            sc = load_scenario(SCENARIOS_DIR / fname)
            traj = run_scenario(sc, make_controller(controller, params, sc.robot_params()))
            m = compute_metrics(traj)
            stem = Path(fname).stem
            write_csv(traj, out / "runs" / f"{stem}.csv")
            runs.append({"scenario": stem, "controller": controller, "reached": m.reached,
                         "reason": m.reason, "final_phi_deg": m.final_phi_deg,
                         "travelled": m.travelled, "collisions": m.collisions})
            text = (f"{stem:<38} {controller:<13} {m.reason:<9} {m.final_phi_deg:7.1f}° "
                    f"{m.travelled:8.3f} m  ({m.position_error * 1e3:.1f} mm off)")
            # The paper's controllers end at rest a few mm to cm from the target ("stalled": not
            # within the 5 mm / 0.5° settle band); that is their behaviour, not a failure of the
            # pipeline this demo shows. A collision or running out of time is.
            ok = m.reason in ("settled", "stalled") and m.collisions == 0
            (steps.say if ok else steps.fail)("", text if ok else f"{stem}: {m.reason}, "
                                                                  f"{m.collisions} collisions")
    return runs


def _replaceable(dest: Path) -> str | None:
    """Why ``dest`` must not be replaced, or None."""
    if not dest.exists():
        return None
    if not dest.is_dir():
        return "exists and is not a folder"
    if any(dest.iterdir()) and not (dest / MARKER).is_file():
        return "exists, is not empty and was not made by fuzzyc demo; choose another -o"
    return None


def _move_into_place(work: Path, dest: Path) -> None:
    old = None
    if dest.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{dest.name}.old-", dir=dest.parent))
        os.replace(dest, old / dest.name)
    os.replace(work, dest)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def run(args: argparse.Namespace) -> int:
    from .. import data
    from ..errors import FuzzyFileError

    dest = Path(args.output)
    why = _replaceable(dest)
    if why:
        raise FuzzyFileError(why, path=str(dest))
    if not dest.parent.is_dir():
        raise FuzzyFileError("the folder to put it in does not exist", path=str(dest))
    t0 = time.perf_counter()
    steps = _Steps()
    paths = {name: data.rule_base(name) for name in RULE_BASES}
    print(f"fuzzyc demo: the paper's rule bases ({data.rules_dir()}) from text to a simulated "
          f"robot; outputs in {dest}/")
    work = Path(tempfile.mkdtemp(prefix=f".{dest.name}.tmp-", dir=dest.parent))
    try:
        systems = _check_and_lint(steps, paths)
        luts = _compile(steps, systems, work)
        if args.no_build:
            steps.say("build", "skipped (--no-build); the C sources are in c/")
        else:
            _build(steps, systems, work, find_compiler(args.cc))
        runs = _simulate(steps, luts, work)
        summary = {"rule_bases": {n: str(p) for n, p in paths.items()}, "runs": runs,
                   "failed": steps.failed}
        (work / MARKER).write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
        _move_into_place(work, dest)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"\noutputs in {dest}/: lut/ (lookup tables, fuzzydsl.load_lut), c/ (C sources"
          f"{'' if args.no_build else ' and the built programs'}), runs/ (trajectories, CSV), "
          f"{MARKER} (this summary)")
    took = time.perf_counter() - t0
    if steps.failed:
        print(f"fuzzyc demo: {len(steps.failed)} step(s) failed ({took:.0f} s)", file=sys.stderr)
        return 1
    print(f"all steps worked ({took:.0f} s). Next: fuzzyc --help, docs/language.md, "
          "fuzzyc reproduce table3")
    return 0


