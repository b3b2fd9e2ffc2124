"""Exact mode, outputs: the aggregation levels and, per output, the block that defuzzifies
(closed-form bands and envelopes, sampled tables, Takagi-Sugeno averages)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ... import defuzz, formula
from ..names import comment_text
from .closed import closed_groups, closed_lines, usable
from .firing import Firing

# one line of a piece for fz_band: (term, top, bottom, 1/(top - bottom) or None, w·xh, w·sw, w)
Line = tuple[int, float, float, float | None, float, float, float]

MAX_SAMPLES = 1 << 16  # a sampled output keeps its samples in a local array of this many reals


class Outputs(Firing):
    # -- exact mode: outputs ----------------------------------------------------------------------

    def wref(self, r: int) -> str:
        """The C expression for rule r's strength (``sparse.py`` keeps them in an array)."""
        return f"w{r}"

    def levels(self, plan: Any, how: str, var: str, sentinel: bool = False) -> list[str]:
        """Statements setting var[t] to the max (or sum, in rule order) of the firing of the rules
        concluding each term t; 0 for terms no rule concludes (and for var[T] with sentinel)."""
        n = self.num
        lines = [f"{self.real} {var}[{plan.n_terms + int(sentinel)}];"]
        if sentinel:
            lines.append(f"{var}[{plan.n_terms}] = {n(0)};")
        by_term: dict[int, list[int]] = {}
        for r, t in zip(plan.rules, plan.rule_terms):
            by_term.setdefault(int(t), []).append(int(r))
        for t in range(plan.n_terms):
            rs = by_term.get(t)
            if not rs:
                lines.append(f"{var}[{t}] = {n(0)};")
                continue
            if how == "sum":
                lines.append(f"{var}[{t}] = {' + '.join(f'w{r}' for r in rs)};")
            else:
                e = f"w{rs[0]}"
                lines.append(f"{var}[{t}] = {e};")
                for r in rs[1:]:
                    lines.append(f"if (w{r} > {var}[{t}]) {var}[{t}] = w{r};")
        return lines

    def closed_code(self, o: int, plan: Any, terms: Any, pairs: Any, present: set[int]
                    ) -> tuple[list[str], list[tuple[str, list[str]]]]:
        """(the closed-form lines of output o, the const tables they read): straight-line
        here, per cell in the sparse firing (``sparse.py``)."""
        return closed_lines(self.num, self.real, terms, pairs, present), []

    def formula_names(self, o: int) -> dict[str, str]:
        """The C expression of every name a formula of output ``o`` may read: the inputs."""
        return {name: f"x{i}" for i, name in enumerate(self.ir.input_names)}

    def output_block(self, o: int) -> dict[str, Any]:
        plan = self.out_plan(o)
        assert plan is not None  # a Tsukamoto output has its own block (sequential.py)
        out = self.ir.outputs[o]
        n = self.num
        var = self.system.outputs[o]
        self.where = (f"output '{var.name}'", var.name_span)
        prefix = f"fz_o{o}"
        blk: dict[str, Any] = {"o": o, "cname": self.out_cnames[o], "fallback": n(out.fallback),
                               "mid": n(plan.mid), "prefix": prefix, "tables": [],
                               "name_comment": comment_text(out.name)}
        tables = blk["tables"]
        if len(plan.rules) == 0:  # no rule concludes this output: always its no-rule value
            blk["kind"] = "none"
            blk["levels"] = []
            return blk
        if plan.sugeno:
            blk["kind"] = "sugeno"
            blk["levels"] = self.levels(plan, "sum", "W")
            zs = []
            zf = dict(plan.z_formulas)
            for t in plan.present:
                if int(t) in zf:  # a function term: its formula of the inputs, math.h
                    self.where = (f"term '{out.name}'.{out.term_names[int(t)]}",
                                  self.system.outputs[o].terms[int(t)].span)
                    names = self.formula_names(o)
                    zs.append((int(t), formula.to_c(zf[int(t)], names, n, n.fn, self.needs)))
                    continue
                c = out.coefficients[t]
                terms = [f"{n(c[i])} * x{i}" for i in range(self.ir.n_inputs) if c[i] != 0.0]
                e = " + ".join(terms) if terms else None
                e = f"({e}) + {n(c[-1])}" if e else n(c[-1])
                zs.append((int(t), e))
            blk["z"] = zs
            blk["weighted_sum"] = out.defuzzifier == "weighted_sum"
            return blk
        if plan.exact:
            shapes = [(out.shape(t), out.term_params(t)) for t in range(out.n_terms)]
            verts = [out.polyline(t)[0] for t in range(out.n_terms)]
            if plan.agg == "max" and plan.impl == "min":
                groups = closed_groups(shapes, verts, out.low, out.high, plan.mid, out.n_terms)
                if groups is not None and usable(groups):
                    blk["kind"] = "closed"
                    blk["levels"] = self.levels(plan, "max", "h")
                    blk["lines"], extra = self.closed_code(o, plan, *groups,
                                                           {int(t) for t in plan.present})
                    tables += extra
                    self.needs.add("finish")
                    return blk
                self._maxmin(blk, shapes, verts, out, plan)
            elif plan.agg == "max":
                self._maxprod(blk, shapes, verts, out, plan)
            elif plan.impl == "prod":
                blk["kind"] = "sumprod"
                blk["levels"] = self.levels(plan, "sum", "W")
                pieces = defuzz.Pieces(shapes, verts, out.low, out.high, split_crossings=False)
                form = defuzz.ExactSum(pieces, plan.mid, "prod")
                blk["terms"] = [(int(t), n(form.area_t[t]), n(form.moment_t[t]))
                                for t in plan.present]
            else:
                self._summin(blk, shapes, verts, out, plan)
            self.needs.add("finish")
            return blk
        # sampled
        R = len(plan.x)
        if R > MAX_SAMPLES:
            from ..errors import located

            span = var.span if var.resolution is not None else \
                self.system.settings.spans.get("resolution", var.name_span)
            raise located(self.system, f"output '{var.name}' is sampled at {R} points; the C "
                          f"backend keeps at most {MAX_SAMPLES} samples on the stack", span,
                          hint=f"use resolution = {MAX_SAMPLES} or fewer for --target c")
        blk["kind"] = "sampled"
        blk["R"] = R
        # the engine's weak-level rescale (engine/outputs.py, WEAK_LEVEL): double only, since a
        # float level below 2^-900 is already 0
        blk["weak"] = ({"before": plan.impl == "prod", "any": plan.agg in ("max", "sum")}
                       if self.real == "double" and plan.impl in ("min", "prod") else None)
        blk["defuzz"] = out.defuzzifier
        tables.append((f"static const {self.real} {prefix}_x[{R}]", [n(v) for v in plan.x]))
        for t in sorted({int(t) for t in plan.rule_terms}):
            tables.append((f"static const {self.real} {prefix}_s{t}[{R}]",
                           [n(v) for v in plan.samples[t]]))
        def imp(a: str, b: str) -> str:
            return self.norm("t", plan.impl, a, b)

        if plan.agg == "max":
            blk["levels"] = self.levels(plan, "max", "h")
            blk["agg_loops"] = [(f"h[{int(t)}]", f"{prefix}_s{int(t)}",
                                 f"mu[k] = {self.norm('s', 'max', 'mu[k]', imp('v', f'{prefix}_s{int(t)}[k]'))};")
                                for t in plan.present]
        else:
            aggname = plan.agg
            blk["levels"] = []
            blk["agg_loops"] = [
                (self.wref(int(r)), f"{prefix}_s{int(t)}",
                 f"mu[k] = {self.norm('s', aggname, 'mu[k]', imp('v', f'{prefix}_s{int(t)}[k]'))};")
                for r, t in zip(plan.rules, plan.rule_terms)]
        return blk

    def _maxmin(self, blk: dict[str, Any], shapes: Any, verts: Any, out: Any, plan: Any) -> None:
        """Line entries grouped by term: for the line of term t on piece j, the terms ranked
        above it there (padded with the sentinel T, whose level is 0), so that its band
        [max h(above), h_t] needs no running state and only the terms that fired are visited."""
        pieces = defuzz.Pieces(shapes, verts, out.low, out.high, split_crossings=True)
        y0, y1, x0, w = pieces.y0, pieces.y1, pieces.x0, pieces.w
        active = np.maximum(y0, y1) > 0
        T = out.n_terms
        entries: list[tuple[Line, list[int]]] = []
        depth = 1
        for j in range(len(w)):
            if not (w[j] > 0 and active[:, j].any()):
                continue
            ts = [t for t in range(T) if active[t, j]]
            ts.sort(key=lambda t: -(0.5 * (y0[t, j] + y1[t, j])))  # top line first (stable)
            depth = max(depth, len(ts))
            for r, t in enumerate(ts):
                entries.append((self._line(t, y0[t, j], y1[t, j], x0[j], w[j], plan.mid), ts[:r]))
        entries.sort(key=lambda e: e[0][0])  # by term, pieces left to right within a term
        rows = [e[0] for e in entries]
        starts = [sum(1 for r in rows if r[0] < t) for t in range(T + 1)]
        width = max(1, depth - 1)
        above: list[str] = []
        for _, ab in entries:
            above.extend(str(a) for a in ab + [T] * (width - len(ab)))
        self._line_tables(blk, rows)
        pre = blk["prefix"]
        blk["tables"].append((f"static const int {pre}_start[{T + 1}]", [str(v) for v in starts]))
        if depth > 1:
            blk["tables"].append((f"static const int {pre}_above[{max(1, len(above))}]",
                                  above or ["0"]))
        blk["kind"] = "maxmin"
        blk["n_terms"] = T
        blk["above_width"] = width if depth > 1 else 0
        blk["levels"] = self.levels(plan, "max", "h", sentinel=True)
        self.needs.add("band")

    def _summin(self, blk: dict[str, Any], shapes: Any, verts: Any, out: Any, plan: Any) -> None:
        pieces = defuzz.Pieces(shapes, verts, out.low, out.high, split_crossings=False)
        y0, y1, x0, w = pieces.y0, pieces.y1, pieces.x0, pieces.w
        starts, rows = [0], []
        for t in range(out.n_terms):
            for j in range(len(w)):
                if w[j] > 0 and max(y0[t, j], y1[t, j]) > 0:
                    rows.append(self._line(t, y0[t, j], y1[t, j], x0[j], w[j], plan.mid))
            starts.append(len(rows))
        self._line_tables(blk, rows)
        blk["tables"].append((f"static const int {blk['prefix']}_start[{len(starts)}]",
                              [str(s) for s in starts]))
        blk["kind"] = "summin"
        blk["levels"] = []
        blk["rules"] = [(self.wref(int(r)), int(t)) for r, t in zip(plan.rules, plan.rule_terms)]
        self.needs.add("band")

    def _line(self, t: int, a: float, b: float, x0: float, w: float, mid: float) -> Line:
        """One line of a piece for ``fz_band``: (term, q = top, p = bottom, 1/(q − p),
        w·(x of the top end − mid), w·(±w towards the bottom end), w)."""
        q, p = max(a, b), min(a, b)
        inv = 1.0 / (q - p) if q > p else None
        up = b > a
        xh = (x0 + w if up else x0) - mid
        sw = -w if up else w
        return (t, q, p, inv, w * xh, w * sw, w)

    def _line_tables(self, blk: dict[str, Any], rows: list[Line]) -> None:
        n, real, pre = self.num, self.real, blk["prefix"]
        m = max(1, len(rows))
        cols = list(zip(*rows)) if rows else [()] * 7
        for k, nm in enumerate(("q", "p", "inv", "wxh", "wsw", "w"), start=1):
            vals = [n.big if v is None else n(v) for v in cols[k]] or [n(0)]
            blk["tables"].append((f"static const {real} {pre}_{nm}[{m}]", vals))

    def _maxprod(self, blk: dict[str, Any], shapes: Any, verts: Any, out: Any, plan: Any) -> None:
        n, real, pre = self.num, self.real, blk["prefix"]
        pieces = defuzz.Pieces(shapes, verts, out.low, out.high, split_crossings=False)
        y0, y1, x0, w = pieces.y0, pieces.y1, pieces.x0, pieces.w
        active = np.maximum(y0, y1) > 0
        starts, rows, px, pw = [0], [], [], []
        depth = 1
        for j in range(len(w)):
            if not (w[j] > 0 and active[:, j].any()):
                continue
            ts = [t for t in range(out.n_terms) if active[t, j]]
            depth = max(depth, len(ts))
            for t in ts:
                a, s = y0[t, j], y1[t, j] - y0[t, j]
                rows.append((t, a, s, (y0[t, j] + y1[t, j]) / 2.0, a / 2.0 + s / 3.0))
            starts.append(len(rows))
            px.append(x0[j] - plan.mid)
            pw.append(w[j])
        m = max(1, len(rows))
        cols = list(zip(*rows)) if rows else [()] * 5
        T = blk["tables"]
        T.append((f"static const int {pre}_term[{m}]", [str(v) for v in cols[0]] or ["0"]))
        for k, nm in enumerate(("a", "s", "A", "U"), start=1):
            T.append((f"static const {real} {pre}_{nm}[{m}]", [n(v) for v in cols[k]] or [n(0)]))
        T.append((f"static const int {pre}_start[{len(starts)}]", [str(s) for s in starts]))
        T.append((f"static const {real} {pre}_x0[{max(1, len(px))}]", [n(v) for v in px] or [n(0)]))
        T.append((f"static const {real} {pre}_pw[{max(1, len(pw))}]", [n(v) for v in pw] or [n(0)]))
        blk["kind"] = "maxprod"
        blk["n_pieces"] = len(starts) - 1
        blk["depth"] = depth
        blk["n_cand"] = 2 + depth * (depth - 1) // 2
        blk["levels"] = self.levels(plan, "max", "h")

