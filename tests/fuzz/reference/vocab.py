"""The reference for fuzzylite's vocabulary (docs/language.md, "Rule blocks" and after): rule
blocks in order with their own operators and activation, rules that test outputs, hedges on
consequents, Tsukamoto outputs, disabled parts, lock_previous and lock_range. One point at a time
in Fractions, as ``evaluate.Reference`` (whose setup and formulas it reuses: the same terms, grids,
norms and defuzzifiers of this package; nothing of fuzzydsl's engine).

Semantics, written from the docs:
1. Blocks run in the order written; a disabled block adds nothing. A rule's degree is
   weight · antecedent, with the block's and/or (the system's where the block says none).
2. A proposition on an input is μ_T(x) (hedges, not as everywhere); on a disabled variable 0;
   on an output, the aggregation (the system's for a Mamdani output, the sum for Takagi-Sugeno
   and Tsukamoto) of the strengths the rules fired so far gave that term (0 if none), at most 1.
3. Activation: general fires every rule in order (each rule sees the rules before it);
   first(n, t) / last(n, t): in order (last: from the end), the first n rules whose degree is > 0
   and ≥ t; threshold(c, t): every rule whose degree compares c with t; highest(n) / lowest(n):
   the n live rules (degree > 0) of highest / lowest degree, ties to the earlier rule, chosen
   after all degrees of the block are known; proportional: the live rules, each degree divided by
   their sum, also after the whole block.
4. A fired rule gives each consequent on an enabled output the strength h1(h2(...(d))) for the
   hedges h1 h2 ... written before the term (the last written applies first).
5. Outputs: Mamdani and Takagi-Sugeno as ``evaluate.Reference`` with the strengths for w_r;
   Tsukamoto: per term W_t = the sum of its strengths, z_t the point where μ_t(z) = W_t (a ramp's line goes on
   above 1, a curve takes min(W_t, 1); infinite:
   the end of the range it tends to), value Σ W_t z_t / Σ W_t (weighted_sum: Σ W_t z_t) over the
   terms with W_t > 0. Nothing fired: lock_previous takes the previous value (when there is one),
   else the default, else the middle of the range; then lock_range clamps to the range.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any, Mapping

from . import defuzz, operators
from .evaluate import Reference, Value
from .numbers import HALF, ONE, ZERO, Margin, _back, _CTX, _mp, q, sqrt, tame


def _log(x: Fraction) -> Fraction:
    return _back(_CTX.log(_mp(x)))  # type: ignore[attr-defined]


def _inverse(shape: str, p: tuple[Fraction, ...], y: Fraction, lo: Fraction,
             hi: Fraction) -> Fraction:
    if shape != "ramp":
        y = min(y, ONE)  # summed degrees above 1: where the curve fully holds (a ramp goes on)
    if shape == "ramp":
        return p[0] + (p[1] - p[0]) * y
    if shape == "s_shape":
        return p[0] + (p[1] - p[0]) * sqrt(y / 2) if y <= HALF else p[1] - (p[1] - p[0]) * sqrt((1 - y) / 2)
    if shape == "z_shape":
        return p[1] - (p[1] - p[0]) * sqrt(y / 2) if y <= HALF else p[0] + (p[1] - p[0]) * sqrt((1 - y) / 2)
    if shape == "sigmoid":
        if y == 1:  # log 0: the sigmoid reaches 1 only at the infinity it rises towards
            return hi if p[1] > 0 else lo
        return p[0] + _log(1 / y - 1) / -p[1]
    raise ValueError(f"no inverse for {shape}")


class SequentialReference:
    def __init__(self, system: Any) -> None:
        self.system = system
        self.base = Reference(system)
        self.outputs = {o.name: o for o in system.outputs}

    def evaluate(self, point: Mapping[str, float],
                 previous: dict[str, Fraction] | None = None) -> tuple[dict[str, Value], list[Fraction]]:
        """(output values, each rule's degree where it fired else 0); ``previous`` (updated) is the
        lock_previous state. ``self.near`` is then how close the point came to a decision that
        rounding can tip (a degree against an activation's threshold or 0, a degree of 1 that a
        Tsukamoto term inverts, the norms' and hedges' own branches): below ~1e-12 a double
        engine may decide the other way, and the outputs jump."""
        system, m = self.system, Margin()
        self.near = float("inf")
        degrees: dict[str, dict[str, Fraction]] = {}
        xs: dict[str, Fraction] = {}
        for name, lo, hi, _clamp, terms in self.base.inputs:
            x = min(max(q(point[name]), lo), hi)
            xs[name] = x
            degrees[name] = {t.name: t.degree(x) for t in terms}
        acc: dict[tuple[str, str], Fraction] = {}
        strengths: dict[str, list[tuple[Fraction, str]]] = {o.name: [] for o in system.outputs}
        fired_degree = [ZERO] * len(system.rules)
        n_blocks = max(1, len(system.blocks))
        for b in range(n_blocks):
            block = system.blocks[b] if system.blocks else None
            if block is not None and not block.enabled:
                continue
            s = system.settings
            and_ = operators.TNORMS[(block and block.and_) or s.and_]
            or_ = operators.SNORMS[(block and block.or_) or s.or_]
            kind = block.activation if block else "general"
            rules = [r for r, rule in enumerate(system.rules) if rule.block == b]

            def degree(r: int) -> Fraction:
                rule = system.rules[r]
                return q(rule.weight) * self._expr(rule.antecedent, degrees, acc, and_, or_, m)

            if kind in ("general", "first", "last", "threshold"):
                count = 0
                n = (block.rules if block and block.rules else 1)
                thr = q(block.threshold) if block and block.threshold is not None else ZERO
                for r in (reversed(rules) if kind == "last" else rules):
                    d = degree(r)
                    self._see(d - thr)
                    self._see(d)
                    if kind == "general":
                        fire = True
                    elif kind == "threshold":
                        assert block is not None
                        fire = {"<": d < thr, "<=": d <= thr, "==": d == thr, "!=": d != thr,
                                ">=": d >= thr, ">": d > thr}[block.comparison or ">"]
                    else:
                        fire = count < n and d > 0 and d >= thr
                        count += fire
                    if fire:
                        self._fire(r, d, acc, strengths, fired_degree)
                continue
            ds = [(degree(r), r) for r in rules]
            for d, _ in ds:
                self._see(d)
            for (d1, _), (d2, _) in zip(sorted(ds), sorted(ds)[1:]):
                self._see(d2 - d1)  # highest / lowest: a near tie may pick the other rule
            live = [(d, r) for d, r in ds if d > 0]
            if kind == "proportional":
                total = sum((d for d, _ in live), ZERO)
                chosen = [(d / total, r) for d, r in live]
            else:
                assert block is not None
                ordered = sorted(live, key=lambda dr: (-dr[0] if kind == "highest" else dr[0], dr[1]))
                chosen = sorted(ordered[: block.rules or 1], key=lambda dr: dr[1])
            for d, r in chosen:
                self._fire(r, d, acc, strengths, fired_degree)
        outs = {o.name: self._output(k, o, strengths[o.name], xs, previous, m)
                for k, o in enumerate(system.outputs)}
        if m.near is not None:
            self._see(Fraction(m.near))
        if m.ties:
            self.near = 0.0
        return outs, fired_degree

    def _see(self, d: Fraction) -> None:
        if d != 0:
            self.near = min(self.near, abs(float(d)))

    def _aggregation(self, out: Any) -> str:
        mamdani = not (out.is_sugeno or out.is_tsukamoto)
        return self.system.settings.aggregation if mamdani else "sum"

    def _fire(self, r: int, d: Fraction, acc: dict[tuple[str, str], Fraction],
              strengths: dict[str, list[tuple[Fraction, str]]], fired: list[Fraction]) -> None:
        fired[r] = d
        for c in self.system.rules[r].consequents:
            out = self.outputs[c.variable]
            if not out.enabled:
                continue
            s = d
            for h in reversed(c.hedges):
                s = tame(operators.hedge(h, s))
            strengths[c.variable].append((s, c.term))
            agg = operators.AGGREGATIONS[self._aggregation(out)]
            key = (c.variable, c.term)
            acc[key] = tame(agg(acc.get(key, ZERO), s))

    def _expr(self, e: Any, degrees: dict[str, dict[str, Fraction]],
              acc: dict[tuple[str, str], Fraction], and_: Any, or_: Any, m: Margin) -> Fraction:
        if e.kind == "is":
            var = self.system.variables[e.variable]
            if not var.enabled:
                return ZERO
            if "any" in e.hedges:
                v = ONE
            elif e.variable in degrees:
                v = degrees[e.variable][e.term]
            else:
                v = min(acc.get((e.variable, e.term), ZERO), ONE)
            for h in reversed(e.hedges):
                if h != "any":
                    v = tame(operators.hedge(h, v, m))
            return ONE - v if e.negated else v
        if e.kind == "not":
            return ONE - self._expr(e.operand, degrees, acc, and_, or_, m)
        norm = and_ if e.kind == "and" else or_
        vals = [self._expr(op, degrees, acc, and_, or_, m) for op in e.operands]
        out = vals[0]
        bounded = norm in (operators.t_bounded_difference, operators.s_bounded_sum,
                           operators.s_normalized_sum)
        for v in vals[1:]:
            if bounded and out + v == 1 and out not in (0, 1):
                m.tie()  # max(0, a + b - 1) exactly 0 (a double a + b may round above 1)
            out = tame(norm(out, v, m))
        return out

    def _output(self, k: int, out: Any, rules: list[tuple[Fraction, str]],
                xs: dict[str, Fraction], previous: dict[str, Fraction] | None,
                m: Margin) -> Value:
        o = self.base.outputs[k]
        lo, hi = o["lo"], o["hi"]
        width = hi - lo
        if not out.enabled:
            value = Value(o["fallback"], False, "disabled", "", width)
        elif out.is_tsukamoto:
            W: dict[str, Fraction] = {}
            for w, t in rules:
                W[t] = W.get(t, ZERO) + w
            num = den = ZERO
            terms = {t.name: t for t in o["terms"]}
            for t, w in W.items():
                if w == 1 and terms[t].shape != "ramp":
                    self.near = 0.0  # the inverse's slope is infinite at 1: rounding moves z
                self._see(w - 1)
                if w > 0:
                    num += w * _inverse(terms[t].shape, terms[t].params, w, lo, hi)
                    den += w
            d = out.defuzzifier
            value = (Value(o["fallback"], False, "tsukamoto", d, width) if den == 0 else
                     Value(num / den if d == "weighted_average" else num, True, "tsukamoto", d, width))
        elif o["sugeno"]:
            value = self.base._sugeno(o, rules, xs, width)
        else:
            value = self._mamdani(o, rules, m, width)
        if not value.fired and out.lock_previous and previous is not None \
                and out.name in previous:
            value = Value(previous[out.name], False, value.mode, value.defuzzifier, value.scale)
        if out.lock_range:
            value = Value(min(max(value.value, lo), hi), value.fired, value.mode,
                          value.defuzzifier, value.scale)
        if previous is not None:
            previous[out.name] = value.value
        return value

    def _mamdani(self, o: dict[str, Any], rules: list[tuple[Fraction, str]], m: Margin,
                 width: Fraction) -> Value:
        base = self.base
        d, mode = o["defuzzifier"], o["mode"]
        live = [(w, t) for w, t in rules if w > 0]
        if not live:
            return Value(o["fallback"], False, mode, d, width)
        terms = {t.name: t for t in o["terms"]}
        if mode == "exact":
            area, moment = defuzz.exact_area_moment(o["lo"], o["hi"], o["cuts"],
                                                    [(w, terms[t].mu) for w, t in live],
                                                    base.implication_name, base.aggregation_name)
            if area == 0:
                return Value(o["fallback"], False, mode, d, width)
            return Value(moment / area, True, mode, d, width)
        mu: list[Fraction] = []
        for i in range(len(o["xs"])):
            acc = ZERO
            for w, t in live:
                col = o["samples"][t][i]
                if col == 0:
                    continue
                v = tame(base.implication(w, col, m))
                acc = v if acc == 0 else tame(base.aggregation(acc, v, m))
            mu.append(acc)
        value = defuzz.sampled(d, o["xs"], mu, m)
        if value is None:
            return Value(o["fallback"], False, mode, d, width)
        return Value(value, True, mode, d, width)
