"""Model -> FuzzyLite Language (FLL) text: ``to_fll`` and ``dumps`` (the same with its losses).

``to_fll(system)`` writes an engine that pyfuzzylite (and fuzzylite C++) evaluates with the same
meaning as our engine, as far as FLL can say it:

- inputs get ``lock-range: true``: fuzzylite does not clamp an out-of-range input unless told to,
  and we clamp by default;
- every output declares its ``default`` (without one, the middle of its range, which is what our
  engine falls back to), so "no rule fired" gives the same number in both;
- Takagi-Sugeno outputs get ``WeightedAverage TakagiSugeno`` / ``WeightedSum TakagiSugeno`` (with
  ``Automatic`` fuzzylite infers the type from the terms, which is fragile) and ``aggregation:
  none``, so that each rule contributes its own weight (fuzzylite 8 otherwise merges the degrees
  of rules that share a term with the aggregation s-norm before weighting);
- integral defuzzifiers carry a resolution: fuzzylite's is a midpoint rule on ``resolution`` cells.
  Our ``exact`` has no FLL equivalent; it becomes ``resolution`` (argument) or 1000, fuzzylite's
  own default.

What FLL cannot express raises ``FllExportError`` naming the construct: a ``not`` over a compound
expression when ``and``/``or`` are not De Morgan duals, names that FLL would read as hedges or
keywords. A ``singleton(v)`` input term becomes ``Rectangle v v`` (1 exactly at v, as ours).
"""

from __future__ import annotations

from typing import Iterable

from ... import formula
from ...model import exact_obstacle
from ...model import And, Expression, Is, Not, Rule, RuleBlock, System, Variable
from ..common import LOST, NOTE, Exported, Loss, UnsupportedError, num
from .names import (ACTIVATION_NAMES, DEFUZZIFIER_NAMES, EXACT_MARK, DUALS, FUZZYLITE_DEFAULT_RESOLUTION, RESERVED, SHAPE_NAMES,
                    SNORM_NAMES, TNORM_NAMES)
from ...type2.interop import refuse_type2


class FllExportError(ValueError):
    """The system uses something that FLL cannot say with the same meaning."""


def _check_name(name: str, what: str) -> str:
    if name.lower() in RESERVED:
        raise FllExportError(
            f"{what} '{name}' cannot be written in FLL: its rule parser reads '{name}' as a "
            "keyword or hedge; rename it")
    return name


def _one_line(text: str) -> str:
    return " ".join(text.split())


def to_fll(system: System, *, resolution: int | None = None, name: str | None = None) -> str:
    """The system as FLL text (see the module docstring for how each concept maps).

    ``resolution`` overrides every integral defuzzifier's resolution; without it an output uses its
    own sampled resolution, or 1000 where ours is exact.
    """
    s = system.settings
    _no_x(system)
    lines = [f"Engine: {_check_name(name or system.name, 'system')}"]
    if system.doc:
        lines.append(f"  description: {_one_line(system.doc)}")
    for var in system.inputs:
        lines.extend(_input(system, var))
    for var in system.outputs:
        lines.extend(_output(system, var, resolution))
    for index in range(max(1, len(system.blocks))):
        block = system.block(index)
        and_, or_, impl = system.block_ops(index)
        lines += [
            f"RuleBlock: {block.name or ('rules' if index == 0 else f'rules{index + 1}')}",
            f"  enabled: {'true' if block.enabled else 'false'}",
            f"  conjunction: {TNORM_NAMES[and_]}",
            f"  disjunction: {SNORM_NAMES[or_]}",
            f"  implication: {TNORM_NAMES[impl]}",
            f"  activation: {_activation(block)}",
        ]
        for r in system.rules:
            if r.block == index:
                lines.extend(f"  rule: {text}" for text in _rules(system, r))
    return "\n".join(lines) + "\n"


def _activation(block: RuleBlock) -> str:
    cls = ACTIVATION_NAMES[block.activation]
    if block.activation == "threshold":
        return f"{cls} {block.comparison or '>'} {num(block.threshold or 0.0)}"
    if block.activation in ("first", "last"):
        return f"{cls} {block.rules or 1} {num(block.threshold or 0.0)}"
    if block.activation in ("highest", "lowest"):
        return f"{cls} {block.rules or 1}"
    return cls


def _description(var: Variable) -> list[str]:
    """FLL's variable description: the .fz variable's quoted doc string."""
    return [f"  description: {_one_line(var.doc)}"] if var.doc else []


def _input(system: System, var: Variable) -> list[str]:
    mode = var.out_of_range or system.settings.out_of_range
    # 'error' has no FLL form; inside the range it means the same as clamp, outside ours raises.
    lock = "true" if mode == "clamp" else "false  # fuzzydsl: out_of_range error"
    return [f"InputVariable: {_check_name(var.name, 'input')}",
            *_description(var),
            f"  enabled: {'true' if var.enabled else 'false'}",
            f"  range: {num(var.low)} {num(var.high)}",
            f"  lock-range: {lock}",
            *_terms(var)]


def _output(system: System, var: Variable, resolution: int | None) -> list[str]:
    defuzz = system.defuzzifier_of(var)
    if var.is_sugeno or var.is_tsukamoto:
        aggregation = "none"  # each rule weighs its own consequent (see module docstring)
        kind = "TakagiSugeno" if var.is_sugeno else "Tsukamoto"
        defuzzifier = f"{DEFUZZIFIER_NAMES[defuzz]} {kind}"
    else:
        aggregation = SNORM_NAMES[system.settings.aggregation]
        res = resolution or system.resolution_of(var)
        exact = not isinstance(res, int) and exact_obstacle(system, var) is None
        if not isinstance(res, int):
            res = FUZZYLITE_DEFAULT_RESOLUTION
        # fuzzylite reads the midpoint rule; fuzzydsl's reader takes the mark back to exact
        defuzzifier = f"{DEFUZZIFIER_NAMES[defuzz]} {res}" + (
            f"  {EXACT_MARK}" if exact and resolution is None else "")
    if var.default is not None:
        default = num(var.default)
    else:  # our engine's no-rule value without a default: the middle of the range (MATLAB's)
        default = f"{num(0.5 * (var.low + var.high))}  # fuzzydsl: no default declared; mid-range"
    return [f"OutputVariable: {_check_name(var.name, 'output')}",
            *_description(var),
            f"  enabled: {'true' if var.enabled else 'false'}",
            f"  range: {num(var.low)} {num(var.high)}",
            # without lock_range a Sugeno output may leave its range: ours is not clipped
            f"  lock-range: {'true' if var.lock_range else 'false'}",
            f"  aggregation: {aggregation}",
            f"  defuzzifier: {defuzzifier}",
            f"  default: {default}",
            f"  lock-previous: {'true' if var.lock_previous else 'false'}",
            *_terms(var)]


def _no_x(system: System) -> None:
    """fuzzylite's Function reserves 'x' (its own argument): an engine with function terms may
    not have a variable of that name."""
    if any(t.shape == "function" for v in system.inputs + system.outputs for t in v.terms):
        for v in system.inputs + system.outputs:
            if v.name == "x":
                raise UnsupportedError(f"'{v.name}' cannot be written: fuzzylite's Function "
                                       "reserves the name 'x' for its argument, so an engine "
                                       "with function terms may not have a variable called x; "
                                       "rename it", v.name_span)


def _terms(var: Variable) -> Iterable[str]:
    for t in var.terms:
        cls = SHAPE_NAMES.get(t.shape)
        if cls is None:
            raise FllExportError(f"term '{t.name}' of '{var.name}': FLL has no '{t.shape}' shape")
        if t.shape == "function":  # fuzzylite's own infix (no unary minus, no exponents)
            text_ = formula.text(t.formula_tree, fuzzylite=True)
            yield f"  term: {_check_name(t.name, 'term')} Function {text_}"
            continue
        params = (t.params[0], t.params[0]) if t.shape == "singleton" else t.params
        text = [num(p) for p in params]
        if t.shape == "binary":  # fuzzylite's own way to say the direction
            text[1] = "inf" if t.params[1] > t.params[0] else "-inf"
        yield f"  term: {_check_name(t.name, 'term')} {cls} {' '.join(text)}"


def _rules(system: System, rule: Rule) -> list[str]:
    """The rule as FLL rules. fuzzylite carries a consequent's hedges into the consequents after
    it: a hedged consequent goes last; with several, the rule becomes one rule per consequent
    where that means the same (the same antecedent, so the same degree, under general or
    threshold activation; the others count or normalise rules, so splitting would change them)."""
    cons = sorted(rule.consequents, key=lambda c: bool(c.hedges))  # stable: hedged ones last
    groups = [cons]
    if sum(1 for c in cons if c.hedges) > 1:
        activation = system.block(rule.block).activation
        if activation not in ("general", "threshold"):
            raise FllExportError(
                f"rule at line {rule.span.line}: several hedged consequents need one FLL rule "
                f"each (fuzzylite carries a consequent's hedges into the next), which changes "
                f"what activation {activation} counts; give each its own rule")
        groups = [[c] for c in cons]
    ante = _expr(system, rule.antecedent, False, top=True, block=rule.block)
    out = []
    for group in groups:
        text = f"if {ante} then " + " and ".join(
            " ".join([c.variable, "is", *c.hedges, c.term]) for c in group)
        if rule.weight != 1.0:
            text += f" with {num(rule.weight)}"
        out.append(text)
    return out


def _expr(system: System, e: Expression, negate: bool, top: bool = False, block: int = 0) -> str:
    """FLL antecedent text. FLL has ``not`` only as a hedge on one proposition, so a ``not`` over a
    compound is pushed down to the leaves by De Morgan, which is exact only for dual norms."""
    if isinstance(e, Is):
        neg = e.negated != negate  # double negation cancels
        if "any" in e.hedges:
            # fuzzylite reads no term after 'any' (it is 1 whatever the term); hedges written
            # before 'any' still apply to that 1.
            before = e.hedges[: e.hedges.index("any")]
            words = (["not"] if neg else []) + list(before) + ["any"]
        else:
            words = (["not"] if neg else []) + list(e.hedges) + [e.term]
        return f"{e.variable} is {' '.join(words)}"
    if isinstance(e, Not):
        return _expr(system, e.operand, not negate, top, block)
    op = "and" if isinstance(e, And) else "or"
    if negate:
        tnorm, snorm, _ = system.block_ops(block)
        if DUALS.get(tnorm) != snorm:
            raise FllExportError(
                f"FLL writes 'not' only before a term; 'not (... {op} ...)' can be rewritten only "
                f"when 'and = {tnorm}' and 'or = {snorm}' are De Morgan duals "
                f"(e.g. min/max, prod/probor)")
        op = "or" if op == "and" else "and"
    parts = [_expr(system, o, negate, block=block) for o in e.operands]
    # Left-associative and fully parenthesised, as our engine folds n-ary operands; FLL's infix
    # parser then needs no precedence rules.
    text = parts[0]
    for p in parts[1:]:
        text = f"({text} {op} {p})"
    return text[1:-1] if top and text.startswith("(") and len(parts) > 1 else text


def dumps(system: System) -> Exported:
    """``to_fll`` plus what FLL says only approximately, as losses; what it cannot say at all is
    an UnsupportedError at the system."""
    refuse_type2(system, "FLL")  # fuzzylite has no type-2 terms
    try:
        text = to_fll(system)
    except FllExportError as exc:
        raise UnsupportedError(str(exc), system.span) from None
    losses: list[Loss] = []
    for v in system.inputs + system.outputs:
        if v.unit:
            # a unit changes no number: a note, never a reason to refuse
            losses.append(Loss(f"the unit of '{v.name}' ({v.unit}) is dropped: FLL has no units",
                               v.span, NOTE))
    for v in system.inputs:
        if (v.out_of_range or system.settings.out_of_range) == "error":
            losses.append(Loss(f"input '{v.name}': out_of_range = error has no FLL form; fuzzylite "
                               "evaluates an out-of-range value as it is", v.span, NOTE))
    for o in system.outputs:
        if o.default is None:
            losses.append(Loss(f"output '{o.name}' has no default: fuzzylite returns nan where no "
                               "rule fires, fuzzydsl the middle of the range", o.span, LOST))
        if o.is_sugeno or o.is_tsukamoto:
            continue
        res = system.resolution_of(o)
        d = system.defuzzifier_of(o)
        if not isinstance(res, int) and exact_obstacle(system, o) is None:
            losses.append(Loss(f"output '{o.name}': the exact centroid becomes fuzzylite's "
                               f"midpoint rule on {FUZZYLITE_DEFAULT_RESOLUTION} cells (agrees to "
                               "~1e-6 of the range)", o.span, NOTE))
        elif system.settings.sampling == "midpoint" and isinstance(res, int):
            continue  # fuzzylite's own sampling: the same numbers
        else:
            n = res if isinstance(res, int) else 101
            written = res if isinstance(res, int) else FUZZYLITE_DEFAULT_RESOLUTION
            losses.append(Loss(f"output '{o.name}': {d} on {n} points including both ends becomes "
                               f"fuzzylite's {written} midpoints", o.span, LOST))
    return Exported(text, losses)
