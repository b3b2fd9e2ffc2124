"""C for interval type-2 systems, exact mode: the same ``.h``/``.c`` API as the type-1 backend
(``fz_<sys>_eval``, ``_eval_batch``, ``_check``, the name and unit tables), computed step by step
as ``fuzzydsl.type2.engine`` computes it, with the same formulas in the same order:

- input terms: triangle and trapezoid by ``membership.sides`` (clip(min((x − A)/WA, (D − x)/WD),
  0, 1)), gaussian as exp(−(x − m)² / (2σ²)); the lower MF lagged and scaled as ``fou.lower_mu``
  (or the explicit lower shape, scaled);
- hedges very/somewhat, ``not``, the t-norms min/prod and s-norms max/probor folded left to
  right, the weights;
- Mamdani outputs: the output's samples and its terms' upper and lower degrees there as
  ``static const`` tables, the upper and lower sets aggregated rule by rule (implication min or
  prod; aggregation max, probor or sum), then the type reduction the system names, on prefix and
  suffix sums as ``fuzzydsl.type2.reduce`` does it;
- Sugeno outputs: each rule's z (constant or linear), sorted (stable), type-reduced.

What this generator does not cover is refused, located (other shapes, norms, hedges; lut mode;
more than ``MAX_SAMPLES`` samples, since the sums live on the stack).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..compile.errors import CompileError, located
from ..compile.names import c_string, unique_idents
from ..membership import sides
from ..model import And, Expression, Is, Not, Or, System, Term, propositions
from .fou import TWO_SIDED, _top, lower_mu
from .plan import OutputPlan
from .reduce import METHODS

SHAPES = ("triangle", "trapezoid", "gaussian")
TNORM = {"min": "fz_min", "prod": "fz_prod"}
SNORM = {"max": "fz_max", "probor": "fz_probor"}
AGG = {"max": "fz_max", "probor": "fz_probor", "sum": "fz_sum"}
HEDGE = {"very": "fz_very", "somewhat": "sqrt"}
MAX_SAMPLES = 10001

REDUCE = r"""
/* Type reduction (fuzzydsl.type2.reduce): the centroid interval of points x[0..n) (sorted) with
 * degrees [lo, hi], on prefix and suffix sums; P holds 8 * (n + 1) doubles. */
typedef struct fz_sums {
    const double *x; int n; double tol;
    double *pxh, *ph, *pxl, *pl, *sxh, *sh, *sxl, *sl;
} fz_sums;

static void fz_sums_init(fz_sums *s, const double *x, const double *lo, const double *hi, int n,
                         double *P)
{
    int i;
    double big = 0.0;
    s->x = x; s->n = n;
    s->pxh = P; s->ph = P + (n + 1); s->pxl = P + 2 * (n + 1); s->pl = P + 3 * (n + 1);
    s->sxh = P + 4 * (n + 1); s->sh = P + 5 * (n + 1); s->sxl = P + 6 * (n + 1);
    s->sl = P + 7 * (n + 1);
    s->pxh[0] = s->ph[0] = s->pxl[0] = s->pl[0] = 0.0;
    for (i = 0; i < n; i++) {
        s->pxh[i + 1] = s->pxh[i] + x[i] * hi[i];
        s->ph[i + 1] = s->ph[i] + hi[i];
        s->pxl[i + 1] = s->pxl[i] + x[i] * lo[i];
        s->pl[i + 1] = s->pl[i] + lo[i];
        if (fabs(x[i]) > big) big = fabs(x[i]);
    }
    s->sxh[n] = s->sh[n] = s->sxl[n] = s->sl[n] = 0.0;
    for (i = n - 1; i >= 0; i--) {
        s->sxh[i] = s->sxh[i + 1] + x[i] * hi[i];
        s->sh[i] = s->sh[i + 1] + hi[i];
        s->sxl[i] = s->sxl[i + 1] + x[i] * lo[i];
        s->sl[i] = s->sl[i + 1] + lo[i];
    }
    s->tol = 8 * 2.220446049250313e-16 * big;
}

static double fz_left(const fz_sums *s, int k)
{
    double num = s->pxh[k] + s->sxl[k], den = s->ph[k] + s->sl[k];
    return den > 0.0 ? num / den : HUGE_VAL;
}

static double fz_right(const fz_sums *s, int k)
{
    double num = s->pxl[k] + s->sxh[k], den = s->pl[k] + s->sh[k];
    return den > 0.0 ? num / den : -HUGE_VAL;
}

static int fz_below(const fz_sums *s, double y, int strict)
{
    int i, c = 0;
    for (i = 0; i < s->n; i++) c += strict ? (s->x[i] < y) : (s->x[i] <= y);
    return c;
}

static double fz_fixed(const fz_sums *s, int k, int left)
{
    int it;
    double y = left ? fz_left(s, k) : fz_right(s, k);
    for (it = 0; it < s->n + 2; it++) {
        int kn = fz_below(s, y, left);
        double yn = left ? fz_left(s, kn) : fz_right(s, kn);
        int better = left ? (yn < y + s->tol) : (yn > y - s->tol);
        if (kn == k || !((isfinite(yn) && better) || !isfinite(y))) break;
        k = kn;
        y = yn;
    }
    return y;
}

static double fz_walk_up(const fz_sums *s, int left)
{
    int k = 0, it;
    double y = left ? fz_left(s, 0) : fz_right(s, 0);
    for (it = 0; it < s->n; it++) {
        double yn;
        int worse;
        if (!((k < s->n ? s->x[k] : HUGE_VAL) <= y)) break;
        yn = left ? fz_left(s, k + 1) : fz_right(s, k + 1);
        worse = left ? (yn > y + s->tol) : (yn < y - s->tol);
        if (!((isfinite(yn) && !worse) || !isfinite(y))) break;
        k++;
        y = yn;
    }
    return y;
}

static double fz_walk_down(const fz_sums *s)
{
    int k = s->n, it;
    double y = fz_right(s, k);
    for (it = 0; it < s->n; it++) {
        double yn;
        if (!(k > 0 && s->x[k - 1] >= y)) break;
        yn = fz_right(s, k - 1);
        if (!((isfinite(yn) && yn >= y - s->tol) || !isfinite(y))) break;
        k--;
        y = yn;
    }
    return y;
}

/* method: 0 karnik_mendel, 1 ekm, 2 iasc, 3 eiasc. Returns 0 when every hi is 0. */
static int fz_reduce(const double *x, const double *lo, const double *hi, int n, int method,
                     double *P, double *yl, double *yr)
{
    fz_sums s;
    int i, any = 0;
    for (i = 0; i < n; i++) any |= hi[i] > 0.0;
    if (!any) return 0;
    fz_sums_init(&s, x, lo, hi, n, P);
    if (method == 0) {
        double num = 0.0, den = 0.0, start;
        for (i = 0; i < n; i++) {
            double th = 0.5 * (lo[i] + hi[i]);
            num += x[i] * th;
            den += th;
        }
        start = den > 0.0 ? num / den : HUGE_VAL;
        *yl = fz_fixed(&s, fz_below(&s, start, 1), 1);
        *yr = fz_fixed(&s, fz_below(&s, start, 0), 0);
    } else if (method == 1) {
        *yl = fz_fixed(&s, (int)floor(n / 2.4 + 0.5), 1);
        *yr = fz_fixed(&s, (int)floor(n / 1.7 + 0.5), 0);
    } else if (method == 2) {
        *yl = fz_walk_up(&s, 1);
        *yr = fz_walk_up(&s, 0);
    } else {
        *yl = fz_walk_up(&s, 1);
        *yr = fz_walk_down(&s);
    }
    return 1;
}
"""

#: the C helpers, each emitted only where the generated code calls it (clang's -Wunused-function
#: flags an unused static function, even an inline one): name → (code, the helpers it calls)
HELPERS: dict[str, tuple[str, tuple[str, ...]]] = {
    "fz_min": ("static double fz_min(double a, double b) { return a < b ? a : b; }", ()),
    "fz_max": ("static double fz_max(double a, double b) { return a > b ? a : b; }", ()),
    "fz_prod": ("static double fz_prod(double a, double b) { return a * b; }", ()),
    "fz_sum": ("static double fz_sum(double a, double b) { return a + b; }", ()),
    "fz_probor": ("static double fz_probor(double a, double b) "
                  "{ return fz_min((a + b) - a * b, 1.0); }", ("fz_min",)),
    "fz_very": ("static double fz_very(double a) { return a * a; }", ()),
    "fz_clip01": ("static double fz_clip01(double v) "
                  "{ return v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v); }", ()),
    # membership.trapezoid: clip(min((x - A)/WA, (D - x)/WD), 0, 1)
    "fz_trap": ("static double fz_trap(double x, double A, double WA, double D, double WD)\n"
                "{\n    return fz_clip01(fz_min((x - A) / WA, (D - x) / WD));\n}",
                ("fz_clip01", "fz_min")),
    "fz_gauss": ("static double fz_gauss(double x, double m, double s)\n"
                 "{\n    return exp(-((x - m) * (x - m)) / (2.0 * s * s));\n}", ()),
    # fou.lower_mu: scale * clip((u - lag) / (1 - lag), 0, 1)
    "fz_lag": ("static double fz_lag(double u, double lag, double scale)\n"
               "{\n    return scale * fz_clip01((u - lag) / (1.0 - lag));\n}", ("fz_clip01",)),
    "fz_reduce": (REDUCE, ()),
}


def runtime(code: str) -> str:
    """The helpers ``code`` calls, with theirs, in ``HELPERS`` order."""
    need: set[str] = set()
    todo = [name for name in HELPERS if f"{name}(" in code]
    while todo:
        name = todo.pop()
        if name not in need:
            need.add(name)
            todo.extend(HELPERS[name][1])
    return "\n".join(HELPERS[name][0] for name in HELPERS if name in need)



def _lit(v: float) -> str:
    if math.isinf(v):
        return "HUGE_VAL" if v > 0 else "(-HUGE_VAL)"
    text = repr(float(v))
    return text if ("." in text or "e" in text) else text + ".0"


class _Gen:
    def __init__(self, system: System) -> None:
        self.system = system
        names = unique_idents([system.name] + [v.name for v in system.inputs + system.outputs])
        self.cname = names[0]
        self.in_c = names[1:1 + len(system.inputs)]
        self.out_c = names[1 + len(system.inputs):]
        self.lines: list[str] = []
        self.tables: list[str] = []
        self.tmp = 0

    def refuse(self, what: str, span: Any) -> CompileError:
        return located(self.system, f"type-2 C (exact mode): {what}", span,
                       hint="evaluate it with the engine (fuzzyc eval), or change it")

    # -- input terms --

    def _shape(self, shape: str, p: tuple[float, ...], x: str, span: Any) -> str:
        if shape in ("triangle", "trapezoid"):
            q = (p[0], p[1], p[1], p[2]) if shape == "triangle" else p
            A, WA, D, WD = sides(*q)
            return f"fz_trap({x}, {_lit(A)}, {_lit(WA)}, {_lit(D)}, {_lit(WD)})"
        if shape == "gaussian":
            return f"fz_gauss({x}, {_lit(p[0])}, {_lit(p[1])})"
        raise self.refuse(f"the {shape} shape is not supported (only {', '.join(SHAPES)})", span)

    def term(self, i: int, k: int, t: Term) -> tuple[str, str]:
        x = f"x[{i}]"
        u, lo = f"u{i}_{k}", f"l{i}_{k}"
        self.lines.append(f"    const double {u} = {self._shape(t.shape, t.params, x, t.span)};")
        lw = t.lower
        if lw is None or lw.is_identity:
            self.lines.append(f"    const double {lo} = {u};")
        elif lw.shape is not None:
            self.lines.append(f"    const double {lo} = {_lit(lw.scale)} * "
                              f"{self._shape(lw.shape, lw.params, x, lw.span)};")
        else:
            left, right = lw.lag
            if left == right:
                lag = _lit(left)
            else:
                assert t.shape in TWO_SIDED
                lag = f"({x} <= {_lit(_top(t.shape, t.params))} ? {_lit(left)} : {_lit(right)})"
            self.lines.append(f"    const double {lo} = fz_lag({u}, {lag}, {_lit(lw.scale)});")
        return lo, u

    # -- antecedents --

    def expr(self, e: Expression, deg: dict[tuple[str, str], tuple[str, str]]) -> tuple[str, str]:
        st = self.system.settings
        if isinstance(e, Is):
            lo, hi = deg[(e.variable, e.term)]
            for h in reversed(e.hedges):
                f = HEDGE.get(h)
                if f is None:
                    raise self.refuse(f"the hedge '{h}' is not supported", e.span)
                lo, hi = f"{f}({lo})", f"{f}({hi})"
            return (f"(1.0 - {hi})", f"(1.0 - {lo})") if e.negated else (lo, hi)
        if isinstance(e, Not):
            lo, hi = self.expr(e.operand, deg)
            return f"(1.0 - {hi})", f"(1.0 - {lo})"
        assert isinstance(e, (And, Or))
        table, name = (TNORM, st.and_) if isinstance(e, And) else (SNORM, st.or_)
        f = table.get(name)
        if f is None:
            raise self.refuse(f"the norm '{name}' is not supported", st.spans.get(
                "and" if isinstance(e, And) else "or"))
        parts = [self.expr(o, deg) for o in e.operands]
        lo, hi = parts[0]
        for a, b in parts[1:]:
            lo, hi = f"{f}({lo}, {a})", f"{f}({hi}, {b})"
        self.tmp += 1
        n = self.tmp
        self.lines.append(f"    const double a{n} = {lo}, b{n} = {hi};")
        return f"a{n}", f"b{n}"

    def table(self, name: str, values: np.ndarray) -> str:
        body = ", ".join(_lit(float(v)) for v in values)
        self.tables.append(f"static const double {name}[{len(values)}] = {{{body}}};")
        return name

    # -- the whole --

    def generate(self) -> dict[str, str]:
        s = self.system
        st = s.settings
        if st.implication not in TNORM or st.aggregation not in AGG:
            raise self.refuse(f"implication '{st.implication}' / aggregation '{st.aggregation}' "
                              "is not supported (min or prod; max, probor or sum)", s.name_span)
        used = {(p.variable, p.term) for rule in s.rules for p in propositions(rule.antecedent)}
        deg: dict[tuple[str, str], tuple[str, str]] = {}
        for i, v in enumerate(s.inputs):
            for k, t in enumerate(v.terms):
                if (v.name, t.name) in used:  # -Wunused-variable: only the degrees rules read
                    deg[(v.name, t.name)] = self.term(i, k, t)
        for r, rule in enumerate(s.rules):
            lo, hi = self.expr(rule.antecedent, deg)
            w = _lit(rule.weight)
            self.lines.append(f"    const double fl{r} = {lo} * {w}, fh{r} = {hi} * {w};")
        method = list(METHODS).index(st.type_reduction)
        for o, out in enumerate(s.outputs):
            plan = OutputPlan(s, out, None)
            fb = _lit(plan.fallback)
            pairs = list(zip(plan.rules.tolist(), plan.terms.tolist()))
            self.lines.append(f"    {{ /* output {out.name} */")
            if not pairs:
                self.lines.append(f"        y[{o}] = {fb};\n    }}")
                continue
            if out.is_sugeno:
                n = len(pairs)
                self.lines.append(f"        double z[{n}], lo[{n}], hi[{n}], P[{8 * (n + 1)}], "
                                  "yl, yr;\n        int i, j;")
                for q, (r, t) in enumerate(pairs):
                    c = plan.coef[t]
                    terms = " + ".join(f"{_lit(float(c[i]))} * x[{i}]"
                                       for i in range(len(s.inputs)))
                    zexpr = f"({terms}) + {_lit(float(c[-1]))}" if terms else _lit(float(c[-1]))
                    self.lines.append(f"        z[{q}] = {zexpr}; lo[{q}] = fl{r}; "
                                      f"hi[{q}] = fh{r};")
                self.lines.append(
                    f"        for (i = 1; i < {n}; i++) {{ /* stable insertion sort by z */\n"
                    "            double zi = z[i], li = lo[i], hi_i = hi[i];\n"
                    "            for (j = i - 1; j >= 0 && z[j] > zi; j--) {\n"
                    "                z[j + 1] = z[j]; lo[j + 1] = lo[j]; hi[j + 1] = hi[j];\n"
                    "            }\n"
                    "            z[j + 1] = zi; lo[j + 1] = li; hi[j + 1] = hi_i;\n"
                    "        }\n"
                    f"        y[{o}] = fz_reduce(z, lo, hi, {n}, {method}, P, &yl, &yr) ? "
                    f"0.5 * (yl + yr) : {fb};\n    }}")
                continue
            n = len(plan.x)
            if n > MAX_SAMPLES:
                raise self.refuse(f"output '{out.name}' has {n} samples; type-2 C keeps "
                                  f"8 sums per sample on the stack, at most {MAX_SAMPLES}",
                                  out.span)
            xs = self.table(f"X{o}", plan.x)
            concluded = sorted({t for _, t in pairs})  # tables only for the terms rules conclude
            up = {t: self.table(f"U{o}_{t}", plan.upper[t]) for t in concluded}
            low = {t: self.table(f"L{o}_{t}", plan.lower[t]) for t in concluded}
            imp, agg = TNORM[st.implication], AGG[st.aggregation]
            self.lines.append(f"        double top[{n}], bot[{n}], P[{8 * (n + 1)}], yl, yr;\n"
                              f"        int k;\n        for (k = 0; k < {n}; k++) {{\n"
                              "            double t_ = 0.0, b_ = 0.0;")
            for r, t in pairs:
                self.lines.append(f"            t_ = {agg}(t_, {imp}(fh{r}, {up[t]}[k]));\n"
                                  f"            b_ = {agg}(b_, {imp}(fl{r}, {low[t]}[k]));")
            self.lines.append(
                "            top[k] = t_; bot[k] = b_;\n        }\n"
                f"        y[{o}] = fz_reduce({xs}, bot, top, {n}, {method}, P, &yl, &yr) ? "
                f"0.5 * (yl + yr) : {fb};\n    }}")
        return self._files()

    def _files(self) -> dict[str, str]:
        s, c = self.system, self.cname
        ins = "".join(f"    double {n};\n" for n in self.in_c)
        outs = "".join(f"    double {n};\n" for n in self.out_c)
        guard = f"FZ_{c.upper()}_H"
        header = (
            f"/* {c}.h -- generated by fuzzydsl (interval type-2, exact mode); do not edit. */\n"
            f"#ifndef {guard}\n#define {guard}\n\n#ifdef __cplusplus\nextern \"C\" {{\n#endif\n\n"
            f"#define FZ_{c.upper()}_N_INPUTS {len(s.inputs)}\n"
            f"#define FZ_{c.upper()}_N_OUTPUTS {len(s.outputs)}\n\n"
            f"typedef struct fz_{c}_in {{\n{ins}}} fz_{c}_in;\n\n"
            f"typedef struct fz_{c}_out {{\n{outs}}} fz_{c}_out;\n\n"
            f"void fz_{c}_eval(const fz_{c}_in *in, fz_{c}_out *out);\n"
            f"void fz_{c}_eval_batch(const fz_{c}_in *in, fz_{c}_out *out, long n);\n"
            f"int fz_{c}_check(const fz_{c}_in *in);\n\n"
            f"extern const char *const fz_{c}_input_names[{len(s.inputs)}];\n"
            f"extern const char *const fz_{c}_input_units[{len(s.inputs)}];\n"
            f"extern const char *const fz_{c}_output_names[{len(s.outputs)}];\n"
            f"extern const char *const fz_{c}_output_units[{len(s.outputs)}];\n\n"
            "#ifdef __cplusplus\n}\n#endif\n\n" f"#endif /* {guard} */\n")
        read = "".join(f"    x[{i}] = in->{n};\n" for i, n in enumerate(self.in_c))
        checks, clamps = [], []
        for i, v in enumerate(s.inputs):
            clamp = (v.out_of_range or s.settings.out_of_range) == "clamp"
            lo, hi = _lit(v.low), _lit(v.high)
            cond = f"isnan(x[{i}])" if clamp else f"isnan(x[{i}]) || x[{i}] < {lo} || x[{i}] > {hi}"
            checks.append(f"    if ({cond}) return {i + 1};")
            clamps.append(f"    if (x[{i}] < {lo}) x[{i}] = {lo};\n"
                          f"    if (x[{i}] > {hi}) x[{i}] = {hi};")
        fallback = "".join(f"        out->{n} = {_lit(_OutputFallback.of(o))};\n"
                           for n, o in zip(self.out_c, s.outputs))
        write = "".join(f"    out->{n} = y[{o}];\n" for o, n in enumerate(self.out_c))

        def names(values: list[str]) -> str:
            return ", ".join(c_string(v) for v in values)

        source = (
            f"/* {c}.c -- generated by fuzzydsl from {c_string(s.name)} (interval type-2, exact "
            "mode); do not edit. */\n"
            f"#include <math.h>\n#include \"{c}.h\"\n\n{runtime(chr(10).join(self.lines))}\n\n"
            + "\n".join(self.tables) + "\n\n"
            f"const char *const fz_{c}_input_names[{len(s.inputs)}] = "
            f"{{{names([v.name for v in s.inputs])}}};\n"
            f"const char *const fz_{c}_input_units[{len(s.inputs)}] = "
            f"{{{names([v.unit or '' for v in s.inputs])}}};\n"
            f"const char *const fz_{c}_output_names[{len(s.outputs)}] = "
            f"{{{names([v.name for v in s.outputs])}}};\n"
            f"const char *const fz_{c}_output_units[{len(s.outputs)}] = "
            f"{{{names([v.unit or '' for v in s.outputs])}}};\n\n"
            f"int fz_{c}_check(const fz_{c}_in *in)\n{{\n    double x[{len(s.inputs)}];\n"
            f"{read}" + "\n".join(checks) + "\n    return 0;\n}\n\n"
            f"static void fz_{c}_point(const double *x, double *y)\n{{\n"
            + "\n".join(self.lines) + "\n}\n\n"
            f"void fz_{c}_eval(const fz_{c}_in *in, fz_{c}_out *out)\n{{\n"
            f"    double x[{len(s.inputs)}], y[{len(s.outputs)}];\n"
            f"    if (fz_{c}_check(in) != 0) {{\n{fallback}        return;\n    }}\n"
            f"{read}" + "\n".join(clamps) + f"\n    fz_{c}_point(x, y);\n{write}}}\n\n"
            f"void fz_{c}_eval_batch(const fz_{c}_in *in, fz_{c}_out *out, long n)\n{{\n"
            f"    long i;\n    for (i = 0; i < n; i++) fz_{c}_eval(in + i, out + i);\n}}\n")
        return {f"{c}.h": header, f"{c}.c": source}


class _OutputFallback:
    @staticmethod
    def of(out: Any) -> float:
        return float(out.default) if out.default is not None else 0.5 * (out.low + out.high)


def generate(system: System, *, float_type: str = "double", mode: str = "exact"
             ) -> dict[str, str]:
    """The ``{"<sys>.h", "<sys>.c"}`` pair of an interval type-2 system (module docstring)."""
    if mode != "exact":
        raise located(system, "interval type-2 systems compile to C in exact mode only (a "
                      "lookup table of a type-2 system is not implemented)", system.name_span,
                      hint="use --mode exact")
    if float_type != "double":
        raise located(system, "interval type-2 C is generated in double precision only",
                      system.name_span, hint="use --float double")
    return _Gen(system).generate()


__all__ = ["generate", "lower_mu"]
