"""Random valid rule bases over the whole ``.fz`` language.

``generate(chooser)`` builds a ``SystemSpec`` (render it with ``spec.render``) from a stream of
choices. Two sources of choices share the one generator:

- ``RandomChooser(seed)``: deterministic, fast, for seeded corpora (the default test run and the
  long run, ``python -m tests.fuzz``);
- ``systems()``: a hypothesis strategy (each choice a hypothesis draw, so hypothesis can shrink).

What it covers: every membership shape (inputs and Mamdani outputs), Sugeno ``constant`` and
``linear`` outputs, every t-norm / s-norm for and, or and implication, every aggregation and
defuzzifier, ``resolution`` exact (only where the language allows it) and sampled, per-output
defuzzifier / resolution / default, per-input ``out_of_range``, hedge chains, ``is not`` and
``not (...)``, nested and/or with redundant parentheses, weights (0, 1, 1e-16, ...), free-form
rules with every consequent separator, tables with '-' cells and slots, stacks of tables
(``when``), partitions of every shape with and without shoulders, aliases, keyword case, term
names equal to hedge words. Nasty but legal values: degenerate triangles and trapezoids (vertical
sides), zero-width plateaus, terms at or beyond the range ends, narrow and wide ranges, far
offsets, tiny and huge slopes, duplicate x in ``points``.

Every spec it returns is meant to be valid: a parser refusal is a finding (see ``checks``).
"""

from __future__ import annotations

import math
import random
from dataclasses import replace
from typing import Any, Callable, Sequence, TypeVar

from .spec import number
from .spec import (AndSpec, Block, ExprSpec, IsSpec, NotSpec, OrSpec, ParenSpec, PartitionSpec,
                   RuleSpec, SystemSpec, TableSpec, TermSpec, VarSpec)

T = TypeVar("T")

TNORMS = ("min", "prod", "bounded_difference", "drastic_product", "einstein_product",
          "hamacher_product", "nilpotent_minimum")
SNORMS = ("max", "probor", "bounded_sum", "drastic_sum", "einstein_sum", "hamacher_sum",
          "nilpotent_maximum")
ALIASES = {"min": ("minimum",), "prod": ("product", "algebraic_product"),
           "bounded_difference": ("lukasiewicz",), "drastic_product": ("drastic",),
           "einstein_product": ("einstein",), "hamacher_product": ("hamacher",),
           "max": ("maximum",), "probor": ("probabilistic_sum", "algebraic_sum"),
           "mom": ("mean_of_maximum",), "som": ("smallest_of_maximum",),
           "lom": ("largest_of_maximum",), "weighted_average": ("wtaver",),
           "weighted_sum": ("wtsum",)}
MAMDANI = ("centroid", "bisector", "mom", "som", "lom")
SUGENO = ("weighted_average", "weighted_sum")
HEDGES = ("very", "somewhat", "extremely", "seldom", "any")
PIECEWISE_LINEAR = ("triangle", "trapezoid", "rectangle", "ramp", "points")
SMOOTH = ("gaussian", "gaussian2", "bell", "sigmoid", "sigmoid_difference", "sigmoid_product",
          "s_shape", "z_shape", "pi_shape", "cosine", "spike")
SHAPES = PIECEWISE_LINEAR + SMOOTH + ("singleton",)
PARTITION_SHAPES = ("triangle", "trapezoid", "gaussian", "cosine")
# fuzzylite's edge and basic shapes added by issue 16; only the 'terms' profile (``seeded_terms``)
# draws them, so every seed of the default corpus (and tests/fuzz/known.json) stays as it was
TERMS16 = ("arc", "binary", "concave", "semi_ellipse", "function")
# What MATLAB's .fis (and so every exchange format) can carry: the 'portable' profile keeps to it
# so that the round-trip checks compare systems instead of collecting refusals.
PORTABLE_SHAPES = ("triangle", "trapezoid", "rectangle", "ramp", "gaussian", "gaussian2", "bell",
                   "sigmoid", "sigmoid_difference", "sigmoid_product", "s_shape", "z_shape",
                   "pi_shape")
PORTABLE_PL = ("triangle", "trapezoid", "rectangle", "ramp")
RESOLUTIONS = (2, 3, 4, 5, 7, 11, 16, 33, 50, 100, 101, 201, 256, 501)


class Chooser:
    """The choices a generator makes; subclasses decide where they come from."""

    def integer(self, lo: int, hi: int) -> int:  # inclusive
        raise NotImplementedError

    def unit(self) -> float:  # in [0, 1]
        raise NotImplementedError

    def choice(self, options: Sequence[T]) -> T:
        return options[self.integer(0, len(options) - 1)]

    def chance(self, p: float) -> bool:
        """True with probability p (a boolean draw: shrinks towards False)."""
        return self.unit() < p

    def uniform(self, lo: float, hi: float) -> float:
        return lo + (hi - lo) * self.unit()


class RandomChooser(Chooser):
    def __init__(self, seed: int) -> None:
        self.rng = random.Random(seed)

    def integer(self, lo: int, hi: int) -> int:
        return self.rng.randint(lo, hi)

    def unit(self) -> float:
        return self.rng.random()


class DrawChooser(Chooser):
    """Choices from hypothesis draws (``draw`` of ``st.composite`` or ``data.draw``)."""

    def __init__(self, draw: Callable[[Any], Any]) -> None:
        from hypothesis import strategies as st

        self.draw, self.st = draw, st

    def integer(self, lo: int, hi: int) -> int:
        return self.draw(self.st.integers(lo, hi))

    def unit(self) -> float:
        # 2**20 steps shrink towards 0, i.e. towards "no" for chance() and the low end of ranges
        return self.draw(self.st.integers(0, 1 << 20)) / float(1 << 20)


# --- numbers -----------------------------------------------------------------------------------


def _round(ch: Chooser, x: float) -> float:
    """Keep a few significant digits (readable reproducers), or all of them."""
    if x == 0 or not math.isfinite(x) or ch.chance(0.3):
        return x
    digits = ch.choice((1, 2, 3, 4, 6))
    return float(f"{x:.{digits}g}")


def _range(ch: Chooser) -> tuple[float, float]:
    kind = ch.choice(("unit", "unit", "symmetric", "symmetric", "offset", "narrow", "wide",
                      "decimal", "far"))
    if kind == "unit":
        return 0.0, 1.0
    if kind == "symmetric":
        a = ch.choice((1.0, 0.3, 2.5, 10.0, 100.0))
        return -a, a
    if kind == "offset":
        lo = _round(ch, ch.uniform(-50, 50))
        return lo, lo + ch.choice((0.5, 1.0, 7.0, 3.14, 25.0))
    if kind == "narrow":
        lo = _round(ch, ch.uniform(-1, 1))
        return lo, lo + ch.choice((1e-3, 1e-6, 2.5e-9))
    if kind == "wide":
        a = ch.choice((1e6, 1e9, 3e12))
        return -a if ch.chance(0.5) else 0.0, a
    if kind == "decimal":
        return -0.56, 3.14
    lo = ch.choice((1000.0, 123456.0, -1e7))
    return lo, lo + ch.choice((0.5, 10.0))


class _Anchors:
    """Points of a variable's universe that make shapes nasty: the ends, the middle, earlier
    parameters (degenerate sides), near-misses of those, and plain random values."""

    def __init__(self, ch: Chooser, lo: float, hi: float) -> None:
        self.ch, self.lo, self.hi = ch, lo, hi
        self.used: list[float] = []

    def draw(self) -> float:
        ch, lo, hi = self.ch, self.lo, self.hi
        w = hi - lo
        k = ch.integer(0, 9)
        if k == 0:
            x = lo
        elif k == 1:
            x = hi
        elif k == 2:
            x = lo + w / 2
        elif k == 3 and self.used:
            x = ch.choice(self.used)
        elif k == 4 and self.used:
            x = ch.choice(self.used) + w * ch.choice((1e-12, -1e-9, 1e-6))
        elif k == 5:
            x = lo + w * ch.uniform(-0.3, 1.3)  # may reach beyond the range
        else:
            x = _round(ch, lo + w * ch.unit())
        self.used.append(x)
        return x

    def width(self) -> float:
        w = self.hi - self.lo
        return _round(self.ch, w * 10 ** self.ch.uniform(-3, 0.3))

    def slope(self) -> float:
        s = 10 ** self.ch.uniform(-0.5, 2.5) / (self.hi - self.lo)
        if self.ch.chance(0.05):
            return 0.0
        return _round(self.ch, -s if self.ch.chance(0.4) else s)


def _ordered(anchors: _Anchors, n: int) -> list[float]:
    xs = sorted(anchors.draw() for _ in range(n))
    if xs[0] == xs[-1]:  # zero width is not a shape: widen to the right
        xs[-1] = xs[0] + (anchors.hi - anchors.lo) * 0.25
    return xs


def _shape_params(ch: Chooser, shape: str, a: _Anchors) -> tuple[tuple[float, ...], bool]:
    pairs = False
    if shape == "triangle":
        p: list[float] = _ordered(a, 3)
    elif shape == "trapezoid":
        p = _ordered(a, 4)
    elif shape == "rectangle":
        p = _ordered(a, 2)
    elif shape == "ramp":
        p = _ordered(a, 2)
        if ch.chance(0.4):
            p.reverse()
    elif shape == "points":
        n = ch.integer(2, 5)
        xs = sorted(a.draw() for _ in range(n))
        ys = [ch.choice((0.0, 1.0, 0.5, _round(ch, ch.unit()))) for _ in range(n)]
        p = [v for xy in zip(xs, ys) for v in xy]
        pairs = ch.chance(0.5)
    elif shape == "gaussian":
        p = [a.draw(), a.width()]
    elif shape == "gaussian2":
        p = [a.draw(), a.width(), a.draw(), a.width()]
    elif shape == "bell":
        p = [a.draw(), a.width(), ch.choice((0.5, 1.0, 2.0, 2.5, 3.0, _round(ch, ch.uniform(0.1, 5))))]
    elif shape == "sigmoid":
        p = [a.draw(), a.slope()]
    elif shape in ("sigmoid_difference", "sigmoid_product"):
        left, right = sorted((a.draw(), a.draw()))
        p = [left, a.slope(), a.slope(), right]
    elif shape in ("s_shape", "z_shape"):
        p = _strict(a, 2)
    elif shape == "pi_shape":
        bl, tl = _strict(a, 2)
        tr = max(tl, a.draw())
        br = tr + (a.hi - a.lo) * ch.choice((0.1, 0.3, 1e-6))
        p = [bl, tl, tr, br]
    elif shape == "cosine":
        p = [a.draw(), a.width()]
    elif shape == "spike":
        p = [a.draw(), a.width()]
    elif shape == "singleton":
        p = [a.draw()]
    elif shape in ("arc", "concave"):  # either direction; the two must differ
        p = _strict(a, 2)
        if ch.chance(0.5):
            p.reverse()
    elif shape == "binary":
        start = a.draw()
        p = [start, start + (a.hi - a.lo) * ch.choice((1.0, -1.0, 1e-3, -1e-3, 1e6, -1e6))]
    elif shape == "semi_ellipse":
        p = _strict(a, 2)
    else:
        raise ValueError(shape)
    return tuple(float(v) for v in p), pairs


def _fn(v: float) -> str:
    """A number inside a formula: negative ones as a negation, which the grammar reads."""
    text = number(abs(v))
    return f"-{text}" if v < 0 or math.copysign(1.0, v) < 0 else text


def _formula_of_x(ch: Chooser, a: _Anchors) -> str:
    """A function input term: shapes written as formulas (well-conditioned, so that rounding
    stays far below the checks' tolerance), with comparisons, min/max and transcendentals."""
    c, w = a.draw(), max(a.width(), (a.hi - a.lo) * 1e-3)
    lo, mid, hi = _strict(a, 3)
    k = ch.integer(0, 8)
    if k == 0:
        return f"exp(-((x - {_fn(c)}) / {_fn(w)})^2)"
    if k == 1:
        return (f"lt(x, {_fn(mid)}) * (x - {_fn(lo)}) / ({_fn(mid)} - {_fn(lo)}) + "
                f"ge(x, {_fn(mid)}) * ({_fn(hi)} - x) / ({_fn(hi)} - {_fn(mid)})")
    if k == 2:
        return f"max(0, min(1, (x - {_fn(c)}) / {_fn(w)}))"
    if k == 3:
        return f"1 / (1 + abs((x - {_fn(c)}) / {_fn(w)})**2)"
    if k == 4:
        return f"0.5 + 0.5 * tanh((x - {_fn(c)}) / {_fn(w)})"
    if k == 5:
        return f"sin(pi * (x - {_fn(lo)}) / ({_fn(hi)} - {_fn(lo)}))^2 * le(x, {_fn(hi)})"
    if k == 6:
        return f"sqrt(abs(x - {_fn(c)}) / {_fn(w)}) / (1 + sqrt(abs(x - {_fn(c)}) / {_fn(w)}))"
    if k == 7:
        return f"{_fn(_round(ch, ch.unit()))}"  # a constant degree
    return f"gt(x, {_fn(c)}) * -(-1)"  # a step, written with unary minus twice


def _formula_of_inputs(ch: Chooser, n_inputs: int, lo: float, hi: float) -> str:
    """A Takagi-Sugeno function term: z of the inputs, of the size of the output's range."""
    i, j = ch.integer(0, n_inputs - 1), ch.integer(0, n_inputs - 1)
    base, size = _round(ch, lo + (hi - lo) * ch.unit()), (hi - lo) / 2
    k = ch.integer(0, 5)
    if k == 0:
        return f"{_fn(base)} + {_fn(_round(ch, size))} * sin(x{i})"
    if k == 1:
        return f"{_fn(base)} + {_fn(_round(ch, size))} * tanh(x{i} - x{j})"
    if k == 2:  # bounded by the size, and no cancellation of large values in float
        return (f"{_fn(base)} + {_fn(_round(ch, size))} * (max(x{i}, x{j}) - min(x{i}, x{j}))"
                f" / (1 + abs(x{i}) + abs(x{j}))")
    if k == 3:
        return f"{_fn(base)} + {_fn(_round(ch, size))} * exp(-abs(x{i}))"
    if k == 4:
        return f"{_fn(base)} * (1 + 0 * x{i})"
    return f"{_fn(base)} + fmod(x{i}, 1) - x{j} % 1"


def _strict(a: _Anchors, n: int) -> list[float]:
    xs = sorted(a.draw() for _ in range(n))
    for i in range(1, n):
        if xs[i] <= xs[i - 1]:
            xs[i] = xs[i - 1] + (a.hi - a.lo) * 0.2
    return xs


# --- names -------------------------------------------------------------------------------------


def _term_names(ch: Chooser, n: int, var_index: int, portable: bool = False) -> list[str]:
    style = ch.integer(0, 9)
    if portable and style in (1, 2):
        style = 3
    if style == 0:  # the paper's labels
        base = ["NB", "NM", "NS", "Z", "PS", "PM", "PB"]
        if n <= len(base):
            return base[:n]
    names = [f"t{k}" for k in range(n)]
    if style == 1 and n >= 1:
        names[ch.integer(0, n - 1)] = ch.choice(HEDGES)  # a term called like a hedge is legal
    if style == 2 and n >= 1:
        names[0] = "Term_" + "x" * ch.integer(20, 60)  # long names reach C identifiers
    return names


# --- variables ---------------------------------------------------------------------------------


def _terms(ch: Chooser, var_index: int, lo: float, hi: float, shapes: Sequence[str],
           max_terms: int, portable: bool = False
           ) -> tuple[tuple[TermSpec | PartitionSpec, ...], bool]:
    """Terms of a membership variable; returns (items, every term piecewise-linear)."""
    anchors = _Anchors(ch, lo, hi)
    items: list[TermSpec | PartitionSpec] = []
    if ch.chance(0.35):
        n = ch.integer(2, 7)
        names = tuple(_term_names(ch, n, var_index, portable))
        shape = ch.choice((None,) + (PARTITION_SHAPES[:3] if portable else PARTITION_SHAPES))
        shoulders = ch.choice((None, True, False))
        items.append(PartitionSpec(names, shape, shoulders))
        pl = shape in (None, "triangle", "trapezoid")
        if ch.chance(0.2):  # a partition plus an extra hand-written term
            sh = ch.choice(tuple(s for s in shapes if s != "function"))
            params, pairs = _shape_params(ch, sh, anchors)
            items.append(TermSpec("extra", sh, params, pairs))
            pl = pl and sh in PIECEWISE_LINEAR + ("binary",)
        return tuple(items), pl
    n = ch.integer(1, max_terms)
    names = _term_names(ch, n, var_index, portable)
    pl = True
    for name in names:
        sh = ch.choice(shapes)
        if sh == "function":
            items.append(TermSpec(name, "function", (), formula=_formula_of_x(ch, anchors)))
            pl = False
            continue
        params, pairs = _shape_params(ch, sh, anchors)
        items.append(TermSpec(name, sh, params, pairs))
        pl = pl and sh in PIECEWISE_LINEAR + ("binary",)
    return tuple(items), pl


def _input(ch: Chooser, i: int, portable: bool = False, extended: bool = False) -> VarSpec:
    lo, hi = _range(ch)
    if portable:
        shapes = ch.choice((PORTABLE_SHAPES, PORTABLE_PL, ("triangle", "trapezoid")))
        items, _ = _terms(ch, i, lo, hi, shapes, 5, portable)
        return VarSpec("input", f"x{i}", lo, hi, items)
    shapes = ch.choice((SHAPES, PIECEWISE_LINEAR, ("triangle", "trapezoid")))
    if extended:
        shapes = shapes + TERMS16
    items, _ = _terms(ch, i, lo, hi, shapes, 5)
    oor = ch.choice((None, None, None, "clamp", "error"))
    unit = ch.choice((None, None, "m", '"rad/s"', "%"))
    return VarSpec("input", f"x{i}", lo, hi, items, unit=unit, out_of_range=oor)


def _output(ch: Chooser, o: int, n_inputs: int, sugeno: bool, portable: bool = False,
            extended: bool = False) -> tuple[VarSpec, bool]:
    lo, hi = _range(ch)
    name = f"y{o}"
    default = None
    if portable:  # MATLAB's no-rule value: the middle of the range
        default = lo + (hi - lo) / 2
    elif ch.chance(0.6):
        default = ch.choice((lo, hi, lo + (hi - lo) / 2, _round(ch, lo + (hi - lo) * ch.unit())))
        default = min(max(default, lo), hi)
    if sugeno:
        n = ch.integer(1, 5)
        items: list[TermSpec] = []
        for k, tn in enumerate(_term_names(ch, n, 10 + o, portable)):
            if extended and ch.chance(0.3):
                items.append(TermSpec(tn, "function", (),
                                      formula=_formula_of_inputs(ch, n_inputs, lo, hi)))
                continue
            if ch.chance(0.5):
                items.append(TermSpec(tn, "constant", (_round(ch, lo + (hi - lo) * ch.uniform(-0.2, 1.2)),)))
            else:
                coef = tuple(_round(ch, ch.uniform(-2, 2)) if ch.chance(0.8) else 0.0
                             for _ in range(n_inputs))
                items.append(TermSpec(tn, "linear", coef + (_round(ch, lo + (hi - lo) * ch.unit()),)))
        defuzz = None if portable else ch.choice((None, None) + SUGENO)
        return VarSpec("output", name, lo, hi, tuple(items), default=default,
                       defuzzifier=defuzz), True
    if portable:
        shapes = ch.choice((PORTABLE_SHAPES, PORTABLE_PL, ("triangle", "trapezoid")))
        terms, pl = _terms(ch, 10 + o, lo, hi, shapes, 5, portable)
        return VarSpec("output", name, lo, hi, terms, default=default), pl
    shapes = ch.choice((SHAPES, PIECEWISE_LINEAR, PIECEWISE_LINEAR, ("triangle", "trapezoid")))
    if extended:  # binary is piecewise linear (a step), the others smooth
        shapes = shapes + TERMS16
    terms, pl = _terms(ch, 10 + o, lo, hi, shapes, 5)
    defuzz = ch.choice((None, None, None) + MAMDANI)
    return VarSpec("output", name, lo, hi, terms, default=default, defuzzifier=defuzz), pl


# --- rules -------------------------------------------------------------------------------------


def _literal(ch: Chooser, inputs: Sequence[VarSpec]) -> IsSpec:
    v = ch.choice(inputs)
    hedges: tuple[str, ...] = ()
    if ch.chance(0.3):
        hedges = tuple(ch.choice(HEDGES) for _ in range(ch.integer(1, 2)))
    return IsSpec(v.name, ch.choice(v.term_names), hedges, ch.chance(0.2))


def _expr(ch: Chooser, inputs: Sequence[VarSpec], depth: int) -> ExprSpec:
    k = ch.integer(0, 9) if depth > 0 else 0
    if k <= 4:
        e: ExprSpec = _literal(ch, inputs)
    elif k == 5:
        e = NotSpec(_expr(ch, inputs, depth - 1))
    else:
        ops = tuple(_expr(ch, inputs, depth - 1) for _ in range(ch.integer(2, 3)))
        e = AndSpec(ops) if k <= 7 else OrSpec(ops)
    if ch.chance(0.1):
        e = ParenSpec(e)
    return e


def _weight(ch: Chooser) -> float | None:
    if not ch.chance(0.35):
        return None
    return ch.choice((1.0, 0.0, 0.5, 1e-16, 1e-300, 0.999999, _round(ch, ch.unit())))


def _flat(ch: Chooser, inputs: Sequence[VarSpec]) -> ExprSpec:
    """A .fis rule: one connective over literals of distinct inputs, 'is not' allowed."""
    pool = list(inputs)
    k = ch.integer(1, len(pool))
    lits: tuple[ExprSpec, ...] = tuple(
        IsSpec(v.name, ch.choice(v.term_names), (), ch.chance(0.2))
        for v in (pool.pop(ch.integer(0, len(pool) - 1)) for _ in range(k)))
    if len(lits) == 1:
        return lits[0]
    return AndSpec(lits) if ch.chance(0.6) else OrSpec(lits)


def _rule(ch: Chooser, inputs: Sequence[VarSpec], outputs: Sequence[VarSpec],
          portable: bool = False) -> RuleSpec:
    n = ch.integer(1, len(outputs))
    chosen = list(outputs)
    order = [chosen.pop(ch.integer(0, len(chosen) - 1)) for _ in range(n)]
    cons = tuple((o.name, ch.choice(o.term_names)) for o in order)
    antecedent = _flat(ch, inputs) if portable else _expr(ch, inputs, ch.integer(0, 3))
    return RuleSpec(antecedent, cons, _weight(ch),
                    ch.choice((", ", ", ", " and ", "parens")), ch.choice(("weight", "with")))


def _subset(ch: Chooser, names: Sequence[str]) -> tuple[str, ...]:
    """A non-empty selection of names in some order (a table lists any order, each once)."""
    pool = list(names)
    k = ch.integer(1, len(pool))
    return tuple(pool.pop(ch.integer(0, len(pool) - 1)) for _ in range(k))


def _tables(ch: Chooser, inputs: Sequence[VarSpec], outputs: Sequence[VarSpec]) -> list[TableSpec]:
    idx = list(range(len(inputs)))
    r = idx.pop(ch.integer(0, len(idx) - 1))
    c = idx.pop(ch.integer(0, len(idx) - 1))
    row, col = inputs[r], inputs[c]
    outs = _subset(ch, [o.name for o in outputs])
    whens: list[tuple[str, str] | None] = [None]
    if idx and ch.chance(0.5):  # a stack: one table per chosen term of a third input
        w = inputs[ch.choice(idx)]
        whens = [(w.name, t) for t in _subset(ch, w.term_names)]
    header = _subset(ch, col.term_names)
    row_terms = _subset(ch, row.term_names)
    tables = []
    for when in whens:
        rows = []
        for label in row_terms:
            cells: list[tuple[str | None, ...] | None] = []
            for _ in header:
                if ch.chance(0.15):
                    cells.append(None)
                    continue
                cell = tuple(None if ch.chance(0.1) else ch.choice(outputs[[o.name for o in outputs].index(name)].term_names)
                             for name in outs)
                cells.append(None if all(v is None for v in cell) else cell)
            rows.append((label, tuple(cells)))
        tables.append(TableSpec(row.name, col.name, outs, header, tuple(rows), when))
    return tables


# --- the system --------------------------------------------------------------------------------


def _op(ch: Chooser, name: str) -> str:
    aliases = ALIASES.get(name, ())
    if aliases and ch.chance(0.15):
        return ch.choice(aliases)
    return name


def generate(ch: Chooser, portable: bool = False, extended: bool = False) -> SystemSpec:
    """A random valid system; ``portable`` keeps to what MATLAB's .fis can say (see above);
    ``extended`` also draws the shapes of ``TERMS16``."""
    n_in = ch.integer(1, 4)
    inputs = [_input(ch, i, portable, extended) for i in range(n_in)]
    n_out = ch.integer(1, 3)
    all_sugeno = ch.chance(0.25)
    outputs: list[VarSpec] = []
    pl: list[bool] = []
    for o in range(n_out):
        sugeno = all_sugeno if portable else (all_sugeno or ch.chance(0.15))
        v, linear = _output(ch, o, n_in, sugeno, portable, extended)
        outputs.append(v)
        pl.append(linear)

    settings: list[tuple[str, str]] = []
    if portable:
        tnorm = ch.choice(("min", "prod"))
        snorm = {"min": "max", "prod": "probor"}[tnorm]  # De Morgan duals, as .fis needs
        impl = ch.choice(("min", "prod"))
        agg = ch.choice(("max", "sum", "probor"))
    else:
        tnorm = ch.choice(TNORMS)
        snorm = ch.choice(SNORMS)
        impl = ch.choice(("min", "prod", "min", "prod") + TNORMS)
        agg = ch.choice(("max", "sum", "max", "sum") + SNORMS)
    if ch.chance(0.8):
        settings.append(("and", _op(ch, tnorm)))
    else:
        tnorm = "min"
    if ch.chance(0.8) or (portable and tnorm != "min"):
        settings.append(("or", _op(ch, snorm)))
    else:
        snorm = "max"
    if ch.chance(0.8):
        settings.append(("implication", _op(ch, impl)))
    else:
        impl = "min"
    if ch.chance(0.8):
        settings.append(("aggregation", _op(ch, agg)))
    else:
        agg = "max"
    mamdani = [o for o in outputs if not o.sugeno]
    defuzz = "centroid"
    if portable:  # one defuzzifier for all outputs, on evalfis' 101 samples
        if mamdani:
            settings.append(("defuzzifier", ch.choice(("centroid", "bisector", "mom"))))
            settings.append(("resolution", "101"))
        elif ch.chance(0.5):
            settings.append(("defuzzifier", ch.choice(SUGENO)))
    elif ch.chance(0.7):
        defuzz = ch.choice(MAMDANI if mamdani else SUGENO + MAMDANI)
        settings.append(("defuzzifier", _op(ch, defuzz)))

    def exactable(o: VarSpec, linear: bool) -> bool:
        d = o.defuzzifier or (defuzz if defuzz in MAMDANI else "centroid")
        return (o.sugeno or (linear and d == "centroid" and impl in ("min", "prod")
                             and agg in ("max", "sum")))

    ok = [exactable(o, p) for o, p in zip(outputs, pl)]
    sys_res: int | str | None = None
    if not portable and ch.chance(0.5):
        sys_res = "exact" if (all(ok) and ch.chance(0.5)) else ch.choice(RESOLUTIONS)
        settings.append(("resolution", str(sys_res)))
    for k, o in enumerate(outputs):
        res: int | str | None = None
        if portable:
            continue
        if sys_res == "exact" and not ok[k]:
            res = ch.choice(RESOLUTIONS)
        elif ch.chance(0.25):
            res = "exact" if ok[k] and ch.chance(0.5) else ch.choice(RESOLUTIONS)
        if res is not None:
            outputs[k] = VarSpec(o.kind, o.name, o.low, o.high, o.items, o.unit, o.default,
                                 o.defuzzifier, res, o.out_of_range)
    if ch.chance(0.3) and not portable:
        settings.append(("out_of_range", ch.choice(("clamp", "error"))))
    order = list(settings)
    if ch.chance(0.3):  # settings may come in any order
        order = [order.pop(ch.integer(0, len(order) - 1)) for _ in range(len(order))]

    blocks: list[Block] = []
    for _ in range(ch.choice((1, 1, 1, 2, 0)) if ch.chance(0.97) else 0):
        items: list[RuleSpec | TableSpec] = []
        for _ in range(ch.integer(0 if ch.chance(0.1) else 1, 6)):
            items.append(_rule(ch, inputs, outputs, portable))
        if n_in >= 2 and ch.chance(0.3):
            items.extend(_tables(ch, inputs, outputs))
        blocks.append(tuple(items))
    names = tuple(ch.choice((None, None, "main", "extra")) for _ in blocks)
    spec = SystemSpec(name=ch.choice(("s", "fuzz", "gen_system")), settings=tuple(order),
                      inputs=tuple(inputs), outputs=tuple(outputs), blocks=tuple(blocks),
                      doc=ch.choice((None, None, "a generated system")),
                      keyword_case=ch.choice(("lower", "lower", "lower", "upper", "title")),
                      block_names=names)
    # drawn last, so that adding descriptions left every earlier seed's system as it was
    described_in = tuple(replace(v, doc=ch.choice(("distance to the wall", "µ-scale input, ±")))
                         if ch.chance(0.1) else v for v in spec.inputs)
    described_out = tuple(replace(v, doc="a described output") if ch.chance(0.1) else v
                          for v in spec.outputs)
    return spec.with_(inputs=described_in, outputs=described_out)


def systems() -> Any:
    """The hypothesis strategy of generated specs."""
    from hypothesis import strategies as st

    @st.composite
    def build(draw: Callable[[Any], Any]) -> SystemSpec:
        return generate(DrawChooser(draw), portable=draw(st.integers(0, 3)) == 3)

    return build()


def seeded(seed: int) -> SystemSpec:
    """The system of one seed; every fourth seed (3, 7, ...) keeps to the portable profile."""
    return generate(RandomChooser(seed), portable=seed % 4 == 3)


def seeded_terms(seed: int) -> SystemSpec:
    """The 'terms' profile: the default generator with issue 16's shapes in every shape list, on
    its own seeds (seed + 1_000_000: a different stream from the default corpus's), made
    ``benign``, so that what it finds is about the terms."""
    return benign(generate(RandomChooser(1_000_000 + seed), extended=True))


BENIGN = {"and": ("min", "prod"), "or": ("max", "probor"), "implication": ("min", "prod"),
          "aggregation": ("max", "sum"), "defuzzifier": ("centroid", "weighted_average",
                                                         "weighted_sum")}
CALM_HEDGES = {"seldom": "very", "somewhat": "extremely"}


def benign(spec: SystemSpec) -> SystemSpec:
    """The spec with Lipschitz operators only: min/prod and max/probor, implication min/prod,
    aggregation max/sum, the centroid (or a Takagi-Sugeno mean), and no hedge whose slope is
    unbounded (seldom → very, somewhat → extremely). The default corpus tests those operators
    and their known issue-11 failures (threshold norms, stepped defuzzifiers, √ near 1); here
    they would hide what the new terms do."""
    def calm(e: ExprSpec) -> ExprSpec:
        if isinstance(e, IsSpec):
            return replace(e, hedges=tuple(CALM_HEDGES.get(h, h) for h in e.hedges))
        if isinstance(e, (NotSpec, ParenSpec)):
            return replace(e, operand=calm(e.operand))
        return replace(e, operands=tuple(calm(o) for o in e.operands))

    settings = []
    for key, value in spec.settings:
        allowed = BENIGN.get(key)
        canon = next((k for k, names in ALIASES.items() if value.lower() in names), value.lower())
        if allowed is not None and canon not in allowed:
            value = allowed[sum(map(ord, value)) % 2] if key != "defuzzifier" else (
                "centroid" if canon in MAMDANI else "weighted_average")
        settings.append((key, value))
    def own(d: str | None) -> str | None:
        canon = next((k for k, names in ALIASES.items() if (d or "").lower() in names),
                     (d or "").lower())
        return None if canon in MAMDANI else d

    outputs = tuple(replace(o, defuzzifier=own(o.defuzzifier)) for o in spec.outputs)
    blocks = tuple(tuple(replace(it, antecedent=calm(it.antecedent)) if isinstance(it, RuleSpec)
                         else it for it in block) for block in spec.blocks)
    return spec.with_(settings=tuple(settings), outputs=outputs, blocks=blocks)
