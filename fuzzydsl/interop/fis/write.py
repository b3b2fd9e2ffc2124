"""Model -> ``.fis`` text (``dumps``): refuses, naming the construct, what a ``.fis`` cannot say,
and lists what it can say only approximately."""

from __future__ import annotations

from ...model import And, Expression, Is, Not, Rule, Span, System, Term, Variable
from ...type2 import fis as fis2
from ...type2.fou import is_type2
from ..common import (LOST, NOTE, Exported, Loss, UnsupportedError, clamp_is_invisible, num,
                      resampled_difference)
from .names import (AGG_METHODS, AND_METHODS, DUALS, IMP_METHODS, MAMDANI_DEFUZZ, MATLAB_RESOLUTION,
                    OR_METHODS, SUGENO_DEFUZZ)


def dumps(system: System) -> Exported:
    """The model as ``.fis`` text; raises UnsupportedError (at the .fz span) for what a .fis
    cannot say, and lists what it can say only approximately."""
    if system.sequential is not None:
        # MATLAB's FIS has one rule list, every rule fired, outputs never tested, no held
        # values; its negated consequent complements the term, not the rule's degree
        raise UnsupportedError(f"a .fis cannot hold {system.sequential} (fuzzylite's "
                               "vocabulary); convert to .fll, which can", system.span)
    return _Writer(system).write()


class _Writer:
    def __init__(self, system: System) -> None:
        self.s = system
        self.losses: list[Loss] = []

    def write(self) -> Exported:
        s, st = self.s, self.s.settings
        sugeno_flags = {o.is_sugeno for o in s.outputs}
        if len(sugeno_flags) > 1:
            o = next(o for o in s.outputs if o.is_sugeno)
            raise UnsupportedError("a .fis system is either Mamdani or Sugeno; this one mixes "
                                   f"Sugeno output '{o.name}' with Mamdani outputs", o.span)
        sugeno = sugeno_flags == {True}
        defuzz = {s.defuzzifier_of(o) for o in s.outputs}
        if len(defuzz) > 1:
            o = next(o for o in s.outputs if s.defuzzifier_of(o) != s.defuzzifier_of(s.outputs[0]))
            raise UnsupportedError(
                f"a .fis system has one DefuzzMethod; output '{o.name}' uses "
                f"'{s.defuzzifier_of(o)}' and '{s.outputs[0].name}' '{s.defuzzifier_of(s.outputs[0])}'",
                o.span)
        method = defuzz.pop()
        and_m = self._method(st.and_, AND_METHODS, "and", "AndMethod")
        or_m = self._method(st.or_, OR_METHODS, "or", "OrMethod")
        if sugeno:
            imp_m, agg_m = "prod", "sum"  # evalfis' fixed Sugeno operators; ours ignore them too
        else:
            imp_m = self._method(st.implication, IMP_METHODS, "implication", "ImpMethod")
            agg_m = self._method(st.aggregation, AGG_METHODS, "aggregation", "AggMethod")
        dm = {v: k for k, v in {**MAMDANI_DEFUZZ, **SUGENO_DEFUZZ}.items()}[method]

        rule_lines = [line for r in s.rules for line in self._rule(r).split("\n")]
        out: list[str] = []
        if s.doc:
            out.append(f"% description: {' '.join(s.doc.split())}")
        for v in s.inputs + s.outputs:
            if v.unit:
                out.append(f"% unit {v.name}: {v.unit}")
            if v.doc:  # like the units: a comment MATLAB ignores and our importer reads
                out.append(f"% description {v.name}: {' '.join(v.doc.split())}")
        out += ["[System]", f"Name='{self._name(s.name, s.name_span, 'system')}'",
                f"Type='{fis2.type_name(s, sugeno)}'", "Version=2.0",
                f"NumInputs={len(s.inputs)}", f"NumOutputs={len(s.outputs)}",
                f"NumRules={len(rule_lines)}", f"AndMethod='{and_m}'", f"OrMethod='{or_m}'",
                f"ImpMethod='{imp_m}'", f"AggMethod='{agg_m}'", f"DefuzzMethod='{dm}'",
                *fis2.system_type(s, sugeno), ""]
        for i, v in enumerate(s.inputs, 1):
            out += self._variable(f"Input{i}", v)
            mode = v.out_of_range or st.out_of_range
            if mode == "error":
                self.losses.append(Loss(f"input '{v.name}' has out_of_range = error; MATLAB warns "
                                        "and evaluates such a value as it is", v.span, NOTE))
            elif not clamp_is_invisible(v):
                self.losses.append(Loss(f"input '{v.name}': fuzzydsl clamps a value outside "
                                        f"[{num(v.low)}, {num(v.high)}], MATLAB evaluates it as "
                                        "it is; results differ only for such inputs", v.span,
                                        NOTE))
        for i, v in enumerate(s.outputs, 1):
            out += self._variable(f"Output{i}", v)
            self._output_losses(v, method)
        out += ["[Rules]", *rule_lines]
        return Exported("\n".join(out) + "\n", self.losses)

    def _name(self, name: str, span: Span, what: str) -> str:
        if "'" in name:
            raise UnsupportedError(f"{what} name {name!r} contains a quote", span)
        return name

    def _method(self, value: str, table: dict[str, str], what: str, field_name: str) -> str:
        back = {v: k for k, v in table.items()}
        if value not in back:
            raise UnsupportedError(
                f"MATLAB's {field_name} is one of {', '.join(table)}; '{what} = {value}' has no "
                ".fis equivalent", self.s.settings.spans.get(what, self.s.span))
        return back[value]

    def _output_losses(self, v: Variable, method: str) -> None:
        mid = (v.low + v.high) / 2.0
        if v.default is not None and v.default != mid:
            self.losses.append(Loss(
                f"output '{v.name}': default {num(v.default)} is lost; where no rule fires MATLAB "
                f"returns the middle of the range, {num(mid)}", v.default_span, LOST))
        if v.is_sugeno:
            return
        res = self.s.resolution_of(v)
        if res is None and is_type2(self.s):
            res = MATLAB_RESOLUTION  # type-2 outputs are type-reduced on 101 samples, as MATLAB's
        if isinstance(res, int) and self.s.settings.sampling == "midpoint":
            self.losses.append(Loss(
                f"output '{v.name}': sampling = midpoint (the midpoints of {res} cells) becomes "
                f"MATLAB's {MATLAB_RESOLUTION} points including both ends", v.span, LOST))
        elif res != MATLAB_RESOLUTION:
            what = "the exact centroid" if res in (None, "exact") and method == "centroid" else (
                f"{res} samples" if isinstance(res, int) else f"{MATLAB_RESOLUTION} samples")
            if isinstance(res, int) or method == "centroid":
                # a loss: the numbers change (by how much is measured, not guessed); writing
                # 'resolution = 101' in the .fz makes both tools compute the same sums
                if not hasattr(self, "_resampled"):
                    self._resampled = resampled_difference(self.s, MATLAB_RESOLUTION)
                diff = self._resampled.get(v.name)
                size = (f"; on 2000 random inputs the outputs differ by up to {diff:.2g} of the "
                        f"range" if diff is not None else "")
                self.losses.append(Loss(
                    f"output '{v.name}': fuzzydsl uses {what}, a .fis has no resolution and "
                    f"evalfis samples {MATLAB_RESOLUTION} points{size} (write 'resolution "
                    f"{MATLAB_RESOLUTION}' on the output, or pass numPts="
                    f"{res if isinstance(res, int) else 'N'} to evalfis, to match)", v.span, LOST))
        if method in ("som", "lom") and v.low < 0:
            self.losses.append(Loss(
                f"output '{v.name}': MATLAB's {method} picks the maximum of {'smallest' if method == 'som' else 'largest'} "
                "|x|, fuzzydsl's the smallest/largest x; they differ where the maxima lie below 0",
                v.span, LOST))

    def _variable(self, header: str, v: Variable) -> list[str]:
        lines = [f"[{header}]", f"Name='{self._name(v.name, v.name_span, v.kind)}'",
                 f"Range=[{num(v.low)} {num(v.high)}]", f"NumMFs={len(v.terms)}"]
        for i, t in enumerate(v.terms, 1):
            mf, params = self._mf(v, t)
            lower, loss = fis2.lower_vector(self.s, t)  # type-2: [LowerScale LowerLag]
            if loss is not None:
                self.losses.append(Loss(loss, t.span, LOST))
            lines.append(f"MF{i}='{self._name(t.name, t.name_span, 'term')}':'{mf}',"
                         f"[{' '.join(num(p) for p in params)}]{lower}")
        return lines + [""]

    def _mf(self, v: Variable, t: Term) -> tuple[str, tuple[float, ...]]:
        p = t.params
        simple = {"triangle": "trimf", "trapezoid": "trapmf", "s_shape": "smf", "z_shape": "zmf",
                  "pi_shape": "pimf", "constant": "constant", "linear": "linear"}
        if t.shape in simple:
            return simple[t.shape], p
        if t.shape == "gaussian":
            return "gaussmf", (p[1], p[0])
        if t.shape == "gaussian2":
            return "gauss2mf", (p[1], p[0], p[3], p[2])
        if t.shape == "bell":
            return "gbellmf", (p[1], p[2], p[0])
        if t.shape == "sigmoid":
            return "sigmf", (p[1], p[0])
        if t.shape == "sigmoid_difference":
            return "dsigmf", (p[1], p[0], p[2], p[3])
        if t.shape == "sigmoid_product":
            return "psigmf", (p[1], p[0], p[2], p[3])
        if t.shape == "rectangle":
            return "trapmf", (p[0], p[0], p[1], p[1])
        if t.shape == "ramp":
            return ("linsmf", p) if p[0] < p[1] else ("linzmf", (p[1], p[0]))
        if t.shape == "points":
            fit = _points_as_matlab(p)
            if fit:
                return fit
        raise UnsupportedError(
            f"term '{t.name}' of '{v.name}': MATLAB has no membership function for "
            f"{t.shape}({', '.join(num(x) for x in p)})", t.span)

    def _rule(self, rule: Rule) -> str:
        s, st = self.s, self.s.settings
        try:
            conn, lits = _flatten(rule.antecedent, st.and_, st.or_, False)
        except _Mixed:
            # (a and (b or c)) → two rules (a and b), (a and c): exact when 'or' and the
            # aggregation are both max, because every t-norm and implication is monotone, so
            # max over the split rules equals the rule with the max inside.
            if not (st.or_ == "max" and st.aggregation == "max"
                    and not any(o.is_sugeno for o in s.outputs)):
                raise UnsupportedError(
                    "a .fis rule joins all its terms with one connective (AND or OR); this one "
                    "mixes them, and splitting it into several rules is exact only with or = max "
                    "and aggregation = max", rule.antecedent.span) from None
            terms = _dnf(rule.antecedent, st.and_, st.or_, False)
            self.losses.append(Loss(f"a rule mixing and/or is written as {len(terms)} .fis rules "
                                    "(exact: or and aggregation are max)", rule.span, NOTE))
            return "\n".join(self._index_rule(rule, "and", c) for c in terms)
        return self._index_rule(rule, conn, lits)

    def _index_rule(self, rule: Rule, conn: str, lits: list[tuple[Is, bool]]) -> str:
        s = self.s
        index = {v.name: i for i, v in enumerate(s.inputs)}
        ante = [0] * len(s.inputs)
        for lit, neg in lits:
            i = index[lit.variable]
            if ante[i] != 0:
                raise UnsupportedError(f"a .fis rule tests each input once; '{lit.variable}' is "
                                       "tested twice in this rule", lit.span)
            k = s.inputs[i].term_names.index(lit.term) + 1
            ante[i] = -k if neg else k
        cons = [0] * len(s.outputs)
        oindex = {v.name: i for i, v in enumerate(s.outputs)}
        for c in rule.consequents:
            i = oindex[c.variable]
            cons[i] = s.outputs[i].term_names.index(c.term) + 1
        return (f"{' '.join(map(str, ante))}, {' '.join(map(str, cons))} ({num(rule.weight)}) : "
                f"{1 if conn == 'and' else 2}")


def _flatten(e: Expression, tnorm: str, snorm: str, negate: bool
             ) -> tuple[str, list[tuple[Is, bool]]]:
    """The antecedent as one connective over (literal, negated) pairs, or UnsupportedError."""
    if isinstance(e, Is):
        if e.hedges:
            raise UnsupportedError(f"a .fis rule cannot apply the hedge '{e.hedges[0]}'", e.span)
        return "and", [(e, e.negated != negate)]
    if isinstance(e, Not):
        return _flatten(e.operand, tnorm, snorm, not negate)
    op = "and" if isinstance(e, And) else "or"
    if negate:
        if DUALS.get(tnorm) != snorm:
            raise UnsupportedError(
                f"a .fis rule writes 'not' only on one term; 'not (... {op} ...)' can be rewritten "
                f"only when and/or are De Morgan duals (min/max, prod/probor), not "
                f"{tnorm}/{snorm}", e.span)
        op = "or" if op == "and" else "and"
    lits: list[tuple[Is, bool]] = []
    for operand in e.operands:
        sub_op, sub = _flatten(operand, tnorm, snorm, negate)
        if len(sub) > 1 and sub_op != op:
            raise _Mixed()
        lits.extend(sub)
    return op, lits


class _Mixed(Exception):
    """The antecedent mixes and/or (see _dnf)."""


def _dnf(e: Expression, tnorm: str, snorm: str, negate: bool) -> list[list[tuple[Is, bool]]]:
    """The antecedent as an OR of ANDs of (literal, negated), negations pushed to the leaves."""
    if isinstance(e, Is):
        if e.hedges:
            raise UnsupportedError(f"a .fis rule cannot apply the hedge '{e.hedges[0]}'", e.span)
        return [[(e, e.negated != negate)]]
    if isinstance(e, Not):
        return _dnf(e.operand, tnorm, snorm, not negate)
    is_and = isinstance(e, And) != negate
    if negate and DUALS.get(tnorm) != snorm:
        raise UnsupportedError("'not (...)' over a compound needs De Morgan dual and/or",
                               e.span)
    parts = [_dnf(o, tnorm, snorm, negate) for o in e.operands]
    if not is_and:
        return [c for p in parts for c in p]
    out: list[list[tuple[Is, bool]]] = [[]]
    for p in parts:
        out = [a + b for a in out for b in p]
        if len(out) > 256:
            raise UnsupportedError("this rule expands into more than 256 .fis rules", e.span)
    result = []
    for conj in out:
        seen: dict[str, tuple[Is, bool]] = {}
        for lit, neg in conj:
            prev = seen.get(lit.variable)
            if prev is None:
                seen[lit.variable] = (lit, neg)
            elif (prev[0].term, prev[1]) != (lit.term, neg) or tnorm != "min":
                raise UnsupportedError(
                    f"splitting this rule for .fis tests '{lit.variable}' twice in one rule",
                    lit.span)
        result.append(list(seen.values()))
    return result


def _points_as_matlab(p: tuple[float, ...]) -> tuple[str, tuple[float, ...]] | None:
    """points(...) that are exactly a trimf, trapmf, linsmf or linzmf (flat beyond the ends)."""
    xs, ys = list(p[0::2]), list(p[1::2])
    if len(set(xs)) != len(xs):
        return None
    if ys == [0.0, 1.0, 0.0]:
        return "trimf", tuple(xs)
    if ys == [0.0, 1.0, 1.0, 0.0]:
        return "trapmf", tuple(xs)
    if ys == [0.0, 1.0]:
        return "linsmf", tuple(xs)
    if ys == [1.0, 0.0]:
        return "linzmf", tuple(xs)
    return None
