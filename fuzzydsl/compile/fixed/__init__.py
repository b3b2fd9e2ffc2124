"""Fixed-point C: ``fuzzyc compile FILE --target c --float fixed [--mode exact|lut]``.

One ``<system>.h``/``<system>.c`` pair with integer arithmetic only (no ``float``, ``double`` or
``<math.h>`` in the ``.c``), for microcontrollers without a floating-point unit. The formats
and why: ``formats``; the exact mode and its proven error bound: ``exact``; what it refuses:
``refuse``; the lookup-table mode: ``table``. Pipeline: text → model → IR (``fuzzydsl.ir``) →
these tables → the jinja2 templates in ``templates/``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Any

from jinja2 import Environment, PackageLoader, StrictUndefined

from ...ir import lower
from ...model import System
from ..errors import CompileError, located
from ..lut import LookupTable, compiler_version, source_hash
from ..names import comment_text, unique_idents
from . import formats as F
from .exact import exact_tables
from .shared import OutputBound
from .refuse import exact_refusal

MAX_LUT_INPUTS = 8  # 2^n corner codes live on the stack: 256 of them at most


@dataclass
class FixedC:
    """The generated pair and the bound each output carries."""

    files: dict[str, str]
    mode: str
    exact_bounds: list[OutputBound] = field(default_factory=list)
    lut_bounds: list[float] = field(default_factory=list)  # proven part, codes
    table: LookupTable | None = None


@functools.lru_cache(maxsize=None)
def _env() -> Environment:
    env = Environment(loader=PackageLoader("fuzzydsl.compile.fixed", "templates"),
                      undefined=StrictUndefined, trim_blocks=True, lstrip_blocks=True,
                      keep_trailing_newline=True, autoescape=False)
    env.filters["u64"] = lambda v: f"UINT64_C({int(v)})"
    return env


def c_names(system: System) -> tuple[str, list[str], list[str]]:
    """The system's, the inputs' and the outputs' C names: the float C's (``compile.c``), so the
    fixed pair is a drop-in replacement."""
    names = unique_idents([system.name] + [v.name for v in system.inputs + system.outputs])
    n = len(system.inputs)
    return names[0], names[1:1 + n], names[1 + n:]


def _vars(system: System) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    _, ins, outs = c_names(system)
    names = ins + outs
    rows = []
    for v, c in zip(list(system.inputs) + list(system.outputs), names):
        unit = f", unit {comment_text(v.unit)}" if v.unit else ""
        rows.append({"c": c, "low": repr(float(v.low)), "high": repr(float(v.high)),
                     "comment": f"'{comment_text(v.name)}' in [{v.low:g}, {v.high:g}]{unit}",
                     "bound": []})
    return rows[:len(system.inputs)], rows[len(system.inputs):]


def _refuse_outside(system: System, table: LookupTable) -> None:
    """Codes 0..65535 map onto the range: a table value beyond it cannot be written."""
    import numpy as np

    for j, var in enumerate(system.outputs):
        span = float(var.high) - float(var.low)
        vals = table.values[..., j]
        lo, hi = float(np.min(vals)), float(np.max(vals))
        slack = 1e-9 * span
        if lo < var.low - slack or hi > var.high + slack:
            worst = lo if var.low - lo > hi - var.high else hi
            raise located(system, f"fixed point: output '{var.name}' takes values outside its "
                          f"range [{var.low:g}, {var.high:g}] (down to or up to {worst:g}); "
                          "its codes 0..65535 cover the range only", var.name_span,
                          hint="widen the output's range")


def _refuse_ranges(system: System) -> None:
    """A universe whose width overflows a double cannot be cut into 65535 codes."""
    for v in list(system.inputs) + list(system.outputs):
        if not math.isfinite(float(v.high) - float(v.low)):
            raise located(system, f"fixed point: {v.kind} '{v.name}': its range is too wide "
                          "for 65535 codes", v.name_span)


def generate_fixed(system: System, *, mode: str = "exact",
                   table: LookupTable | None = None) -> FixedC:
    """The fixed-point pair of ``system`` (``mode`` exact or lut; lut embeds ``table``)."""
    ir = lower(system)
    sys_c = c_names(system)[0]
    inputs, outputs = _vars(system)
    ctx: dict[str, Any] = {
        "sys": sys_c, "title": comment_text(system.doc or system.name),
        "version": compiler_version(), "source": comment_text(system.path or "(no file)"),
        "sha": source_hash(system) or "(no file)", "code_max": F.CODE_MAX,
        "pos_shift": F.POS_SHIFT, "inputs": inputs, "outputs": outputs, "mode": mode}
    result = FixedC({}, mode)
    _refuse_ranges(system)
    lines = []
    if mode == "exact":
        why = exact_refusal(system, ir)
        if why is not None:
            raise why
        tables = exact_tables(ir)
        ctx.update(tables.context)
        result.exact_bounds = tables.bounds
        ctx["mode_comment"] = "fixed point, exact (closed-form centroid, Sugeno weighted means)"
        for v, b, var in zip(outputs, tables.bounds, system.outputs):
            unit = (var.high - var.low) / F.CODE_MAX
            v["bound"] = [("ERR_CODES", math.ceil(b.constant)),
                          ("ERR_PER_AREA", math.ceil(b.per_area))]
            what = (f"firing error {b.e_h:.3g} LSB per rule, {b.e_a:.3g} LSB summed, "
                    "area = the summed firing" if var.is_sugeno else
                    f"firing error {b.e_h:.3g} LSB, aggregate {b.e_a:.3g} LSB")
            lines.append(f"{comment_text(var.name)}: |code - engine code| <= "
                         f"{math.ceil(b.constant)} + {math.ceil(b.per_area)} / area "
                         f"(1 code = {unit:.3g}; {what})")
        template = "fixed_exact.c.j2"
    elif mode == "lut":
        if ir.n_inputs > MAX_LUT_INPUTS:
            raise located(system, f"fixed point: --mode lut interpolates 2^n corners on the "
                          f"stack; {ir.n_inputs} inputs is more than {MAX_LUT_INPUTS}",
                          system.name_span, hint="use --mode exact")
        if table is None:
            from ..lut import compile_lut

            table = compile_lut(system)
        from .table import table_context

        _refuse_outside(system, table)
        tctx, proven = table_context(table)
        ctx.update(tctx)
        result.lut_bounds = proven
        result.table = table
        ctx["mode_comment"] = (f"fixed point, lookup table {'x'.join(map(str, table.size))}")
        jumpy = table.unbounded_outputs()
        for v, e, var, rec in zip(outputs, proven, system.outputs, table.max_error):
            span = var.high - var.low
            rec_codes = float(rec) / span * F.CODE_MAX
            v["bound"] = [("ERR_CODES", math.ceil(e + rec_codes))]
            kind = "no bound: it can jump" if var.name in jumpy else "an estimate"
            lines.append(f"{comment_text(var.name)}: {math.ceil(e)} codes proven against the "
                         f"float table + the table's recorded {float(rec):.3g} ({kind})")
        template = "fixed_lut.c.j2"
    else:
        raise CompileError(f"--mode must be exact or lut; got {mode!r}")
    ctx["bound_lines"] = lines
    env = _env()
    result.files = {f"{sys_c}.h": env.get_template("fixed.h.j2").render(**ctx),
                    f"{sys_c}.c": env.get_template(template).render(**ctx)}
    return result
