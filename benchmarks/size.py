"""Flash, RAM and stack per rule base on Cortex-M0 and M4F, float and fixed, and a cycle proxy.

    python benchmarks/size.py                 # rules/*.fz
    python benchmarks/size.py rules/fuzzy_pi.fz --lut-grid 17

For each rule base: the float C (``--float float``, exact), the fixed-point C exact and with a
lookup table, each built with ``-Os`` for both cores (``fuzzydsl.compile.targets.size``:
differences of linked images, so libgcc/soft-float/libm helpers are in, the C runtime is out;
stack = the deepest ``-fcallgraph-info`` path from the eval function, helper frames not
counted) and run on armhf under qemu-arm for instructions per evaluation (a Cortex-A
instruction count: a proxy that ranks the variants, not M0 cycles). Needs the toolchains that
``.ci/run`` installs.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from fuzzydsl.compile.c import generate_c  # noqa: E402
from fuzzydsl.compile.fixed import generate_fixed  # noqa: E402
from fuzzydsl.compile.lut import compile_lut, parse_grid  # noqa: E402
from fuzzydsl.compile.targets.report import input_fields  # noqa: E402
from fuzzydsl.compile.targets.size import instructions, measure  # noqa: E402
from fuzzydsl.compile.targets.toolchains import missing  # noqa: E402
from fuzzydsl.loading import load  # noqa: E402


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("files", nargs="*", default=sorted(str(f) for f in (ROOT / "rules").glob("*.fz")))
    p.add_argument("--lut-grid", default=None,
                   help="grid of the fixed lut variant (default 17, 5 above 3 inputs)")
    a = p.parse_args()
    for t in ("cortex-m0", "cortex-m4f", "armhf"):
        why = missing(t)
        if why:
            print(f"{t}: {why}", file=sys.stderr)
            return 2
    print(f"{'rule base':<12} {'variant':<18} {'M0 flash':>9} {'M0 RAM':>7} {'M0 stack':>9} "
          f"{'M4F flash':>10} {'M4F RAM':>8} {'M4F stack':>10} {'insn/eval':>10}")
    for f in a.files:
        system = load(f)
        grid = a.lut_grid or ("5" if len(system.inputs) > 3 else "17")
        table = compile_lut(system, parse_grid(grid, system))
        variants = {"float exact": (generate_c(system, float_type="float"), False),
                    "fixed exact": (generate_fixed(system).files, True),
                    f"fixed lut {grid}": (generate_fixed(system, mode="lut", table=table).files,
                                          True)}
        for name, (files, fixed) in variants.items():
            m0, m4 = measure(files, "cortex-m0"), measure(files, "cortex-m4f")
            insn = instructions(files, input_fields(system, fixed))
            print(f"{system.name:<12} {name:<18} {m0.flash:>9} {m0.ram:>7} {m0.stack:>9} "
                  f"{m4.flash:>10} {m4.ram:>8} {m4.stack:>10} {insn:>10.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
