"""fuzzylite's rule-by-rule evaluation, for systems the one-pass plans cannot express (see
``System.sequential``): rule blocks in order, each with its own operators and activation method;
rules that test an output (its degree is what earlier rules concluded, aggregated); hedges on
consequents (they modify the activation degree); Tsukamoto outputs; locked outputs.

Every point of a batch is independent here, except through an explicit ``State``: an output
with ``lock_previous`` takes, where no rule fires, the value it had at the point before (the
batch's points in order, then the next call's). The outputs are computed in declaration order, so
that a Takagi-Sugeno formula may read the outputs declared before its own (fuzzylite's ``Function``
reads the engine's variables' values: those defuzzified before it in the same evaluation). The defuzzification is the one-pass engine's:
each (rule, consequent) becomes one "pseudo-rule" whose strength is the hedged degree where the
rule fired and 0 where it did not, and the ordinary output plans reduce those strengths.
"""

from __future__ import annotations

import dataclasses
import operator
from typing import Any, Callable, Mapping

import numpy as np
from numpy.typing import NDArray

from .. import defuzz, norms
from ..errors import FuzzyValueError
from ..ir import IR
from ..membership import evaluate as membership
from ..model import And, Expression, Is, Not, Or, System
from . import tsukamoto
from .outputs import OutputPlan

Array = NDArray[Any]
COMPARE: dict[str, Callable[[Any, Any], Any]] = {
    "<": operator.lt, "<=": operator.le, "==": operator.eq, "!=": operator.ne,
    ">=": operator.ge, ">": operator.gt}


@dataclasses.dataclass
class State:
    """What a stateful system carries between points: each output's previous value (NaN before
    the first). ``Engine.new_state()`` makes one; ``evaluate(..., state=s)`` reads and updates it."""

    previous: dict[str, float]

    def copy(self) -> "State":
        return State(dict(self.previous))


class Sequential:
    """The rule-by-rule plan of one system (see the module docstring)."""

    def __init__(self, system: System, ir: IR, resolution: int | str | None, grid: str) -> None:
        self.system = system
        self.inputs = {v.name: i for i, v in enumerate(system.inputs)}
        self.outputs = {v.name: j for j, v in enumerate(system.outputs)}
        # one pseudo-rule per (rule, consequent), in rule order
        self.pseudo: list[tuple[int, int, int, tuple[str, ...]]] = []  # (rule, output, term, hedges)
        for r, rule in enumerate(system.rules):
            for c in rule.consequents:
                o = self.outputs[c.variable]
                self.pseudo.append((r, o, system.outputs[o].term_names.index(c.term), c.hedges))
        self.of_rule: list[list[int]] = [[] for _ in system.rules]
        for k, (r, _, _, _) in enumerate(self.pseudo):
            self.of_rule[r].append(k)
        consequents = np.full((len(self.pseudo), len(system.outputs)), -1, dtype=np.int32)
        for k, (_, o, t, _) in enumerate(self.pseudo):
            consequents[k, o] = t
        self.aggregation = [("sum" if (o.is_sugeno or o.is_tsukamoto) else system.settings.aggregation)
                            for o in system.outputs]
        self.plans: list[OutputPlan | None] = []
        for o, (out, oir) in enumerate(zip(system.outputs, ir.outputs)):
            if out.is_tsukamoto:
                self.plans.append(None)
                continue
            impls = {system.block_ops(system.rules[r].block)[2]
                     for r, oo, _, _ in self.pseudo if oo == o}
            if len(impls) > 1:
                raise FuzzyValueError(
                    f"output '{out.name}' is concluded by rule blocks with different implications "
                    f"({', '.join(sorted(impls))}); the engine needs one per output", out.span,
                    path=system.path)
            impl = impls.pop() if impls else system.settings.implication
            pir = dataclasses.replace(ir, consequents=consequents, implication=impl,
                                      weights=np.ones(len(self.pseudo)))
            exact, n = oir.exact, oir.resolution
            if resolution == "exact":
                exact = not oir.sugeno
            elif isinstance(resolution, int):
                exact, n = False, resolution
            self.plans.append(OutputPlan(pir, o, oir, exact and not oir.sugeno, n, grid))

    @property
    def n_pseudo(self) -> int:
        return len(self.pseudo)

    # -- one block of points ---------------------------------------------------------------------

    def strengths(self, X: Array) -> tuple[Array, Array]:
        """(pseudo (P, N), rules (n_rules, N)): every (rule, consequent)'s hedged strength where
        the rule fired (0 elsewhere), and every rule's activation degree where it fired."""
        n = X.shape[1]
        system = self.system
        P = np.zeros((len(self.pseudo), n))
        D = np.zeros((len(system.rules), n))
        # per (output, term): the aggregated degree concluded so far (what an output tests)
        acc = [np.zeros((len(o.terms), n)) for o in system.outputs]
        by_block: dict[int, list[int]] = {}
        for r, rule in enumerate(system.rules):
            by_block.setdefault(rule.block, []).append(r)
        for b in sorted(by_block):
            block = system.block(b)
            if not block.enabled:
                continue
            ops = system.block_ops(b)
            rules = by_block[b]
            kind = block.activation

            def degree(r: int) -> Array:
                rule = system.rules[r]
                return rule.weight * self._degree(rule.antecedent, X, acc, ops, n)

            if kind in ("general", "first", "last", "threshold"):
                count = np.zeros(n, dtype=np.int64)
                limit = block.rules or 1
                thr = block.threshold if block.threshold is not None else 0.0
                for r in (reversed(rules) if kind == "last" else rules):
                    d = degree(r)
                    if kind == "general":
                        fire = np.ones(n, dtype=bool)
                    elif kind == "threshold":
                        fire = np.asarray(COMPARE[block.comparison or ">"](d, thr), dtype=bool)
                    else:
                        fire = (count < limit) & (d > 0) & (d >= thr)
                        count += fire
                    self._trigger(r, d, fire, P, D, acc)
                continue
            Dall = np.array([degree(r) for r in rules]).reshape(len(rules), n)
            live = Dall > 0
            if kind == "proportional":
                total = np.sum(np.where(live, Dall, 0.0), axis=0)
                Dall = np.divide(Dall, total, out=np.zeros_like(Dall), where=total > 0)
                chosen = live
            else:  # highest / lowest: the n best of the live rules, ties to the earlier rule
                key = np.where(live, -Dall if kind == "highest" else Dall, np.inf)
                order = np.argsort(key, axis=0, kind="stable")
                rank = np.empty_like(order)
                np.put_along_axis(rank, order, np.arange(len(rules))[:, None], axis=0)
                chosen = live & (rank < (block.rules or 1))
            for i, r in enumerate(rules):
                self._trigger(r, Dall[i], chosen[i], P, D, acc)
        return P, D

    def _trigger(self, r: int, d: Array, fire: Array, P: Array, D: Array,
                 acc: list[Array]) -> None:
        D[r] = np.where(fire, d, 0.0)
        for k in self.of_rule[r]:
            _, o, t, hedges = self.pseudo[k]
            if not self.system.outputs[o].enabled:
                continue
            s = d
            for h in reversed(hedges):
                s = norms.HEDGES[h](s)
            s = np.where(fire, s, 0.0)
            P[k] = s
            agg = norms.AGGREGATIONS[self.aggregation[o]]
            acc[o][t] = np.where(fire, agg(acc[o][t], s), acc[o][t])

    def _degree(self, e: Expression, X: Array, acc: list[Array], ops: tuple[str, str, str],
                n: int) -> Array:
        if isinstance(e, Is):
            return self._literal(e, X, acc, n)
        if isinstance(e, Not):
            return norms.complement(self._degree(e.operand, X, acc, ops, n))
        norm = norms.TNORMS[ops[0]] if isinstance(e, And) else norms.SNORMS[ops[1]]
        assert isinstance(e, (And, Or))
        result = self._degree(e.operands[0], X, acc, ops, n)
        for op in e.operands[1:]:
            result = norm(result, self._degree(op, X, acc, ops, n))
        return np.asarray(result, dtype=float)

    def _literal(self, p: Is, X: Array, acc: list[Array], n: int) -> Array:
        system = self.system
        var = system.variables[p.variable]
        if not var.enabled:
            return np.zeros(n)  # fuzzylite: a disabled variable's propositions are 0
        if "any" in p.hedges:
            mu = np.ones(n)
        elif p.variable in self.inputs:
            t = var.term(p.term)
            mu = np.asarray(membership(t.shape, t.params, X[self.inputs[p.variable]]), dtype=float)
        else:
            o = self.outputs[p.variable]
            # a degree lies in [0, 1]: summed strengths (Takagi-Sugeno, aggregation = sum) may
            # pass 1, and a norm or hedge of such a number is no degree
            mu = np.minimum(acc[o][var.term_names.index(p.term)], 1.0)
        for h in reversed(p.hedges):
            if h != "any":
                mu = norms.HEDGES[h](mu)
        return norms.complement(mu) if p.negated else mu

    # -- outputs ---------------------------------------------------------------------------------

    def output_of(self, o: int, P: Array, X: Array, ws: defuzz.Workspace,
                  seen: Mapping[str, Array]) -> tuple[Array, Array]:
        """(value, fired) of output ``o`` from the pseudo strengths; ``seen``: the values of the
        outputs before it at these points (``finish_one``), which its formulas may read."""
        out, plan = self.system.outputs[o], self.plans[o]
        n = X.shape[1]
        if not out.enabled:
            return np.zeros(n), np.zeros(n, dtype=bool)
        if plan is None:  # Tsukamoto
            W = np.zeros((len(out.terms), n))
            for k, (_, oo, t, _) in enumerate(self.pseudo):
                if oo == o:
                    W[t] += P[k]
            shapes = [(t.shape, t.params) for t in out.terms]
            return tsukamoto.defuzzify(W, shapes, out.low, out.high,
                                       out.defuzzifier == "weighted_sum")
        v, ok = plan.evaluate(P, X, ws, seen)
        return np.array(v, dtype=float), np.array(ok, dtype=bool)

    def finish_one(self, o: int, v: Array, ok: Array, fallback: float,
                   state: State | None) -> tuple[Array, Array, Array]:
        """(value, fell back, seen) of output ``o``, in fuzzylite's order: where no rule fired or
        the value is undefined (NaN: a formula's 0/0, as fuzzylite's), the previous value
        (lock_previous, from the state), else the default; then lock_range clamps. ``seen`` is
        fuzzylite's value, what later formulas read: NaN where the output has none; the value
        reported there is ``fallback`` (the default, else the middle of the range). The state
        keeps ``seen``: NaN until the output had a value."""
        out = self.system.outputs[o]
        ok = ok & ~np.isnan(v)
        v = np.where(ok, v, np.nan)
        if out.lock_previous:
            prev = np.nan if state is None else state.previous.get(out.name, np.nan)
            idx = np.where(ok, np.arange(len(v)), -1)
            idx = np.maximum.accumulate(idx) if len(idx) else idx
            held = np.where(idx >= 0, v[np.maximum(idx, 0)], prev)
            v = np.where(ok, v, held)
        if out.default is not None:
            v = np.where(np.isnan(v), float(out.default), v)
        if out.lock_range:
            v = np.clip(v, out.low, out.high)  # NaN stays NaN
        if state is not None and len(v):
            state.previous[out.name] = float(v[-1])
        return np.where(np.isnan(v), fallback, v), ~ok, v
