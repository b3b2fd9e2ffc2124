"""Function terms for the reference, written from docs/language.md ("Function terms"): its own
tokenizer and recursive-descent parser (no code of fuzzydsl/formula.py), evaluated exactly.

Numbers in a formula are doubles (the literal's nearest double, as every number of a .fz file);
+ − * / on them are exact ``Fraction`` arithmetic; transcendental functions go through mpmath at
``numbers.BITS`` bits. A value that is undefined in IEEE arithmetic (0/0, log of a negative, a
negative base to a non-integer power, ...) is ``None`` (NaN), and ±infinity is kept as a float so
that the comparisons still order it. ``degree`` is the language's rule for input terms: clipped to
[0, 1], 0 where undefined.

Precedence, loosest first: + − (left), * / % (left), unary + −, ^ and ** (right; the exponent may
carry a unary sign): so -x^2 is −(x²) and 2^3^2 is 2⁹.
"""

from __future__ import annotations

import math
import re
from fractions import Fraction
from typing import Any, Mapping, Union

import mpmath

from .numbers import BITS, ONE, ZERO

Value = Union[Fraction, float, None]  # float only for ±inf; None is NaN
Tree = tuple[Any, ...]

_CTX = mpmath.MPContext()
_CTX.prec = BITS
_TOKEN = re.compile(r"\s*(?:(\d+(?:\.\d*)?(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?)|"
                    r"([A-Za-z_][A-Za-z0-9_]*)|(\*\*|[-+*/%^(),]))")
ARITY = {"sin": 1, "cos": 1, "tan": 1, "asin": 1, "acos": 1, "atan": 1, "sinh": 1, "cosh": 1,
         "tanh": 1, "asinh": 1, "acosh": 1, "atanh": 1, "exp": 1, "log": 1, "log10": 1,
         "log1p": 1, "sqrt": 1, "abs": 1, "fabs": 1, "floor": 1, "ceil": 1, "round": 1,
         "pow": 2, "atan2": 2, "fmod": 2, "min": 2, "max": 2, "gt": 2, "ge": 2, "lt": 2,
         "le": 2, "eq": 2, "neq": 2}


def tokens(text: str) -> list[tuple[str, str]]:
    out, pos = [], 0
    while pos < len(text):
        if text[pos:].strip() == "":
            break
        m = _TOKEN.match(text, pos)
        if not m:
            raise ValueError(f"cannot read {text[pos:]!r}")
        kind = "num" if m.group(1) else "name" if m.group(2) else "op"
        out.append((kind, m.group(1) or m.group(2) or m.group(3)))
        pos = m.end()
    return out


class _Parser:
    def __init__(self, text: str) -> None:
        self.toks = tokens(text)
        self.i = 0

    def peek(self) -> str | None:
        return self.toks[self.i][1] if self.i < len(self.toks) else None

    def take(self) -> tuple[str, str]:
        tok = self.toks[self.i]
        self.i += 1
        return tok

    def sum(self) -> Tree:
        t = self.prod()
        while self.peek() in ("+", "-"):
            t = ("bin", self.take()[1], t, self.prod())
        return t

    def prod(self) -> Tree:
        t = self.unary()
        while self.peek() in ("*", "/", "%"):
            t = ("bin", self.take()[1], t, self.unary())
        return t

    def unary(self) -> Tree:
        if self.peek() in ("+", "-"):
            op = self.take()[1]
            return ("neg", self.unary()) if op == "-" else self.unary()
        return self.power()

    def power(self) -> Tree:
        base = self.atom()
        if self.peek() in ("^", "**"):
            self.take()
            return ("bin", "^", base, self.unary())
        return base

    def atom(self) -> Tree:
        kind, v = self.take()
        if kind == "num":
            return ("num", Fraction(float(v)))
        if kind == "name":
            if self.peek() == "(":
                self.take()
                args = []
                if self.peek() != ")":
                    args.append(self.sum())
                    while self.peek() == ",":
                        self.take()
                        args.append(self.sum())
                if self.take()[1] != ")":
                    raise ValueError("expected )")
                if ARITY.get(v) != len(args):
                    raise ValueError(f"{v} with {len(args)} arguments")
                return ("call", v, tuple(args))
            return ("ref", v)
        if v == "(":
            t = self.sum()
            if self.take()[1] != ")":
                raise ValueError("expected )")
            return t
        raise ValueError(f"unexpected {v!r}")


def parse(text: str) -> Tree:
    p = _Parser(text)
    t = p.sum()
    if p.i != len(p.toks):
        raise ValueError(f"trailing {p.toks[p.i:]!r}")
    return t


def names(t: Tree) -> set[str]:
    if t[0] == "ref":
        return set() if t[1] in ("pi", "e") else {t[1]}
    if t[0] == "call":
        return set().union(*(names(a) for a in t[2]))
    if t[0] == "neg":
        return names(t[1])
    if t[0] == "bin":
        return names(t[2]) | names(t[3])
    return set()


# --- exact-ish evaluation --------------------------------------------------------------------


def _mp(v: Value) -> Any:
    if isinstance(v, Fraction):
        return _CTX.mpf(v.numerator) / v.denominator
    return _CTX.mpf(v)


def _back(m: Any) -> Value:
    if isinstance(m, _CTX.mpc) or not isinstance(m, _CTX.mpf):  # a complex result: undefined
        if isinstance(m, _CTX.mpc) and m.imag == 0:
            m = m.real
        else:
            return None
    if _CTX.isnan(m):
        return None
    if _CTX.isinf(m):
        return math.inf if m > 0 else -math.inf
    sign, man, exp, _ = m._mpf_
    man, exp = (-1) ** sign * int(man), int(exp)
    return Fraction(man * 2 ** exp) if exp >= 0 else Fraction(man, 2 ** -exp)


def _transcendental(name: str, a: Value) -> Value:
    if a is None:
        return None
    x = _mp(a)
    try:
        if name in ("log", "log10") and x <= 0:
            return -math.inf if x == 0 else None
        if name == "log1p" and x <= -1:
            return -math.inf if x == -1 else None
        if name == "sqrt" and x < 0:
            return None
        if name in ("asin", "acos") and abs(x) > 1:
            return None
        if name == "acosh" and x < 1:
            return None
        if name == "atanh" and abs(x) >= 1:
            return None if abs(x) > 1 else (math.inf if x > 0 else -math.inf)
        f = {"sin": _CTX.sin, "cos": _CTX.cos, "tan": _CTX.tan, "asin": _CTX.asin,
             "acos": _CTX.acos, "atan": _CTX.atan, "sinh": _CTX.sinh, "cosh": _CTX.cosh,
             "tanh": _CTX.tanh, "asinh": _CTX.asinh, "acosh": _CTX.acosh, "atanh": _CTX.atanh,
             "exp": _CTX.exp, "log": _CTX.log, "log10": _CTX.log10,
             "log1p": lambda v: _CTX.log(1 + v), "sqrt": _CTX.sqrt}[name]
        if name in ("exp", "sinh", "cosh") and isinstance(a, Fraction) and abs(a) > 800:
            return _back(f(x)) if name != "exp" or a > 0 else ZERO
        return _back(f(x))
    except (ValueError, ZeroDivisionError):
        return None


def _div(a: Value, b: Value) -> Value:
    if a is None or b is None:
        return None
    if isinstance(b, float):  # ±inf
        return None if isinstance(a, float) else ZERO
    if b == 0:
        if a == 0:
            return None
        return math.inf if a > 0 else -math.inf
    if isinstance(a, float):
        return a if b > 0 else -a
    return a / b


def _finite(*vs: Value) -> bool:
    return all(isinstance(v, Fraction) for v in vs)


def _round_half_even(a: Fraction) -> Fraction:
    f = math.floor(a)
    r = a - f
    if r > Fraction(1, 2) or (r == Fraction(1, 2) and f % 2 == 1):
        f += 1
    return Fraction(f)


def evaluate(t: Tree, env: Mapping[str, Fraction]) -> Value:
    kind = t[0]
    if kind == "num":
        return t[1]
    if kind == "ref":
        if t[1] in env:
            return env[t[1]]
        return _back(+_CTX.pi if t[1] == "pi" else +_CTX.e)  # unary +: the constant as an mpf
    if kind == "neg":
        v = evaluate(t[1], env)
        return None if v is None else -v
    if kind == "bin":
        op = t[1]
        a, b = evaluate(t[2], env), evaluate(t[3], env)
        if a is None or b is None:
            return None
        if op == "/":
            return _div(a, b)
        if op == "^":
            return _power(a, b)
        if op == "%":
            if not _finite(a, b) or b == 0:
                return None
            assert isinstance(a, Fraction) and isinstance(b, Fraction)
            return a - b * math.floor(a / b)  # the sign of the divisor
        if not _finite(a, b):
            try:
                return {"+": lambda: float(a) + float(b), "-": lambda: float(a) - float(b),
                        "*": lambda: float(a) * float(b)}[op]()  # inf arithmetic
            except (ValueError, OverflowError):
                return None
        assert isinstance(a, Fraction) and isinstance(b, Fraction)
        return a + b if op == "+" else a - b if op == "-" else a * b
    name, args = t[1], [evaluate(a, env) for a in t[2]]
    if any(v is None for v in args):
        if name in ("gt", "ge", "lt", "le", "eq"):
            return ZERO
        return ONE if name == "neq" else None
    if name in ("gt", "ge", "lt", "le", "eq", "neq"):
        a, b = args
        assert a is not None and b is not None
        res = {"gt": a > b, "ge": a >= b, "lt": a < b, "le": a <= b, "eq": a == b,
               "neq": a != b}[name]
        return ONE if res else ZERO
    if name == "min":
        a, b = args
        return b if b < a else a  # type: ignore[operator]
    if name == "max":
        a, b = args
        return b if b > a else a  # type: ignore[operator]
    if name in ("abs", "fabs"):
        return abs(args[0])  # type: ignore[arg-type]
    if name in ("floor", "ceil", "round"):
        a = args[0]
        if not isinstance(a, Fraction):
            return a
        return Fraction(math.floor(a) if name == "floor" else math.ceil(a) if name == "ceil"
                        else _round_half_even(a))
    if name == "pow":
        return _power(args[0], args[1])
    if name == "fmod":
        a, b = args
        if not _finite(a, b) or b == 0:
            return None
        assert isinstance(a, Fraction) and isinstance(b, Fraction)
        return a - b * math.trunc(a / b)  # the sign of the dividend
    if name == "atan2":
        a, b = args
        return _back(_CTX.atan2(_mp(a), _mp(b)))
    return _transcendental(name, args[0])


def _power(a: Value, b: Value) -> Value:
    if a is None or b is None:
        return None
    if _finite(a, b):
        assert isinstance(a, Fraction) and isinstance(b, Fraction)
        if b.denominator == 1 and abs(b) <= 64:
            if a == 0 and b < 0:
                return math.inf
            return a ** int(b)
        if a < 0:
            return None
        if a == 0:
            return ZERO if b > 0 else math.inf
    try:
        return _back(_CTX.power(_mp(a), _mp(b)))
    except (ValueError, ZeroDivisionError):
        return None


def degree(v: Value) -> Fraction:
    """A formula's value as an input term's degree: clipped to [0, 1], 0 where undefined."""
    if v is None or v <= 0:
        return ZERO
    if v >= 1:
        return ONE
    assert isinstance(v, Fraction)
    return v
