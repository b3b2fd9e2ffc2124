"""What the exact fixed-point mode cannot carry, as located refusals.

The exact mode evaluates every membership, norm and the closed-form centroid in integers with a
proven error bound (``fuzzydsl.compile.fixed.bound``). That needs functions that are Lipschitz
and made of + − × only:

* input terms piecewise-linear without an inner jump (gaussians, bells, sigmoids … need ``exp``;
  a vertical edge inside the universe makes μ jump, so one code of rounding moves it by 1);
* hedges ``very``, ``extremely``, ``any`` and ``not`` (``somewhat`` and ``seldom`` take a square
  root whose slope is unbounded at 0);
* ``and``/``or``: min, prod, bounded_difference / max, probor, bounded_sum (the drastic and
  nilpotent norms jump; einstein and hamacher need a division per operation);
* Mamdani outputs with the exact centroid, ``aggregation = max`` and ``implication`` min or prod;
* Takagi-Sugeno outputs (constant/linear terms, not function terms; ``weighted_average`` or ``weighted_sum``) whose
  values stay within ±2^30 output codes (``sugeno``).

Everything else compiles with ``--mode lut``: its table is sampled by the engine, so any shape,
norm or defuzzifier works there, with the table's recorded error plus the proven fixed-point
part.
"""

from __future__ import annotations

import numpy as np

from ...ir import IR
from ...membership import SHAPES
from ...model import System
from ..errors import SourceCompileError, located

FIXED_HEDGES = ("very", "extremely", "any", "not")
FIXED_AND = ("min", "prod", "bounded_difference")
FIXED_OR = ("max", "probor", "bounded_sum")
# what a smooth shape needs beyond + − × ÷ of codes (the default: exp or a power)
_NEEDS = {"arc": "a square root", "semi_ellipse": "a square root",
          "concave": "a division by the input", "function": "a formula evaluated in floating point"}
HINT = "use --mode lut: the table is sampled by the engine and carries any shape and norm"


def exact_refusal(system: System, ir: IR) -> SourceCompileError | None:
    """Why ``--float fixed --mode exact`` cannot compile the system, or None when it can."""
    spans = system.settings.spans
    for key, value, allowed in (("and", ir.and_, FIXED_AND), ("or", ir.or_, FIXED_OR)):
        if value not in allowed:
            return located(system, f"fixed point: {key} = {value} is not one of "
                           f"{', '.join(allowed)} (it jumps or needs a division per operation)",
                           spans.get(key, system.name_span), hint=HINT)
    for v, var in zip(system.inputs, ir.inputs):
        for t, term in enumerate(v.terms):
            shape = SHAPES[term.shape]
            if not shape.piecewise_linear or shape.polyline is None:
                return located(system, f"fixed point: term '{term.name}' of '{v.name}' is "
                               f"{term.shape}, which needs {_NEEDS.get(term.shape, 'exp or a power')}; the exact mode "
                               "evaluates piecewise-linear shapes only", term.span, hint=HINT)
            xs, _ = shape.polyline(var.term_params(t), var.low, var.high)
            if _inner_jump(np.asarray(xs), var.low, var.high):
                return located(system, f"fixed point: term '{term.name}' of '{v.name}' jumps "
                               "inside the universe; a step cannot keep an error bound once "
                               "the input is rounded to a code", term.span, hint=HINT)
    for r, rule in enumerate(system.rules):
        for name in _rule_hedges(ir, r):
            if name not in FIXED_HEDGES:
                return located(system, f"fixed point: hedge '{name}' takes a square root, "
                               "whose slope is unbounded at 0", rule.span, hint=HINT)
    for o, out in enumerate(ir.outputs):
        decl = system.outputs[o]
        why = None
        if out.sugeno:
            why = _sugeno_refusal(ir, o)
        elif out.defuzzifier != "centroid":
            why = f"the {out.defuzzifier} defuzzifier jumps; only the centroid has a bound"
        elif not out.exact:
            why = (f"the engine computes it on {out.resolution} samples; the fixed-point "
                   "centroid is the closed form (write resolution = exact)")
        elif ir.aggregation != "max":
            why = f"aggregation = {ir.aggregation} (the fixed-point centroid needs max)"
        elif ir.implication not in ("min", "prod"):
            why = f"implication = {ir.implication} (the fixed-point centroid needs min or prod)"
        if why is not None:
            # a Sugeno output beyond int32 codes leaves its range, which lut codes cannot hold
            hint = ("narrow the linear terms' slopes or widen the output's range"
                    if out.sugeno and "function term" not in why else HINT)
            return located(system, f"fixed point: output '{decl.name}': {why}", decl.name_span,
                           hint=hint)
    return None


def _sugeno_refusal(ir: IR, o: int) -> str | None:
    from .exact import _rule_errors, _inputs
    from .sugeno import SugenoRange, sugeno_output

    if ir.outputs[o].defuzzifier not in ("weighted_average", "weighted_sum"):
        return f"the {ir.outputs[o].defuzzifier} defuzzifier is not a Takagi-Sugeno mean"
    out = ir.outputs[o]
    fn = [out.term_names[t] for t in range(out.n_terms) if out.shape(t) == "function"]
    if fn:  # z of a formula: no bound on its error in integers
        return (f"function term '{fn[0]}' computes z by a formula, which integers cannot "
                "evaluate with a bound (only constant and linear terms)")
    try:
        sugeno_output(ir, o, _rule_errors(ir, _inputs(ir)[1]))
    except SugenoRange as err:
        return str(err)
    return None


def _inner_jump(xs: np.ndarray, low: float, high: float) -> bool:
    """Two vertices at one x strictly inside the universe (a vertical edge)."""
    same = xs[1:] == xs[:-1]
    return bool(np.any(same & (xs[1:] > low) & (xs[1:] < high)))


def _rule_hedges(ir: IR, r: int) -> list[str]:
    """The modifier names rule r applies to its literals."""
    names: list[str] = []
    for op, _, _, chain in ir.rule_program(r):
        if op == 0:
            names.extend(ir.chain(int(chain)))
    return names
