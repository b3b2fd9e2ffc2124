"""Model -> FCL text (``dumps``); raises UnsupportedError (at the .fz span) for what FCL cannot
say."""

from __future__ import annotations

from ...model import exact_obstacle
from ...model import And, Expression, Is, Not, Or, Span, System, Term, Variable
from ..common import LOST, NOTE, Exported, Loss, UnsupportedError, clamp_is_invisible, num
from .names import FL_SHAPES, HEDGES, METHOD_OUT, SNORM_OUT, TNORM_OUT
from ...type2.interop import refuse_type2


def dumps(system: System) -> Exported:
    """The model as FCL text; raises UnsupportedError (at the .fz span) for what FCL cannot say."""
    refuse_type2(system, "FCL")  # IEC 61131-7 has no type-2 terms
    s, st = system, system.settings
    if s.sequential is not None:
        raise UnsupportedError(f"this FCL writer cannot hold {s.sequential} (fuzzylite's "
                               "vocabulary); convert to .fll, which can", s.span)
    losses: list[Loss] = [Loss(f"the description of '{v.name}' is dropped: FCL has no place for "
                               "it; it changes no number", v.span, NOTE)
                          for v in s.inputs + s.outputs if v.doc]
    for w, what in ((s.name, "system"),):
        _check_name(w, what, s.name_span)
    out = [f"FUNCTION_BLOCK {s.name}"]
    if s.doc:
        out.append(f"(* {s.doc.replace('*)', '* )')} *)")
    out.append("")
    for kind, vars_ in (("VAR_INPUT", s.inputs), ("VAR_OUTPUT", s.outputs)):
        out.append(kind)
        for v in vars_:
            _check_name(v.name, v.kind, v.name_span)
            unit = f" (* unit: {v.unit} *)" if v.unit else ""
            out.append(f"    {v.name} : REAL;{unit}")
        out += ["END_VAR", ""]
    for v in s.inputs:
        out.append(f"FUZZIFY {v.name}")
        out.append(f"    RANGE := ({num(v.low)} .. {num(v.high)});")
        out += [f"    TERM {_check_name(t.name, 'term', t.name_span)} := {_term(v, t, losses)};"
                for t in v.terms]
        out += ["END_FUZZIFY", ""]
        if (v.out_of_range or st.out_of_range) == "error":
            losses.append(Loss(f"input '{v.name}': out_of_range = error has no FCL form", v.span,
                               NOTE))
        elif not clamp_is_invisible(v):
            losses.append(Loss(f"input '{v.name}': FCL does not say that an input outside RANGE "
                               "is clamped (fuzzydsl clamps); results differ only for such inputs",
                               v.span, NOTE))
    for v in s.outputs:
        d = s.defuzzifier_of(v)
        if v.is_sugeno and any(t.shape == "linear" for t in v.terms):
            losses.append(Loss(f"output '{v.name}': linear terms are written in fuzzylite's "
                               "vocabulary (Linear ...); IEC FCL has only singletons", v.span, NOTE))
        out.append(f"DEFUZZIFY {v.name}")
        out.append(f"    RANGE := ({num(v.low)} .. {num(v.high)});")
        out += [f"    TERM {_check_name(t.name, 'term', t.name_span)} := {_term(v, t, losses)};"
                for t in v.terms]
        out.append(f"    METHOD : {METHOD_OUT[d]};")
        default = v.default if v.default is not None else (v.low + v.high) / 2.0
        out.append(f"    DEFAULT := {num(default)};")
        out += ["END_DEFUZZIFY", ""]
        if not v.is_sugeno:
            res = s.resolution_of(v)
            if isinstance(res, int) or exact_obstacle(s, v) is not None:
                n = res if isinstance(res, int) else 101
                losses.append(Loss(f"output '{v.name}': FCL has no resolution (its {METHOD_OUT[d]} "
                                   f"is an integral); fuzzydsl samples {n} points", v.span, LOST))
    if not any(s.outputs) or all(o.is_sugeno for o in s.outputs):
        accu = None
    else:
        accu = SNORM_OUT.get(st.aggregation) or SNORM_OUT['bounded_sum']  # normalized_sum
    out.append("RULEBLOCK rules")
    out.append(f"    AND : {TNORM_OUT[st.and_]};")
    # normalized_sum, (a + b) / max(1, a + b), is min(1, a + b) bit for bit: FCL's BSUM
    out.append(f"    OR : {SNORM_OUT.get(st.or_) or SNORM_OUT['bounded_sum']};")
    out.append(f"    ACT : {TNORM_OUT[st.implication]};")
    if accu:
        out.append(f"    ACCU : {accu};")
    hedged = False
    for i, r in enumerate(s.rules, 1):
        text, h = _expr(r.antecedent, top=True)
        hedged = hedged or h
        cons = ", ".join(f"{c.variable} IS {c.term}" for c in r.consequents)
        weight = f" WITH {num(r.weight)}" if r.weight != 1.0 else ""
        out.append(f"    RULE {i} : IF {text} THEN {cons}{weight};")
    out += ["END_RULEBLOCK", "", "END_FUNCTION_BLOCK"]
    if hedged:
        losses.append(Loss("hedges (very, somewhat, ...) are written as fuzzylite reads them; IEC "
                           "FCL has none", s.span, NOTE))
    return Exported("\n".join(out) + "\n", losses)


_FCL_KEYWORDS = {"IF", "THEN", "IS", "AND", "OR", "NOT", "WITH", "RULE", "TERM", "RANGE", "METHOD",
                 "DEFAULT", "ACCU", "ACT", "REAL", "END_VAR", "VAR_INPUT", "VAR_OUTPUT", "FUZZIFY",
                 "DEFUZZIFY", "RULEBLOCK", "END_RULEBLOCK", "END_FUZZIFY", "END_DEFUZZIFY",
                 "FUNCTION_BLOCK", "END_FUNCTION_BLOCK", "ENABLED", "LOCK", "NC"}


def _check_name(name: str, what: str, span: Span) -> str:
    if name.upper() in _FCL_KEYWORDS or name in HEDGES or name.lower() in ("nan", "inf"):
        raise UnsupportedError(f"{what} '{name}' is an FCL keyword; rename it", span)
    return name


def _term(v: Variable, t: Term, losses: list[Loss]) -> str:
    p = t.params
    n = " ".join(num(x) for x in p)
    if t.shape == "triangle":
        return f"trian {n}"
    if t.shape == "trapezoid":
        return f"trape {n}"
    if t.shape == "gaussian":
        return f"gauss {n}"
    if t.shape == "bell":
        return f"gbell {num(p[1])} {num(p[2])} {num(p[0])}"
    if t.shape == "sigmoid":
        return f"sigm {num(p[1])} {num(p[0])}"
    if t.shape == "points":
        return " ".join(f"({num(x)}, {num(y)})" for x, y in zip(p[0::2], p[1::2]))
    if t.shape in ("singleton", "constant"):
        return num(p[0])
    back = {shape: cls for cls, (shape, _) in FL_SHAPES.items()}
    if t.shape in back:
        return f"{back[t.shape]} {n}"
    raise UnsupportedError(f"term '{t.name}' of '{v.name}': FCL has no {t.shape}", t.span)


def _expr(e: Expression, top: bool = False) -> tuple[str, bool]:
    """FCL antecedent text, every compound operand parenthesised (readers disagree on and/or
    precedence); returns whether a hedge was written."""
    if isinstance(e, Is):
        words = (["NOT"] if e.negated else []) + list(e.hedges)
        if "any" not in e.hedges:
            words.append(e.term)
        else:
            words = (["NOT"] if e.negated else []) + list(e.hedges[: e.hedges.index("any") + 1])
        return f"{e.variable} IS {' '.join(words)}", bool(e.hedges)
    if isinstance(e, Not):
        inner, h = _expr(e.operand)
        if not isinstance(e.operand, (And, Or)):
            inner = f"({inner})"
        return f"NOT {inner}", h
    op = " AND " if isinstance(e, And) else " OR "
    parts = [_expr(o) for o in e.operands]
    text = op.join(p for p, _ in parts)
    return (text if top else f"({text})"), any(h for _, h in parts)
