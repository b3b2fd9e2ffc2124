"""Text → model: Lark parses ``grammar.lark``, a Transformer builds the pydantic model.

Every error that reaches the user is a ``FuzzyError`` with the file, line, column and span; Lark's
exceptions are translated here, once, into messages that say what was expected.
"""

from __future__ import annotations

import math
import re
import warnings
from functools import lru_cache
from pathlib import Path
from typing import Any, Iterator

from lark import Lark, Token, Transformer, Tree, v_args
from lark.exceptions import (UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken,
                             VisitError)
from lark.lexer import PatternStr

from .errors import (FuzzyError, FuzzyFileError, FuzzyNameError, FuzzySyntaxError, FuzzyValueError,
                     did_you_mean, line_column, split_lines)
from .membership import MATLAB_ALIASES
from .model import (HEDGES, MAX_MAGNITUDE, MAX_NESTING, And, Cell, Consequent, Is, Name, Not, Or,
                    Rule, Settings, Span, System, check_resolution,
                    Table, TableRow, Term, Variable, canonical, span_of)

GRAMMAR = Path(__file__).with_name("grammar.lark")

SETTING_KEYS = ("and", "or", "implication", "aggregation", "defuzzifier", "resolution",
                "out_of_range")
INPUT_OPTIONS = ("out_of_range",)
OUTPUT_OPTIONS = ("defuzzifier", "resolution")
PARTITION_SHAPES = ("triangle", "trapezoid", "gaussian", "cosine")
KEYWORDS = {"system", "input", "output", "unit", "default", "rules", "if", "then", "is", "and",
            "or", "not", "weight", "with", "table", "when"}


class TablePostLexer:
    """Passes newlines to the parser only inside a table body, where a line is a row, and
    refuses parentheses nested deeper than MAX_NESTING.

    Runs of newlines become one; a newline right after the opening brace or right before the
    closing one is dropped, so the grammar reads ``{ header (NEWLINE row)* }``.
    """

    always_accept = ("_NEWLINE",)

    def process(self, stream: Iterator[Token]) -> Iterator[Token]:
        armed = False  # saw 'table', waiting for its '{'
        in_table = False
        pending: Token | None = None
        just_opened = False
        parens = 0
        for tok in stream:
            if tok.type == "LPAR":  # redundant parentheses leave no trace in the tree: count here
                parens += 1
                if parens > MAX_NESTING:
                    raise FuzzyValueError(f"parentheses nest deeper than the limit of "
                                          f"{MAX_NESTING}", _span(tok))
            elif tok.type == "RPAR":
                parens -= 1
            if tok.type == "_NEWLINE":
                if in_table and not just_opened:
                    pending = pending or tok
                continue
            if in_table:
                if tok.type == "RBRACE":
                    in_table = False
                    pending = None
                elif pending is not None:
                    yield pending
                    pending = None
                just_opened = False
            elif tok.type == "TABLE":
                armed = True
            elif armed and tok.type == "LBRACE":
                armed, in_table, just_opened = False, True, True
            yield tok


@lru_cache(maxsize=1)
def _lark() -> Lark:
    return Lark(GRAMMAR.read_text(encoding="utf-8"), parser="lalr", lexer="contextual",
                postlex=TablePostLexer(), propagate_positions=True, maybe_placeholders=True)


def _span(item: Any) -> Span:
    return span_of(Span.of(item))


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


class ToModel(Transformer):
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

    def pair(self, children: list[Token]) -> tuple[str, Any, Any]:
        x, y = children
        return ("pair", (_number(x), _number(y)), x)

    @v_args(meta=True)
    def call(self, meta: Any, children: list[Any]) -> _Call:
        name, *args = children
        return _Call(name, [a for a in args if a is not None], _span(meta))

    @v_args(meta=True)
    def term_def(self, meta: Any, children: list[Any]) -> list[Term]:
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
                what, value = key, _option_value(key, val_tok)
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
        var, _is, term = children
        return Consequent(variable=str(var), term=str(term), span=_span(meta),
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
        name = lambda t: Name(value=str(t), span=_span(t))  # noqa: E731
        return Table(row_variable=name(row_var), column_variable=name(col_var),
                     when_variable=name(when_var) if when_var is not None else None,
                     when_term=name(when_term) if when_term is not None else None,
                     outputs=tuple(name(t) for t in rest), header=header, rows=rows,
                     span=_span(meta))

    def rules(self, children: list[Any]) -> list[Rule | Table]:
        return [c for c in children if isinstance(c, (Rule, Table))]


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


def _option_value(key: str, tok: Token) -> Any:
    """A setting's or option's value, checked for its kind (number, name, 'exact')."""
    if key == "resolution":
        if tok.type == "NUMBER":
            value = float(tok)
            if value != int(value) if math.isfinite(value) else True:
                raise FuzzyValueError(f"resolution must be a whole number; got {tok}", _span(tok))
            whole = int(str(tok)) if re.fullmatch(r"[+-]?\d+", str(tok)) else int(value)
            check_resolution(whole, _span(tok))
            return whole
        if str(tok).lower() == "exact":
            return "exact"
        raise FuzzyValueError(f"resolution must be a whole number or 'exact'; got '{tok}'",
                              _span(tok))
    if tok.type != "NAME":
        raise FuzzyValueError(f"'{key}' takes a name, got {tok}", _span(tok))
    value = canonical(str(tok))
    if key == "out_of_range" and value not in ("clamp", "error"):
        raise FuzzyValueError(f"out_of_range must be 'clamp' or 'error'; got '{tok}'", _span(tok),
                              hint=did_you_mean(value, ("clamp", "error")))
    if key == "defuzzifier":
        from .model import DEFUZZIFIERS
        if value not in DEFUZZIFIERS:
            raise FuzzyValueError(f"unknown defuzzifier '{tok}'", _span(tok),
                                  hint=did_you_mean(value, DEFUZZIFIERS)
                                  or f"defuzzifiers are {', '.join(DEFUZZIFIERS)}")
    return value


def _build(cls: type, **kwargs: Any) -> Any:
    """Construct a model; pydantic's own type errors become FuzzyValueError at the model's span."""
    from pydantic import ValidationError

    try:
        return cls(**kwargs)
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first.get("loc", ()))
        span = kwargs.get("span") or kwargs.get("name_span")
        raise FuzzyValueError(f"{where}: {first.get('msg')}", span) from None


def _term(name: Token, call: _Call) -> Term:
    params: list[float] = []
    for kind, value, tok in call.args:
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
    return Term(name=str(name), shape=shape, params=values, span=call.span, name_span=_span(name))


def _partition(names: list[Token], call: _Call) -> list["PendingTerm"]:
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


class PendingTerm:
    """A term of a partition, made concrete once the variable's range is known."""

    def __init__(self, name: str, shape: str, shoulders: bool, span: Span, name_span: Span,
                 index: int, count: int) -> None:
        self.name, self.shape, self.shoulders = name, shape, shoulders
        self.span, self.name_span, self.index, self.count = span, name_span, index, count

    def make(self, lo: float, hi: float) -> Term:
        return Term(name=self.name, span=self.span, name_span=self.name_span,
                    partition=self.shape if self.shoulders else f"{self.shape}, shoulders=false",
                    **partition_term(self.shape, self.index, self.count, lo, hi, self.shoulders))


def partition_term(shape: str, i: int, n: int, lo: float, hi: float,
                   shoulders: bool = True) -> dict[str, Any]:
    """Term i of n evenly spaced terms on [lo, hi].

    Neighbours cross at μ = 0.5 and, for triangle/trapezoid/cosine, sum to 1 everywhere (a Ruspini
    partition). With shoulders the end terms stay at 1 out to the range ends.
    """
    step = (hi - lo) / (n - 1)

    def center(k: int) -> float:
        # lo + (hi - lo)·k/(n − 1), and exactly hi for the last (the product need not round to
        # it): every neighbour then shares its breakpoints exactly, so their degrees sum to 1
        return hi if k == n - 1 else lo + (hi - lo) * k / (n - 1)

    c = center(i)
    first, last = i == 0, i == n - 1
    if shape == "triangle":
        if shoulders and first:
            return {"shape": "trapezoid", "params": (lo, lo, lo, center(1))}
        if shoulders and last:
            return {"shape": "trapezoid", "params": (center(n - 2), hi, hi, hi)}
        return {"shape": "triangle", "params": (center(i - 1), c, center(i + 1))}
    if shape == "trapezoid":
        w = step / 4.0  # plateau half-width: a quarter of the spacing
        a, b, cc, d = c - step + w, c - w, c + w, c + step - w
        if shoulders and first:
            a, b = lo, lo
        if shoulders and last:
            cc, d = hi, hi
        return {"shape": "trapezoid", "params": (a, b, cc, d)}
    if shape == "cosine":
        return {"shape": "cosine", "params": (c, 2.0 * step)}
    # gaussian: σ such that neighbours cross at 0.5
    return {"shape": "gaussian", "params": (c, step / (2.0 * math.sqrt(2.0 * math.log(2.0))))}


def _display(parser: Lark, terminal: str) -> str:
    """How to show an expected terminal to a user: the keyword itself, or what it stands for."""
    friendly = {"NAME": "a name", "NUMBER": "a number", "STRING": "a quoted string",
                "UNIT": "a unit", "_NEWLINE": "the end of the line", "$END": "the end of the file"}
    if terminal in friendly:
        return friendly[terminal]
    try:
        pattern = parser.get_terminal(terminal).pattern
    except KeyError:
        return terminal
    if isinstance(pattern, PatternStr):
        return f"'{pattern.value}'"
    word = re.match(r"\(?(\w+)", pattern.value)  # keywords are /word\b/i or /(word|other)\b/i
    return f"'{word.group(1)}'" if word else terminal


def _expected(parser: Lark, names: set[str]) -> list[str]:
    order = sorted(names, key=lambda n: (n in ("NAME", "NUMBER", "STRING", "UNIT", "$END"), n))
    return [_display(parser, n) for n in order]


def _join_words(words: list[str]) -> str:
    words = list(dict.fromkeys(words))
    if len(words) <= 1:
        return "".join(words)
    return ", ".join(words[:-1]) + " or " + words[-1]


def _syntax_error(exc: UnexpectedInput, text: str) -> FuzzySyntaxError:
    parser = _lark()
    if isinstance(exc, UnexpectedToken) and exc.token.type == "$END":
        exc = UnexpectedEOF(exc.expected)  # type: ignore[assignment]
    if isinstance(exc, UnexpectedEOF):
        expected = _expected(parser, set(exc.expected))
        lines = split_lines(text) or [""]  # at the end of the last line, not after its line end
        line, col = len(lines), len(lines[-1]) + 1
        hint = "an opening brace is never closed" if "'}'" in expected else None
        return FuzzySyntaxError(f"unexpected end of file; expected {_join_words(expected)}",
                                Span(line, col, line, col + 1), hint=hint)
    if isinstance(exc, UnexpectedCharacters):
        ch = text[exc.pos_in_stream] if exc.pos_in_stream < len(text) else ""
        shown = repr(ch) if not ch.isprintable() or ch in "'\"" else f"'{ch}'"
        allowed = _expected(parser, set(exc.allowed or ()) - {"_NEWLINE"})
        msg = f"unexpected character {shown}"
        if allowed:
            msg += f"; expected {_join_words(allowed)}"
        hint = "a string is never closed on its line" if ch == '"' else None
        return FuzzySyntaxError(msg, Span(exc.line, exc.column, exc.line, exc.column + 1,
                                          exc.pos_in_stream, exc.pos_in_stream + 1), hint=hint)
    assert isinstance(exc, UnexpectedToken)
    tok = exc.token
    expected_set = set(exc.expected) - {"_NEWLINE"} if tok.type != "_NEWLINE" else set(exc.expected)
    expected = _expected(parser, expected_set)
    found = "the end of the line" if tok.type == "_NEWLINE" else f"'{tok}'"
    hint = None
    keywords = [e.strip("'") for e in expected if e.startswith("'") and e.strip("'").isalpha()]
    if tok.type == "NAME" and keywords:
        hint = did_you_mean(str(tok), keywords)
    if tok.type == "NAME" and str(tok).lower() in KEYWORDS and hint is None:
        hint = f"'{tok}' is a keyword and cannot be used as a name here"
    if tok.type == "IS" and "'then'" in expected:
        hint = "is a 'then' missing before this?"
    if tok.type == "_NEWLINE" and "'/'" in expected or (tok.type == "RBRACE" and "the end of the line" in expected):
        hint = hint or "a table row ends early"
    span = _span(tok)
    if tok.type == "_NEWLINE":  # the line's end: where its \r\n, \r or \n starts
        at = tok.start_pos - 1 if tok.start_pos > 0 and text[tok.start_pos - 1] == "\r" \
            else tok.start_pos
        line, col = line_column(text, at)
        span = Span(line, col, line, col + 1, at, at + 1)
    return FuzzySyntaxError(f"unexpected {found}; expected {_join_words(expected)}", span,
                            hint=hint)


def parse(text: str, path: str | None = None) -> System:
    """Parse ``.fz`` text into a structurally valid System; raise a located FuzzyError on failure.

    Only parsing and the model's own checks: the linter's load-time validation (a contradiction,
    a term outside its range) and reading other formats by extension are ``fuzzydsl.loading``'s
    job (``fuzzydsl.load``/``fuzzydsl.loads``), so this module never imports the linter.
    """
    try:
        return _loads(text, path)
    except FuzzyError as err:
        raise err.located(path, text) from None


#: Characters refused anywhere in a file, even in comments and strings: NUL (a binary file),
#: lone surrogates (not Unicode scalar values: no UTF-8, no C string can hold them) and the
#: Unicode line breaks that some editors show as a new line and others (and LSP) do not, so that
#: line numbers would disagree (``errors.LINE_END``; docs/language.md, "Lines and whitespace").
UNSAFE_CHARACTERS = re.compile("[\x00\x85\u2028\u2029\ud800-\udfff]")
_UNSAFE_NAMES = {"\x00": "a NUL byte (U+0000): is it a binary file?",
                 "\x85": "NEXT LINE (U+0085), a line break to some editors but not to others",
                 "\u2028": "LINE SEPARATOR (U+2028), a line break to some editors but not to others",
                 "\u2029": "PARAGRAPH SEPARATOR (U+2029), a line break to some editors but not to "
                 "others"}


def _check_characters(text: str) -> None:
    m = UNSAFE_CHARACTERS.search(text)
    if m is None:
        return
    ch = m.group()
    line, col = line_column(text, m.start())
    what = _UNSAFE_NAMES.get(ch) or f"U+{ord(ch):04X}, a lone surrogate (not a Unicode character)"
    hint = "end lines with \\n, \\r\\n or \\r" if ch in "\x85\u2028\u2029" else None
    raise FuzzySyntaxError(f"the file contains {what}", Span(line, col, line, col + 1,
                                                             m.start(), m.start() + 1), hint=hint)


def lexable(text: str) -> str:
    """The text with every line end (\\r\\n, \\r, \\n) made a \\n, offsets unchanged: Lark
    counts lines by \\n only, so its line:col then agree with ``errors.line_column``."""
    return text.replace("\r\n", " \n").replace("\r", "\n")


def _loads(text: str, path: str | None) -> System:
    _check_characters(text)
    if all(not l.strip() or l.lstrip().startswith("#") for l in split_lines(text)):
        raise FuzzySyntaxError("empty file: expected a 'system' block", Span(1, 1, 1, 2))
    try:
        tree = _lark().parse(lexable(text))
    except UnexpectedInput as exc:
        raise _syntax_error(exc, text) from None
    _check_nesting(tree)
    try:
        items = ToModel().transform(tree)
    except VisitError as exc:
        if isinstance(exc.orig_exc, FuzzyError):
            raise exc.orig_exc from None
        raise
    return _assemble(items.children, path)


_EXPRESSION_NODES = frozenset({"negation", "and_expr", "or_expr", "proposition"})


def _check_nesting(tree: Tree) -> None:
    """Refuse antecedents nested deeper than MAX_NESTING before anything recurses into them
    (Lark's transformer, pydantic, the engine and the printer all do); walked with a stack."""
    stack: list[tuple[Any, int]] = [(tree, 0)]
    while stack:
        node, depth = stack.pop()
        if not isinstance(node, Tree):
            continue
        if node.data in _EXPRESSION_NODES:
            depth += 1
            if depth > MAX_NESTING:
                first = node
                while isinstance(first, Tree):  # its first token (Tree.scan_values recurses)
                    first = first.children[0]
                raise FuzzyValueError(f"this rule nests deeper than the limit of {MAX_NESTING} "
                                      "levels of not, and, or and parentheses", _span(first),
                                      hint="split it into several rules")
        stack.extend((child, depth) for child in node.children)


def _assemble(items: list[Any], path: str | None) -> System:
    systems = [i for i in items if isinstance(i, dict)]
    if not systems:
        raise FuzzySyntaxError("no 'system' block: a .fz file starts with 'system NAME { ... }'",
                               Span(1, 1, 1, 2))
    if len(systems) > 1:
        raise FuzzyNameError("a file holds one system; this is a second 'system' block",
                             systems[1]["span"])
    head = systems[0]
    variables = [i for i in items if isinstance(i, Variable)]
    rules: list[Rule] = []
    tables: list[Table] = []
    for block in (i for i in items if isinstance(i, list)):
        for entry in block:
            if isinstance(entry, Table):
                tables.append(entry)
                rules.extend(entry.cell_rules(len(tables) - 1))
            else:
                rules.append(entry)
    return System(inputs=tuple(v for v in variables if v.kind == "input"),
                  outputs=tuple(v for v in variables if v.kind == "output"),
                  rules=tuple(rules), tables=tuple(tables), path=path, **head)


def read_text(path: str | Path) -> str:
    """A file's text, or a FuzzyFileError that says in one line why it cannot be read."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except FileNotFoundError:
        raise FuzzyFileError("no such file", path=str(path)) from None
    except IsADirectoryError:
        raise FuzzyFileError("is a directory, not a .fz file", path=str(path)) from None
    except PermissionError:
        raise FuzzyFileError("permission denied", path=str(path)) from None
    except OSError as exc:
        raise FuzzyFileError(f"cannot read: {exc.strerror or exc}", path=str(path)) from None
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        text = data.decode("utf-8", errors="replace")
        line, col = line_column(text, len(data[: exc.start].decode("utf-8", errors="replace")))
        raise FuzzySyntaxError(f"byte 0x{data[exc.start]:02x} is not UTF-8 text: is it a binary "
                               "file?", Span(line, col, line, col + 1), path=str(path),
                               text=text) from None

