"""Lark's tree -> model objects: one ``ToModel`` method per grammar rule, each value checked for its
kind, and every error a located ``FuzzyError``."""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass, field
from typing import Any, TypeVar

from lark import Token, Transformer, v_args
from pydantic import BaseModel, ValidationError

from .. import formula
from ..errors import FuzzyNameError, FuzzySyntaxError, FuzzyValueError, did_you_mean
from ..membership import MATLAB_ALIASES
from ..model import (HEDGES, MAX_MAGNITUDE, And, Cell, Consequent, Is, Name, Not, Or, Rule,
                     RuleBlock, Settings, Span, check_resolution, Table, TableRow, Term, Variable, canonical)
from .lexer import KEYWORDS, UNSAFE_CHARACTERS
from .lexer import token_span as _span  # short: it is on nearly every line
from ..type2.fou import lower_from_args
from .partition import PARTITION_SHAPES, PendingTerm

M = TypeVar("M", bound=BaseModel)

SETTING_KEYS = ("and", "or", "implication", "aggregation", "defuzzifier", "resolution",
                "out_of_range", "type_reduction", "sampling")
INPUT_OPTIONS = ("out_of_range", "enabled")
OUTPUT_OPTIONS = ("defuzzifier", "resolution", "enabled", "lock_previous", "lock_range")
FLAGS = ("enabled", "lock_previous", "lock_range")  # options that take true or false
BLOCK_KEYS = ("and", "or", "implication", "activation", "enabled")


def _number(tok: Token) -> float:
    value = float(tok)
    if not math.isfinite(value):
        raise FuzzyValueError(f"number '{tok}' is not finite", _span(tok))
    if abs(value) > MAX_MAGNITUDE:
        raise FuzzyValueError(f"number '{tok}' is too large: numbers must lie within "
                              f"±{MAX_MAGNITUDE:g}", _span(tok),
                              hint="a range this wide cannot be sampled in double precision")
    return value


def _join(first: Any, last: Any) -> Span:
    a, b = _span(first), _span(last)
    return Span(a.line, a.column, b.end_line, b.end_column, a.start, b.end)


class _Call:
    """A parsed ``name(args)`` before it becomes terms."""

    def __init__(self, name: Token, args: list[tuple[str, Any, Any]], span: Span) -> None:
        self.name, self.args, self.span = name, args, span


@dataclass(frozen=True)
class ChainSyntax:
    """An ``import`` or a ``chain`` block as written: ``fuzzydsl.chain`` builds its model (the
    text stage knows no chains; ``parser.parse`` refuses a file that holds one)."""

    kind: str  # "import", "chain", "port", "input", "link", "output"
    span: Span
    data: dict[str, Any] = field(default_factory=dict)


class ToModel(Transformer[Token, Any]):
    """One method per grammar rule; tokens keep their positions for the model's spans."""

    # -- small pieces --

    def range(self, children: list[Token]) -> tuple[float, float, Span]:
        lo, hi = children
        return _number(lo), _number(hi), _join(lo, hi)

    def number(self, children: list[Token]) -> tuple[str, Any, Any]:
        return ("number", _number(children[0]), children[0])

    def word(self, children: list[Token]) -> tuple[str, Any, Any]:
        return ("word", str(children[0]), children[0])

    def keyword(self, children: list[Token]) -> tuple[str, Any, Any]:
        key, val = children
        return ("keyword", (str(key), val), key)

    def string(self, children: list[Token]) -> tuple[str, Any, Any]:
        return ("string", _unquote(children[0]), children[0])

    def pair(self, children: list[Token]) -> tuple[str, Any, Any]:
        x, y = children
        return ("pair", (_number(x), _number(y)), x)

    def keyword_pair(self, children: list[Token]) -> tuple[str, Any, Any]:
        key, x, y = children
        return ("keyword_pair", (str(key), (_number(x), _number(y))), key)

    def keyword_call(self, children: list[Any]) -> tuple[str, Any, Any]:
        key, call = children
        return ("keyword_call", (str(key), call), key)

    @v_args(meta=True)
    def call(self, meta: Any, children: list[Any]) -> _Call:
        name, *args = children
        return _Call(name, [a for a in args if a is not None], _span(meta))

    @v_args(meta=True)
    def term_def(self, meta: Any, children: list[Any]) -> list[Term] | list[PendingTerm]:
        *names, call = children
        for n in names:
            _not_keyword(n)
        if str(call.name) == "partition":
            return _partition(names, call)
        if str(call.name).lower() == "partition":  # keywords ignore case; function names do not
            raise FuzzyNameError(f"'{call.name}' is written 'partition': keywords are "
                                 "case-insensitive, but shape and function names are not",
                                 call.span, hint="write partition(triangle)")
        if len(names) > 1:
            raise FuzzyValueError(
                f"{len(names)} names share one '{call.name}(...)'; only partition(...) makes "
                "several terms", _join(names[0], names[-1]))
        return [_term(names[0], call)]

    @v_args(meta=True)
    def function_def(self, meta: Any, children: list[Any]) -> list[Term]:
        """``name = function(formula)``: the formula's tree as written (fuzzydsl/formula.py)."""
        *names, fn, tree = children
        for n in names:
            _not_keyword(n)
        if len(names) > 1:
            raise FuzzyValueError(f"{len(names)} names share one 'function(...)'; only "
                                  "partition(...) makes several terms", _join(names[0], names[-1]))
        root = formula.build(tree)
        whole = _span(meta)  # from the first name: the term's span starts at 'function'
        a = _span(fn)
        span = Span(a.line, a.column, whole.end_line, whole.end_column, a.start, whole.end)
        return [_build(Term, name=str(names[0]), shape="function", params=(), span=span,
                       name_span=_span(names[0]), formula_tree=root, formula=formula.text(root),
                       formula_span=_span(tree.meta))]

    # -- variables and the system block --

    def unit(self, children: list[Token]) -> tuple[str, Any, Token]:
        tok = children[1]
        text = str(tok)
        if tok.type == "STRING":
            text = _unquote(tok)
        return ("unit", text, tok)

    def default(self, children: list[Token]) -> tuple[str, Any, Token]:
        return ("default", _number(children[1]), children[1])

    def option(self, children: list[Token]) -> tuple[str, Any, Token]:
        return ("option", (children[0], children[1]), children[0])

    @v_args(meta=True)
    def variable(self, meta: Any, children: list[Any]) -> Variable:
        kind_tok, name, doc, (lo, hi, rspan), *rest = children
        _not_keyword(name)
        kind = str(kind_tok).lower()
        attrs: dict[str, Any] = {}
        terms: list[Term] = []
        seen_attr: dict[str, Token] = {}
        for item in rest:
            if isinstance(item, list):
                terms.extend(t.make(lo, hi) if isinstance(t, PendingTerm) else t for t in item)
                continue
            what, value, tok = item
            if what == "option":
                key_tok, val_tok = value
                key = str(key_tok)
                allowed = INPUT_OPTIONS if kind == "input" else OUTPUT_OPTIONS
                if key == "default" or key == "unit":
                    pass
                elif key not in allowed:
                    raise FuzzyNameError(f"unknown {kind} option '{key}'", _span(key_tok),
                                         hint=did_you_mean(key, allowed + ("unit", "default"))
                                         or f"{kind}s take {', '.join(allowed + ('unit', 'default'))}")
                what, value = key, (_flag(key, val_tok) if key in FLAGS
                                    else _option_value(key, val_tok))
            if what == "default" and kind == "input":
                raise FuzzyNameError("only outputs take a 'default'", _span(tok))
            if what in seen_attr:
                raise FuzzyNameError(f"'{what}' is given twice", _span(tok))
            seen_attr[what] = tok
            attrs[what] = value
            if what == "default":
                attrs["default_span"] = _span(tok)
        if doc is not None:
            attrs["doc"] = _unquote(doc)
        return _build(Variable, kind=kind, name=str(name), low=lo, high=hi, terms=tuple(terms),
                      span=_span(meta), name_span=_span(name), range_span=rspan, **attrs)

    def setting_key(self, children: list[Token]) -> Token:
        return children[0]

    def setting(self, children: list[Token]) -> tuple[Token, Token]:
        return children[0], children[1]

    @v_args(meta=True)
    def system(self, meta: Any, children: list[Any]) -> dict[str, Any]:
        _, name, doc, *settings = children
        values: dict[str, Any] = {}
        spans: dict[str, Span] = {}
        for key_tok, val in settings:
            key = str(key_tok).lower()
            if key not in SETTING_KEYS:
                raise FuzzyNameError(f"unknown system setting '{key_tok}'", _span(key_tok),
                                     hint=did_you_mean(key, SETTING_KEYS)
                                     or f"settings are {', '.join(SETTING_KEYS)}")
            if key in spans:
                raise FuzzyNameError(f"setting '{key}' is given twice", _span(key_tok))
            spans[key] = _span(val)
            field = {"and": "and_", "or": "or_"}.get(key, key)
            values[field] = _option_value(key, val)
        settings_model = _build(Settings, spans=spans, **values)
        return {"name": str(name), "doc": _unquote(doc) if doc is not None else None,
                "settings": settings_model, "span": _span(meta), "name_span": _span(name)}

    # -- rules --

    @v_args(meta=True)
    def proposition(self, meta: Any, children: list[Token]) -> Is:
        var, _is, negation, *words = children
        *hedges, term = words
        for h in hedges:
            if str(h).lower() not in HEDGES:
                raise FuzzyNameError(f"unknown hedge '{h}' (or a term name with a space in it)",
                                     _span(h), hint=did_you_mean(str(h), HEDGES)
                                     or f"hedges are {', '.join(HEDGES)}")
        return Is(variable=str(var), term=str(term), hedges=tuple(str(h).lower() for h in hedges),
                  negated=negation is not None, span=_span(meta), variable_span=_span(var),
                  term_span=_span(term))

    @v_args(meta=True)
    def negation(self, meta: Any, children: list[Any]) -> Not:
        return Not(operand=children[1], span=_span(meta))

    @v_args(meta=True)
    def and_expr(self, meta: Any, children: list[Any]) -> And:
        return And(operands=tuple(c for c in children if not isinstance(c, Token)), span=_span(meta))

    @v_args(meta=True)
    def or_expr(self, meta: Any, children: list[Any]) -> Or:
        return Or(operands=tuple(c for c in children if not isinstance(c, Token)), span=_span(meta))

    @v_args(meta=True)
    def consequent(self, meta: Any, children: list[Token]) -> Consequent:
        var, _is, *words = children
        *hedges, term = words
        names = tuple(str(h).lower() for h in hedges)  # as written: the last applies first
        return Consequent(variable=str(var), term=str(term), hedges=names, span=_span(meta),
                          variable_span=_span(var), term_span=_span(term))

    def consequents(self, children: list[Any]) -> tuple[Consequent, ...]:
        return tuple(c for c in children if isinstance(c, Consequent))

    @v_args(meta=True)
    def rule(self, meta: Any, children: list[Any]) -> Rule:
        _if, antecedent, _then, consequents, weight_kw, weight = children
        kwargs: dict[str, Any] = {}
        if weight is not None:
            kwargs = {"weight": _number(weight), "weight_span": _span(weight)}
        return _build(Rule, antecedent=antecedent, consequents=consequents, span=_span(meta),
                      **kwargs)

    @v_args(meta=True)
    def cell(self, meta: Any, children: list[Token]) -> Cell:
        values = tuple(None if t.type == "DASH" else str(t) for t in children)
        return Cell(values=values, span=_span(meta), value_spans=tuple(_span(t) for t in children))

    @v_args(meta=True)
    def row(self, meta: Any, children: list[Any]) -> TableRow:
        label, *cells = children
        return TableRow(term=Name(value=str(label), span=_span(label)), cells=tuple(cells),
                        span=_span(meta))

    def header(self, children: list[Token]) -> tuple[Name, ...]:
        return tuple(Name(value=str(t), span=_span(t)) for t in children)

    @v_args(meta=True)
    def table(self, meta: Any, children: list[Any]) -> Table:
        names = [c for c in children if isinstance(c, Token) and c.type == "NAME"]
        header = next(c for c in children if isinstance(c, tuple))
        rows = tuple(c for c in children if isinstance(c, TableRow))
        has_when = any(isinstance(c, Token) and c.type == "WHEN" for c in children)
        row_var, col_var, *rest = names
        when_var = when_term = None
        if has_when:
            when_var, when_term, *rest = rest
        def name(t: Token) -> Name:
            return Name(value=str(t), span=_span(t))

        return Table(row_variable=name(row_var), column_variable=name(col_var),
                     when_variable=name(when_var) if when_var is not None else None,
                     when_term=name(when_term) if when_term is not None else None,
                     outputs=tuple(name(t) for t in rest), header=header, rows=rows,
                     span=_span(meta))

    @v_args(meta=True)
    def rules(self, meta: Any, children: list[Any]) -> tuple[RuleBlock, bool, list[Rule | Table]]:
        """(the section as a rule block, whether it has settings, its entries): sections make
        rule blocks only when one has settings; a name alone is a label, as it always was."""
        entries = [c for c in children if isinstance(c, (Rule, Table))]
        name = children[1] if len(children) > 1 and isinstance(children[1], Token) \
            and children[1].type == "NAME" else None
        settings = [c for c in children if isinstance(c, tuple)]
        values: dict[str, Any] = {}
        spans: dict[str, Span] = {}
        for key_tok, val in settings:
            key = str(key_tok).lower()
            if key not in BLOCK_KEYS:
                raise FuzzyNameError(f"unknown rule block setting '{key_tok}'", _span(key_tok),
                                     hint=did_you_mean(key, BLOCK_KEYS)
                                     or f"rule blocks take {', '.join(BLOCK_KEYS)}")
            if key in spans:
                raise FuzzyNameError(f"setting '{key}' is given twice", _span(key_tok))
            spans[key] = _span(val) if isinstance(val, Token) else val.span
            if key == "activation":
                values.update(_activation(val))
            elif key == "enabled":
                values["enabled"] = _flag(key, val)
            else:
                values[{"and": "and_", "or": "or_"}.get(key, key)] = _option_value(key, val)
        if name is not None:
            _not_keyword(name)
        return _build(RuleBlock, name=None if name is None else str(name), span=_span(meta),
                      spans=spans, **values), bool(settings), entries

    # -- chains (fuzzydsl/chain/ gives them meaning) --

    @v_args(meta=True)
    def import_stmt(self, meta: Any, children: list[Token]) -> ChainSyntax:
        _import, path, _as, alias = children
        _not_keyword(alias)
        return ChainSyntax("import", _span(meta), {"path": _unquote(path), "path_span": _span(path),
                                                   "alias": str(alias), "alias_span": _span(alias)})

    @v_args(meta=True)
    def port(self, meta: Any, children: list[Token]) -> ChainSyntax:
        system, variable = children
        return ChainSyntax("port", _span(meta), {"system": str(system), "variable": str(variable),
                                                 "system_span": _span(system),
                                                 "variable_span": _span(variable)})

    @v_args(meta=True)
    def chain_input(self, meta: Any, children: list[Any]) -> ChainSyntax:
        _input, name, *ports = children
        _not_keyword(name)
        return ChainSyntax("input", _span(meta), {"name": str(name), "name_span": _span(name),
                                                  "targets": tuple(ports)})

    @v_args(meta=True)
    def chain_link(self, meta: Any, children: list[Any]) -> ChainSyntax:
        source, *targets = children
        return ChainSyntax("link", _span(meta), {"source": source, "targets": tuple(targets)})

    @v_args(meta=True)
    def chain_output(self, meta: Any, children: list[Any]) -> ChainSyntax:
        source, _output, name = children
        _not_keyword(name)
        return ChainSyntax("output", _span(meta), {"source": source, "name": str(name),
                                                   "name_span": _span(name)})

    @v_args(meta=True)
    def chain(self, meta: Any, children: list[Any]) -> ChainSyntax:
        _chain, name, doc, *statements = children
        _not_keyword(name)
        return ChainSyntax("chain", _span(meta), {
            "name": str(name), "name_span": _span(name),
            "doc": _unquote(doc) if doc is not None else None, "statements": tuple(statements)})


def _not_keyword(tok: Token) -> None:
    if str(tok).lower() in KEYWORDS:
        raise FuzzyNameError(f"'{tok}' is a keyword and cannot name a variable or term", _span(tok))


def _unquote(tok: Token) -> str:
    """A string literal's value: Python's escapes (\\n, \\t, \\", \\\\, \\xNN, \\uNNNN,
    \\UNNNNNNNN), refused when malformed or when they make something that is not a Unicode scalar
    value (a lone surrogate \\uD800 cannot be written as UTF-8, so no backend could emit it)."""
    body = str(tok)[1:-1]
    if "\\" in body:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", DeprecationWarning)  # '\\q' stays '\\q'
                body = body.encode("latin-1", "backslashreplace").decode("unicode_escape")
        except UnicodeDecodeError as exc:
            raise FuzzySyntaxError(f"bad escape in string: {exc.reason}", _span(tok),
                                   hint="escapes are \\n, \\t, \\\", \\\\, \\xNN, \\uNNNN and "
                                   "\\UNNNNNNNN; write \\\\ for a backslash") from None
    bad = UNSAFE_CHARACTERS.search(body)  # what the file may not hold, its strings may not make
    if bad is not None:
        ch = bad.group()
        what = ("a lone surrogate, not a Unicode scalar value" if 0xD800 <= ord(ch) <= 0xDFFF
                else "which no .fz file may contain (docs/language.md, 'Lines, whitespace and "
                "strings')")
        raise FuzzyValueError(f"string contains U+{ord(ch):04X}, {what}", _span(tok))
    return body


def _flag(key: str, tok: Any) -> bool:
    if not isinstance(tok, Token) or str(tok).lower() not in ("true", "false"):
        raise FuzzyValueError(f"'{key}' takes true or false", _span(tok) if isinstance(tok, Token)
                              else tok.span)
    return str(tok).lower() == "true"


def _activation(val: Any) -> dict[str, Any]:
    """``activation = general | highest(2) | first(2, 0.5) | threshold(">=", 0.5) | ...``."""
    from ..model import ACTIVATIONS
    if isinstance(val, Token):
        name, args, span = str(val).lower(), [], _span(val)
    else:
        name, args, span = str(val.name).lower(), val.args, val.span
    if name not in ACTIVATIONS:
        raise FuzzyValueError(f"unknown activation '{name}'", span,
                              hint=did_you_mean(name, ACTIVATIONS)
                              or f"activations are {', '.join(ACTIVATIONS)}")
    out: dict[str, Any] = {"activation": name}
    kinds = [a[0] for a in args]
    if name in ("first", "last", "highest", "lowest") and args:
        most = 2 if name in ("first", "last") else 1
        if len(args) > most or any(k != "number" for k in kinds):
            raise FuzzyValueError(f"{name}(rules{', threshold' if most == 2 else ''}) takes "
                                  f"numbers", span)
        if args[0][1] != int(args[0][1]):
            raise FuzzyValueError(f"{name}: the number of rules must be whole", span)
        out["rules"] = int(args[0][1])
        if len(args) == 2:
            out["threshold"] = args[1][1]
    elif name == "threshold":
        if kinds != ["string", "number"]:
            raise FuzzyValueError('threshold takes a comparison and a value: threshold(">=", 0.5)',
                                  span)
        out["comparison"], out["threshold"] = args[0][1], args[1][1]
    elif args:
        raise FuzzyValueError(f"activation {name} takes no parameters", span)
    return out


def _option_value(key: str, tok: Token) -> int | str:
    """A setting's or option's value, checked for its kind (number, name, 'exact')."""
    if key == "resolution":
        if tok.type == "NUMBER":
            number = float(tok)
            if number != int(number) if math.isfinite(number) else True:
                raise FuzzyValueError(f"resolution must be a whole number; got {tok}", _span(tok))
            whole = int(str(tok)) if re.fullmatch(r"[+-]?\d+", str(tok)) else int(number)
            check_resolution(whole, _span(tok))
            return whole
        if str(tok).lower() == "exact":
            return "exact"
        raise FuzzyValueError(f"resolution must be a whole number or 'exact'; got '{tok}'",
                              _span(tok))
    if not isinstance(tok, Token) or tok.type != "NAME":
        raise FuzzyValueError(f"'{key}' takes a name, got {tok if isinstance(tok, Token) else 'a call'}",
                              _span(tok) if isinstance(tok, Token) else tok.span)
    value = canonical(str(tok))
    if key == "sampling" and value not in ("linspace", "midpoint"):
        raise FuzzyValueError(f"sampling must be 'linspace' or 'midpoint'; got '{tok}'", _span(tok),
                              hint=did_you_mean(value, ("linspace", "midpoint")))
    if key == "out_of_range" and value not in ("clamp", "error"):
        raise FuzzyValueError(f"out_of_range must be 'clamp' or 'error'; got '{tok}'", _span(tok),
                              hint=did_you_mean(value, ("clamp", "error")))
    if key == "type_reduction":
        from ..model import TYPE_REDUCTIONS
        if value not in TYPE_REDUCTIONS:
            raise FuzzyValueError(f"unknown type reduction '{tok}'", _span(tok),
                                  hint=did_you_mean(value, TYPE_REDUCTIONS)
                                  or f"type reductions are {', '.join(TYPE_REDUCTIONS)}")
    if key == "defuzzifier":
        from ..model import DEFUZZIFIERS
        if value not in DEFUZZIFIERS:
            raise FuzzyValueError(f"unknown defuzzifier '{tok}'", _span(tok),
                                  hint=did_you_mean(value, DEFUZZIFIERS)
                                  or f"defuzzifiers are {', '.join(DEFUZZIFIERS)}")
    return value


def _build(cls: type[M], **kwargs: Any) -> M:
    """Construct a model; pydantic's own type errors become FuzzyValueError at the model's span."""
    try:
        return cls(**kwargs)
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first.get("loc", ()))
        span = kwargs.get("span") or kwargs.get("name_span")
        raise FuzzyValueError(f"{where}: {first.get('msg')}", span) from None


def _term(name: Token, call: _Call) -> Term:
    params: list[float] = []
    args, lower = lower_from_args(call.args, _lower_shape, _keyword_number, _span)
    for kind, value, tok in args:
        if kind == "number":
            params.append(value)
        elif kind == "pair":
            params.extend(value)
        else:
            raise FuzzyValueError(f"{call.name}(...) takes numbers; got '{tok}'", _span(tok))
    shape, values = str(call.name), tuple(params)
    alias = MATLAB_ALIASES.get(shape)
    if alias is not None:  # MATLAB's name and parameter order (docs/language.md)
        if len(values) != len(alias.order):
            raise FuzzyValueError(f"{shape}({', '.join(alias.matlab_params)}) takes "
                                  f"{len(alias.order)} parameters (MATLAB's order); got "
                                  f"{len(values)}", call.span)
        shape, values = alias.shape, alias.to_shape(values)
    return Term(name=str(name), shape=shape, params=values, span=call.span, name_span=_span(name),
                lower=lower)


def _lower_shape(call: _Call) -> tuple[str, tuple[float, ...]]:
    """An explicit lower MF (``lower=triangle(0.2, 0.5, 0.8)``): its shape and numbers."""
    params: list[float] = []
    for kind, value, tok in call.args:
        if kind == "number":
            params.append(value)
        elif kind == "pair":
            params.extend(value)
        else:
            raise FuzzyValueError(f"lower={call.name}(...) takes numbers; got '{tok}'", _span(tok))
    return str(call.name), tuple(params)


def _keyword_number(tok: Token) -> float:
    if tok.type != "NUMBER":
        raise FuzzyValueError(f"expected a number, got '{tok}'", _span(tok))
    return _number(tok)


def _partition(names: list[Token], call: _Call) -> list[PendingTerm]:
    """N evenly spaced terms over the variable's range (filled in when the variable is built)."""
    if len(names) < 2:
        raise FuzzyValueError("partition(...) needs at least two term names", _span(names[0]))
    shape = "triangle"
    shoulders = True
    for kind, value, tok in call.args:
        if kind == "word":
            if value not in PARTITION_SHAPES:
                raise FuzzyValueError(f"partition cannot make '{value}' terms", _span(tok),
                                      hint=did_you_mean(value, PARTITION_SHAPES)
                                      or f"it makes {', '.join(PARTITION_SHAPES)}")
            shape = value
        elif kind == "keyword" and value[0] == "shoulders":
            flag = str(value[1]).lower()
            if flag not in ("true", "false"):
                raise FuzzyValueError("shoulders must be true or false", _span(value[1]))
            shoulders = flag == "true"
        else:
            raise FuzzyValueError("partition takes a shape name and shoulders=true|false",
                                  _span(tok))
    # Placeholder terms: the real parameters need the range, known only in `variable`.
    return [PendingTerm(str(n), shape, shoulders, call.span, _span(n), i, len(names))
            for i, n in enumerate(names)]
