"""Exact mode, sparse firing: only the rules that can fire at the point are evaluated.

Where some input's terms read by the rules are all triangles/trapezoids, most of their
degrees are exactly 0 at any point (the engine's trapezoid formula clips to 0 outside the
support), and so is every "table rule" (an ``and`` of plain terms, no hedges) that reads one of
them: a t-norm with one operand 0 is 0 (T(0, x) ≤ T(0, 1) = 0). So per such input the
generated C

1. finds the segment of the input's range between consecutive feet of its terms
   (``k = (x >= b0) + (x >= b1) + ...``, branch-free),
2. computes the degrees of the terms that can be non-zero on that segment only (a partition:
   two), with the engine's trapezoid formula and the same constants as the dense code,
3. ANDs per-segment bit masks of the rules compatible with it (a rule that does not test the
   input is compatible with every segment),

and then visits only the set bits: the rule strength is the same fold of the same degrees as
the dense code (identity slots for inputs a rule does not test), and each output's levels
(max or sum, in rule order: adding exact zeros changes no sum) are updated from it directly,
instead of 2 x 49 max operations over mostly-zero strengths for Table 1. The other rules (``or``,
hedges, general antecedents) are written out as in the dense code, on the same degrees (the
arrays hold exact zeros for the terms off the segment), and update the max levels after the
loop; with a sum level and such rules the whole system keeps the dense code (a sum in rule
order). Results are identical to the dense code's; a system without a table rule or without an
input that splits keeps the dense code (``firing.py``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ...ir import AND, MODIFIERS, OP_LOAD
from .outputs import Outputs

WORD = 64  # rules per mask word (unsigned long long)
SKIP_PER_INPUT = 8  # rules the masks must skip (on average) per input searched, to be worth it


class Sparse(Outputs):
    """The sparse firing code; ``sparse`` is False until ``plan_sparse`` decides to use it."""

    sparse: bool = False

    def plan_sparse(self, force: bool = False) -> bool:
        """Decide whether the system fits (module docstring) and gains (``force``: fits)."""
        ir = self.ir
        self.sparse = False
        self.sparse_levels: dict[int, tuple[str, int]] = {}
        self.sparse_need_w = False
        tested = ir.terms >= 0
        self.table_rules = {r for r in range(int(ir.n_rules))
                            if ir.kind[r] == AND and not np.any(ir.chains[r][tested[r]] != 0)}
        if not self.table_rules:
            return False
        for plan in self.engine.outputs:  # one conclusion per rule and output (levels update)
            if len(set(int(r) for r in plan.rules)) != len(plan.rules):
                return False
            other = [int(r) for r in plan.rules if int(r) not in self.table_rules]
            if other and (plan.sugeno or plan.agg != "max"):
                return False  # a sum level would add the other rules out of rule order
        self.loads = self._loads()
        self.segments = [self._segments(i) for i in range(ir.n_inputs)]
        split = [i for i, s in enumerate(self.segments) if s is not None and s[0]]
        if not split:
            return False
        # worth it only where the masks skip many more rules than the segment searches and
        # the loop's control cost: measured (cachegrind), Table 1 (49 rules, 2 inputs, ~4 that
        # can fire) gains ~20 % of its instructions, avoidance (25 rules, 5 inputs) loses ~15 %
        skipped = len(self.table_rules) - self.expected_candidates(split)
        if not force and skipped < SKIP_PER_INPUT * len(split):
            return False
        self.sparse = True
        return True

    def expected_candidates(self, split: list[int]) -> float:
        """How many table rules the masks let through on average over the input box (each
        input uniform over its range, independently)."""
        ir = self.ir
        total = 0.0
        for r in self.table_rules:
            p = 1.0
            for i in split:
                t = int(ir.terms[r, i])
                if t < 0:
                    continue
                feet, active = self.segments[i]  # type: ignore[misc]
                v = ir.inputs[i]
                edges = [v.low] + list(feet) + [v.high]
                p *= sum(edges[k + 1] - edges[k] for k, act in enumerate(active) if t in act) \
                    / (v.high - v.low)
            total += p
        return total

    def _loads(self) -> list[set[tuple[int, int]]]:
        """Per input, the (term, chain) rows some rule reads."""
        used: list[set[tuple[int, int]]] = [set() for _ in range(self.ir.n_inputs)]
        for r in range(int(self.ir.n_rules)):
            for op, a, t, ch in self.ir.rule_program(r):
                if op == OP_LOAD:
                    used[int(a)].add((int(t), int(ch)))
        return used

    # -- per input ---------------------------------------------------------------------------------

    def _round(self, v: float) -> float:
        return float(np.float32(v)) if self.real == "float" else float(v)

    def _trap_params(self, i: int, t: int) -> tuple[float, float, float, float] | None:
        v = self.ir.inputs[i]
        shape, p = v.shape(t), v.term_params(t)
        if shape == "triangle":
            return (p[0], p[1], p[1], p[2])
        if shape == "trapezoid":
            return (p[0], p[1], p[2], p[3])
        return None

    def _read_terms(self, i: int) -> list[int]:
        return sorted({t for t, _ in self.loads[i]})

    def _segments(self, i: int) -> tuple[list[float], list[list[int]]] | None:
        """(interior breakpoints, the terms that can be non-zero on each segment), or None when
        some term the rules read is not a triangle/trapezoid (the input stays dense)."""
        terms = self._read_terms(i)
        params = {t: self._trap_params(i, t) for t in terms}
        if not terms or any(p is None for p in params.values()):
            return None
        v = self.ir.inputs[i]
        lo, hi = self._round(v.low), self._round(v.high)
        feet = sorted({self._round(q) for t in terms for q in (params[t][0], params[t][3])  # type: ignore[index]
                       if lo < self._round(q) < hi})
        edges = [lo] + feet + [hi]
        active: list[list[int]] = []
        for k in range(len(edges) - 1):
            s_lo, s_hi, last = edges[k], edges[k + 1], k == len(edges) - 2
            act = []
            for t in terms:
                a, b, c, d = params[t]  # type: ignore[misc]
                ar, dr = self._round(a), self._round(d)
                fall_vertical = not d > c
                fall_zero_width = not fall_vertical and self._round(d) - self._round(c) == 0
                rises = ar < s_hi or (last and ar <= s_hi)
                falls = dr > s_lo or (dr == s_lo and (fall_vertical or fall_zero_width))
                if rises and falls:
                    act.append(t)
            active.append(act)
        return feet, active

    def _side_table(self, i: int, t: int) -> list[str]:
        """a, b, b − a (−1: a vertical side), c, d, d − c (−1: vertical) for ``fz_trap_t``,
        the same literals the dense code writes (``_side``/``_width``)."""
        a, b, c, d = self._trap_params(i, t)  # type: ignore[misc]
        n = self.num
        wab = self._width(a, b) if b > a else n(-1)
        wcd = self._width(c, d) if d > c else n(-1)
        return [n(a), n(b), wab, n(c), n(d), wcd]

    # -- code ---------------------------------------------------------------------------------------

    def sparse_inputs_code(self) -> list[str]:
        """Per input: its degree array m<i>[T + 1] (slot T: the identity 1), filled for the
        terms of the point's segment (or for every read term of a dense input)."""
        ir, n, R = self.ir, self.num, self.real
        lines: list[str] = []
        self.needs.add("trap")
        for i in range(ir.n_inputs):
            T = ir.inputs[i].n_terms
            terms = self._read_terms(i)
            name = self.system.inputs[i].name
            lines.append(f"{R} m{i}[{T + 1}] = {{ {n(0)} }}; /* degrees of '{self._c(name)}' */")
            # (void): the rules that read this input may all be written out and then pruned
            lines.append(f"m{i}[{T}] = {n(1)};")
            lines.append(f"(void)m{i};")
            seg = self.segments[i]
            if seg is None or not seg[0]:  # no split: every read term, written out
                for t in terms:
                    lines.append(f"m{i}[{t}] = {self.membership(i, t, f'x{i}')};")
                continue
            feet, active = seg
            lines.append(f"k{i} = {' + '.join(f'(x{i} >= {n(b)})' for b in feet)};")
            starts, flat = [0], []
            for act in active:
                flat.extend(act)
                starts.append(len(flat))
            self.tables.append((f"static const int fz_act{i}_start[{len(starts)}]",
                                [str(s) for s in starts]))
            self.tables.append((f"static const int fz_act{i}[{max(1, len(flat))}]",
                                [str(t) for t in flat] or ["0"]))
            rows = []
            for t in range(T):
                rows += self._side_table(i, t) if t in terms else [n(0)] * 6
            self.tables.append((f"static const {R} fz_tr{i}[{6 * T}]", rows))
            self.needs.add("trap_t")
            lines.append(f"for (j = fz_act{i}_start[k{i}]; j < fz_act{i}_start[k{i} + 1]; j++) "
                         f"m{i}[fz_act{i}[j]] = fz_trap_t(x{i}, fz_tr{i} + 6 * fz_act{i}[j]);")
            # the dense code's trapezoid for the terms that stay 0 here is exactly 0 too
        return lines

    def _c(self, text: str) -> str:
        from ..names import comment_text

        return comment_text(text)

    def sparse_firing_code(self) -> list[str]:
        """The masks ANDed per word, the set bits visited: strength, then every level."""
        ir, n, R = self.ir, self.num, self.real
        n_r = int(ir.n_rules)
        words = (n_r + WORD - 1) // WORD
        lines: list[str] = []
        split = [i for i in range(ir.n_inputs)
                 if self.segments[i] is not None and len(self.segments[i][0]) > 0]  # type: ignore[index]
        for i in split:
            feet, active = self.segments[i]  # type: ignore[misc]
            vals = []
            for act in active:
                for wd in range(words):
                    bits = 0
                    for r in range(wd * WORD, min(n_r, (wd + 1) * WORD)):
                        t = int(ir.terms[r, i])
                        if r in self.table_rules and (t < 0 or t in act):
                            bits |= 1 << (r - wd * WORD)
                    vals.append(f"0x{bits:x}ULL")
            self.tables.append((f"static const unsigned long long fz_mask{i}[{len(vals)}]", vals))
        # the inputs the dense code folds over: those some 'and' rule tests (firing.py)
        ands = ir.kind == AND
        tested = [i for i in range(ir.n_inputs) if np.any(ir.terms[ands, i] >= 0)]
        for i in tested:
            T = ir.inputs[i].n_terms
            self.tables.append((f"static const int fz_rt{i}[{n_r}]",
                                [str(int(t)) if t >= 0 else str(T) for t in ir.terms[:, i]]))
        weighted = not np.all(ir.weights == 1.0)
        if weighted:
            self.tables.append((f"static const {R} fz_wt[{n_r}]", [n(w) for w in ir.weights]))
        for o, (how, T) in sorted(self.sparse_levels.items()):
            plan = self.engine.outputs[o]
            concl = [T + 1] * n_r  # T + 1: a sink for the rules that do not conclude o
            for rr, tt in zip(plan.rules, plan.rule_terms):
                concl[int(rr)] = int(tt)
            self.tables.append((f"static const int fz_c{o}[{n_r}]", [str(c) for c in concl]))
            lines.append(f"{R} lv{o}[{T + 2}] = {{ {n(0)} }};")
        if self.sparse_need_w:
            lines.append(f"{R} wr[{n_r}] = {{ {n(0)} }};")
        # the fold of the dense code: input by input, the identity slot where a rule does not test
        if tested:
            e = f"m{tested[0]}[fz_rt{tested[0]}[r]]"
            for i in tested[1:]:
                e = self.norm("t", ir.and_, e, f"m{i}[fz_rt{i}[r]]")
        else:
            e = n(1)
        if weighted:
            e = f"{e} * fz_wt[r]"
        body = [f"v = {e};"]
        for o, (how, _) in sorted(self.sparse_levels.items()):
            if how == "sum":
                body.append(f"lv{o}[fz_c{o}[r]] += v;")
            else:
                body.append(f"lv{o}[fz_c{o}[r]] = v > lv{o}[fz_c{o}[r]] ? v : lv{o}[fz_c{o}[r]];")
        if self.sparse_need_w:
            body.append("wr[r] = v;")
        self.needs.add("ctz")
        for wd in range(words):
            mask = " & ".join(f"fz_mask{i}[k{i} * {words} + {wd}]" if words > 1 else f"fz_mask{i}[k{i}]"
                              for i in split)
            lines.append(f"cand = {mask};")
            lines.append("while (cand) {")
            lines.append(f"    r = {wd * WORD} + fz_ctz(cand);" if wd else "    r = fz_ctz(cand);")
            lines.append("    cand &= cand - 1u;")
            lines += [f"    {b}" for b in body]
            lines.append("}")
        lines += self._other_rules()
        return lines

    def _other_rules(self) -> list[str]:
        """The rules outside the mask loop, as the dense code writes them (on the degree
        arrays), then folded into the max levels."""
        ir, n = self.ir, self.num
        other = [r for r in range(int(ir.n_rules)) if r not in self.table_rules]
        if not other:
            return []
        lines: list[str] = []
        self.rows = {}
        for i, used in enumerate(self.loads):
            for t, ch in sorted(used):
                self.rows[(i, t, 0)] = f"m{i}[{t}]"
            for t, ch in sorted(used):
                if ch == 0:
                    continue
                e = f"m{i}[{t}]"
                mods = [MODIFIERS[k] for k in ir.chain_table[ch] if k]
                if "any" in mods:  # as inputs_code: 'any' ignores what came before it
                    last = len(mods) - 1 - mods[::-1].index("any")
                    e, mods = n(1), mods[last + 1:]
                e = self.chain(e, mods)
                lines.append(f"const {self.real} m{i}_{t}_c{ch} = {e};")
                self.rows[(i, t, ch)] = f"m{i}_{t}_c{ch}"
        keep = {f"w{r}" for r in other}
        lines += [ln for ln in self.firing_code() if ln.split(" = ")[0].split()[-1] in keep]
        for o, (how, _) in sorted(self.sparse_levels.items()):
            plan = self.engine.outputs[o]
            for r, t in zip(plan.rules, plan.rule_terms):
                if int(r) in self.table_rules:
                    continue
                lv = f"lv{o}[{int(t)}]"
                lines.append(f"{lv} = w{int(r)} > {lv} ? w{int(r)} : {lv};")
        return lines

    def sparse_decls(self) -> list[str]:
        """The scalar locals the sparse code uses (C99 allows them here, before any statement
        that reads them)."""
        ks = [f"k{i} = 0" for i in range(self.ir.n_inputs)
              if self.segments[i] is not None and len(self.segments[i][0]) > 0]  # type: ignore[index]
        return [f"int j, r, {', '.join(ks)};", "unsigned long long cand;", f"{self.real} v;"]

    # -- hooks the output blocks call ---------------------------------------------------------------

    def wref(self, r: int) -> str:
        """The C expression for rule r's strength."""
        if self.sparse and r in self.table_rules:
            self.sparse_need_w = True
            return f"wr[{r}]"
        return f"w{r}"

    def levels(self, plan: Any, how: str, var: str, sentinel: bool = False) -> list[str]:
        if not self.sparse:
            return super().levels(plan, how, var, sentinel)
        o = next(k for k, p in enumerate(self.engine.outputs) if p is plan)
        self.sparse_levels[o] = (how, int(plan.n_terms))
        # slot T stays 0 (the maxmin sentinel): rules that do not conclude o write slot T + 1
        return [f"const {self.real} *{var} = lv{o};"]
