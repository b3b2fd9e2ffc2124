"""FLL rule text -> model rules: ``if A then C [with w]``, against the variables a reader has read
(``RuleScope``)."""

from __future__ import annotations

from typing import Protocol

from ...errors import FuzzySyntaxError, FuzzyValueError
from ...model import And, Consequent, Expression, Is, Or, Rule, Span, Variable
from ..common import UnsupportedError
from .lines import number
from .names import HEDGES


class RuleScope(Protocol):
    """What the rule parser needs of the reader: the variables read so far, by name, and the
    FLL name of each variable and term mapped to its model name."""

    inputs: dict[str, Variable]
    outputs: dict[str, Variable]
    var_names: dict[str, str]
    term_names: dict[str, dict[str, str]]


class RuleParser:
    """``if A then C [with w]``: A := or; or := and ('or' and)*; and := atom ('and' atom)*;
    atom := '(' or ')' | var 'is' [not] hedge* (term | 'any')."""

    def __init__(self, toks: list[tuple[str, Span]], reader: RuleScope, span: Span) -> None:
        self.toks, self.r, self.i, self.span = toks, reader, 0, span
        self.needs: dict[str, Span] = {}

    def peek(self) -> str | None:
        return self.toks[self.i][0] if self.i < len(self.toks) else None

    def here(self) -> Span:
        if self.i < len(self.toks):
            return self.toks[self.i][1]
        if not self.toks:  # an empty rule: its (empty) value, just after 'rule:'
            return self.span
        last = self.toks[-1][1]
        return Span(last.end_line, last.end_column, last.end_line, last.end_column + 1)

    def take(self, expected: str | None = None) -> tuple[str, Span]:
        """The next token; ``expected`` is a keyword it must be, or a description (with spaces)."""
        if self.i >= len(self.toks):
            what = f"'{expected}'" if expected and " " not in expected else (expected or "more")
            raise FuzzySyntaxError(f"unexpected end of rule; expected {what}", self.here())
        tok = self.toks[self.i]
        if expected is not None and " " not in expected and tok[0] != expected:
            raise FuzzySyntaxError(f"expected '{expected}', found '{tok[0]}'", tok[1])
        self.i += 1
        return tok

    def rule(self) -> tuple[Rule, dict[str, Span]]:
        self.take("if")
        ante = self.or_()
        self.take("then")
        cons = [self.consequent()]
        weight, wspan = 1.0, self.span
        while self.peek() == "and":
            self.take()
            cons.append(self.consequent())
        # fuzzylite applies a consequent's hedges to the rule's degree and keeps the result for
        # the consequents after it: their hedges, written out, are their own after all earlier
        carried: tuple[str, ...] = ()
        for k, c in enumerate(cons):
            carried = c.hedges + carried
            cons[k] = c.model_copy(update={"hedges": carried})
        if self.peek() == "with":
            self.take()
            w, wspan = self.take("a weight")
            weight = number(w, wspan)
            if not 0.0 <= weight <= 1.0:
                raise FuzzyValueError(f"rule weight must lie in [0, 1]; got {w}", wspan)
        if self.peek() is not None:
            raise FuzzySyntaxError(f"unexpected '{self.peek()}' after the rule", self.here())
        # Takagi-Sugeno and Tsukamoto outputs take the firing degree as it is: no implication
        if any(not (self.r.outputs[c.variable].is_sugeno or self.r.outputs[c.variable].is_tsukamoto)
               for c in cons):
            self.needs.setdefault("implication", self.span)
        return Rule(antecedent=ante, consequents=tuple(cons), weight=weight, span=self.span,
                    weight_span=wspan), self.needs

    def or_(self) -> Expression:
        parts = [self.and_()]
        while self.peek() == "or":
            self.needs.setdefault("disjunction", self.here())
            self.take()
            parts.append(self.and_())
        return parts[0] if len(parts) == 1 else Or(operands=tuple(parts), span=self.span)

    def and_(self) -> Expression:
        parts = [self.atom()]
        while self.peek() == "and":
            self.needs.setdefault("conjunction", self.here())
            self.take()
            parts.append(self.atom())
        return parts[0] if len(parts) == 1 else And(operands=tuple(parts), span=self.span)

    def atom(self) -> Expression:
        if self.peek() == "(":
            self.take()
            e = self.or_()
            self.take(")")
            return e
        raw, vspan = self.take("an input variable")
        name = self.r.var_names.get(raw)
        if name is None or (name not in self.r.inputs and name not in self.r.outputs):
            raise FuzzyValueError(f"'{raw}' is not a variable", vspan)
        self.take("is")
        negated = False
        hedges: list[str] = []
        start = self.here()
        while self.peek() in ("not",) + HEDGES:
            word, span = self.take()
            if word == "not":
                if hedges or negated:
                    raise UnsupportedError("'not' after a hedge (or twice) has no fuzzydsl form; "
                                           "write 'not' first", span)
                negated = True
                continue
            hedges.append(word)
            if word == "any":
                var = self.r.inputs.get(name) or self.r.outputs[name]
                return Is(variable=name, term=var.terms[0].name, hedges=tuple(hedges),
                          negated=negated, span=start, variable_span=vspan, term_span=span)
        raw_term, tspan = self.take("a term")
        term = self.r.term_names[name].get(raw_term)
        if term is None:
            raise FuzzyValueError(f"'{raw}' has no term '{raw_term}'", tspan)
        return Is(variable=name, term=term, hedges=tuple(hedges), negated=negated, span=tspan,
                  variable_span=vspan, term_span=tspan)

    def consequent(self) -> Consequent:
        raw, vspan = self.take("an output variable")
        name = self.r.var_names.get(raw)
        if name is None or name not in self.r.outputs:
            raise FuzzyValueError(f"'{raw}' is not an output variable", vspan)
        self.take("is")
        hedges: list[str] = []
        while self.peek() in ("not",) + HEDGES:
            word, span = self.take()
            if word == "any":
                raise UnsupportedError("'any' on a consequent has no fuzzydsl form", span)
            hedges.append(word)
        raw_term, tspan = self.take("a term")
        term = self.r.term_names[name].get(raw_term)
        if term is None:
            raise FuzzyValueError(f"'{raw}' has no term '{raw_term}'", tspan)
        return Consequent(variable=name, term=term, hedges=tuple(hedges), span=tspan,
                          variable_span=vspan, term_span=tspan)
