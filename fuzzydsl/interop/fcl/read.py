"""FCL text -> model (``loads``): the declarations, FUZZIFY / DEFUZZIFY blocks and RULEBLOCKs of one
FUNCTION_BLOCK; errors carry the line and column in the ``.fcl`` file."""

from __future__ import annotations

import math
import re

from ...errors import FuzzyError, FuzzySyntaxError, FuzzyValueError
from ...model import And, Consequent, Expression, Is, Not, Or, Rule, Span, Term, span_of
from ..common import LOST, Imported, Kind, Loss, Namer, UnsupportedError, num
from .names import ACCUS, FL_SHAPES, HEDGES, JFL_SHAPES, METHODS, SNORMS, TNORMS
from .build import Declared, build
from .tokens import Cursor


def loads(text: str, path: str | None = None) -> Imported:
    """Read ``.fcl`` text into a model; errors carry the line and column in the ``.fcl`` file."""
    try:
        return _Parser(text).read()
    except FuzzyError as err:
        raise err.located(path, text) from None


class _Parser(Cursor):
    def __init__(self, text: str) -> None:
        super().__init__(text)
        self.losses: list[Loss] = []
        self.namer = Namer(self.losses)
        self.vars: dict[str, Declared] = {}
        self.settings: dict[str, tuple[str, Span]] = {}

    # -- the function block --

    def read(self) -> Imported:
        head = self.expect_word("FUNCTION_BLOCK")
        name_span = head.span
        raw_name = "fcl"
        if self.tok.kind == "name" and self.tok.span.line == head.span.line:
            t = self.next()
            raw_name, name_span = t.text, t.span
        name = self.namer(raw_name, (), "function block", name_span)
        self.doc = next((c.text[2:-2].strip() for c in self.comments
                         if c.span.line == head.span.line + 1 and c.text.startswith("(*")), None)
        rules: list[tuple[Rule, Span]] = []
        while not self.at("END_FUNCTION_BLOCK"):
            if self.at("VAR_INPUT", "VAR_OUTPUT"):
                self._declarations()
            elif self.at("FUZZIFY", "DEFUZZIFY"):
                self._fuzzify()
            elif self.at("RULEBLOCK"):
                rules.extend(self._ruleblock())
            else:
                raise self.error("VAR_INPUT, VAR_OUTPUT, FUZZIFY, DEFUZZIFY, RULEBLOCK or "
                                 "END_FUNCTION_BLOCK")
        self.next()
        if self.tok.kind != "eof":
            raise FuzzySyntaxError("only one FUNCTION_BLOCK per file is supported", self.tok.span)
        return build(name, head.span, [r for r, _ in rules], self.vars, self.settings,
                     self.doc, self.losses)

    def _declarations(self) -> None:
        kind: Kind = "input" if self.next().upper == "VAR_INPUT" else "output"
        while not self.at("END_VAR"):
            t = self.expect_name("a variable name or END_VAR")
            self.expect_sym(":")
            self.expect_word("REAL")
            semi = self.expect_sym(";")
            if t.text in self.vars:
                raise FuzzyValueError(f"'{t.text}' is declared twice", t.span)
            v = Declared(kind, t.text, self.namer(t.text, [x.name for x in self.vars.values()], kind,
                                              t.span), t.span)
            self.vars[t.text] = v
            for c in self.comments:  # our exporter's "(* unit: V *)"
                m = re.fullmatch(r"\(\*\s*unit:\s*(.*?)\s*\*\)", c.text, re.DOTALL)
                if m and c.span.line == semi.span.line and c.span.start > semi.span.start:
                    v.unit = m.group(1)
            if self.at("RANGE"):
                self._range(v)
        self.next()

    def _range(self, v: Declared) -> None:
        start = self.next().span
        self.expect_sym(":=")
        self.expect_sym("(")
        lo, _ = self.number()
        self.expect_sym("..")
        hi, end = self.number()
        self.expect_sym(")")
        self.accept_sym(";")
        v.low, v.high = lo, hi
        v.range_span = span_of(Span(start.line, start.column, end.end_line, end.end_column,
                                    start.start, end.end))

    def _fuzzify(self) -> None:
        block = self.next()
        kind = "input" if block.upper == "FUZZIFY" else "output"
        t = self.expect_name("a variable name")
        v = self.vars.get(t.text)
        if v is None:
            raise FuzzyValueError(f"'{t.text}' is not declared in VAR_{kind.upper()}", t.span)
        if v.kind != kind:
            raise FuzzyValueError(f"'{t.text}' is an {v.kind}; {block.text} is for "
                                  f"{kind}s", t.span)
        if v.terms is not None:
            raise FuzzyValueError(f"'{t.text}' is {block.text}'d twice", t.span)
        v.terms, v.term_map, v.block_span = [], {}, t.span
        end = "END_FUZZIFY" if kind == "input" else "END_DEFUZZIFY"
        while not self.at(end):
            if self.at("TERM"):
                self._term(v)
            elif self.at("RANGE"):
                self._range(v)
            elif self.at("ENABLED"):
                self._enabled()
            elif kind == "output" and self.at("METHOD"):
                self.next()
                self.expect_sym(":")
                m = self.expect_name("a defuzzification method")
                if m.upper not in METHODS:
                    raise UnsupportedError(f"METHOD '{m.text}' is not supported; fuzzydsl reads "
                                           f"{', '.join(METHODS)}", m.span)
                self.accept_sym(";")
                v.method = (METHODS[m.upper], m.span)
            elif kind == "output" and self.at("DEFAULT"):
                self._default(v)
            elif kind == "output" and self.at("ACCU"):
                v.accu = self._operator(ACCUS, "ACCU")
            elif self.at("LOCK"):
                self._lock(v)
            else:
                raise self.error(f"TERM, RANGE, {'METHOD, DEFAULT, ACCU, ' if kind == 'output' else ''}"
                                 f"or {end}")
        self.next()

    def _enabled(self) -> None:
        self.next()
        self.expect_sym(":")
        t = self.expect_word("TRUE", "FALSE")
        self.accept_sym(";")
        if t.upper == "FALSE":
            raise UnsupportedError("a disabled block (ENABLED : FALSE) has no fuzzydsl form",
                                   t.span)

    def _lock(self, v: Declared) -> None:
        self.next()
        self.expect_sym(":")
        while True:
            t = self.expect_word("PREVIOUS", "RANGE")
            if t.upper == "PREVIOUS":
                self.losses.append(Loss(f"'{v.raw}': LOCK : PREVIOUS (keep the last value when no "
                                        "rule fires) is dropped; the default is used", t.span, LOST))
            if not self.accept_sym("|"):
                break
        self.accept_sym(";")

    def _default(self, v: Declared) -> None:
        self.next()
        self.expect_sym(":=")
        if self.at("NC"):
            t = self.next()
            self.losses.append(Loss(f"'{v.raw}': DEFAULT := NC (no change) is dropped; the middle "
                                    "of the range is used where no rule fires", t.span, LOST))
        else:
            value, span = self.number("a number or NC")
            if math.isnan(value):
                self.losses.append(Loss(f"'{v.raw}': DEFAULT := nan is dropped; fuzzydsl gives "
                                        "the middle of the range where no rule fires", span, LOST))
            else:
                v.default = (value, span)
            if self.accept_sym("|"):
                t = self.expect_word("NC")
                self.losses.append(Loss(f"'{v.raw}': '| NC' (keep the previous value) is dropped",
                                        t.span, LOST))
        self.accept_sym(";")

    def _operator(self, table: dict[str, str], what: str) -> tuple[str, Span]:
        self.next()
        self.expect_sym(":")
        t = self.expect_name(f"a {what} operator")
        self.accept_sym(";")
        if t.upper not in table:
            if t.upper == "NSUM":
                raise UnsupportedError("NSUM (normalised sum) has no fuzzydsl equivalent", t.span)
            raise UnsupportedError(f"{what} '{t.text}' is not supported; fuzzydsl reads "
                                   f"{', '.join(table)}", t.span)
        return table[t.upper], t.span

    def _term(self, v: Declared) -> None:
        self.next()
        t = self.expect_name("a term name")
        self.expect_sym(":=")
        start = self.tok.span
        shape, params = self._membership(v)
        end = self.toks[self.i - 1].span
        self.accept_sym(";")
        span = span_of(Span(start.line, start.column, end.end_line, end.end_column, start.start,
                            end.end))
        assert v.terms is not None and v.term_map is not None
        if t.text in v.term_map:
            raise FuzzyValueError(f"term '{t.text}' is defined twice in '{v.raw}'", t.span)
        name = self.namer(t.text, [x.name for x in v.terms], f"term of '{v.raw}'", t.span)
        v.term_map[t.text] = name
        v.terms.append(Term(name=name, shape=shape, params=tuple(params), span=span,
                            name_span=t.span))

    def _membership(self, v: Declared) -> tuple[str, list[float]]:
        t = self.tok
        if t.kind == "sym" and t.text == "(":
            params: list[float] = []
            while self.accept_sym("("):
                if self.tok.kind == "name" and self.tok.text.lower() not in ("nan", "inf"):
                    raise UnsupportedError("a point given by a variable name has no fuzzydsl "
                                           "form", self.tok.span)
                x, _ = self.number("the x of a point")
                self.expect_sym(",")
                y, yspan = self.number("the y of a point")
                self.expect_sym(")")
                params += [x, y]
            if len(params) == 2:
                if params[1] != 1.0:
                    raise UnsupportedError("a single point of height other than 1 has no "
                                           "fuzzydsl form", t.span)
                return ("singleton" if v.kind == "input" else "constant"), [params[0]]
            return "points", params
        if t.kind == "number":
            value, _ = self.number()
            return ("singleton" if v.kind == "input" else "constant"), [value]
        if t.kind == "name":
            self.next()
            if t.text in FL_SHAPES:
                shape, count = FL_SHAPES[t.text]
                params = self._numbers()
                if shape == "linear":
                    n = sum(1 for x in self.vars.values() if x.kind == "input")
                    if len(params) == n:
                        params.append(0.0)
                    return shape, params
                if len(params) == count + 1 and params[-1] == 1.0:
                    params = params[:-1]  # fuzzylite's optional height
                if len(params) != count:
                    raise FuzzyValueError(f"{t.text} takes {count} parameters; got "
                                          f"{len(params)}", t.span)
                if shape == "rectangle" and params[0] == params[1]:
                    return "singleton", [params[0]]
                return shape, params
            spec = JFL_SHAPES.get(t.text.lower())
            if spec is not None:
                shape, count, mapping = spec
                params = self._numbers()
                if len(params) != count:
                    raise FuzzyValueError(f"{t.text} takes {count} parameters; got "
                                          f"{len(params)}", t.span)
                return shape, [float(p) for p in mapping(params)]
            raise UnsupportedError(
                f"membership function '{t.text}' is not supported; fuzzydsl reads points, "
                f"singletons, {', '.join(JFL_SHAPES)} and fuzzylite's {', '.join(FL_SHAPES)}",
                t.span)
        raise self.error("a membership function")

    def _numbers(self) -> list[float]:
        out = []
        while self.tok.kind == "number" or (self.tok.kind == "name"
                                            and self.tok.text.lower() in ("nan", "inf")):
            out.append(self.number()[0])
        return out

    # -- rules --

    def _ruleblock(self) -> list[tuple[Rule, Span]]:
        self.next()
        if self.tok.kind == "name" and not self.at("AND", "OR", "ACT", "ACCU", "RULE", "ENABLED",
                                                  "END_RULEBLOCK"):
            self.next()
        rules: list[tuple[Rule, Span]] = []
        while not self.at("END_RULEBLOCK"):
            if self.at("AND", "OR", "ACT"):
                key = self.tok.upper
                op = self._operator(TNORMS if key in ("AND", "ACT") else SNORMS, key)
                prev = self.settings.get(key)
                if prev is not None and prev[0] != op[0]:
                    raise UnsupportedError(f"rule blocks use different {key} operators ({prev[0]} "
                                           f"and {op[0]}); a .fz system has one", op[1])
                self.settings[key] = op
            elif self.at("ACCU"):
                op = self._operator(ACCUS, "ACCU")
                prev = self.settings.get("ACCU")
                if prev is not None and prev[0] != op[0]:
                    raise UnsupportedError("rule blocks use different ACCU operators", op[1])
                self.settings["ACCU"] = op
            elif self.at("ENABLED"):
                self._enabled()
            elif self.at("RULE"):
                rules.append(self._rule())
            else:
                raise self.error("AND, OR, ACT, ACCU, RULE or END_RULEBLOCK")
        self.next()
        return rules

    def _rule(self) -> tuple[Rule, Span]:
        start = self.next().span
        if self.tok.kind in ("name", "number"):
            self.next()
        self.expect_sym(":")
        self.expect_word("IF")
        ante = self._or()
        self.expect_word("THEN")
        cons = [self._consequent()]
        while self.accept_sym(",") or (self.at("AND") and self.next()):
            cons.append(self._consequent())
        weight, wspan = 1.0, start
        if self.at("WITH"):
            self.next()
            weight, wspan = self.number("a weight")
            if not 0.0 <= weight <= 1.0:
                raise FuzzyValueError(f"rule weight must lie in [0, 1]; got {num(weight)}", wspan)
        end = self.toks[self.i - 1].span
        if not self.accept_sym(";") and not self.at("RULE", "END_RULEBLOCK"):
            raise self.error("';'")
        span = span_of(Span(start.line, start.column, end.end_line, end.end_column, start.start,
                            end.end))
        return Rule(antecedent=ante, consequents=tuple(cons), weight=weight, span=span,
                    weight_span=wspan), span

    def _or(self) -> Expression:
        start = self.tok.span
        parts = [self._and()]
        while self.at("OR"):
            self.settings.setdefault("uses_or", ("yes", self.tok.span))
            self.next()
            parts.append(self._and())
        return parts[0] if len(parts) == 1 else Or(operands=tuple(parts), span=start)

    def _and(self) -> Expression:
        start = self.tok.span
        parts = [self._not()]
        while self.at("AND"):
            self.settings.setdefault("uses_and", ("yes", self.tok.span))
            self.next()
            parts.append(self._not())
        return parts[0] if len(parts) == 1 else And(operands=tuple(parts), span=start)

    def _not(self) -> Expression:
        if self.at("NOT"):
            t = self.next()
            return Not(operand=self._not(), span=t.span)
        if self.accept_sym("("):
            e = self._or()
            self.expect_sym(")")
            return e
        vt = self.expect_name("an input variable")
        v = self.vars.get(vt.text)
        if v is None or v.kind != "input":
            what = "an output: rules test inputs" if v else "not a declared input"
            raise FuzzyValueError(f"'{vt.text}' is {what}", vt.span)
        self.expect_word("IS")
        negated = False
        if self.at("NOT"):
            self.next()
            negated = True
        hedges: list[str] = []
        while self.tok.kind == "name" and self.tok.text in HEDGES:
            h = self.next()
            hedges.append(h.text)
            if h.text == "any":
                assert v.terms
                return Is(variable=v.name, term=v.terms[0].name, hedges=tuple(hedges),
                          negated=negated, span=vt.span, variable_span=vt.span, term_span=h.span)
        tt = self.expect_name("a term")
        term = (v.term_map or {}).get(tt.text)
        if term is None:
            raise FuzzyValueError(f"'{vt.text}' has no term '{tt.text}'", tt.span)
        return Is(variable=v.name, term=term, hedges=tuple(hedges), negated=negated,
                  span=vt.span, variable_span=vt.span, term_span=tt.span)

    def _consequent(self) -> Consequent:
        vt = self.expect_name("an output variable")
        v = self.vars.get(vt.text)
        if v is None or v.kind != "output":
            raise FuzzyValueError(f"'{vt.text}' is not a declared output", vt.span)
        self.expect_word("IS")
        if self.tok.kind == "name" and self.tok.text in HEDGES + ("not", "NOT"):
            raise UnsupportedError(f"a hedge on a consequent ('{self.tok.text}') has no fuzzydsl "
                                   "form", self.tok.span)
        tt = self.expect_name("a term")
        term = (v.term_map or {}).get(tt.text)
        if term is None:
            raise FuzzyValueError(f"'{vt.text}' has no term '{tt.text}'", tt.span)
        return Consequent(variable=v.name, term=term, span=tt.span, variable_span=vt.span,
                          term_span=tt.span)
