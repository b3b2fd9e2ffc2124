"""``fuzzyc compile ... --report size``: the size table of one generated pair.

Prints, for Cortex-M0 and Cortex-M4F, flash / RAM / stack of what was generated (see
``size``), and the armhf instruction count per evaluation when ``qemu-arm`` is there. A target
whose toolchain is absent is one line saying so, not an error.
"""

from __future__ import annotations

from typing import Mapping

from ...model import System
from .size import instructions, measure
from .toolchains import missing

SIZE_TARGETS = ("cortex-m0", "cortex-m4f")


def input_fields(system: System, fixed: bool) -> list[str]:
    """One ``in.<field> = f(r)`` per input for the instruction-count bench."""
    from ..fixed import c_names

    out = []
    for v, c in zip(system.inputs, c_names(system)[1]):
        if fixed:
            out.append(f"in.{c} = (int32_t)r;")
        else:
            out.append(f"in.{c} = {float(v.low)!r} + (double)r * ({float(v.high - v.low)!r} "
                       "/ 65535.0);")
    return out


def size_lines(system: System, files: Mapping[str, str], fixed: bool) -> list[str]:
    lines = []
    for target in SIZE_TARGETS:
        why = missing(target)
        if why:
            lines.append(f"{target}: not measured: {why}")
            continue
        lines.append(measure(files, target).row() + " (libgcc helpers' frames included)")
    why = missing("armhf")
    if why:
        lines.append(f"armhf instructions per evaluation: not measured: {why}")
    else:
        n = instructions(files, input_fields(system, fixed))
        lines.append(f"armhf instructions per evaluation (qemu-arm, a cycle proxy): {n:.0f}")
    return lines
