"""Exact mode, inputs and firing: the membership degree of every term the rules read, the
hedges and norms, and the firing strength of every rule, as C statements."""

from __future__ import annotations

import math

import numpy as np

from ... import formula
from ...ir import AND, MODIFIERS, OP_AND, OP_LOAD, OP_NOT, OR, PROGRAM
from ..errors import CompileError
from ..names import comment_text
from .gen import GenBase

# norms whose result is exactly the other operand when one operand is the identity (1 for a
# t-norm, 0 for an s-norm): the engine's and/or groups fold identities in, C may leave them out
EXACT_IDENTITY = {"min", "prod", "drastic_product", "max", "probor", "bounded_sum",
                  "drastic_sum", "einstein_sum", "hamacher_sum", "nilpotent_maximum",
                  "nilpotent_minimum"}


class Firing(GenBase):
    # -- exact mode: inputs and firing ------------------------------------------------------------

    def membership(self, i: int, t: int, x: str) -> str:
        v = self.ir.inputs[i]
        shape, p = v.shape(t), v.term_params(t)
        n = self.num
        term = self.system.inputs[i].terms[t]
        self.where = (f"term '{v.name}'.{term.name}", term.span)
        if shape in ("triangle", "trapezoid"):
            a, b, c, d = (p[0], p[1], p[1], p[2]) if shape == "triangle" else p
            self.needs.add("trap")
            return f"fz_trap({self._side(x, a, b, 'rise')}, {self._side(x, c, d, 'fall')})"
        if shape == "points":
            xs, ys = p[0::2], p[1::2]
            self.needs.add("points")
            key = f"fz_pts_{i}_{t}"
            self.tables.append((f"static const {self.real} {key}_x[{len(xs)}]", [n(q) for q in xs]))
            self.tables.append((f"static const {self.real} {key}_y[{len(ys)}]", [n(q) for q in ys]))
            return f"fz_points({x}, {key}_x, {key}_y, {len(xs)})"
        if shape == "singleton":
            return f"({x} == {n(p[0])} ? {n(1)} : {n(0)})"
        if shape == "rectangle":
            return f"(({x} >= {n(p[0])} && {x} <= {n(p[1])}) ? {n(1)} : {n(0)})"
        if shape == "ramp":
            if p[0] == p[1]:
                return n(0)
            self.needs.add("clip01")
            return f"fz_clip01(({x} - {n(p[0])}) / {self._width(p[0], p[1])})"
        if shape == "gaussian":
            self.needs.add("gaussian")
            return f"fz_gaussian({x}, {n(p[0])}, {n(2.0 * p[1] * p[1])})"
        if shape == "gaussian2":
            self.needs.add("gaussian")
            return (f"(({x} < {n(p[0])} ? fz_gaussian({x}, {n(p[0])}, {n(2.0 * p[1] * p[1])}) : "
                    f"{n(1)}) * ({x} > {n(p[2])} ? fz_gaussian({x}, {n(p[2])}, "
                    f"{n(2.0 * p[3] * p[3])}) : {n(1)}))")
        if shape == "bell":
            return (f"({n(1)} / ({n(1)} + {n.fn('pow')}({n.fn('fabs')}(({x} - {n(p[0])}) / "
                    f"{n(p[1])}), {n(2.0 * p[2])})))")
        if shape == "sigmoid":
            self.needs.add("logistic")
            return f"fz_logistic({n(p[1])} * ({x} - {n(p[0])}))"
        if shape in ("sigmoid_difference", "sigmoid_product"):
            self.needs.add("logistic")
            l1 = f"fz_logistic({n(p[1])} * ({x} - {n(p[0])}))"
            l2 = f"fz_logistic({n(p[2])} * ({x} - {n(p[3])}))"
            if shape == "sigmoid_product":
                return f"({l1} * {l2})"
            return f"{n.fn('fabs')}({l1} - {l2})"
        if shape in ("s_shape", "z_shape", "pi_shape"):
            # membership.s_shape/z_shape: each half computed directly (z keeps its tail)
            self.needs.add("s_shape")
            w01, w23 = self._width(p[0], p[1]), self._width(p[-2], p[-1])
            if shape == "s_shape":
                return f"fz_s_shape({x}, {n(p[0])}, {n(p[1])}, {w01}, 0)"
            if shape == "z_shape":
                return f"fz_s_shape({x}, {n(p[0])}, {n(p[1])}, {w01}, 1)"
            return (f"(fz_s_shape({x}, {n(p[0])}, {n(p[1])}, {w01}, 0) * "
                    f"fz_s_shape({x}, {n(p[2])}, {n(p[3])}, {w23}, 1))")
        if shape == "cosine":
            # membership.cosine: sin²(π·d/width), d the distance to the nearer end of the support
            self.needs.add("cosine")
            return f"fz_cosine({x}, {n(p[0])}, {n(p[1] / 2.0)}, {n(np.pi / p[1])})"
        if shape == "spike":
            return (f"{n.fn('exp')}(-{n.fn('fabs')}({n(10.0)} * ({x} - {n(p[0])}) / "
                    f"{n(p[1])}))")
        if shape == "function":  # membership.function: the formula, clipped to a degree
            self.needs.add("f_degree")
            root = formula.lookup(p[0]).root
            return f"fz_f_degree({formula.to_c(root, {'x': x}, n, n.fn, self.needs)})"
        if shape == "binary":  # membership.binary: closed at start, towards the direction
            op = ">=" if p[1] > p[0] else "<="
            return f"({x} {op} {n(p[0])} ? {n(1)} : {n(0)})"
        if shape == "arc":  # membership.arc: sqrt(u(2 - u)), u = clip((x - start)/(end - start))
            self.needs.add("arc")
            return f"fz_arc({x}, {n(p[0])}, {self._signed_width(p[0], p[1])})"
        if shape == "semi_ellipse":  # membership.semi_ellipse: 2 sqrt(t u) on [start, end]
            self.needs.add("semi_ellipse")
            return f"fz_semi_ellipse({x}, {n(p[0])}, {n(p[1])}, {self._width(p[0], p[1])})"
        if shape == "concave":  # membership.concave: w/(w + (end - x)) on the approach side
            self.needs.add("concave")
            return f"fz_concave({x}, {n(p[1])}, {self._signed_width(p[0], p[1])})"
        var = self.system.inputs[i]
        raise CompileError(f"cannot generate C for the '{shape}' membership function of "
                           f"'{var.name}'.{var.terms[t].name}", path=self.system.path)

    def _side(self, x: str, p: float, q: float, kind: str) -> str:
        """One side of a trapezoid as membership.sides: (x − p)/(q − p) rising, (q − x)/(q − p)
        falling; a vertical side (p = q) as a comparison."""
        n = self.num
        if q > p:
            w = self._width(p, q)
            return f"(({x} - {n(p)}) / {w})" if kind == "rise" else f"(({n(q)} - {x}) / {w})"
        if kind == "rise":
            return f"({x} >= {n(q)} ? {n(1)} : {n(0)})"
        return f"({x} <= {n(p)} ? {n(1)} : {n(0)})"

    def _width(self, p: float, q: float) -> str:
        """q − p as a literal, the difference taken in the target type: x = q then gives
        (x − p)/(q − p) = 1 exactly in float too (the double difference rounded to float need
        not be the float difference)."""
        if self.real == "float":
            with np.errstate(over="ignore"):
                width = float(np.float32(q) - np.float32(p))
            # a float difference that overflows is refused by num() with the true width
            return self.num(width if math.isfinite(width) else q - p)
        return self.num(q - p)

    def _signed_width(self, p: float, q: float) -> str:
        """q − p of either sign, taken in the target type as ``_width``."""
        return self._width(p, q) if q >= p else f"(-{self._width(q, p)})"

    def complement(self, e: str) -> str:
        """``norms.complement``: 1 − e, below 1 wherever e > 0."""
        self.needs.update(("not", "below1"))
        return f"fz_not({e})"

    def hedge(self, name: str, e: str) -> str:
        n = self.num
        if name == "not":
            return self.complement(e)
        if name == "any":
            return n(1)
        self.needs.add(f"h_{name}")
        if name in ("extremely", "seldom"):
            self.needs.add("below1")
        return f"fz_h_{name}({e})"

    def chain(self, e: str, mods: list[str]) -> str:
        """The hedges and ``not`` of a literal on the degree e: ``norms.hedge_chain``'s steps,
        each carrying the value and its complement 1 − value computed without cancellation
        (``not extremely`` near 1 is 2(1 − μ)², not 1 − (1 − 2(1 − μ)²) = 0)."""
        n, sqrt = self.num, self.num.fn("sqrt")
        v, c = e, f"({n(1)} - {e})"
        for mod in mods:
            if mod == "not":
                v, c = c, v
            elif mod == "any":
                v, c = n(1), n(0)
            elif mod == "very":
                v, c = f"({v} * {v})", f"({c} * ({n(1)} + {v}))"
            elif mod == "somewhat":
                r = f"{sqrt}({v})"
                v, c = r, f"({c} / ({n(1)} + {r}))"
            elif mod == "extremely":
                low = f"{v} <= {n(0.5)}"
                vv, cc = f"{n(2)} * {v} * {v}", f"{n(2)} * {c} * {c}"
                v, c = (f"({low} ? {vv} : {n(1)} - {cc})", f"({low} ? {n(1)} - {vv} : {cc})")
            elif mod == "seldom":
                low = f"{v} <= {n(0.5)}"
                lv, hc = f"{sqrt}({n(0.5)} * {v})", f"{sqrt}({n(0.5)} * {c})"
                v, c = (f"({low} ? {lv} : {n(1)} - {hc})", f"({low} ? {n(1)} - {lv} : {hc})")
            else:
                raise CompileError(f"unknown hedge {mod!r}")
        if any(m in ("not", "extremely", "seldom") for m in mods):
            # a 1 − small that rounded up to 1: norms.below_one (the drastic norms test == 1)
            self.needs.add("below1")
            return f"fz_below1({v}, {c})"
        return v

    def norm(self, kind: str, name: str, a: str, b: str) -> str:
        if name == "normalized_sum":  # (a + b) / max(1, a + b) is min(1, a + b), bit for bit
            name = "bounded_sum"
        key = f"{kind}_{name}"
        if key in ("t_prod",):
            return f"({a} * {b})"
        if key == "s_sum":
            return f"({a} + {b})"
        self.needs.add(key)
        return f"fz_{key}({a}, {b})"

    def inputs_code(self) -> tuple[list[str], list[str]]:
        """(declarations/statements computing every membership row the rules read, the name of
        each row by (input, term, chain))."""
        lines: list[str] = []
        self.rows = {}
        for i, plan in enumerate(self.engine.inputs):
            used = set()
            for r in range(self.ir.n_rules):
                for op, a, t, ch in self.ir.rule_program(r):
                    if op == OP_LOAD and a == i:
                        used.add((int(t), int(ch)))
            for t in sorted({t for t, _ in used}):
                name = f"m{i}_{t}"
                term = self.system.inputs[i].terms[t]
                lines.append(f"const {self.real} {name} = {self.membership(i, t, f'x{i}')}; "
                             f"/* {comment_text(self.system.inputs[i].name)} is "
                             f"{comment_text(term.name)} */")
                self.rows[(i, t, 0)] = name
            for t, ch in sorted(used):
                if ch == 0:
                    continue
                e = self.rows[(i, t, 0)]
                mods = [MODIFIERS[k] for k in self.ir.chain_table[ch] if k]
                if "any" in mods:  # 'any' ignores what came before it: μ ↦ 1
                    last = len(mods) - 1 - mods[::-1].index("any")
                    e, mods = self.num(1), mods[last + 1:]
                e = self.chain(e, mods)
                name = f"m{i}_{t}_c{ch}"
                lines.append(f"const {self.real} {name} = {e};")
                self.rows[(i, t, ch)] = name
        return lines, []

    def firing_code(self) -> list[str]:
        ir, n = self.ir, self.num
        exprs: dict[int, str] = {}
        for kind, tnorm in ((AND, True), (OR, False)):
            idx = np.nonzero(ir.kind == kind)[0]
            if len(idx) == 0:
                continue
            name = ir.and_ if tnorm else ir.or_
            knd = "t" if tnorm else "s"
            tested = [i for i in range(ir.n_inputs) if np.any(ir.terms[idx, i] >= 0)]
            exact_id = name in EXACT_IDENTITY
            ident = n(1) if tnorm else n(0)
            for r in (int(v) for v in idx):
                vals = []
                for i in tested:
                    t = int(ir.terms[r, i])
                    if t >= 0:
                        vals.append(self.rows[(i, t, int(ir.chains[r, i]))])
                    elif not exact_id:
                        vals.append(ident)
                if not vals:
                    vals = [ident]
                e = vals[0]
                for v in vals[1:]:
                    e = self.norm(knd, name, e, v)
                exprs[int(r)] = e
        for r in range(int(ir.n_rules)):
            if ir.kind[r] != PROGRAM:
                continue
            stack: list[str] = []
            for op, a, b, c in ir.rule_program(r):
                if op == OP_LOAD:
                    stack.append(self.rows[(int(a), int(b), int(c))])
                elif op == OP_NOT:
                    stack.append(self.complement(stack.pop()))
                else:
                    na = int(a)
                    args = stack[-na:]
                    del stack[-na:]
                    nm, knd = (ir.and_, "t") if op == OP_AND else (ir.or_, "s")
                    e = args[0]
                    for v in args[1:]:
                        e = self.norm(knd, nm, e, v)
                    stack.append(e)
            exprs[r] = stack[0] if stack else n(0)
        lines = []
        weighted = not np.all(ir.weights == 1.0)
        for r in range(ir.n_rules):
            e = exprs[r]
            if weighted and ir.weights[r] != 1.0:
                e = f"{e} * {n(ir.weights[r])}"
            line, col = (int(v) for v in ir.rule_lines[r])
            self.needs.add("flush")
            lines.append(f"const {self.real} w{r} = fz_flush({e}); /* rule {r + 1}, line "
                         f"{line}:{col} */")
        return lines

