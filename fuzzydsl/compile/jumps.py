"""Where a system's outputs can jump: what a continuous interpolant (the lookup table) cannot
follow, found from the IR before any table is sampled.

A lookup table interpolates between nodes, so its error near a discontinuity of the engine's
output is up to the size of the jump, however fine the grid, and a sampled error measurement
finds it only if it happens to land beside it. ``static_jumps(system, ir)`` lists every source
the language has:

* an input term that steps: ``singleton`` (1 at one point only), the edges of a ``rectangle``,
  a vertical side of a ``triangle``/``trapezoid``, a vertical step of ``points``, the step of
  ``binary``, a step of a ``function`` term (found by sampling its formula, when it has a
  comparison, rounding, remainder or division) — inside the input's range and read by some
  rule (under an ``any`` hedge a term is not read);
* a discontinuous operator in use: ``drastic_product``/``nilpotent_minimum`` as ``and`` (rules
  with two operands or more) or as the implication (Mamdani outputs), ``drastic_sum``/
  ``nilpotent_maximum`` as ``or`` or as the aggregation (an output concluded by two rules or
  more);
* a defuzzifier whose value moves in steps: ``mom``, ``som``, ``lom`` (the maximum can move from
  one term to another) and ``bisector`` (a sample of the output grid).

The remaining source, an output falling back to its default where no rule fires ("foot
jumps"), depends on where the rules' supports end; ``lut`` finds it on the sampled points
(``foot_jump``).

Each ``Jump`` carries the source span it comes from and, for input terms, the input and the
coordinates of its steps (the error measurement samples them and both sides of them).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from ..ir import IR, MODIFIERS, OP_AND, OP_LOAD, OP_OR, PROGRAM

JUMPY_AND = ("drastic_product", "nilpotent_minimum")
JUMPY_OR = ("drastic_sum", "nilpotent_maximum")
STEPPED_DEFUZZ = ("mom", "som", "lom", "bisector")
ADVICE = "use --target c --mode exact"


@dataclass(frozen=True)
class Jump:
    """One reason the table's error is not bounded by its grid."""

    cause: str
    span: Any = None
    input: int | None = None  # the input whose coordinate steps (input-term jumps)
    at: tuple[float, ...] = field(default=())
    outputs: tuple[str, ...] | None = None  # the outputs affected (None: every output)

    def message(self) -> str:
        return f"{self.cause}; {ADVICE}"


def _read_terms(ir: IR) -> set[tuple[int, int]]:
    """(input, term) pairs whose degree some rule actually reads (not under 'any')."""
    read = set()
    for r in range(ir.n_rules):
        for op, i, t, ch in ir.rule_program(r):
            if op == OP_LOAD and "any" not in [MODIFIERS[k] for k in ir.chain_table[ch] if k]:
                read.add((int(i), int(t)))
    return read


def _steps(shape: str, p: tuple[float, ...]) -> list[float]:
    """Coordinates where the membership function jumps."""
    if shape == "singleton":
        return [p[0]]
    if shape == "rectangle":
        return [p[0], p[1]]
    if shape == "triangle":
        a, b, c = p
        return ([a] if a == b else []) + ([c] if b == c else [])
    if shape == "trapezoid":
        a, b, c, d = p
        return ([a] if a == b else []) + ([d] if c == d else [])
    if shape == "binary":
        return [p[0]]
    if shape == "points":
        xs, ys = p[0::2], p[1::2]
        return [xs[k] for k in range(len(xs) - 1) if xs[k] == xs[k + 1] and ys[k] != ys[k + 1]]
    return []


def _function_steps(key: float, lo: float, hi: float) -> list[float]:
    """Steps of a function term's degree on the universe, found by sampling when its formula
    can jump (``formula.steps``)."""
    from .. import formula
    from ..membership import function

    if not formula.may_jump(formula.lookup(key).root):
        return []
    return formula.steps(lambda x: function(x, key), lo, hi)


def _uses_connective(ir: IR, op_code: int, kind: int) -> bool:
    """Some rule combines two operands or more with this connective."""
    for r in range(ir.n_rules):
        if ir.kind[r] == kind and np.count_nonzero(ir.terms[r] >= 0) >= 2:
            return True
        if ir.kind[r] == PROGRAM:
            if any(op == op_code and a >= 2 for op, a, _, _ in ir.rule_program(r)):
                return True
    return False


def static_jumps(system: Any, ir: IR) -> list[Jump]:
    """Every discontinuity source of the system that the IR shows (module docstring)."""
    from ..ir import AND, OR

    jumps: list[Jump] = []
    read = _read_terms(ir)
    for i, (var, v) in enumerate(zip(system.inputs, ir.inputs)):
        for t, term in enumerate(var.terms):
            if (i, t) not in read:
                continue
            found = (_function_steps(v.term_params(t)[0], v.low, v.high)
                     if v.shape(t) == "function" else _steps(v.shape(t), v.term_params(t)))
            at = tuple(x for x in found
                       if (v.low <= x <= v.high if v.shape(t) == "singleton"
                           else v.low < x < v.high))
            if not at:
                continue
            what = ("is 1 at one point only" if v.shape(t) == "singleton"
                    else "steps at " + ", ".join(f"{x:g}" for x in at))
            jumps.append(Jump(f"{v.shape(t)} input term '{var.name}'.{term.name} {what}: a "
                              "table cannot represent it", term.span, i, at))
    spans = system.settings.spans
    mamdani = [o for o in range(ir.n_outputs) if not ir.outputs[o].sugeno
               and np.any(ir.consequents[:, o] >= 0)]
    if ir.and_ in JUMPY_AND and _uses_connective(ir, OP_AND, AND):
        jumps.append(Jump(f"and = {ir.and_} jumps where a degree reaches "
                          f"{'1' if ir.and_ == 'drastic_product' else 'the threshold a + b = 1'}",
                          spans.get("and")))
    if ir.or_ in JUMPY_OR and _uses_connective(ir, OP_OR, OR):
        jumps.append(Jump(f"or = {ir.or_} jumps where a degree leaves "
                          f"{'0' if ir.or_ == 'drastic_sum' else 'the threshold a + b = 1'}",
                          spans.get("or")))
    names = tuple(ir.outputs[o].name for o in mamdani)
    if ir.implication in JUMPY_AND and mamdani:
        jumps.append(Jump(f"implication = {ir.implication} jumps with the firing strength",
                          spans.get("implication"), outputs=names))
    multi = tuple(ir.outputs[o].name for o in mamdani
                  if np.count_nonzero(ir.consequents[:, o] >= 0) >= 2)
    if ir.aggregation in JUMPY_OR and multi:
        jumps.append(Jump(f"aggregation = {ir.aggregation} jumps where two rules overlap",
                          spans.get("aggregation"), outputs=multi))
    for o in mamdani:
        out, var = ir.outputs[o], system.outputs[o]
        if out.defuzzifier in STEPPED_DEFUZZ:
            how = ("moves in steps of the output's samples" if out.defuzzifier == "bisector"
                   else "jumps where the highest term changes")
            span = var.span if var.defuzzifier else spans.get("defuzzifier", var.name_span)
            jumps.append(Jump(f"the {out.defuzzifier} of output '{var.name}' {how}", span,
                              outputs=(var.name,)))
    return jumps


def foot_jump(system: Any, ir: IR, o: int, fallback: np.ndarray, X: np.ndarray) -> Jump | None:
    """The no-rule jump of output o when the points X (d, N) hold both points where some rule
    fires and points where none does (``fallback``: the engine's flags there), else None. A
    weighted sum whose default is 0 is continuous there (Σ w·z → 0) and is not reported."""
    var, out = system.outputs[o], ir.outputs[o]
    if not (fallback.any() and not fallback.all()):
        return None
    if out.sugeno and out.defuzzifier == "weighted_sum" and out.fallback == 0.0:
        return None
    k = int(np.flatnonzero(fallback)[0])
    where = ", ".join(f"{v.name} = {X[i, k]:.6g}" for i, v in enumerate(system.inputs))
    return Jump(f"no rule fires for output '{var.name}' at {where}: it jumps to its no-rule "
                f"value {out.fallback:g} where the rules' supports end", var.name_span,
                outputs=(var.name,))


def records(found: list[Jump]) -> list[dict[str, Any]]:
    """The jumps as a table's metadata records it (``meta["not_a_bound"]``), one dict each."""
    return [{"cause": j.cause, "line": getattr(j.span, "line", None),
             "column": getattr(j.span, "column", None),
             "outputs": list(j.outputs) if j.outputs is not None else None}
            for j in found]


def refuse_jumps(system: Any, table: Any, bounds: Mapping[str, float]) -> None:
    """``--max-error`` asks for a bound; where an output can jump the table has none (its error
    near the jump is the jump's size on every grid): refuse, at the source of the jump."""
    from .errors import located

    for j in table.jumps:
        hit = [o for o in bounds if j.outputs is None or o in j.outputs]
        if hit:
            raise located(system, f"--max-error cannot be guaranteed for output '{hit[0]}': "
                          f"{j.cause}", j.span, hint=ADVICE)
