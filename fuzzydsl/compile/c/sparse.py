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

Three refinements on top, each giving the dense code's results bit for bit:

* slot degrees: on its segment an active term needs at most one side (the other is provably
  >= 1 there), so a degree is one quotient ``clip01((x - p) / q)`` with p, q per segment from
  a table, straight-line (an input where some term needs both sides keeps the fz_trap_t loop);
* the per-cell closed form: a cell is one combination of the split inputs' segments; an
  abstract evaluation of every rule on it (each literal 0, 1 or unknown) tells which output
  terms can have a level above 0, and the closed form of ``closed.py`` visits only the groups of
  those terms, padded to a fixed count (the cells whose lists are longer take the straight-line
  form after a branch, for at most MAX_BIG of uniform points);
* crisp cells: where every degree on a cell is exactly 0 or 1, the outputs are constants,
  computed at generation time with the C's operations in its order and type, and looked up.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ...ir import AND, MODIFIERS, OP_AND, OP_LOAD, OP_NOT
from .closed import closed_lines, group_list
from .literals import FLT_MAX
from .outputs import Outputs

WORD = 64  # rules per mask word (unsigned long long)
MAX_CELLS = 4096  # segment combinations the per-cell closed form tabulates at most
ZERO, ONE, SOME = 0, 1, 2
COST_ROW, COST_TERM, COST_PAIR, COST_MISS = 13.0, 17.0, 20.0, 60.0
RULE_LIST_SHARE = 0.95  # the share of the points the per-cell rule lists cover
MAX_RULE_LIST = 4  # rules a list may pad to (each costs about as much as a loop turn)
MIN_CRISP = 0.05  # the share of the points in crisp cells below which no lookup is written
# the norms whose result on degrees 0 and 1 is 0 or 1 as for min / max (identities exact)
CRISP_TNORMS = {"min", "prod", "bounded_difference", "drastic_product", "einstein_product",
                "hamacher_product", "nilpotent_minimum"}
CRISP_SNORMS = {"max", "probor", "bounded_sum", "drastic_sum", "einstein_sum", "hamacher_sum",
                "nilpotent_maximum", "normalized_sum"}
MAX_BIG = 0.1  # the share of the points the per-cell closed form may send to the straight line  # what a degree or rule strength is known to be on a cell
SKIP_PER_INPUT = 8  # rules the masks must skip (on average) per input searched, to be worth it
SKIP_PER_INPUT_SLOTS = 2  # the same where the inputs take the slot form (``_slots``)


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
        self.slots = [self._slots(i) for i in range(ir.n_inputs)]
        self.cell_used = False
        self.closed_rows: dict[int, list[tuple[int, int, float, list[float]]]] = {}
        self.crisp_table: tuple[list[int], list[list[float]]] | None = None
        self.rule_lists: tuple[int, list[int], list[bool]] | None = None
        split = [i for i, s in enumerate(self.segments) if s is not None and s[0]]
        if not split:
            return False
        # worth it only where the masks skip many more rules than the segment searches and
        # the loop's control cost: measured (cachegrind), Table 1 (49 rules, 2 inputs, ~4 that
        # can fire) gains ~20 % of its instructions; avoidance (25 rules, 5 inputs, ~1.7 that
        # can fire) lost ~15 % with the fz_trap_t loop per input, and gains ~13 % where every
        # split input takes the slot form (one division per degree) and the per-cell closed form
        skipped = len(self.table_rules) - self.expected_candidates(split)
        per_input = SKIP_PER_INPUT_SLOTS if all(self.slots[i] is not None for i in split) \
            else SKIP_PER_INPUT
        if not force and skipped < per_input * len(split):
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

    def _sides(self, i: int, k: int, t: int) -> tuple[bool, bool] | None:
        """Which sides of term t the degree on segment k of input i needs: (rising, falling),
        a side not needed being provably >= 1 there (then clip(min(up, down)) is the clip of
        the other side, bit for bit: rounding is monotonic, so x >= b gives (x - a)/(b - a) >= 1
        and x <= c gives (d - x)/(d - c) >= 1). None: a side of zero width in the target type
        (0/0 at its foot, kept as the engine's formula computes it)."""
        a, b, c, d = self._trap_params(i, t)  # type: ignore[misc]
        feet, _ = self.segments[i]  # type: ignore[misc]
        v = self.ir.inputs[i]
        edges = [self._round(v.low)] + list(feet) + [self._round(v.high)]
        s_lo, s_hi = edges[k], edges[k + 1]
        for p, q in ((a, b), (c, d)):
            if q > p and self._round(q) - self._round(p) == 0:
                return None
        return not s_lo >= self._round(b), not s_hi <= self._round(c)

    def _slots(self, i: int) -> list[list[tuple[int, str, str]]] | None:
        """Per segment of a split input, per term that can be non-zero there: (term, p, q)
        with degree = clip01((x - p) / q), the one side it needs written as (x - a)/(b - a) or
        (x - d)/(-(d - c)) (= (d - x)/(d - c) bit for bit: the rounding is symmetric), or
        p below the segment, q = 1 where neither side is needed (the degree is 1). None when some term
        needs both sides, or a vertical one, on a segment (the generic fz_trap_t loop)."""
        seg = self.segments[i]
        if seg is None or not seg[0]:
            return None
        n = self.num
        out: list[list[tuple[int, str, str]]] = []
        for k, act in enumerate(seg[1]):
            row = []
            for t in act:
                need = self._sides(i, k, t)
                if need is None or all(need):
                    return None
                a, b, c, d = self._trap_params(i, t)  # type: ignore[misc]
                if need[0]:
                    if not b > a:
                        return None
                    row.append((t, n(a), self._width(a, b)))
                elif need[1]:
                    if not d > c:
                        return None
                    row.append((t, n(d), n(-float(self._width(c, d).rstrip("f")))))
                else:
                    one = self._one_below(i, k)
                    if one is None:
                        return None
                    row.append((t, one, n(1)))
            out.append(row)
        return out

    def _one_below(self, i: int, k: int) -> str | None:
        """A literal p with x - p >= 1 in the target type for every x of segment k (from its
        lower edge s: x - p >= s - p by the monotonic rounding, checked in that type), so that
        clip01((x - p) / 1) is the degree 1 of a term neither of whose sides is needed there;
        None where no such finite p is found."""
        feet, _ = self.segments[i]  # type: ignore[misc]
        s_lo = ([self._round(self.ir.inputs[i].low)] + list(feet))[k]
        p = s_lo - max(1.0, abs(s_lo))
        real = np.float32 if self.real == "float" else np.float64
        if not math.isfinite(p) or (self.real == "float" and abs(p) > FLT_MAX):
            return None
        lit = self.num(p)
        with np.errstate(over="ignore"):
            if not real(s_lo) - real(float(lit.rstrip("f"))) >= 1:
                return None
        return lit

    def literal_class(self, i: int, k: int, t: int) -> int:
        """What the degree of term t is on segment k of split input i: ZERO (not active), ONE
        (active, neither side needed) or SOME."""
        feet, active = self.segments[i]  # type: ignore[misc]
        if t not in active[k]:
            return ZERO
        need = self._sides(i, k, t)
        return ONE if need is not None and not any(need) else SOME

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
        """Per input: its degree array m<i>[T + 2] (slot T: the identity 1, T + 1: scratch),
        filled for the terms of the point's segment (or for every read term of a dense input)."""
        ir, n, R = self.ir, self.num, self.real
        lines: list[str] = []
        # the segments first: a crisp cell needs nothing else
        seg_lines = [f"k{i} = {' + '.join(f'(x{i} >= {n(b)})' for b in self.segments[i][0])};"  # type: ignore[index]
                     for i in self._split()]
        self.needs.add("trap")
        for i in range(ir.n_inputs):
            T = ir.inputs[i].n_terms
            terms = self._read_terms(i)
            name = self.system.inputs[i].name
            lines.append(f"{R} m{i}[{T + 2}] = {{ {n(0)} }}; /* degrees of '{self._c(name)}' */")
            # (void): the rules that read this input may all be written out and then pruned
            lines.append(f"m{i}[{T}] = {n(1)};")
            lines.append(f"(void)m{i};")
            seg = self.segments[i]
            if seg is None or not seg[0]:  # no split: every read term, written out
                for t in terms:
                    lines.append(f"m{i}[{t}] = {self.membership(i, t, f'x{i}')};")
                continue
            feet, active = seg
            slots = self.slots[i]
            if slots is not None:
                # a fixed number of slots per segment, the ones a segment lacks writing the
                # scratch slot: straight-line code, one division per degree
                width = max(len(row) for row in slots)
                terms_, ps, qs = [], [], []
                for row in slots:
                    row = row + [(T + 1, n(0), n(1))] * (width - len(row))
                    terms_ += [str(t) for t, _, _ in row]
                    ps += [p for _, p, _ in row]
                    qs += [q for _, _, q in row]
                self.tables.append((f"static const int fz_st{i}[{len(terms_)}]", terms_))
                self.tables.append((f"static const {R} fz_sp{i}[{len(ps)}]", ps))
                self.tables.append((f"static const {R} fz_sq{i}[{len(qs)}]", qs))
                self.needs.add("deg")
                for j in range(width):
                    at = f"{width} * k{i} + {j}" if j else f"{width} * k{i}"
                    lines.append(f"m{i}[fz_st{i}[{at}]] = fz_deg((x{i} - fz_sp{i}[{at}]) / "
                                 f"fz_sq{i}[{at}]);")
                continue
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
        crisp = self.crisp_table
        if self.cell_used or crisp is not None:
            self.cell_used = True
            seg_lines.append(f"cell = {self._cell_expr()};")
        if crisp is not None:
            index, values = crisp
            idx = "unsigned char" if len(values) < 256 else "unsigned short"
            self.tables.append((f"static const {idx} fz_crisp[{len(index)}]",
                                [str(ix) for ix in index]))
            consts = [n(val) for row in values for val in row]
            self.tables.append((f"static const {R} fz_crisp_out[{len(consts)}]", consts))
            n_out = self.ir.n_outputs
            seg_lines.append("if (fz_crisp[cell]) {")
            seg_lines.append("    /* every degree 0 or 1 here: the outputs of the cell, computed "
                             "as below */")
            seg_lines.append(f"    const {R} *o = fz_crisp_out + {n_out} * (fz_crisp[cell] - 1);")
            seg_lines += [f"    out->{c} = o[{k}];" for k, c in enumerate(self.out_cnames)]
            seg_lines.append("    return;")
            seg_lines.append("}")
        return seg_lines + lines

    # -- crisp cells ------------------------------------------------------------------------------

    def _crisp(self) -> tuple[list[int], list[list[float]]] | None:
        """Where every input is split and every output a closed-form max-min centroid: the cells
        on which every degree is 0 or 1 (each active term's sides both >= 1), and there the
        outputs, computed with the operations of the C in its order and type (the rule
        strengths are then 0, 1 or a weight; the closed form's rows as the per-cell and
        straight-line forms write them), so that the lookup returns the C's own result bit
        for bit. None where that does not apply or the crisp cells are rare (MIN_CRISP)."""
        ir = self.ir
        split = self._split()
        if (len(split) != ir.n_inputs or self.system.stateful
                or set(self.closed_rows) != set(range(ir.n_outputs))
                or ir.and_ not in CRISP_TNORMS or ir.or_ not in CRISP_SNORMS):
            return None
        cells = self._cells()
        if cells is None:
            return None
        weight = self._cell_weights(cells)
        index, values, share = [0] * len(cells), [], 0.0
        for j, combo in enumerate(cells):
            if not all(self.literal_class(i, k, t) == ONE
                       for i, k in zip(split, combo) for t in self.segments[i][1][k]):  # type: ignore[index]
                continue
            outs = self._crisp_outputs(dict(zip(split, combo)))
            if outs is None:
                return None
            values.append(outs)
            index[j] = len(values)
            share += weight[j]
        if share < MIN_CRISP:
            return None
        return index, values

    def _crisp_outputs(self, cell: dict[int, int]) -> list[float] | None:
        ir = self.ir
        real = np.float32 if self.real == "float" else np.float64

        def rd(v: float) -> Any:  # a literal of the C, in its type
            return real(float(self.num(v).rstrip("f")))

        strengths: list[Any] = []
        for r in range(int(ir.n_rules)):
            stack: list[float] = []
            for op, a, t, ch in ir.rule_program(r):
                if op == OP_LOAD:
                    i = int(a)
                    v = 1.0 if int(t) in self.segments[i][1][cell[i]] else 0.0  # type: ignore[index]
                    for mod in (MODIFIERS[k] for k in ir.chain_table[int(ch)] if k):
                        v = 1.0 - v if mod == "not" else 1.0 if mod == "any" else v
                    stack.append(v)
                elif op == OP_NOT:
                    stack.append(1.0 - stack.pop())
                else:
                    na = int(a)
                    args = stack[-na:]
                    del stack[-na:]
                    stack.append(0.0 if 0.0 in args else 1.0) if op == OP_AND else \
                        stack.append(1.0 if 1.0 in args else 0.0)
            v = stack[0] if stack else 0.0
            w = real(v) * rd(float(ir.weights[r])) if ir.weights[r] != 1.0 else real(v)
            strengths.append(w if w >= np.finfo(real).tiny else real(0.0))  # fz_flush
        outs = []
        for o, rows in sorted(self.closed_rows.items()):
            plan = self.engine.outputs[o]
            h: list[Any] = [real(0.0)] * (int(plan.n_terms) + 2)
            for rr, tt in zip(plan.rules, plan.rule_terms):
                w = strengths[int(rr)]
                h[int(tt)] = w if w > h[int(tt)] else h[int(tt)]
            area, mom = real(0.0), real(0.0)
            for t, u, q, c in rows:
                x = h[u] if h[t] > h[u] else h[t]
                x = rd(q) if x > rd(q) else x
                a1, a2, m1, m2, m3 = (rd(v) for v in c)
                area = area + x * (a1 + x * a2)
                mom = mom + x * (m1 + x * (m2 + x * m3))
            fallback = rd(float(ir.outputs[o].fallback))
            if not area > 0:
                outs.append(float(fallback))
                continue
            v = rd(float(plan.mid)) + mom / area
            outs.append(float(v) if np.isfinite(v) else float(fallback))
        return outs

    # -- the per-cell closed form -------------------------------------------------------------------

    def _split(self) -> list[int]:
        return [i for i in range(self.ir.n_inputs)
                if self.segments[i] is not None and len(self.segments[i][0]) > 0]  # type: ignore[index]

    def _cell_expr(self) -> str:
        e = ""
        for i in self._split():
            K = len(self.segments[i][1])  # type: ignore[index]
            e = f"k{i}" if not e else f"({e}) * {K} + k{i}"
        return e

    def _cells(self) -> list[tuple[int, ...]] | None:
        """Every combination of the split inputs' segments, in the order of ``_cell_expr``."""
        import itertools

        sizes = [len(self.segments[i][1]) for i in self._split()]  # type: ignore[index]
        if int(np.prod(sizes)) > MAX_CELLS:
            return None
        return list(itertools.product(*[range(k) for k in sizes]))

    def rule_class(self, r: int, cell: dict[int, int]) -> int:
        """ZERO when rule r's strength is exactly 0 on the cell (a t-norm with an operand 0,
        an s-norm of zeros, not of 1), else ONE or SOME: the rule's program on the classes of
        its literals (a weight keeps 0)."""
        ir = self.ir
        flip = {ZERO: ONE, ONE: ZERO, SOME: SOME}
        stack: list[int] = []
        for op, a, t, ch in ir.rule_program(r):
            if op == OP_LOAD:
                i = int(a)
                v = self.literal_class(i, cell[i], int(t)) if i in cell else SOME
                for mod in (MODIFIERS[k] for k in ir.chain_table[int(ch)] if k):
                    if mod == "not":
                        v = flip[v]
                    elif mod == "any":
                        v = ONE
                    elif v == ONE:  # a hedge of 1: left unknown (0 stays 0)
                        v = SOME
                stack.append(v)
            elif op == OP_NOT:
                stack.append(flip[stack.pop()])
            else:
                na = int(a)
                args = stack[-na:]
                del stack[-na:]
                if op == OP_AND:  # 0 absorbs
                    stack.append(ZERO if ZERO in args else
                                 ONE if ir.and_ == "min" and all(x == ONE for x in args) else SOME)
                else:
                    stack.append(ZERO if all(x == ZERO for x in args) else
                                 ONE if ir.or_ == "max" and ONE in args else SOME)
        v = stack[0] if stack else ZERO
        return SOME if v == ONE and ir.weights[r] != 1.0 else v

    def cell_closed(self, o: int, plan: Any, rows: list[tuple[int, int, float, list[float]]],
                    full: list[str]) -> tuple[list[str], list[tuple[str, list[str]]]]:
        """The closed-form lines of output o (``closed.group_list`` rows), visiting only the
        groups whose terms can have a level above 0 on the point's cell (a group left out adds
        c = 0, exactly nothing), in their order, padded to the most any cell needs with a row of
        zeros on the sentinel level. ``full``: the straight-line form, kept where the cells are
        too many or the lists save too little."""
        cells = self._cells() if self.sparse else None
        if cells is None or not rows:
            return full, []
        split = self._split()
        T = int(plan.n_terms)
        lists: list[list[int]] = []
        for combo in cells:
            cell = dict(zip(split, combo))
            live = {int(t) for r, t in zip(plan.rules, plan.rule_terms)
                    if self.rule_class(int(r), cell) != ZERO}
            lists.append([g for g, (t, u, _, _) in enumerate(rows) if t in live and u in live])
        # terms (t = u) and pairs padded apart: a term needs no second level
        n_terms = sum(1 for t, u, _, _ in rows if t == u)
        counts = [(sum(1 for g in gl if g < n_terms), sum(1 for g in gl if g >= n_terms))
                  for gl in lists]
        weight = self._cell_weights(cells)
        n_full = len(rows)
        # (expected cost, terms slots, pairs slots) in instructions, as measured on x86-64
        # (cachegrind): a row written out ~13, a row through the cell's list ~17 (term) or
        # ~20 (pair); cells whose lists are longer than the slots take the straight-line form
        # after a branch that mispredicts (~60) about as often as the rarer side comes (at
        # most MAX_BIG of the points: a branch taken more often than that measured slower)
        best = (float(COST_ROW * n_full), -1, -1)
        for wt in sorted({c[0] for c in counts}):
            for wp in sorted({c[1] for c in counts}):
                big = sum(w for w, (ct, cp) in zip(weight, counts) if ct > wt or cp > wp)
                if big > MAX_BIG:
                    continue
                cost = COST_TERM * wt + COST_PAIR * wp + big * COST_ROW * n_full + \
                    (min(big, 1.0 - big) * COST_MISS + 2.0 if big > 0 else 0.0)
                if cost < best[0]:
                    best = (cost, wt, wp)
        _, wt, wp = best
        if wt < 0:
            return full, []
        n, R = self.num, self.real
        pad = len(rows)
        idx = "unsigned char" if 6 * pad < 256 and T < 256 else "unsigned short"
        flat: list[str] = []
        bigs: list[str] = []
        for gl, (ct, cp) in zip(lists, counts):
            ts = [g for g in gl if g < n_terms]
            ps = [g for g in gl if g >= n_terms]
            bigs.append("1" if ct > wt or cp > wp else "0")
            if ct > wt or cp > wp:
                ts, ps = [], []  # the straight-line form
            for g in ts + [pad] * (wt - len(ts)):
                flat += [str(rows[g][0] if g < pad else T), str(6 * g)]
            for g in ps + [pad] * (wp - len(ps)):
                flat += [str(rows[g][0] if g < pad else T), str(rows[g][1] if g < pad else T),
                         str(6 * g)]
        ks = [n(v) for _, _, q, c in rows for v in [q] + c] + [n(0)] * 6
        pre = f"fz_o{o}"
        stride = 2 * wt + 3 * wp
        tables = [(f"static const {idx} {pre}_cell[{max(1, len(flat))}]", flat or ["0"]),
                  (f"static const {R} {pre}_k[{len(ks)}]", ks)]
        self.cell_used = True
        lines = [f"const {idx} *g = {pre}_cell + {stride} * cell;",
                 f"const {R} *k;",
                 "/* the groups (level, row of top and coefficients) that can be above 0 here */"]
        for j in range(wt):
            lines += [f"k = {pre}_k + g[{2 * j + 1}];",
                      f"c = h[g[{2 * j}]] > k[0] ? k[0] : h[g[{2 * j}]];",
                      "area += c * (k[1] + c * k[2]);",
                      "mom += c * (k[3] + c * (k[4] + c * k[5]));"]
        for j in range(wp):
            o3 = 2 * wt + 3 * j
            lines += [f"k = {pre}_k + g[{o3 + 2}];",
                      f"c = h[g[{o3}]] > h[g[{o3 + 1}]] ? h[g[{o3 + 1}]] : h[g[{o3}]];",
                      "c = c > k[0] ? k[0] : c;",
                      "area += c * (k[1] + c * k[2]);",
                      "mom += c * (k[3] + c * (k[4] + c * k[5]));"]
        if "1" in bigs:
            tables.append((f"static const unsigned char {pre}_big[{len(bigs)}]", bigs))
            lines = ([full[0], f"if ({pre}_big[cell]) {{"] + [f"    {ln}" for ln in full[1:]] +
                     ["} else {"] + [f"    {ln}" for ln in lines] + ["}"])
        else:
            lines = [full[0]] + lines
        return lines, tables

    def _cell_weights(self, cells: list[tuple[int, ...]]) -> list[float]:
        """The probability of each cell for inputs uniform over their ranges, independent."""
        probs = []
        for i in self._split():
            feet, act = self.segments[i]  # type: ignore[misc]
            v = self.ir.inputs[i]
            e = [v.low] + list(feet) + [v.high]
            span = v.high - v.low
            probs.append([(e[k + 1] - e[k]) / span if span > 0 else 1.0 / len(act)
                          for k in range(len(act))])
        return [float(np.prod([probs[j][c] for j, c in enumerate(combo)])) for combo in cells]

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
        mask_tables: list[tuple[str, list[str]]] = []  # only where the mask loop is written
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
            mask_tables.append((f"static const unsigned long long fz_mask{i}[{len(vals)}]", vals))
        # the inputs the dense code folds over: those some 'and' rule tests (firing.py)
        ands = ir.kind == AND
        tested = [i for i in range(ir.n_inputs) if np.any(ir.terms[ands, i] >= 0)]
        lists = self.rule_lists
        # with the per-cell rule lists, rule n_r pads them: the identity on every input, weight
        # 1, concluding the sinks
        n_t = n_r + (lists is not None)
        for i in tested:
            T = ir.inputs[i].n_terms
            self.tables.append((f"static const int fz_rt{i}[{n_t}]",
                                [str(int(t)) if t >= 0 else str(T) for t in ir.terms[:, i]] +
                                [str(T)] * (n_t - n_r)))
        weighted = not np.all(ir.weights == 1.0)
        if weighted:
            self.tables.append((f"static const {R} fz_wt[{n_t}]",
                                [n(w) for w in ir.weights] + [n(1)] * (n_t - n_r)))
        for o, (how, T) in sorted(self.sparse_levels.items()):
            plan = self.engine.outputs[o]
            concl = [T + 1] * n_t  # T + 1: a sink for the rules that do not conclude o
            for rr, tt in zip(plan.rules, plan.rule_terms):
                concl[int(rr)] = int(tt)
            self.tables.append((f"static const int fz_c{o}[{n_t}]", [str(c) for c in concl]))
            lines.append(f"{R} lv{o}[{T + 2}] = {{ {n(0)} }};")
        if self.sparse_need_w:
            lines.append(f"{R} wr[{n_t}] = {{ {n(0)} }};")
        # the fold of the dense code: input by input, the identity slot where a rule does not test
        if tested:
            e = f"m{tested[0]}[fz_rt{tested[0]}[r]]"
            for i in tested[1:]:
                e = self.norm("t", ir.and_, e, f"m{i}[fz_rt{i}[r]]")
        else:
            e = n(1)
        if weighted:
            e = f"{e} * fz_wt[r]"
        self.needs.add("flush")
        body = [f"v = fz_flush({e});"]
        for o, (how, _) in sorted(self.sparse_levels.items()):
            if how == "sum":
                body.append(f"lv{o}[fz_c{o}[r]] += v;")
            else:
                body.append(f"lv{o}[fz_c{o}[r]] = v > lv{o}[fz_c{o}[r]] ? v : lv{o}[fz_c{o}[r]];")
        if self.sparse_need_w:
            body.append("wr[r] = v;")
        loop: list[str] = []
        for wd in range(words):
            mask = " & ".join(f"fz_mask{i}[k{i} * {words} + {wd}]" if words > 1 else f"fz_mask{i}[k{i}]"
                              for i in split)
            loop.append(f"cand = {mask};")
            loop.append("while (cand) {")
            loop.append(f"    r = {wd * WORD} + fz_ctz(cand);" if wd else "    r = fz_ctz(cand);")
            loop.append("    cand &= cand - 1u;")
            loop += [f"    {b}" for b in body]
            loop.append("}")
        if lists is None:
            self.needs.add("ctz")
            self.tables += mask_tables
            lines += loop
        else:
            width, flat, long = lists
            idx = "unsigned char" if n_r < 256 else "unsigned short"
            self.tables.append((f"static const {idx} fz_rl[{max(1, len(flat))}]",
                                [str(r) for r in flat] or ["0"]))
            listed = ["/* the rules that can fire on the cell, padded with rule "
                      f"{n_r} (whose strength goes to the sinks) */"]
            if width:
                listed.append(f"const {idx} *rl = fz_rl + {width} * cell;")
            for j in range(width):
                listed.append(f"r = rl[{j}];")
                listed += body
            if any(long):
                self.needs.add("ctz")
                self.tables += mask_tables
                self.tables.append((f"static const unsigned char fz_rlong[{len(long)}]",
                                    ["1" if b else "0" for b in long]))
                lines.append("if (fz_rlong[cell]) {")
                lines += [f"    {ln}" for ln in loop]
                lines.append("} else {")
                lines += [f"    {ln}" for ln in listed]
                lines.append("}")
            else:
                lines += listed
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
        split = self._split()
        self.crisp_table = self._crisp()  # the output blocks are written: their rows are known
        self.rule_lists = self._rule_lists()
        self.cell_used |= self.crisp_table is not None or self.rule_lists is not None
        ks = [f"k{i} = 0" for i in split]
        loop = any(self.slots[i] is None for i in split)
        decl = f"int {'j, ' if loop else ''}r, {', '.join(ks)}{', cell' if self.cell_used else ''};"
        cand = self.rule_lists is None or any(self.rule_lists[2])
        return [decl] + (["unsigned long long cand;"] if cand else []) + [f"{self.real} v;"]

    def _rule_lists(self) -> tuple[int, list[int], list[bool]] | None:
        """Per cell the table rules the masks would let through, in rule order, padded to the
        count that covers RULE_LIST_SHARE of the points that get that far (uniform inputs; a
        crisp cell returns before): (count, the flat lists, which cells are longer and keep
        the mask loop). A loop whose trip count changes from point to point mispredicts its
        exit about once a point; None where the lists would be long, or the masks have more
        than one word."""
        ir = self.ir
        n_r = int(ir.n_rules)
        cells = self._cells()
        if cells is None or n_r + 1 > WORD:
            return None
        split = self._split()
        weight = self._cell_weights(cells)
        crisp = self.crisp_table[0] if self.crisp_table is not None else [0] * len(cells)
        lists = []
        for combo in cells:
            cell = dict(zip(split, combo))
            lists.append([r for r in sorted(self.table_rules)
                          if all(int(ir.terms[r, i]) < 0 or
                                 int(ir.terms[r, i]) in self.segments[i][1][cell[i]]  # type: ignore[index]
                                 for i in split)])
        live = [w if not c else 0.0 for w, c in zip(weight, crisp)]
        total = sum(live)
        width = 0
        while sum(w for w, gl in zip(live, lists) if len(gl) <= width) < RULE_LIST_SHARE * total:
            width += 1
        if width > MAX_RULE_LIST:
            return None
        flat: list[int] = []
        long = []
        for gl in lists:
            long.append(len(gl) > width)
            gl = [] if len(gl) > width else gl
            flat += gl + [n_r] * (width - len(gl))
        return width, flat, long

    # -- hooks the output blocks call ---------------------------------------------------------------

    def closed_code(self, o: int, plan: Any, terms: Any, pairs: Any, present: set[int]
                    ) -> tuple[list[str], list[tuple[str, list[str]]]]:
        full = closed_lines(self.num, self.real, terms, pairs, present)
        if not self.sparse:
            return full, []
        rows = group_list(terms, pairs, present)
        self.closed_rows[o] = rows
        return self.cell_closed(o, plan, rows, full)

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
