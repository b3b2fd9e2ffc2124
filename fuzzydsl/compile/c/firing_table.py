"""Firing-table mode (``--mode lut --form firing``): the rules' strengths read from a
``FiringTable`` by simplex interpolation (``fuzzydsl.compile.lut_kuhn``), in the order of the
numpy evaluator (the same sums, so the same roundings but for the compiler's contractions),
then the exact mode's output blocks on them."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import CompileError
from ..names import comment_text
from .gen import GenBase


class FiringTableMode(GenBase):
    def firing_table_lines(self, table: Any) -> tuple[list[str], list[tuple[str, list[str]]]]:
        """(the C lines that define w0 … w{R-1} from the table, the static tables they read)."""
        n, R = self.num, self.real
        ir = self.ir
        if tuple(table.input_names) != ir.input_names or \
                tuple(table.output_names) != ir.output_names or table.n_rules != ir.n_rules:
            raise CompileError("the firing table does not belong to this system",
                               path=self.system.path)
        size = table.size
        d, K = len(size), table.n_rules
        strides = [int(np.prod(size[i + 1:], dtype=np.int64)) for i in range(d)]
        tables: list[tuple[str, list[str]]] = []
        values = table.values.reshape(-1)
        tables.append((f"static const {R} fz_fire[{values.size}]", [n(v) for v in values]))
        lines = [f"/* rule strengths: simplex interpolation in the firing table, grid "
                 f"{' x '.join(f'{comment_text(a)}={k}' for a, k in zip(ir.input_names, size))}"
                 f" */",
                 f"{R} fz_u[{d}], fz_w[{K}], fz_v[{K}];",
                 f"long fz_step[{d}], fz_base = 0;",
                 f"int fz_ord[{d}], fz_k, fz_j, fz_r;",
                 "const " + R + " *fz_q;"]
        for i in range(d):
            nodes = table.axes[i]
            flip = table.flip[i]
            tables.append((f"static const {R} fz_fnode{i}[{len(nodes)}]", [n(v) for v in nodes]))
            tables.append((f"static const {R} fz_fwinv{i}[{len(nodes) - 1}]",
                           [n(v) for v in 1.0 / np.diff(nodes)]))
            tables.append((f"static const unsigned char fz_fflip{i}[{len(flip)}]",
                           ["1" if f else "0" for f in flip]))
            lines += [
                "{",
                f"    const {R} *b = fz_fnode{i};",
                f"    long len = {len(nodes) - 1}, c;",
                f"    {R} t;",
                "    while (len > 1) {",
                "        const long half = len / 2;",
                f"        b = (b[half] <= x{i}) ? b + half : b;",
                "        len -= half;",
                "    }",
                f"    c = (long)(b - fz_fnode{i});",
                f"    t = (x{i} - *b) * fz_fwinv{i}[c];",
                f"    if (t < {n(0)}) t = {n(0)};",
                f"    if (t > {n(1)}) t = {n(1)};",
                f"    if (fz_fflip{i}[c]) {{",
                f"        fz_u[{i}] = {n(1)} - t; fz_base += (c + 1) * {strides[i]}L; "
                f"fz_step[{i}] = -{strides[i]}L;",
                "    } else {",
                f"        fz_u[{i}] = t; fz_base += c * {strides[i]}L; fz_step[{i}] = "
                f"{strides[i]}L;",
                "    }",
                "}"]
        lines += [
            "/* the simplex: inputs by decreasing u, ties in input order (insertion sort) */",
            f"for (fz_k = 0; fz_k < {d}; fz_k++) {{",
            "    fz_j = fz_k;",
            "    while (fz_j > 0 && fz_u[fz_ord[fz_j - 1]] < fz_u[fz_k]) {",
            "        fz_ord[fz_j] = fz_ord[fz_j - 1];",
            "        fz_j--;",
            "    }",
            "    fz_ord[fz_j] = fz_k;",
            "}",
            f"fz_q = fz_fire + fz_base * {K}L;",
            f"for (fz_r = 0; fz_r < {K}; fz_r++) fz_w[fz_r] = fz_v[fz_r] = fz_q[fz_r];",
            f"for (fz_k = 0; fz_k < {d}; fz_k++) {{",
            "    const int ax = fz_ord[fz_k];",
            f"    fz_base += fz_step[ax];",
            f"    fz_q = fz_fire + fz_base * {K}L;",
            f"    for (fz_r = 0; fz_r < {K}; fz_r++) {{",
            "        fz_w[fz_r] += fz_u[ax] * (fz_q[fz_r] - fz_v[fz_r]);",
            "        fz_v[fz_r] = fz_q[fz_r];",
            "    }",
            "}"]
        lines += [f"const {R} w{r} = fz_w[{r}];" for r in range(K)]
        return lines, tables
