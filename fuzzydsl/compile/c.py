"""C backend: a ``.h``/``.c`` pair from the jinja2 templates in ``templates/``.

``generate_c(system, float_type="double", mode="exact")`` returns ``{"<sys>.h": text,
"<sys>.c": text}``; ``write_c(files, directory)`` writes them atomically.

The C API (``<sys>`` is the mangled system name, see ``fuzzydsl.compile.names``)::

    typedef struct fz_<sys>_in  { double <input>;  ... } fz_<sys>_in;   (float with --float float)
    typedef struct fz_<sys>_out { double <output>; ... } fz_<sys>_out;
    void fz_<sys>_eval(const fz_<sys>_in *in, fz_<sys>_out *out);
    void fz_<sys>_eval_batch(const fz_<sys>_in *in, fz_<sys>_out *out, long n);
    int  fz_<sys>_check(const fz_<sys>_in *in);     0, or 1 + the index of a rejected input
    extern const char *const fz_<sys>_input_names[], fz_<sys>_input_units[], ... (UTF-8)

C99, no allocation, no mutable globals (tables are ``static const``), ``<math.h>`` only in
exact mode and nothing at all in lut mode.

Exact mode reproduces the engine step by step, with the same formulas in the same order so that
double results agree to rounding (tested to 1e-9 of the output range): the engine's trapezoid
formula for triangle/trapezoid inputs, membership.py's for the others, the norms and hedges of
norms.py, the and/or groups folded input by input as the engine folds them (identities kept
where a norm does not return its operand exactly), postfix programs for general antecedents, and
per output one of:

* max aggregation, min implication: the exact centroid of μ(x) = max_t min(h_t, μ_t(x)). The
  output terms are cut into pieces (breakpoints and pairwise crossings, as ``defuzz.Pieces``) on
  which every term is one line and the lines keep one order; on a piece the aggregate is
  Σ_k clamp(l_k − M_k, 0, h_k − M_k) over the lines from the top (M_k: the running max of the
  levels above), and each such band is integrated in closed form (no cancellation, so float
  stays accurate for weak firing);
* max aggregation, prod implication: per piece the upper envelope of the scaled lines h_t·l_t,
  split at their crossings, integrated exactly;
* sum aggregation: Σ_t W_t·∫μ_t (prod) or Σ_r ∫min(w_r, μ_t_r) (min), in closed form;
* sampled defuzzifiers (centroid, bisector, mom, som, lom, and every aggregate that is not
  piecewise linear): the engine's sample points and sampled term memberships as const tables,
  the aggregate on them, then MATLAB's discrete rules (``fuzzydsl.defuzz``);
* Takagi-Sugeno: weighted average / weighted sum of the constant or linear terms.

Lut mode embeds a ``LookupTable`` (``fuzzydsl.compile.lut``) and interpolates multilinearly:
a uniform axis finds its cell arithmetically, a non-uniform one by a branchless binary search in
its ``static const`` node array (with the inverse cell widths beside it, so no division).
"""

from __future__ import annotations

import functools
import math
import re
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from jinja2 import Environment, PackageLoader, StrictUndefined

from .. import defuzz
from ..ir import AND, IR, MODIFIERS, OP_AND, OP_LOAD, OP_NOT, OR, PROGRAM
from ..model import System
from .atomic import write_files
from .errors import CompileError
from .lut import LookupTable, compiler_version, source_hash
from .names import c_string, comment_text, unique_idents

MAX_SAMPLES = 1 << 16  # a sampled output keeps its samples in a local array of this many reals

# norms whose result is exactly the other operand when one operand is the identity (1 for a
# t-norm, 0 for an s-norm): the engine's and/or groups fold identities in, C may leave them out
_EXACT_IDENTITY = {"min", "prod", "drastic_product", "max", "probor", "bounded_sum",
                   "drastic_sum", "einstein_sum", "hamacher_sum", "nilpotent_maximum",
                   "nilpotent_minimum"}


@functools.lru_cache(maxsize=None)
def _env() -> Environment:  # one per process: loading and compiling the templates is the cost
    env = Environment(loader=PackageLoader("fuzzydsl.compile", "templates"),
                      undefined=StrictUndefined, trim_blocks=True, lstrip_blocks=True,
                      keep_trailing_newline=True, autoescape=False)
    return env


FLT_MAX = float(np.finfo(np.float32).max)
MAX_STRING = 4095  # characters in a string literal that C99 guarantees (5.2.4.1)


class _Num:
    """Literal formatting for one floating-point type. ``fail(v)`` raises the (located) error
    for a value the type cannot hold: non-finite, or beyond ±FLT_MAX in float."""

    def __init__(self, real: str, fail: Any = None) -> None:
        self.real = real
        self.f = "f" if real == "float" else ""
        self.big = "1e30f" if real == "float" else "1e300"
        self.fail = fail

    def __call__(self, v: float) -> str:
        v = float(v)
        if not math.isfinite(v) or (self.real == "float" and abs(v) > FLT_MAX):
            if self.fail is not None:
                self.fail(v)
            raise CompileError(f"cannot write the number {v:g} as a C {self.real} literal")
        if self.real == "float":
            s = "%.9g" % float(np.float32(v))
        else:
            s = repr(v)
        if not any(c in s for c in ".en"):
            s += ".0"
        return s + self.f

    def fn(self, name: str) -> str:
        return name + self.f


@dataclass
class _Var:
    name: str
    cname: str
    describe: str
    low: str
    high: str
    extra: dict[str, Any] = field(default_factory=dict)


def _describe(v: Any, kind: str, fallback: float | None = None, clamp: bool = True) -> str:
    parts = [f"{kind} '{comment_text(v.name)}' in [{v.low:g}, {v.high:g}]"]
    if v.unit:
        parts.append(f'unit "{comment_text(v.unit)}"')
    if kind == "input":
        parts.append("clamped" if clamp else "out of range: no-rule values")
    if fallback is not None:
        parts.append(f"no rule: {fallback:g}")
    return ", ".join(parts)


class _Gen:
    """Everything the templates need, computed from the IR and the engine's plans."""

    def __init__(self, system: System, real: str, mode: str) -> None:
        from ..engine import Engine

        self.system = system
        self.engine = Engine(system)
        self.ir: IR = self.engine.ir
        # what is being generated, for the message when a constant does not fit the type
        self.where: tuple[str, Any] = (f"system '{system.name}'", system.name_span)
        self.num = _Num(real, self._literal_error)
        self.real = real
        self.mode = mode
        self.needs: set[str] = set()
        self.long_strings: list[tuple[str, list[str]]] = []
        names = unique_idents([system.name] + [v.name for v in system.inputs + system.outputs])
        self.sys_cname = names[0]
        self.in_cnames = names[1: 1 + len(system.inputs)]
        self.out_cnames = names[1 + len(system.inputs):]

    def _literal_error(self, v: float, source: bool = False) -> None:
        from .errors import located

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
        inputs = [_Var(v.name, c, _describe(v, "input", clamp=ir.inputs[i].clamp), n(v.low), n(v.high),
                       {"clamp": ir.inputs[i].clamp, "unit": v.unit or ""})
                  for i, (v, c) in enumerate(zip(s.inputs, self.in_cnames))]
        outputs = [_Var(v.name, c, _describe(v, "output", ir.outputs[k].fallback), n(v.low),
                        n(v.high), {"fallback": n(ir.outputs[k].fallback), "unit": v.unit or ""})
                   for k, (v, c) in enumerate(zip(s.outputs, self.out_cnames))]
        sys = {"name": s.name, "cname": self.sys_cname, "upper": self.sys_cname.upper(),
               "name_comment": comment_text(s.name),
               "doc_comment": comment_text(s.doc) if s.doc else ""}
        st = s.settings
        ops = (f"and {st.and_}, or {st.or_}, implication {st.implication}, aggregation "
               f"{st.aggregation}")
        return {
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

    def hedge(self, name: str, e: str) -> str:
        n = self.num
        if name == "not":
            return f"({n(1)} - {e})"
        if name == "any":
            return n(1)
        self.needs.add(f"h_{name}")
        return f"fz_h_{name}({e})"

    def norm(self, kind: str, name: str, a: str, b: str) -> str:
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
        self.rows: dict[tuple[int, int, int], str] = {}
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
                for mod in mods:
                    e = self.hedge(mod, e)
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
            exact_id = name in _EXACT_IDENTITY
            ident = n(1) if tnorm else n(0)
            for r in idx:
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
        for r in range(ir.n_rules):
            if ir.kind[r] != PROGRAM:
                continue
            stack: list[str] = []
            for op, a, b, c in ir.rule_program(r):
                if op == OP_LOAD:
                    stack.append(self.rows[(int(a), int(b), int(c))])
                elif op == OP_NOT:
                    stack.append(f"({n(1)} - {stack.pop()})")
                else:
                    args = stack[-a:]
                    del stack[-a:]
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
            lines.append(f"const {self.real} w{r} = {e}; /* rule {r + 1}, line {line}:{col} */")
        return lines

    # -- exact mode: outputs ----------------------------------------------------------------------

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

    def output_block(self, o: int) -> dict[str, Any]:
        plan = self.engine.outputs[o]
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
            for t in plan.present:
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
            from .errors import located

            span = var.span if var.resolution is not None else \
                self.system.settings.spans.get("resolution", var.name_span)
            raise located(self.system, f"output '{var.name}' is sampled at {R} points; the C "
                          f"backend keeps at most {MAX_SAMPLES} samples on the stack", span,
                          hint=f"use resolution = {MAX_SAMPLES} or fewer for --target c")
        blk["kind"] = "sampled"
        blk["R"] = R
        blk["defuzz"] = out.defuzzifier
        tables.append((f"static const {self.real} {prefix}_x[{R}]", [n(v) for v in plan.x]))
        for t in sorted({int(t) for t in plan.rule_terms}):
            tables.append((f"static const {self.real} {prefix}_s{t}[{R}]",
                           [n(v) for v in plan.samples[t]]))
        imp = lambda a, b: self.norm("t", plan.impl, a, b)  # noqa: E731
        if plan.agg == "max":
            blk["levels"] = self.levels(plan, "max", "h")
            blk["agg_loops"] = [(f"h[{int(t)}]", f"{prefix}_s{int(t)}",
                                 f"mu[k] = {self.norm('s', 'max', 'mu[k]', imp('v', f'{prefix}_s{int(t)}[k]'))};")
                                for t in plan.present]
        else:
            aggname = plan.agg
            blk["levels"] = []
            blk["agg_loops"] = [
                (f"w{int(r)}", f"{prefix}_s{int(t)}",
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
        entries: list[tuple[tuple, list[int]]] = []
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
        above = []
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
        blk["rules"] = [(int(r), int(t)) for r, t in zip(plan.rules, plan.rule_terms)]
        self.needs.add("band")

    def _line(self, t: int, a: float, b: float, x0: float, w: float, mid: float) -> tuple:
        """One line of a piece for ``fz_band``: (term, q = top, p = bottom, 1/(q − p),
        w·(x of the top end − mid), w·(±w towards the bottom end), w)."""
        q, p = max(a, b), min(a, b)
        inv = 1.0 / (q - p) if q > p else None
        up = b > a
        xh = (x0 + w if up else x0) - mid
        sw = -w if up else w
        return (t, q, p, inv, w * xh, w * sw, w)

    def _line_tables(self, blk: dict[str, Any], rows: list[tuple]) -> None:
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


def generate_c(system: System, *, float_type: str = "double", mode: str = "exact",
               table: LookupTable | None = None) -> dict[str, str]:
    """The ``{"<sys>.h": ..., "<sys>.c": ...}`` pair (see the module docstring).

    ``mode="lut"`` embeds ``table`` (compiled with ``compile_lut`` when not given)."""
    if float_type not in ("double", "float"):
        raise CompileError(f"--float must be float or double; got {float_type!r}")
    if mode not in ("exact", "lut"):
        raise CompileError(f"--mode must be exact or lut; got {mode!r}")
    g = _Gen(system, float_type, mode)
    g.check_float_range()
    ctx = g.context()
    # names and units beyond a C99 string literal's 4095 characters: char arrays (g.string)
    for key, texts in (("input_names", [v.name for v in system.inputs]),
                       ("input_units", [v.unit or "" for v in system.inputs]),
                       ("output_names", [v.name for v in system.outputs]),
                       ("output_units", [v.unit or "" for v in system.outputs])):
        ctx[key] = [g.string(t) for t in texts]
    ctx["long_strings"] = g.long_strings
    env = _env()
    if mode == "exact":
        g.tables = []
        ctx["input_lines"], _ = g.inputs_code()
        ctx["firing_lines"] = g.firing_code()
        ctx["blocks"] = [g.output_block(o) for o in range(g.ir.n_outputs)]
        ctx["input_tables"] = g.tables
        ctx["needs"] = g.needs
        body = _render_pruned(env.get_template("exact.c.j2"), ctx)
    else:
        if table is None:
            from .lut import compile_lut

            table = compile_lut(system)
        ctx.update(g.lut_context(table))
        ctx["mode_comment"] += (f"; grid {ctx['grid_comment']}; recorded max error "
                                f"{ctx['error_comment']}")
        body = env.get_template("lut.c.j2").render(**ctx)
    header = env.get_template("header.h.j2").render(**ctx)
    return {f"{g.sys_cname}.h": header, f"{g.sys_cname}.c": body}


_CODE_NOISE = re.compile(r'/\*.*?\*/|"(?:[^"\\\n]|\\.)*"', re.DOTALL)
_LOCAL = re.compile(r"const \w+ (\w+) = ")
_TABLE = re.compile(r"static const \w+ (\w+)\[")


_IDENT_USE = re.compile(r"(?<![\w.])(?<!->)[A-Za-z_]\w*")


def _uses(code: str) -> Counter:
    """How often each identifier occurs in the code (a struct member ``->name`` does not)."""
    return Counter(_IDENT_USE.findall(code))


def _render_pruned(template: Any, ctx: dict[str, Any]) -> str:
    """Render, then drop what nothing reads (a membership row that only an ``any`` hedge saw, a
    table or helper function left without users), until nothing changes: the file builds under
    -Wall -Wextra -Werror whatever the rules use."""
    while True:
        body = template.render(**ctx)
        uses = _uses(_CODE_NOISE.sub(" ", body))
        changed = False
        for key in ("input_lines", "firing_lines"):
            keep = [ln for ln in ctx[key]
                    if not ((m := _LOCAL.match(ln)) and uses[m.group(1)] <= 1)]
            changed |= len(keep) != len(ctx[key])
            ctx[key] = keep
        for tables in [ctx["input_tables"]] + [b["tables"] for b in ctx["blocks"]]:
            keep = [t for t in tables
                    if not ((m := _TABLE.match(t[0])) and uses[m.group(1)] <= 1)]
            changed |= len(keep) != len(tables)
            tables[:] = keep
        unused = {k for k in ctx["needs"] if uses[f"fz_{k}"] <= 1}
        changed |= bool(unused)
        ctx["needs"] -= unused
        if not changed:
            return body


def write_c(files: dict[str, str], directory: str | Path) -> list[Path]:
    """Write the pair into ``directory`` (created when missing), each file atomically."""
    d = Path(directory)
    if d.exists() and not d.is_dir():
        raise CompileError("exists and is not a directory; --target c writes a .h/.c pair into "
                           "a directory", path=str(d))
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CompileError(f"cannot create the output directory: {exc.strerror or exc}",
                           path=str(d)) from None
    targets = {d / name: text.encode("utf-8") for name, text in files.items()}
    write_files(targets)
    return list(targets)
