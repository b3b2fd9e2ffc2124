"""Exact mode for systems with fuzzylite's rule-by-rule semantics (``System.sequential``): the
C statements that run ``engine/sequential.py``'s ``Sequential.strengths`` step by step, and the
output side it needs beyond the one-pass blocks (Tsukamoto outputs, held and clamped values).

The strengths are the engine's pseudo-rules, one per (rule, consequent), in C locals ``w<k>``;
the ordinary output blocks (``outputs.py``) reduce them through the engine's own output plans,
whose "rules" are those pseudo-rules. The rule blocks are written out in order, each rule's
degree a C expression of the memberships and of what earlier rules concluded (``acc<o>_<t>``),
with the block's norms and activation method, in the order sequential.py takes them."""

from __future__ import annotations

from typing import Any

from ...model import And, Expression, Is, Not, Or, propositions
from ..errors import CompileError
from ..names import comment_text
from .outputs import Outputs

# the engine's comparisons (sequential.COMPARE) as C operators
COMPARE_C = {"<": "<", "<=": "<=", "==": "==", "!=": "!=", ">=": ">=", ">": ">"}


class SequentialFiring(Outputs):
    """The rule-by-rule firing and the Tsukamoto / lock output code (module docstring)."""

    # -- firing -----------------------------------------------------------------------------------

    def _by_block(self) -> list[tuple[int, list[int]]]:
        """(block, its rules in order) for the enabled blocks, in block order (as strengths())."""
        by: dict[int, list[int]] = {}
        for r, rule in enumerate(self.system.rules):
            by.setdefault(rule.block, []).append(r)
        return [(b, by[b]) for b in sorted(by) if self.system.block(b).enabled]

    def _reads(self) -> tuple[set[tuple[int, int]], set[tuple[int, int]]]:
        """((input, term) memberships, (output, term) degrees) that some literal of an enabled
        block reads: only those are computed (the C must have no unused locals)."""
        s = self.system
        ins = {v.name: i for i, v in enumerate(s.inputs)}
        outs = {v.name: j for j, v in enumerate(s.outputs)}
        mem: set[tuple[int, int]] = set()
        acc: set[tuple[int, int]] = set()
        for _, rules in self._by_block():
            for r in rules:
                for p in propositions(s.rules[r].antecedent):
                    var = s.variables[p.variable]
                    if not var.enabled or "any" in p.hedges:
                        continue
                    key = (ins[p.variable], var.term_names.index(p.term)) if p.variable in ins \
                        else (outs[p.variable], var.term_names.index(p.term))
                    (mem if p.variable in ins else acc).add(key)
        return mem, acc

    def seq_inputs_code(self) -> list[str]:
        """The membership degree of every (input, term) a literal reads."""
        mem, self.seq_acc = self._reads()
        lines = []
        for i, t in sorted(mem):
            term = self.system.inputs[i].terms[t]
            lines.append(f"const {self.real} m{i}_{t} = {self.membership(i, t, f'x{i}')}; "
                         f"/* {comment_text(self.system.inputs[i].name)} is "
                         f"{comment_text(term.name)} */")
        return lines

    def seq_firing_code(self) -> list[str]:
        """Declarations, then every enabled block's rules: degree, activation, trigger."""
        seq = self.seq
        assert seq is not None
        s, n, R = self.system, self.num, self.real
        lines = [f"{R} w{k} = {n(0)}; /* rule {r + 1}, consequent on "
                 f"'{comment_text(s.outputs[o].name)}' */"
                 for k, (r, o, _, _) in enumerate(seq.pseudo) if s.outputs[o].enabled]
        lines += self.seen_decls()
        lines += [f"{R} acc{o}_{t} = {n(0)}; /* what '{comment_text(s.outputs[o].name)}' is "
                  f"{comment_text(s.outputs[o].terms[t].name)} so far */"
                  for o, t in sorted(self.seq_acc)]
        for b, rules in self._by_block():
            block, ops = s.block(b), s.block_ops(b)
            kind = block.activation
            lines.append(f"/* rule block {b + 1}: activation {kind} */")
            if not any(s.outputs[seq.pseudo[k][1]].enabled for r in rules for k in seq.of_rule[r]):
                # it concludes only disabled outputs: nothing it computes is read
                continue
            if kind in ("general", "first", "last", "threshold"):
                limit = block.rules or 1
                thr = block.threshold if block.threshold is not None else 0.0
                if kind in ("first", "last"):
                    lines.append(f"int cnt{b} = 0;")
                for r in (reversed(rules) if kind == "last" else rules):
                    lines.append(f"const {R} d{r} = {self._rule_degree(r, ops)};")
                    if kind == "general":
                        lines += self._trigger(r, f"d{r}", None)
                    elif kind == "threshold":
                        op = COMPARE_C[block.comparison or ">"]
                        lines += self._trigger(r, f"d{r}", f"d{r} {op} {n(thr)}")
                    else:
                        cond = f"cnt{b} < {limit} && d{r} > {n(0)} && d{r} >= {n(thr)}"
                        lines += self._trigger(r, f"d{r}", cond, f"cnt{b}++;")
                continue
            # proportional, highest, lowest: every degree of the block first
            for r in rules:
                lines.append(f"const {R} d{r} = {self._rule_degree(r, ops)};")
            if kind == "proportional":
                lines.append(f"{R} tot{b} = {n(0)};")
                lines += [f"if (d{r} > {n(0)}) tot{b} += d{r};" for r in rules]
                for r in rules:
                    lines.append(f"const {R} p{r} = tot{b} > {n(0)} ? d{r} / tot{b} : {n(0)};")
                    lines += self._trigger(r, f"p{r}", f"d{r} > {n(0)}")
                continue
            # highest / lowest: the n best of the live rules, ties to the earlier rule
            self.needs.add("rank")
            lines.append(f"const {R} db{b}[{len(rules)}] = {{ "
                         + ", ".join(f"d{r}" for r in rules) + " };")
            high = int(kind == "highest")
            for i, r in enumerate(rules):
                cond = (f"d{r} > {n(0)} && fz_rank(db{b}, {len(rules)}, {i}, {high}) < "
                        f"{block.rules or 1}")
                lines += self._trigger(r, f"d{r}", cond)
        return lines

    def _trigger(self, r: int, d: str, cond: str | None, extra: str = "") -> list[str]:
        """Sequential._trigger: each consequent's hedged degree into its pseudo strength and
        into the degree its output term has so far, where the rule fires."""
        seq = self.seq
        assert seq is not None
        body = [extra] if extra else []
        for k in seq.of_rule[r]:
            _, o, t, hedges = seq.pseudo[k]
            if not self.system.outputs[o].enabled:
                continue
            e = d
            for h in reversed(hedges):
                e = self.hedge(h, e)
            body.append(f"w{k} = {e};")
            if (o, t) in self.seq_acc:
                agg = self.norm("s", seq.aggregation[o], f"acc{o}_{t}", f"w{k}")
                body.append(f"acc{o}_{t} = {agg};")
        if cond is None:
            return body
        if not body:
            return []
        return [f"if ({cond}) {{ {' '.join(body)} }}"]

    def _rule_degree(self, r: int, ops: tuple[str, str, str]) -> str:
        rule = self.system.rules[r]
        e = self._degree(rule.antecedent, ops)
        return e if rule.weight == 1.0 else f"{self.num(rule.weight)} * {e}"

    def _degree(self, e: Expression, ops: tuple[str, str, str]) -> str:
        """Sequential._degree: not is 1 − x (below 1 where x > 0: fz_not), and/or fold the
        block's norms left to right."""
        if isinstance(e, Is):
            return self._literal(e)
        if isinstance(e, Not):
            return self.complement(self._degree(e.operand, ops))
        assert isinstance(e, (And, Or))
        knd, name = ("t", ops[0]) if isinstance(e, And) else ("s", ops[1])
        result = self._degree(e.operands[0], ops)
        for op in e.operands[1:]:
            result = self.norm(knd, name, result, self._degree(op, ops))
        return result

    def _literal(self, p: Is) -> str:
        """Sequential._literal: a disabled variable's proposition is 0; an output's degree is
        what earlier rules concluded, at most 1; the hedges innermost last, then ``not``."""
        s, n, seq = self.system, self.num, self.seq
        assert seq is not None
        var = s.variables[p.variable]
        if not var.enabled:
            return n(0)
        t = var.term_names.index(p.term)
        if "any" in p.hedges:
            mu = n(1)
        elif p.variable in seq.inputs:
            mu = f"m{seq.inputs[p.variable]}_{t}"
        else:
            self.needs.add("f_min")
            mu = f"fz_f_min(acc{seq.outputs[p.variable]}_{t}, {n(1)})"
        for h in reversed(p.hedges):
            if h != "any":
                mu = self.hedge(h, mu)
        return self.complement(mu) if p.negated else mu

    # -- outputs ----------------------------------------------------------------------------------

    def _read_outputs(self) -> set[int]:
        """The outputs some Takagi-Sugeno formula reads (each one declared before the reader)."""
        s = self.system
        names = set().union(*(t.formula_names for out in s.outputs for t in out.terms
                              if t.shape == "function" and t.is_sugeno))
        return {j for j, out in enumerate(s.outputs) if out.name in names}

    def _seen(self, o: int) -> str:
        """Where output o's value as fuzzylite has it (NaN: none) lives once its block ran: the
        state for a held output, else a local ``seen<o>``."""
        var = self.system.outputs[o]
        return f"st->{self.out_cnames[o]}" if var.lock_previous else f"seen{o}"

    def formula_names(self, o: int) -> dict[str, str]:
        names = super().formula_names(o)
        if self.seq is not None:
            names.update({self.system.outputs[j].name: self._seen(j)
                          for j in self._read_outputs() if j < o})
        return names

    def seen_decls(self) -> list[str]:
        """The locals of the read outputs that are not held (the held ones are in the state)."""
        return [f"{self.real} seen{j}; /* '{comment_text(self.system.outputs[j].name)}' as a "
                "formula reads it: NaN where it has no value */"
                for j in sorted(self._read_outputs()) if not self.system.outputs[j].lock_previous]

    def output_block(self, o: int) -> dict[str, Any]:
        if self.seq is None:
            return super().output_block(o)
        var = self.system.outputs[o]
        c = self.out_cnames[o]
        if not var.enabled:  # fuzzylite: a disabled output concludes nothing
            blk: dict[str, Any] = {"o": o, "cname": c, "prefix": f"fz_o{o}", "tables": [],
                                   "levels": [], "kind": "none",
                                   "name_comment": comment_text(var.name)}
        elif var.is_tsukamoto:
            blk = self._tsukamoto_block(o)
        else:
            blk = super().output_block(o)
        n = self.num
        # Sequential.finish_one: without a value (no rule, or NaN) the held value, else the
        # default, else none (NaN: what a formula reads) and the reported fallback
        read = o in self._read_outputs()
        none = n(var.default) if var.default is not None else "NAN"
        blk["fallback"] = (f"st->{c}" if var.lock_previous else none if read
                           else n(self.ir.outputs[o].fallback))
        post = []
        if var.lock_range:  # np.clip: after the held value or the default (NaN stays)
            post += [f"if (out->{c} < {n(var.low)}) out->{c} = {n(var.low)};",
                     f"if (out->{c} > {n(var.high)}) out->{c} = {n(var.high)};"]
        if var.lock_previous:
            post.append(f"st->{c} = out->{c}; /* held where no rule fires next */")
        elif read:
            post.append(f"seen{o} = out->{c};")
        if (var.lock_previous or read) and var.default is None:
            post.append(f"if (isnan(out->{c})) out->{c} = {n(self.ir.outputs[o].fallback)};")
        blk["post"] = post
        return blk

    def _tsukamoto_block(self, o: int) -> dict[str, Any]:
        """tsukamoto.defuzzify: per term the summed pseudo strengths W, each live term's inverse
        at W (a curve's at min(W, 1)), Σ W·z / Σ W (or Σ W·z)."""
        seq = self.seq
        assert seq is not None
        var = self.system.outputs[o]
        n = self.num
        self.where = (f"output '{var.name}'", var.name_span)
        by_term: dict[int, list[int]] = {}
        for k, (_, oo, t, _) in enumerate(seq.pseudo):
            if oo == o:
                by_term.setdefault(t, []).append(k)
        if not by_term:  # no rule concludes it: always its no-rule value
            return {"o": o, "cname": self.out_cnames[o], "prefix": f"fz_o{o}", "tables": [],
                    "name_comment": comment_text(var.name), "kind": "none", "levels": []}
        levels = [f"{self.real} W[{len(var.terms)}];"]
        for t in range(len(var.terms)):
            ks = by_term.get(t)
            levels.append(f"W[{t}] = {' + '.join(f'w{k}' for k in ks) if ks else n(0)};")
        zs = [(t, self._inverse(var.terms[t].shape, var.terms[t].params, f"W[{t}]",
                                var.low, var.high, f"{var.name}'.{var.terms[t].name}"))
              for t in sorted(by_term)]
        self.needs.add("f_min")
        return {"o": o, "cname": self.out_cnames[o], "prefix": f"fz_o{o}", "tables": [],
                "name_comment": comment_text(var.name), "kind": "tsukamoto",
                "levels": levels, "z": zs, "weighted_sum": var.defuzzifier == "weighted_sum"}

    def _inverse(self, shape: str, p: tuple[float, ...], w: str, low: float, high: float,
                 what: str) -> str:
        """tsukamoto.inverse as C: the point where the term's membership is w; an infinite
        point is the end of the universe it tends to."""
        n, R = self.num, self.real
        y = w if shape == "ramp" else f"fz_f_min({w}, {n(1)})"
        sqrt, log = n.fn("sqrt"), n.fn("log")
        if shape == "ramp":
            return f"{n(p[0])} + ({n(p[1])} - {n(p[0])}) * {y}"
        if shape in ("s_shape", "z_shape"):
            sign_lo, sign_hi = ("+", "-") if shape == "s_shape" else ("-", "+")
            lo, hi = (p[0], p[1]) if shape == "s_shape" else (p[1], p[0])
            wd = f"({n(p[1])} - {n(p[0])})"
            return (f"({y} <= {n(0.5)} ? {n(lo)} {sign_lo} {wd} * {sqrt}({y} / {n(2)}) : "
                    f"{n(hi)} {sign_hi} {wd} * {sqrt}(({n(1)} - {y}) / {n(2)}))")
        if shape == "sigmoid":
            self.needs.add("tsuk_inf")
            z = f"{n(p[0])} + {log}({n(1)} / {y} - {n(1)}) / ({n(-p[1])})"
            return f"fz_tsuk_inf(({R})({z}), {n(low)}, {n(high)})"
        if shape == "concave":
            self.needs.add("tsuk_inf")
            z = f"({n(p[0])} - {n(p[1])}) / {y} + {n(2.0)} * {n(p[1])} - {n(p[0])}"
            return f"fz_tsuk_inf(({R})({z}), {n(low)}, {n(high)})"
        raise CompileError(f"cannot generate C for the Tsukamoto inverse of a '{shape}' term "
                           f"('{what})", path=self.system.path)

