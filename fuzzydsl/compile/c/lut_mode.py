"""Lut mode: a ``LookupTable`` as ``static const`` arrays and the multilinear interpolation
code the lut template renders."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import CompileError
from ..lut import LookupTable
from ..names import comment_text
from .gen import GenBase


class LutMode(GenBase):
    # -- lut mode ---------------------------------------------------------------------------------

    def lut_context(self, table: LookupTable) -> dict[str, Any]:
        n = self.num
        if tuple(table.input_names) != self.ir.input_names or \
                tuple(table.output_names) != self.ir.output_names:
            raise CompileError("the lookup table does not belong to this system",
                               path=self.system.path)
        size = table.size
        d = len(size)
        K = table.n_outputs
        self.where = (f"the lookup table of system '{self.system.name}'", self.system.name_span)
        strides = [int(np.prod(size[i + 1:])) for i in range(d)]
        corners = [[(c >> (d - 1 - i)) & 1 for i in range(d)] for c in range(1 << d)]
        offsets = [sum(b * s for b, s in zip(bits, strides)) for bits in corners]
        axes = []
        for i in range(d):
            a = {"i": i, "n": size[i], "lo": n(table.low[i]), "hi": n(table.high[i]),
                 "inv": n((size[i] - 1) / (table.high[i] - table.low[i])), "stride": strides[i],
                 "uniform": table.uniform[i], "name": comment_text(table.input_names[i])}
            if not table.uniform[i]:
                nodes = table.axes[i]
                a["nodes"] = [n(v) for v in nodes]
                a["winv"] = [n(v) for v in 1.0 / np.diff(nodes)]
            axes.append(a)
        values = table.values.reshape(-1)
        # up to 6 inputs: the 2^d corners and the lerp tree as straight-line code, one block per
        # output (constant offsets, no loop control); more inputs use the loops of the template
        unrolled = []
        if 3 <= d <= 6:
            for m in range(K):
                lines = [f"const {self.real} *q = c + {m};"]
                lines += [f"{self.real} a{k} = q[{off * K}];" for k, off in enumerate(offsets)]
                width = len(offsets)
                for i in range(d):
                    width //= 2
                    lines += [f"a{k} += (a{k + width} - a{k}) * t{i};" for k in range(width)]
                lines.append(f"out->{self.out_cnames[m]} = a0;")
                unrolled.append(lines)
        jumpy = table.unbounded_outputs()
        errors = [f"'{comment_text(o)}' {e:.3g}{' (not a bound: the output can jump)' if o in jumpy else ''}"
                  for o, e in zip(table.output_names, table.max_error)]
        return {"axes": axes, "K": K, "d": d, "offsets": offsets, "unrolled": unrolled,
                "n_values": int(values.size), "values": [n(v) for v in values],
                "grid_comment": " x ".join(f"{comment_text(nm)}={k}" for nm, k in
                                           zip(table.input_names, size)),
                "rectilinear": not all(table.uniform),
                "error_comment": ", ".join(errors)}

