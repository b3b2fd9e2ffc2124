"""The reference evaluator: what a ``.fz`` system means at one point, in exact arithmetic.

It reads only the parsed model (``fuzzydsl.model.System``: variables, terms, rules, settings) and
computes everything else from docs/language.md, sharing no code with fuzzydsl's engine, IR,
membership, norms or defuzz modules. Slow on purpose: one point at a time, plain loops, Fractions.

Semantics (docs/language.md, with the engine's module docstring where the docs are silent):
1. Inputs: outside [low, high] clamped, or ``OutOfRange`` where ``out_of_range = error`` (the
   input's own setting, else the system's).
2. A literal ``x is [not] h1 h2 T``: μ_T(x), then the hedges innermost first (h2, then h1), then
   ``not`` (1 − μ). ``not (e)`` is 1 − e. ``and`` / ``or`` fold the system's t-norm / s-norm over
   the operands left to right (all are associative and commutative).
3. Firing strength w_r = weight_r · antecedent_r, and 0 where that is below the smallest normal
   double 2⁻¹⁰²² (docs/language.md: a subnormal strength has too few bits for the output
   stage's products and ratios to mean anything, so such a rule does not fire).
4. Mamdani output: μ(y) = S_r I(w_r, μ_{t_r}(y)) over the rules concluding it (I = implication,
   S = aggregation). Resolution: the output's, else the system's; ``exact`` or unset means the
   exact centroid when the output's defuzzifier is centroid, every term piecewise-linear, I in
   {min, prod} and S in {max, sum}; unset and not exact-able means 101 samples. Samples are
   ``numpy.linspace(low, high, N)`` as doubles (the language's grid, MATLAB's), taken exactly.
5. Takagi-Sugeno output: z_t = Σ cᵢ·xᵢ + c₀ on the clamped inputs; Σ w_r z_r / Σ w_r
   (weighted_average, the default) or Σ w_r z_r (weighted_sum).
6. Degrees are doubles: each membership degree μ_T(x) (of an input term at the input, of an output
   term at a sample) is computed exactly and rounded once to the nearest double, which is the
   best a double implementation can return; everything after (hedges, norms, defuzzification)
   is exact. Without that rounding a degree of 1 − 1e-32 (the exact value one ulp inside a
   shoulder) would turn, through ``seldom seldom``, into 1 − 8e-9, a difference no double
   engine can avoid and that says nothing about its formulas.
7. Nothing fired (every w_r = 0, or the aggregate is zero): the output's default, else the middle
   of its range; ``Value.fired`` is False there.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, Mapping

import numpy as np

from . import defuzz, operators, shapes
from . import formula as formulas
from .numbers import ONE, ZERO, Margin, q, tame

MAMDANI = ("centroid", "bisector", "mom", "som", "lom")
DEFAULT_RESOLUTION = 101


SMALLEST_NORMAL = Fraction(1, 2 ** 1022)


def _cut(w: Fraction) -> Fraction:
    """A strength below the smallest normal double is 0 (semantics 3)."""
    return w if w >= SMALLEST_NORMAL else ZERO


class OutOfRange(Exception):
    """An input outside its range where ``out_of_range = error``."""

    def __init__(self, name: str, value: float) -> None:
        super().__init__(f"input '{name}' = {value!r} is outside its range")
        self.name = name


@dataclass
class Value:
    value: Fraction
    fired: bool
    mode: str  # "exact", "sampled N", "sugeno"
    defuzzifier: str
    scale: Fraction  # the output's range width (Sugeno: also the size of the z values involved)


@dataclass
class Result:
    outputs: dict[str, Value]
    firing: list[Fraction]  # per rule, weights applied
    near: float | None  # closest nonzero call of a rounding-sensitive comparison (Margin)
    ties: int  # exact ties rounding could tip (Margin)
    near_norm: float | None = None  # the same, of the norms alone (what firing depends on)
    ties_norm: int = 0
    degrees: dict[str, dict[str, Fraction]] = field(default_factory=dict)  # input → term → μ
    uncut: list[Fraction] = field(default_factory=list)  # per rule, before semantics 3's cut


@dataclass
class _Term:
    name: str
    shape: str
    params: tuple[Fraction, ...]
    formula: Any = None  # function terms: the reference's own parse of the formula text

    def mu(self, x: Fraction) -> Fraction:
        """μ(x), exactly (the exact centroid integrates this)."""
        if self.formula is not None:
            return formulas.degree(formulas.evaluate(self.formula, {"x": x}))
        return shapes.mu(self.shape, self.params, x)

    def degree(self, x: Fraction) -> Fraction:
        """μ(x) as a degree: exact, then rounded once to the nearest double (see module doc)."""
        return q(float(self.mu(x)))

    @property
    def sugeno(self) -> bool:
        """constant, linear, or a function of the inputs (not of x): docs/language.md"""
        if self.formula is not None:
            return bool(formulas.names(self.formula) - {"x"})
        return self.shape in ("constant", "linear")


def _terms(var: Any) -> list[_Term]:
    return [_Term(t.name, t.shape, () if t.shape == "function" else tuple(q(p) for p in t.params),
                  formulas.parse(t.formula) if t.shape == "function" else None)
            for t in var.terms]


class Reference:
    """``grid`` / ``resolution`` / ``bisector``: for cross-checks against other tools only
    (check_peers.py): ``grid="midpoint"`` samples at lo + (k + ½)·((hi − lo)/N) as the engine's
    ``grid="midpoint"`` does, ``resolution`` samples every Mamdani output at N points (as
    ``Engine(resolution=N)``), ``bisector="closest"`` is fuzzylite's bisector (the mean of the
    samples whose running sum is closest to half the total) instead of MATLAB's first to reach
    half."""

    def __init__(self, system: Any, grid: str = "linspace", resolution: int | None = None,
                 bisector: str = "first") -> None:
        self.system = system
        self.grid, self.resolution, self.bisector = grid, resolution, bisector
        s = system.settings
        self.and_, self.or_ = operators.TNORMS[s.and_], operators.SNORMS[s.or_]
        self.implication_name, self.aggregation_name = s.implication, s.aggregation
        self.implication = operators.TNORMS[s.implication]
        self.aggregation = operators.AGGREGATIONS[s.aggregation]
        self.inputs = [(v.name, q(v.low), q(v.high),
                        (v.out_of_range or s.out_of_range) == "clamp", _terms(v))
                       for v in system.inputs]
        self.outputs = [self._output(o) for o in system.outputs]

    # -- setup -----------------------------------------------------------------------------------

    def _output(self, o: Any) -> dict[str, Any]:
        s = self.system.settings
        terms = _terms(o)
        lo, hi = q(o.low), q(o.high)
        sugeno = any(t.sugeno for t in terms)
        fallback = q(o.default) if o.default is not None else (lo + hi) / 2
        info: dict[str, Any] = {"name": o.name, "lo": lo, "hi": hi, "terms": terms,
                                "fallback": fallback, "sugeno": sugeno}
        if sugeno:
            d = o.defuzzifier or (s.defuzzifier if s.defuzzifier in ("weighted_average",
                                                                     "weighted_sum")
                                  else "weighted_average")
            info.update(defuzzifier=d, mode="sugeno")
            return info
        d = o.defuzzifier or s.defuzzifier
        if d == "bisector" and self.bisector == "closest":
            d = "bisector_closest"
        res = o.resolution if o.resolution is not None else s.resolution
        if self.resolution is not None:
            res = self.resolution
        exactable = (d == "centroid" and all(t.shape in shapes.PIECEWISE_LINEAR for t in terms)
                     and s.implication in ("min", "prod") and s.aggregation in ("max", "sum"))
        if res == "exact" and not exactable:
            raise ValueError(f"output '{o.name}': resolution = exact is not possible")
        info["defuzzifier"] = d
        if isinstance(res, int) or not exactable:
            n = res if isinstance(res, int) else DEFAULT_RESOLUTION
            if self.grid == "midpoint" or getattr(s, "sampling", "linspace") == "midpoint":
                grid = float(o.low) + (np.arange(n) + 0.5) * ((float(o.high) - float(o.low)) / n)
            else:
                grid = np.linspace(float(o.low), float(o.high), n)
            xs = [q(float(v)) for v in grid]
            info.update(mode=f"sampled {n}", xs=xs,
                        samples={t.name: [t.degree(x) for x in xs] for t in terms})
        else:
            info.update(mode="exact",
                        cuts=sorted({c for t in terms for c in shapes.breakpoints(t.shape, t.params)}))
        return info

    # -- evaluation ------------------------------------------------------------------------------

    def evaluate(self, point: Mapping[str, float]) -> Result:
        margin = Margin()
        xs: dict[str, Fraction] = {}
        degrees: dict[str, dict[str, Fraction]] = {}
        for name, lo, hi, clamp, terms in self.inputs:
            x = q(point[name])
            if not lo <= x <= hi:
                if not clamp:
                    raise OutOfRange(name, point[name])
                x = min(max(x, lo), hi)
            xs[name] = x
            degrees[name] = {t.name: t.degree(x) for t in terms}
        uncut = [q(r.weight) * self._expr(r.antecedent, degrees, margin)
                 for r in self.system.rules]
        firing = [_cut(w) for w in uncut]
        outputs = {}
        for k, o in enumerate(self.outputs):
            outputs[o["name"]] = self._defuzzify(k, o, firing, xs, margin)
        return Result(outputs, firing, margin.near, margin.ties, margin.near_norm, margin.ties_norm,
                      degrees, uncut)

    def _expr(self, e: Any, degrees: dict[str, dict[str, Fraction]], m: Margin) -> Fraction:
        kind = e.kind
        if kind == "is":
            v = degrees[e.variable][e.term]
            for h in reversed(e.hedges):
                v = tame(operators.hedge(h, v, m))
            return operators.complement(v) if e.negated else v
        if kind == "not":
            return operators.complement(self._expr(e.operand, degrees, m))
        norm = self.and_ if kind == "and" else self.or_
        vals = [self._expr(op, degrees, m) for op in e.operands]
        acc = vals[0]
        for v in vals[1:]:
            acc = tame(norm(acc, v, m))
        return acc

    def _concluding(self, name: str, firing: list[Fraction]) -> list[tuple[Fraction, str]]:
        out = []
        for r, w in zip(self.system.rules, firing):
            for c in r.consequents:
                if c.variable == name:
                    out.append((w, c.term))
        return out

    def _defuzzify(self, k: int, o: dict[str, Any], firing: list[Fraction],
                   xs: dict[str, Fraction], m: Margin) -> Value:
        rules = self._concluding(o["name"], firing)
        width = o["hi"] - o["lo"]
        if o["sugeno"]:
            return self._sugeno(o, rules, xs, width)
        d, mode = o["defuzzifier"], o["mode"]
        if not any(w > 0 for w, _ in rules):
            return Value(o["fallback"], False, mode, d, width)
        terms = {t.name: t for t in o["terms"]}
        if mode == "exact":
            area, moment = defuzz.exact_area_moment(
                o["lo"], o["hi"], o["cuts"], [(w, terms[t].mu) for w, t in rules if w > 0],
                self.implication_name, self.aggregation_name)
            if area == 0:
                return Value(o["fallback"], False, mode, d, width)
            return Value(moment / area, True, mode, d, width)
        samples = o["samples"]
        mu: list[Fraction] = []
        # I(0, μ) = I(w, 0) = 0 for every t-norm and S(a, 0) = a for every aggregation: rules that
        # did not fire and samples outside a term's support add nothing and are skipped.
        fired = [(w, samples[t]) for w, t in rules if w > 0]
        for i in range(len(o["xs"])):
            acc = ZERO
            for w, col in fired:
                if col[i] == 0:
                    continue
                v = tame(self.implication(w, col[i], m))
                acc = v if acc == 0 else tame(self.aggregation(acc, v, m))
            mu.append(acc)
        value = defuzz.sampled(d, o["xs"], mu, m)
        if value is None:
            return Value(o["fallback"], False, mode, d, width)
        return Value(value, True, mode, d, width)

    def _sugeno(self, o: dict[str, Any], rules: list[tuple[Fraction, str]],
                xs: dict[str, Fraction], width: Fraction) -> Value:
        terms = {t.name: t for t in o["terms"]}
        order = [name for name, *_ in self.inputs]
        num = den = ZERO
        size = width
        for w, t in rules:
            term = terms[t]
            if term.shape == "constant":
                z = term.params[0]
            elif term.formula is not None:
                value = formulas.evaluate(term.formula, xs)
                if not isinstance(value, Fraction):
                    raise ValueError(f"function term '{t}' is not finite at {xs}")
                z = value
            else:
                z = sum((c * xs[n] for c, n in zip(term.params[:-1], order)), ZERO) + term.params[-1]
            if w > 0:
                size = max(size, abs(z))
            num += w * z
            den += w
        d = o["defuzzifier"]
        if den == 0:
            return Value(o["fallback"], False, "sugeno", d, size)
        return Value(num / den if d == "weighted_average" else num, True, "sugeno", d, size)
