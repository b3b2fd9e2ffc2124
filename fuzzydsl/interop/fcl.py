"""IEC 61131-7 Fuzzy Control Language (``.fcl``): import and export.

A function block declares its variables, fuzzifies the inputs, defuzzifies the outputs and holds
rule blocks::

    FUNCTION_BLOCK tipper
    VAR_INPUT  service : REAL; END_VAR
    VAR_OUTPUT tip : REAL; END_VAR
    FUZZIFY service
        RANGE := (0 .. 10);
        TERM poor := (0, 1) (4, 0);
        TERM good := trian 1 5 9;
    END_FUZZIFY
    DEFUZZIFY tip
        RANGE := (0 .. 30);
        TERM cheap := trian 0 5 10;
        METHOD : COG;  DEFAULT := 15;
    END_DEFUZZIFY
    RULEBLOCK rules
        AND : MIN;  ACT : MIN;  ACCU : MAX;
        RULE 1 : IF service IS poor THEN tip IS cheap WITH 0.5;
    END_RULEBLOCK
    END_FUNCTION_BLOCK

The reader is hand-written (a tokenizer with positions and a recursive-descent parser), so every
error names the line and column in the ``.fcl`` file. It reads the standard and the two dialects
in use: jFuzzyLogic's shaped terms (``trian``, ``trape``, ``gauss``, ``gbell``, ``sigm``) and
fuzzylite's (its term classes ``Triangle`` … ``Linear``, hedges, ``ENABLED``, ``ACCU`` in
``DEFUZZIFY``, rules without ``;``). Keywords are case-insensitive, names are not. Comments:
``(* *)``, ``/* */``, ``//``.

Vocabulary: AND MIN PROD BDIF DPROD/DMIN EPROD HPROD/HAMACHER NMIN/NIPMIN; OR MAX ASUM/PROBOR BSUM
DSUM/DMAX ESUM/EINSTEIN HSUM NMAX/NIPMAX; ACT any of the AND names; ACCU MAX BSUM ASUM/PROBOR SUM
DSUM ESUM HSUM NMAX (NSUM, a normalised sum, is refused); METHOD COG → centroid, COGS →
weighted_average over singletons, COA/BIS → bisector, MM/MOM → mom, LM/SOM → som, RM/LOM → lom,
WTAVG / WTSUM → weighted_average / weighted_sum; a numeric term of an output is a singleton
(Sugeno constant), of an input a ``singleton``. ``DEFAULT := NC`` (keep the previous value) and
``nan`` are LOST; ``AND`` binds tighter than ``OR`` (IEC and fuzzylite; jFuzzyLogic reads a
mixed chain left to right, so the exporter always parenthesises).

Semantics: IEC's COG is the integral, so an imported output takes the exact centroid where the
engine has one (else the language's 101 samples: LOST). FCL says nothing about inputs outside
RANGE; ours clamps (a NOTE when that changes a degree).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

from ..errors import FuzzyError, FuzzySyntaxError, FuzzyValueError, Span
from ..model import (And, Consequent, Expression, Is, Not, Or, Rule, Settings, System, Term,
                     Variable, span_of)
from .common import (LOST, NOTE, Exported, Imported, Loss, Namer, UnsupportedError,
                      Positions, clamp_is_invisible, num, unclamped_note)

TNORMS = {"MIN": "min", "PROD": "prod", "BDIF": "bounded_difference", "DPROD": "drastic_product",
          "DMIN": "drastic_product", "EPROD": "einstein_product", "HPROD": "hamacher_product",
          "HAMACHER": "hamacher_product", "NMIN": "nilpotent_minimum",
          "NIPMIN": "nilpotent_minimum"}
SNORMS = {"MAX": "max", "ASUM": "probor", "PROBOR": "probor", "BSUM": "bounded_sum",
          "DSUM": "drastic_sum", "DMAX": "drastic_sum", "ESUM": "einstein_sum",
          "EINSTEIN": "einstein_sum", "HSUM": "hamacher_sum", "NMAX": "nilpotent_maximum",
          "NIPMAX": "nilpotent_maximum"}
ACCUS = {**SNORMS, "SUM": "sum"}
METHODS = {"COG": "centroid", "COGS": "weighted_average", "COA": "bisector", "BIS": "bisector",
           "MM": "mom", "MOM": "mom", "LM": "som", "SOM": "som", "RM": "lom", "LOM": "lom",
           "WTAVG": "weighted_average", "WEIGHTEDAVERAGE": "weighted_average",
           "WTSUM": "weighted_sum", "WEIGHTEDSUM": "weighted_sum"}
TNORM_OUT = {"min": "MIN", "prod": "PROD", "bounded_difference": "BDIF",
             "drastic_product": "DPROD", "einstein_product": "EPROD",
             "hamacher_product": "HPROD", "nilpotent_minimum": "NMIN"}
SNORM_OUT = {"max": "MAX", "probor": "ASUM", "bounded_sum": "BSUM", "drastic_sum": "DSUM",
             "einstein_sum": "ESUM", "hamacher_sum": "HSUM", "nilpotent_maximum": "NMAX",
             "sum": "SUM"}
METHOD_OUT = {"centroid": "COG", "bisector": "COA", "mom": "MM", "som": "LM", "lom": "RM",
              "weighted_average": "COGS", "weighted_sum": "WTSUM"}

# jFuzzyLogic's shaped terms (case-insensitive): name → (our shape, count, parameter mapping)
JFL_SHAPES: dict[str, tuple[str, int, Any]] = {
    "trian": ("triangle", 3, lambda p: p),
    "trape": ("trapezoid", 4, lambda p: p),
    "gauss": ("gaussian", 2, lambda p: p),
    "gbell": ("bell", 3, lambda p: (p[2], p[0], p[1])),  # gbell a b mean
    "sigm": ("sigmoid", 2, lambda p: (p[1], p[0])),  # sigm gain center
}
# fuzzylite's term classes (case-sensitive), parameters 1:1 with ours
FL_SHAPES = {"Triangle": ("triangle", 3), "Trapezoid": ("trapezoid", 4),
             "Rectangle": ("rectangle", 2), "Ramp": ("ramp", 2), "Gaussian": ("gaussian", 2),
             "GaussianProduct": ("gaussian2", 4), "Bell": ("bell", 3), "Sigmoid": ("sigmoid", 2),
             "SigmoidDifference": ("sigmoid_difference", 4),
             "SigmoidProduct": ("sigmoid_product", 4), "SShape": ("s_shape", 2),
             "ZShape": ("z_shape", 2), "PiShape": ("pi_shape", 4), "Cosine": ("cosine", 2),
             "Spike": ("spike", 2), "Constant": ("constant", 1), "Linear": ("linear", -1)}
HEDGES = ("very", "somewhat", "extremely", "seldom", "any")

_TOKEN = re.compile(r"""
    (?P<ws>\s+)
  | (?P<comment>\(\*.*?\*\)|/\*.*?\*/|//[^\n\r\x0b\x0c\x1c-\x1e\x85\u2028\u2029]*)
  | (?P<number>[+-]?(?:\d+(?:\.\d+)?|\.\d+)(?:[eE][+-]?\d+)?(?![A-Za-z_]))
  | (?P<name>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<sym>:=|\.\.|[:;(),|])
""", re.VERBOSE | re.DOTALL)
_BLOCK_NAME = re.compile(r"[ \t]*([^\s(/]+)")


@dataclass
class _Tok:
    kind: str  # number, name, sym, eof
    text: str
    span: Span

    @property
    def upper(self) -> str:
        return self.text.upper()


def _tokens(text: str, comments: list[_Tok] | None = None) -> list[_Tok]:
    out: list[_Tok] = []
    where = Positions(text)
    pos = 0
    while pos < len(text):
        if out and out[-1].upper == "FUNCTION_BLOCK" and text[pos] in " \t" \
                and where.at(pos)[0] == out[-1].span.line:
            # fuzzylite writes block names such as Sugeno-Tip-Calculator: the rest of the line
            m = _BLOCK_NAME.match(text, pos)
            if m:
                out.append(_Tok("name", m.group(1), where.span(m.start(1), m.end(1))))
                pos = m.end()
                continue
        m = _TOKEN.match(text, pos)
        if m and m.lastgroup == "sym" and text.startswith(("(*", "/*"), pos):
            m = None  # an opening comment whose closing never comes
        if not m:
            ch = text[pos]
            if text.startswith("(*", pos) or text.startswith("/*", pos):
                raise FuzzySyntaxError("a comment is never closed", where.span(pos, pos + 2))
            raise FuzzySyntaxError(f"unexpected character {ch!r}", where.span(pos, pos + 1))
        kind = m.lastgroup or ""
        if kind not in ("ws", "comment"):
            out.append(_Tok(kind, m.group(), where.span(pos, m.end())))
        elif kind == "comment" and comments is not None:
            comments.append(_Tok(kind, m.group(), where.span(pos, m.end())))
        pos = m.end()
    out.append(_Tok("eof", "", where.span(pos, pos + 1)))
    return out


def loads(text: str, path: str | None = None) -> Imported:
    """Read ``.fcl`` text into a model; errors carry the line and column in the ``.fcl`` file."""
    try:
        return _Parser(text).read()
    except FuzzyError as err:
        raise err.located(path, text) from None


@dataclass
class _Var:
    kind: str
    raw: str
    name: str
    span: Span
    low: float | None = None
    high: float | None = None
    range_span: Span | None = None
    terms: list[Term] | None = None
    term_map: dict[str, str] | None = None
    block_span: Span | None = None
    method: tuple[str, Span] | None = None
    default: tuple[float, Span] | None = None
    accu: tuple[str, Span] | None = None
    unit: str | None = None


class _Parser:
    def __init__(self, text: str) -> None:
        self.text = text
        self.comments: list[_Tok] = []
        self.toks = _tokens(text, self.comments)
        self.i = 0
        self.losses: list[Loss] = []
        self.namer = Namer(self.losses)
        self.vars: dict[str, _Var] = {}
        self.settings: dict[str, tuple[str, Span]] = {}

    # -- token helpers --

    @property
    def tok(self) -> _Tok:
        return self.toks[self.i]

    def next(self) -> _Tok:
        t = self.toks[self.i]
        if t.kind != "eof":
            self.i += 1
        return t

    def at(self, *words: str) -> bool:
        return self.tok.kind == "name" and self.tok.upper in words

    def expect_word(self, *words: str) -> _Tok:
        if not self.at(*words):
            raise self.error(" or ".join(repr(w) for w in words))
        return self.next()

    def expect_sym(self, sym: str) -> _Tok:
        if not (self.tok.kind == "sym" and self.tok.text == sym):
            raise self.error(f"'{sym}'")
        return self.next()

    def accept_sym(self, sym: str) -> bool:
        if self.tok.kind == "sym" and self.tok.text == sym:
            self.next()
            return True
        return False

    def expect_name(self, what: str = "a name") -> _Tok:
        if self.tok.kind != "name":
            raise self.error(what)
        return self.next()

    def number(self, what: str = "a number") -> tuple[float, Span]:
        t = self.tok
        if t.kind == "number" or (t.kind == "name" and t.text.lower() in ("nan", "inf")):
            self.next()
            return float(t.text), t.span
        raise self.error(what)

    def error(self, expected: str) -> FuzzySyntaxError:
        t = self.tok
        found = "the end of the file" if t.kind == "eof" else f"'{t.text}'"
        return FuzzySyntaxError(f"expected {expected}, found {found}", t.span)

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
        return self._build(name, head.span, [r for r, _ in rules])

    def _declarations(self) -> None:
        kind = "input" if self.next().upper == "VAR_INPUT" else "output"
        while not self.at("END_VAR"):
            t = self.expect_name("a variable name or END_VAR")
            self.expect_sym(":")
            self.expect_word("REAL")
            semi = self.expect_sym(";")
            if t.text in self.vars:
                raise FuzzyValueError(f"'{t.text}' is declared twice", t.span)
            v = _Var(kind, t.text, self.namer(t.text, [x.name for x in self.vars.values()], kind,
                                              t.span), t.span)
            self.vars[t.text] = v
            for c in self.comments:  # our exporter's "(* unit: V *)"
                m = re.fullmatch(r"\(\*\s*unit:\s*(.*?)\s*\*\)", c.text, re.DOTALL)
                if m and c.span.line == semi.span.line and c.span.start > semi.span.start:
                    v.unit = m.group(1)
            if self.at("RANGE"):
                self._range(v)
        self.next()

    def _range(self, v: _Var) -> None:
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

    def _lock(self, v: _Var) -> None:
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

    def _default(self, v: _Var) -> None:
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

    def _term(self, v: _Var) -> None:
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

    def _membership(self, v: _Var) -> tuple[str, list[float]]:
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

    # -- the model --

    def _build(self, name: str, span: Span, rules: list[Rule]) -> Imported:
        from ..ir import exact_obstacle

        inputs, outputs = [], []
        for v in self.vars.values():
            if v.terms is None:
                raise FuzzyValueError(f"'{v.raw}' is declared but never "
                                      f"{'FUZZIFY' if v.kind == 'input' else 'DEFUZZIFY'}'d",
                                      v.span)
            if not v.terms:
                raise UnsupportedError(f"'{v.raw}' has no terms", v.block_span or v.span)
            if v.low is None or v.high is None:
                v.low, v.high = self._infer_range(v)
            attrs: dict[str, Any] = {}
            if v.kind == "output":
                if v.default is not None:
                    attrs["default"], attrs["default_span"] = v.default
                if v.method is None:
                    sugeno = v.terms[0].is_sugeno
                    v.method = ("weighted_average" if sugeno else "centroid", v.block_span or v.span)
                    self.losses.append(Loss(f"'{v.raw}' has no METHOD; {v.method[0]} is assumed",
                                            v.block_span, NOTE))
            var = Variable(kind=v.kind, name=v.name, low=v.low, high=v.high,
                           terms=tuple(v.terms), unit=v.unit, span=v.block_span or v.span, name_span=v.span,
                           range_span=v.range_span or v.span, **attrs)
            (inputs if v.kind == "input" else outputs).append((var, v))
        if not outputs:
            raise FuzzyValueError("the function block has no output", span)
        accu = self.settings.get("ACCU")
        accus = {v.accu[0] for _, v in outputs if v.accu is not None and not v.terms[0].is_sugeno}
        if accu is not None:
            accus.add(accu[0])
        if len(accus) > 1:
            raise UnsupportedError("the outputs accumulate with different ACCU operators; a .fz "
                                   "system has one", next(v.accu[1] for _, v in outputs if v.accu))
        mamdani = [(o, v) for o, v in outputs if not o.is_sugeno]
        first = (mamdani or outputs)[0][1]
        assert first.method is not None
        system_defuzz = first.method[0]
        outs = []
        for o, v in outputs:
            assert v.method is not None
            d, dspan = v.method
            if o.is_sugeno and d not in ("weighted_average", "weighted_sum"):
                raise UnsupportedError(f"METHOD {d} needs membership functions; '{v.raw}' has "
                                       "singletons", dspan)
            if not o.is_sugeno and d in ("weighted_average", "weighted_sum"):
                raise UnsupportedError(f"'{v.raw}': METHOD {METHOD_OUT[d]} needs singleton terms",
                                       dspan)
            if o.is_sugeno and system_defuzz not in ("weighted_average", "weighted_sum") \
                    and d == "weighted_average":
                d = system_defuzz
            outs.append(o.model_copy(update={"defuzzifier": None if d == system_defuzz else d}))
        st = self.settings
        settings = Settings(and_=st["AND"][0] if "AND" in st else "min",
                            or_=st["OR"][0] if "OR" in st else "max",
                            implication=st["ACT"][0] if "ACT" in st else "min",
                            aggregation=accus.pop() if accus else "max",
                            defuzzifier=system_defuzz)
        system = System(name=name, doc=self.doc, settings=settings, inputs=tuple(i for i, _ in inputs),
                        outputs=tuple(outs), rules=tuple(rules), span=span, name_span=span)
        for o in system.outputs:
            if not o.is_sugeno and exact_obstacle(system, o) is not None:
                self.losses.append(Loss(
                    f"output '{o.name}': FCL's {system.defuzzifier_of(o)} is an integral; "
                    f"fuzzydsl samples it at 101 points here ({exact_obstacle(system, o)})",
                    o.span, LOST))
        for v in system.inputs:
            if not clamp_is_invisible(v):
                self.losses.append(unclamped_note(v, "an FCL engine", v.span))
        return Imported(system, self.losses)

    def _infer_range(self, v: _Var) -> tuple[float, float]:
        xs: list[float] = []
        assert v.terms is not None
        for t in v.terms:
            if t.shape == "points":
                xs += list(t.params[0::2])
            elif t.shape in ("triangle", "trapezoid", "singleton", "constant", "rectangle"):
                xs += list(t.params)
            else:
                raise UnsupportedError(f"'{v.raw}' has no RANGE and its '{t.shape}' term does "
                                       "not bound one: add RANGE := (low .. high);",
                                       v.block_span or v.span)
        lo, hi = min(xs), max(xs)
        if not lo < hi:
            raise UnsupportedError(f"'{v.raw}' has no RANGE and its terms span no interval",
                                   v.block_span or v.span)
        self.losses.append(Loss(f"'{v.raw}' has no RANGE; [{num(lo)}, {num(hi)}] is taken from "
                                "its terms", v.block_span, NOTE))
        return lo, hi


# --- export ------------------------------------------------------------------------------------


def dumps(system: System) -> Exported:
    """The model as FCL text; raises UnsupportedError (at the .fz span) for what FCL cannot say."""
    from ..ir import exact_obstacle

    s, st = system, system.settings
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
        accu = SNORM_OUT[st.aggregation]
    out.append("RULEBLOCK rules")
    out.append(f"    AND : {TNORM_OUT[st.and_]};")
    out.append(f"    OR : {SNORM_OUT[st.or_]};")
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


__all__ = ["loads", "dumps"]
