"""Build the fixed-point C with a small harness, run it on random input codes and check it
against the engine within the recorded bound (the documented long check)::

    python -m fuzzydsl.compile.fixed.check rules/*.fz -n 100000 --seed 1
    python -m fuzzydsl.compile.fixed.check rules/fuzzy_pi.fz --mode lut --grid 65
    python -m fuzzydsl.compile.fixed.check rules/fuzzy_pi.fz --cc arm-linux-gnueabihf-gcc \
        --run qemu-arm --cflags=-static

The harness reads one line of input codes per point on stdin and prints the output codes (and,
in exact mode, the areas). Exact mode: every point must satisfy
``|code − engine code| ≤ ERR_CODES + ERR_PER_AREA / area`` (``shared.OutputBound``), the engine
evaluated at the codes' values. Lut mode: ``|code − float table code|`` within the proven part
(``table``), and the distance to the engine is reported next to the table's recorded error.
Exit status 1 when a bound fails.
"""

from __future__ import annotations

import argparse
import shlex
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from ...engine import Engine
from ...loading import load
from ...model import System
from . import FixedC, generate_fixed
from . import formats as F

CFLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2")


def harness(sys_c: str, system: System, mode: str) -> str:
    """A C main: codes in on stdin (one point a line), codes (and areas) out on stdout."""
    names = [f"in.{c}" for c in _cnames(system)[0]]
    outs = [f"out.{c}" for c in _cnames(system)[1]]
    reads = " ".join("%ld" for _ in names)
    args = ", ".join(f"&v[{i}]" for i in range(len(names)))
    sets = " ".join(f"{n} = (int32_t)v[{i}];" for i, n in enumerate(names))
    prints = " ".join(f'printf("%ld ", (long){o});' for o in outs)
    if mode == "exact":
        prints += " " + " ".join(f'printf("%lu ", (unsigned long)out.area[{j}]);'
                                 for j in range(len(outs)))
    return f"""#include <stdio.h>
#include "{sys_c}.h"
int main(void)
{{
    long v[{len(names)}];
    fz_{sys_c}_in in;
    fz_{sys_c}_out out;
    while (scanf("{reads}", {args}) == {len(names)}) {{
        {sets}
        fz_{sys_c}_eval(&in, &out);
        {prints}
        printf("\\n");
    }}
    return 0;
}}
"""


def _cnames(system: System) -> tuple[list[str], list[str]]:
    from . import c_names

    return c_names(system)[1], c_names(system)[2]


@dataclass
class Built:
    fixed: FixedC
    exe: Path
    run: list[str] = field(default_factory=list)


def build(system: System, fixed: FixedC, directory: Path, cc: str = "gcc",
          cflags: Sequence[str] = (), run: Sequence[str] = ()) -> Built:
    """Write the pair and the harness into ``directory`` and compile them with ``cc``."""
    sys_c = next(iter(fixed.files)).removesuffix(".h")
    for name, text in fixed.files.items():
        (directory / name).write_text(text)
    (directory / "harness.c").write_text(harness(sys_c, system, fixed.mode))
    exe = directory / "harness"
    res = subprocess.run([cc, *CFLAGS, *cflags, "-o", str(exe), str(directory / "harness.c"),
                          str(directory / f"{sys_c}.c")], capture_output=True, text=True)
    if res.returncode != 0:
        raise RuntimeError(f"{cc} failed on {directory / sys_c}.c:\n{res.stderr}")
    return Built(fixed, exe, list(run))


def run_codes(built: Built, codes: np.ndarray) -> np.ndarray:
    """The harness's output rows (codes, then areas) for the (N, n_inputs) input codes."""
    text = "\n".join(" ".join(str(int(c)) for c in row) for row in codes) + "\n"
    res = subprocess.run([*built.run, str(built.exe)], input=text, capture_output=True,
                         text=True, check=True)
    return np.loadtxt(res.stdout.splitlines(), dtype=np.int64, ndmin=2)


@dataclass
class Report:
    name: str
    output: str
    max_error: float  # fraction of the range
    max_bound: float  # fraction of the range, largest over the points
    violations: int
    no_area: int = 0

    def line(self) -> str:
        return (f"{self.name}.{self.output}: max error {self.max_error:.3g} of range, bound "
                f"up to {self.max_bound:.3g}; {self.violations} over the bound"
                + (f"; {self.no_area} points with area 0" if self.no_area else ""))


def engine_codes(system: System, codes: np.ndarray) -> np.ndarray:
    """The engine's outputs at the values of the input codes, as real-valued output codes."""
    eng = Engine(system)
    vals = {v.name: F.value_of(codes[:, i].astype(float), v.low, v.high)
            for i, v in enumerate(system.inputs)}
    res = eng.evaluate(vals)
    return np.stack([F.code_of(np.asarray(res[v.name]), v.low, v.high)
                     for v in system.outputs], axis=1)


def check(system: System, built: Built, codes: np.ndarray) -> list[Report]:
    """Run the harness on the codes and compare with the engine (see the module docstring)."""
    rows = run_codes(built, codes)
    n_out = len(system.outputs)
    fixed = rows[:, :n_out].astype(float)
    ref = engine_codes(system, codes)
    reports = []
    for j, var in enumerate(system.outputs):
        err = np.abs(fixed[:, j] - ref[:, j])
        if built.fixed.mode == "exact":
            b = built.fixed.exact_bounds[j]
            area = rows[:, n_out + j].astype(float)
            bound = np.where(area > 0, b.constant + b.per_area / np.maximum(area, 1), np.inf)
            finite = np.isfinite(bound)
            bad = int(np.sum(err > bound))
            mb = float(np.max(bound[finite])) if finite.any() else float("inf")
            reports.append(Report(system.name, var.name, float(err.max()) / F.CODE_MAX,
                                  mb / F.CODE_MAX, bad, int(np.sum(~finite))))
        else:
            table = built.fixed.table
            assert table is not None
            vals = {v.name: F.value_of(codes[:, i].astype(float), v.low, v.high)
                    for i, v in enumerate(system.inputs)}
            tab = F.code_of(np.asarray(table.evaluate(vals)[var.name]), var.low, var.high)
            proven = built.fixed.lut_bounds[j]
            bad = int(np.sum(np.abs(fixed[:, j] - tab) > proven))
            reports.append(Report(system.name, var.name, float(err.max()) / F.CODE_MAX,
                                  proven / F.CODE_MAX + float(table.max_error[j])
                                  / (var.high - var.low), bad))
    return reports


def random_codes(system: System, n: int, seed: int) -> np.ndarray:
    """n points of uniform input codes, plus every corner of the input box."""
    rng = np.random.default_rng(seed)
    pts = rng.integers(0, F.CODE_MAX + 1, size=(n, len(system.inputs)))
    k = len(system.inputs)
    corners = np.array([[(c >> i & 1) * F.CODE_MAX for i in range(k)]
                        for c in range(min(1 << k, 256))])
    return np.concatenate([corners, pts])


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m fuzzydsl.compile.fixed.check",
                                description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("files", nargs="+")
    p.add_argument("-n", type=int, default=100_000, help="random points per system")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--mode", choices=("exact", "lut"), default="exact")
    p.add_argument("--grid", default=None, help="lut mode: the table's --grid")
    p.add_argument("--cc", default="gcc")
    p.add_argument("--cflags", default="", help="extra compiler flags, e.g. -static")
    p.add_argument("--run", default="", help="runner for the harness, e.g. qemu-arm")
    a = p.parse_args(argv)
    failed = False
    for f in a.files:
        system = load(f)
        table = None
        if a.mode == "lut":
            from ..lut import compile_lut, parse_grid

            table = compile_lut(system, parse_grid(a.grid, system))
        fixed = generate_fixed(system, mode=a.mode, table=table)
        with tempfile.TemporaryDirectory() as d:
            built = build(system, fixed, Path(d), a.cc, shlex.split(a.cflags),
                          shlex.split(a.run))
            for rep in check(system, built, random_codes(system, a.n, a.seed)):
                print(rep.line())
                failed |= rep.violations > 0
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
