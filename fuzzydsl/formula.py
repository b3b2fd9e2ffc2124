"""Function terms: an arithmetic expression parsed by the language's own grammar (no ``eval``),
checked, evaluated with numpy and written as C.

The vocabulary is fuzzylite 8's ``Function``: + − * / % ^ (and ** for ^), unary + and −, the
functions of ``FUNCTIONS`` with their arities, and the constants pi and e. Precedence as fuzzylite
ranks its operators: ^ binds tightest (right-associative), then unary + and −, then * / %, then
+ −; so ``-x^2`` is −(x²). ``%`` is fuzzylite's ``np.remainder`` (the sign of the divisor), ``fmod``
C's (the sign of the dividend); ``round`` rounds half to even, as numpy and C's ``nearbyint`` do;
the comparisons ``gt ge eq neq le lt`` give 1 or 0. fuzzylite's logical operators (``!``, ``~``,
``and``, ``or``) are not part of the language.

A formula is carried in the model as its canonical text (``text``) and in a term's parameters as
one number, its ``key`` (48 bits of a hash of that text, exact in a double), so that every layer
that evaluates shapes by parameters (engine, lookup tables, plots) reaches it through
``membership.function``. ``lookup(key)`` returns the parsed formula; a formula is registered when
its term is validated.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Callable, Iterator, Mapping, Sequence, Union

import numpy as np

from .errors import FuzzyNameError, FuzzySyntaxError, FuzzyValueError, Span, did_you_mean

Array = np.ndarray


# --- the tree ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Num:
    value: float
    span: Span = field(compare=False)  # where it is written; never part of equality


@dataclass(frozen=True)
class Ref:
    """A name: ``x``, an input's name, or a constant (pi, e)."""

    name: str
    span: Span = field(compare=False)  # where it is written; never part of equality


@dataclass(frozen=True)
class Call:
    name: str
    args: tuple["Node", ...]
    span: Span = field(compare=False)  # where it is written; never part of equality
    name_span: Span = field(compare=False)


@dataclass(frozen=True)
class Unary:
    op: str  # "-" or "+"
    operand: "Node"
    span: Span = field(compare=False)  # where it is written; never part of equality


@dataclass(frozen=True)
class Binary:
    op: str  # + - * / % ^
    left: "Node"
    right: "Node"
    span: Span = field(compare=False)  # where it is written; never part of equality


Node = Union[Num, Ref, Call, Unary, Binary]

CONSTANTS: dict[str, float] = {"pi": math.pi, "e": math.e}


def _cmp(f: Callable[..., object]) -> Callable[[Array, Array], Array]:
    def compare(a: Array, b: Array) -> Array:
        return np.asarray(f(a, b), dtype=float)

    return compare


def _pick(cond: Array, a: Array, b: Array) -> Array:
    result: Array = np.where(cond, a, b)
    return result


# name → (arity, numpy implementation, C function or None for a helper written by ``to_c``)
FUNCTIONS: dict[str, tuple[int, Callable[..., Array], str | None]] = {
    "sin": (1, np.sin, "sin"), "cos": (1, np.cos, "cos"), "tan": (1, np.tan, "tan"),
    "asin": (1, np.arcsin, "asin"), "acos": (1, np.arccos, "acos"), "atan": (1, np.arctan, "atan"),
    "sinh": (1, np.sinh, "sinh"), "cosh": (1, np.cosh, "cosh"), "tanh": (1, np.tanh, "tanh"),
    "asinh": (1, np.arcsinh, "asinh"), "acosh": (1, np.arccosh, "acosh"),
    "atanh": (1, np.arctanh, "atanh"),
    "exp": (1, np.exp, "exp"), "log": (1, np.log, "log"), "log10": (1, np.log10, "log10"),
    "log1p": (1, np.log1p, "log1p"), "sqrt": (1, np.sqrt, "sqrt"),
    "abs": (1, np.fabs, "fabs"), "fabs": (1, np.fabs, "fabs"),
    "floor": (1, np.floor, "floor"), "ceil": (1, np.ceil, "ceil"),
    "round": (1, np.round, "nearbyint"),
    "pow": (2, np.float_power, "pow"), "atan2": (2, np.arctan2, "atan2"),
    "fmod": (2, np.fmod, "fmod"),
    # Python's min/max on two numbers, as fuzzylite calls them: the first unless the second wins
    "min": (2, lambda a, b: _pick(b < a, b, a), None),
    "max": (2, lambda a, b: _pick(b > a, b, a), None),
    "gt": (2, _cmp(np.greater), None), "ge": (2, _cmp(np.greater_equal), None),
    "lt": (2, _cmp(np.less), None), "le": (2, _cmp(np.less_equal), None),
    "eq": (2, _cmp(np.equal), None), "neq": (2, _cmp(np.not_equal), None),
}
COMPARISONS = {"gt": ">", "ge": ">=", "lt": "<", "le": "<=", "eq": "==", "neq": "!="}
BINARY: dict[str, Callable[[Array, Array], Array]] = {
    "+": np.add, "-": np.subtract, "*": np.multiply, "/": np.true_divide, "%": np.remainder,
    "^": np.float_power,
}
PRECEDENCE = {"+": 1, "-": 1, "*": 2, "/": 2, "%": 2, "neg": 3, "^": 4}


# --- parsing -------------------------------------------------------------------------------------


def _span(item: object) -> Span:
    return Span.of(item)


def build(tree: object) -> Node:
    """The formula tree of Lark's parse of a ``formula`` (grammar.lark), spans as written."""
    from lark import Token, Tree

    def walk(t: object) -> Node:
        if isinstance(t, Token):  # pragma: no cover - the grammar wraps every token in a rule
            raise TypeError(t)
        assert isinstance(t, Tree)
        kids = [k for k in t.children if not (isinstance(k, Token) and k.type not in
                                              ("NAME", "F_NUMBER"))]
        rule = str(t.data)
        span = _span(t.meta)
        if rule == "formula":
            return walk(kids[0])
        if rule == "f_number":
            return Num(float(str(kids[0])), _span(kids[0]))
        if rule == "f_name":
            return Ref(str(kids[0]), _span(kids[0]))
        if rule == "f_call":
            name, *args = kids
            return Call(str(name), tuple(walk(a) for a in args if a is not None), span,
                        _span(name))
        if rule in ("f_minus", "f_plus"):
            return Unary("-" if rule == "f_minus" else "+", walk(kids[0]), span)
        op = {"f_add": "+", "f_sub": "-", "f_mul": "*", "f_div": "/", "f_mod": "%",
              "f_power": "^"}[rule]
        return Binary(op, walk(kids[0]), walk(kids[1]), span)

    return walk(tree)


@lru_cache(maxsize=1)
def _parser() -> object:
    from lark import Lark

    grammar = (Path(__file__).with_name("grammar.lark")).read_text(encoding="utf-8")
    return Lark(grammar, parser="lalr", lexer="contextual", start="formula",
                propagate_positions=True, maybe_placeholders=True)


def parse(text: str, at: Span | None = None) -> Node:
    """Parse a formula written on its own (a .fll Function, a model built in code). ``at`` is
    where the text stands in its file (one line): errors and spans are shifted there."""
    from lark.exceptions import UnexpectedInput

    if "\n" in text or "\r" in text:
        raise FuzzySyntaxError("a function's formula is one line", at)
    try:
        tree = _parser().parse(text)  # type: ignore[attr-defined]
    except UnexpectedInput as exc:
        col = getattr(exc, "column", 1) or 1
        where = _shift(Span(1, col, 1, col + 1, col - 1, col), at)
        got = text[col - 1:col] or "the end"
        raise FuzzySyntaxError(f"cannot read the formula at '{got}'", where,
                               hint="a formula is numbers, names, + - * / % ^, parentheses "
                               "and function calls such as sin(x)") from None
    node = build(tree)
    return _shifted(node, at) if at is not None else node


def _shift(s: Span, at: Span | None) -> Span:
    if at is None:
        return s
    return Span(at.line, at.column + s.column - 1, at.line, at.column + s.end_column - 1,
                at.start + s.start, at.start + s.end)


def _shifted(n: Node, at: Span) -> Node:
    if isinstance(n, Num):
        return Num(n.value, _shift(n.span, at))
    if isinstance(n, Ref):
        return Ref(n.name, _shift(n.span, at))
    if isinstance(n, Call):
        return Call(n.name, tuple(_shifted(a, at) for a in n.args), _shift(n.span, at),
                    _shift(n.name_span, at))
    if isinstance(n, Unary):
        return Unary(n.op, _shifted(n.operand, at), _shift(n.span, at))
    return Binary(n.op, _shifted(n.left, at), _shifted(n.right, at), _shift(n.span, at))


# --- checks --------------------------------------------------------------------------------------


def walk(n: Node) -> Iterator[Node]:
    yield n
    if isinstance(n, Call):
        for a in n.args:
            yield from walk(a)
    elif isinstance(n, Unary):
        yield from walk(n.operand)
    elif isinstance(n, Binary):
        yield from walk(n.left)
        yield from walk(n.right)


def check(n: Node, names: Sequence[str], what: str, max_magnitude: float = math.inf) -> None:
    """Every function known and called with its arity, every name one of ``names`` or a
    constant, every number within ±max_magnitude; ``what`` says whose names those are."""
    for m in walk(n):
        if isinstance(m, Call):
            if m.name not in FUNCTIONS:
                raise FuzzyNameError(f"unknown function '{m.name}'", m.name_span,
                                     hint=did_you_mean(m.name, FUNCTIONS)
                                     or f"functions are {', '.join(sorted(FUNCTIONS))}")
            arity = FUNCTIONS[m.name][0]
            if len(m.args) != arity:
                raise FuzzyValueError(f"{m.name}(...) takes {arity} argument"
                                      f"{'s' if arity != 1 else ''}, got {len(m.args)}", m.span)
        elif isinstance(m, Ref) and m.name not in names and m.name not in CONSTANTS:
            if m.name in FUNCTIONS:
                raise FuzzyNameError(f"'{m.name}' is a function: write {m.name}(...)", m.span)
            raise FuzzyNameError(f"unknown name '{m.name}' in the formula: {what}", m.span,
                                 hint=did_you_mean(m.name, [*names, *CONSTANTS]))
        elif isinstance(m, Num) and not abs(m.value) <= max_magnitude:
            raise FuzzyValueError(f"number {m.value:g} is too large: numbers must lie within "
                                  f"±{max_magnitude:g}", m.span)


def names_in(n: Node) -> set[str]:
    return {m.name for m in walk(n) if isinstance(m, Ref) and m.name not in CONSTANTS}


# --- text ----------------------------------------------------------------------------------------


def number_text(v: float, positional: bool = False) -> str:
    """The shortest text that reads back as v (no sign: the parser has none on numbers);
    ``positional`` never uses an exponent (fuzzylite splits 1e-05 at its minus sign)."""
    s = repr(float(v))
    if positional and "e" in s:
        s = np.format_float_positional(float(v), trim="-")
    if s.endswith(".0"):
        s = s[:-2]
    return s


def text(n: Node, fuzzylite: bool = False) -> str:
    """Canonical text: single spaces around binary operators, parentheses only where the
    precedence needs them; reads back as the same tree. ``fuzzylite``: the text fuzzylite 8's
    Function reads as the same formula: it has no unary minus (−a is written (0 - a)), no
    constant e and no exponents in numbers."""
    return _text(_for_fuzzylite(n) if fuzzylite else n, fuzzylite)


def _for_fuzzylite(n: Node) -> Node:
    if isinstance(n, Ref) and n.name == "e":
        return Num(math.e, n.span)
    if isinstance(n, Call):
        return Call(n.name, tuple(_for_fuzzylite(a) for a in n.args), n.span, n.name_span)
    if isinstance(n, Unary):
        inner = _for_fuzzylite(n.operand)
        # −a as 0 − a: _text parenthesises it wherever the precedence needs (2 * (0 - a))
        return inner if n.op == "+" else Binary("-", Num(0.0, n.span), inner, n.span)
    if isinstance(n, Binary):
        return Binary(n.op, _for_fuzzylite(n.left), _for_fuzzylite(n.right), n.span)
    return n


def _prec(n: Node) -> int:
    if isinstance(n, Binary):
        return PRECEDENCE[n.op]
    if isinstance(n, Unary):
        return PRECEDENCE["neg"]
    return 5


def _text(n: Node, positional: bool = False) -> str:
    if isinstance(n, Num):
        return number_text(n.value, positional)
    if isinstance(n, Ref):
        return n.name
    if isinstance(n, Call):
        return f"{n.name}({', '.join(_text(a, positional) for a in n.args)})"
    if isinstance(n, Unary):
        inner = _text(n.operand, positional)
        if _prec(n.operand) < PRECEDENCE["neg"]:
            inner = f"({inner})"
        return f"{n.op}{inner}"
    p = PRECEDENCE[n.op]
    left, right = _text(n.left, positional), _text(n.right, positional)
    if n.op == "^":  # base an atom, exponent at the level of unary minus (right-assoc)
        if _prec(n.left) < 5:
            left = f"({left})"
        if _prec(n.right) < PRECEDENCE["neg"]:
            right = f"({right})"
        return f"{left}^{right}"
    if _prec(n.left) < p:
        left = f"({left})"
    if _prec(n.right) <= p:  # left-associative: a - (b - c) keeps its parentheses
        right = f"({right})"
    return f"{left} {n.op} {right}"


# --- the registry behind a term's key ------------------------------------------------------------


@dataclass(frozen=True)
class Formula:
    text: str
    root: Node
    key: float


_REGISTRY: dict[float, Formula] = {}


def key_of(canonical: str) -> float:
    digest = hashlib.blake2b(canonical.encode("utf-8"), digest_size=6).digest()
    return float(int.from_bytes(digest, "big"))


def register(root: Node) -> Formula:
    t = text(root)
    f = Formula(t, root, key_of(t))
    known = _REGISTRY.setdefault(f.key, f)
    if known.text != t:  # two formulas on one 48-bit key: never silently evaluate the other
        raise ValueError(f"formula key collision between '{known.text}' and '{t}'")
    return known


def lookup(key: float) -> Formula:
    try:
        return _REGISTRY[float(key)]
    except KeyError:
        raise KeyError(f"no function term with key {key!r} was validated in this process") from None


# --- numpy -------------------------------------------------------------------------------------


def evaluate(n: Node, values: Mapping[str, Array | float]) -> Array:
    """The formula at the given values of its names (arrays broadcast), raw: no clipping."""
    with np.errstate(all="ignore"):
        return np.asarray(_eval(n, values), dtype=float)


def _eval(n: Node, v: Mapping[str, Array | float]) -> Array:
    if isinstance(n, Num):
        return np.asarray(n.value)
    if isinstance(n, Ref):
        if n.name in v:
            return np.asarray(v[n.name], dtype=float)
        return np.asarray(CONSTANTS[n.name])
    if isinstance(n, Call):
        args = [_eval(a, v) for a in n.args]
        result: Array = FUNCTIONS[n.name][1](*args)
        return result
    if isinstance(n, Unary):
        x = _eval(n.operand, v)
        return -x if n.op == "-" else +x
    return BINARY[n.op](_eval(n.left, v), _eval(n.right, v))


def degree(raw: Array) -> Array:
    """A formula's value as a membership degree: clipped to [0, 1], 0 where it is undefined
    (NaN), since every norm and hedge expects a degree."""
    raw = np.asarray(raw, dtype=float)
    result: Array = np.where(raw > 0.0, np.minimum(raw, 1.0), 0.0)
    return result


# --- discontinuities -------------------------------------------------------------------------

#: what can make a formula jump: comparisons, rounding, remainders (division by a value that
#: crosses 0 too, but that is a pole, found the same way)
STEPPING = ("gt", "ge", "lt", "le", "eq", "neq", "floor", "ceil", "round", "fmod")


def may_jump(n: Node) -> bool:
    return any((isinstance(m, Call) and m.name in STEPPING) or
               (isinstance(m, Binary) and m.op in ("%", "/")) for m in walk(n))


def steps(f: Callable[[Array], Array], lo: float, hi: float, n: int = 4097,
          tol: float = 1e-3) -> list[float]:
    """Where f (vectorised) jumps on [lo, hi], found on n samples: a change above ``tol`` between
    neighbours that stays when the interval is halved 60 times (a steep slope does not),
    located to the last bisection's width. Sample-based: a step narrower than one sample may be
    missed (the lookup table's measurement samples its steps, so a miss shows there)."""
    xs = np.linspace(lo, hi, n)
    ys = np.asarray(f(xs), dtype=float)
    out: list[float] = []
    for k in np.flatnonzero(np.abs(np.diff(ys)) > tol):
        a, b = float(xs[k]), float(xs[k + 1])
        ya, yb = float(ys[k]), float(ys[k + 1])
        for _ in range(60):
            m = 0.5 * (a + b)
            if not a < m < b:
                break
            ym = float(np.asarray(f(np.array([m])))[0])
            if abs(ym - ya) > abs(yb - ym):
                b, yb = m, ym
            else:
                a, ya = m, ym
        if abs(yb - ya) > tol:
            out.append(b)
    return out


# --- C -------------------------------------------------------------------------------------------


def to_c(n: Node, names: Mapping[str, str], num: Callable[[float], str],
         fn: Callable[[str], str], needs: set[str]) -> str:
    """A C expression of the formula: ``names`` maps each name to its C expression, ``num``
    writes a literal, ``fn`` a math.h function in the target type; helpers it needs (``fz_mod``)
    are added to ``needs``."""

    def c(m: Node) -> str:
        if isinstance(m, Num):
            return num(m.value)
        if isinstance(m, Ref):
            return names[m.name] if m.name in names else num(CONSTANTS[m.name])
        if isinstance(m, Unary):
            return f"({m.op}{c(m.operand)})"
        if isinstance(m, Binary):
            a, b = c(m.left), c(m.right)
            if m.op == "^":
                return f"{fn('pow')}({a}, {b})"
            if m.op == "%":
                needs.add("f_mod")
                return f"fz_f_mod({a}, {b})"
            return f"({a} {m.op} {b})"
        args = [c(a) for a in m.args]
        if m.name in COMPARISONS:
            return f"({args[0]} {COMPARISONS[m.name]} {args[1]} ? {num(1)} : {num(0)})"
        if m.name == "min":
            needs.add("f_min")
            return f"fz_f_min({args[0]}, {args[1]})"
        if m.name == "max":
            needs.add("f_max")
            return f"fz_f_max({args[0]}, {args[1]})"
        cname = FUNCTIONS[m.name][2]
        assert cname is not None
        return f"{fn(cname)}({', '.join(args)})"

    return c(n)
