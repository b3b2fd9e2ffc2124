"""The state every part of the C generator shares: the system, its engine plans, the literal
formatter of the target type, and the template context common to exact and lut mode."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from ...ir import IR
from ...engine.outputs import OutputPlan
from ...engine.sequential import Sequential
from ...model import System
from ..lut import compiler_version, source_hash
from ..names import c_string, comment_text, unique_idents
from .literals import FLT_MAX, MAX_STRING, Num, Var, describe

class GenBase:
    """The shared state: system, engine plans, literal formatter, names, the common context."""

    def __init__(self, system: System, real: str, mode: str) -> None:
        from ...engine import Engine

        self.system = system
        self.engine = Engine(system)
        self.ir: IR = self.engine.ir
        # fuzzylite's rule-by-rule semantics (engine/sequential.py): its plans, whose "rules" are
        # the (rule, consequent) pseudo-rules; None for a plain one-pass system
        self.seq: Sequential | None = self.engine._seq
        # what is being generated, for the message when a constant does not fit the type
        self.where: tuple[str, Any] = (f"system '{system.name}'", system.name_span)
        self.num = Num(real, self._literal_error)
        self.real = real
        self.mode = mode
        self.needs: set[str] = set()
        self.long_strings: list[tuple[str, list[str]]] = []
        # exact mode: the input-side const tables, and the C name of each membership row
        self.tables: list[tuple[str, list[str]]] = []
        self.rows: dict[tuple[int, int, int], str] = {}
        names = unique_idents([system.name] + [v.name for v in system.inputs + system.outputs])
        self.sys_cname = names[0]
        self.in_cnames = names[1: 1 + len(system.inputs)]
        self.out_cnames = names[1 + len(system.inputs):]

    def out_plan(self, o: int) -> OutputPlan | None:
        """Output o's engine plan (a sequential system's reads pseudo-rule strengths; None for a
        Tsukamoto output, which has no plan)."""
        return self.engine.outputs[o] if self.seq is None else self.seq.plans[o]

    def _literal_error(self, v: float, source: bool = False) -> None:
        from ..errors import located

        what, span = self.where
        if source:
            raise located(self.system, f"{what} does not fit in a float (largest "
                          f"{FLT_MAX:.3g})", span, hint="compile with --float double")
        if self.real == "float" and math.isfinite(v):
            raise located(self.system, f"{what}: the C code needs the constant {v:g}, beyond "
                          f"float's range (±{FLT_MAX:.3g})", span,
                          hint="compile with --float double, or use a smaller range")
        raise located(self.system, f"{what}: the C code needs the constant {v:g}, which is not "
                      f"a finite {self.real}", span, hint="use a smaller range")

    def check_float_range(self) -> None:
        """In float mode every number of the source must be a finite float: refuse, located at
        the number's variable or term, before any derived constant is computed."""
        if self.real != "float":
            return
        for v in self.system.inputs + self.system.outputs:
            for end in (v.low, v.high):
                if abs(end) > FLT_MAX:
                    self.where = (f"'{v.name}': range end {end:g}", v.range_span)
                    self._literal_error(end, source=True)
            if v.default is not None and abs(v.default) > FLT_MAX:
                self.where = (f"'{v.name}': default {v.default:g}", v.default_span)
                self._literal_error(v.default, source=True)
            for t in v.terms:
                for p in t.params:
                    if abs(p) > FLT_MAX:
                        self.where = (f"term '{v.name}'.{t.name}: parameter {p:g}", t.span)
                        self._literal_error(p, source=True)

    # -- shared context ---------------------------------------------------------------------------

    def context(self) -> dict[str, Any]:
        s, ir, n = self.system, self.ir, self.num
        inputs = [Var(v.name, c, describe(v, "input", clamp=ir.inputs[i].clamp), n(v.low), n(v.high),
                       {"clamp": ir.inputs[i].clamp, "unit": v.unit or ""})
                  for i, (v, c) in enumerate(zip(s.inputs, self.in_cnames))]
        outputs = [Var(v.name, c, describe(v, "output", ir.outputs[k].fallback), n(v.low),
                        n(v.high), {"fallback": n(ir.outputs[k].fallback), "unit": v.unit or "",
                         "lock_previous": v.lock_previous,
                         # a held value starts as fuzzylite's: the default, else none (NaN)
                         "reset": n(v.default) if v.default is not None else "NAN"})
                   for k, (v, c) in enumerate(zip(s.outputs, self.out_cnames))]
        sys = {"name": s.name, "cname": self.sys_cname, "upper": self.sys_cname.upper(),
               "name_comment": comment_text(s.name),
               "doc_comment": comment_text(s.doc) if s.doc else ""}
        st = s.settings
        ops = (f"and {st.and_}, or {st.or_}, implication {st.implication}, aggregation "
               f"{st.aggregation}")
        return {
            "sequential": s.sequential is not None,
            # lock_previous: a caller-owned state (exact mode; lut refuses such systems)
            "stateful": s.stateful and self.mode == "exact",
            "sys": sys, "inputs": inputs, "outputs": outputs, "real": self.real,
            "compiler": comment_text(compiler_version()),
            # the file name only: the same source gives the same bytes from any folder
            "source_path": comment_text(Path(s.path).name if s.path else "<string>"),
            "source_sha256": source_hash(s) or "(no file)",
            "guard": f"FZ_{self.sys_cname.upper()}_H",
            "mode_comment": (f"{self.mode}, {self.real}; {ops}" if self.mode == "exact" else
                             f"lut ({self.real}), multilinear interpolation on a rectilinear grid"),
            "c_string": c_string, "n": n, "fn": n.fn, "big": n.big,
            # norms.nilpotent_side's tie band, 4 ulp of 1 in the target type
            "tie": n(2.0 ** (-21 if self.real == "float" else -50)),
            "tie_floor": n(2.0 ** (-17 if self.real == "float" else -46)),
            # norms.BELOW_ONE in the target type: 1 - 2^-24 (float), 1 - 2^-53 (double)
            "below_one": n(1.0 - 2.0 ** (-24 if self.real == "float" else -53)),
            # norms.TINY in the target type: FLT_MIN / DBL_MIN, the smallest normal number
            "tiny": n(2.0 ** (-126 if self.real == "float" else -1022)),
            "input_names": [c_string(v.name) for v in s.inputs],
            "input_units": [c_string(v.unit or "") for v in s.inputs],
            "output_names": [c_string(v.name) for v in s.outputs],
            "output_units": [c_string(v.unit or "") for v in s.outputs],
        }

    def string(self, text: str) -> str:
        """A C expression for the UTF-8 text: a string literal, or (beyond the 4095 characters
        a C99 string literal is guaranteed to hold) a char array of its bytes, by name."""
        data = text.encode("utf-8")
        if len(data) <= MAX_STRING:
            return c_string(text)
        name = f"fz_str{len(self.long_strings)}"
        self.long_strings.append((f"static const char {name}[{len(data) + 1}]",
                                  [f"'\\{b:03o}'" for b in data] + ["0"]))
        return name

