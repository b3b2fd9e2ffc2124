"""The model lowered to arrays: the one input of every backend (engine, lookup tables, C, exporters).

``lower(system)`` returns a frozen ``IR``. Nothing in it refers back to pydantic models, so a
backend reads numbers, codes and names only. Layout (all indices 0-based; ``int32`` unless noted):

Vocabulary codes (stable; a C generator can emit them as enums)
    ``SHAPE_NAMES``   shape id → membership-function name (``fuzzydsl.membership.SHAPES`` order)
    ``MODIFIERS``     modifier code → name; code 0 is padding (no-op), then the hedges, then
                      ``not`` (μ ↦ 1 − μ). Formulas in ``fuzzydsl.norms.HEDGES``.
    Operators are carried by canonical name (``"min"``, ``"probor"``, …; see ``fuzzydsl.model``).

Per input ``InputIR`` / per output ``OutputIR``
    ``low, high``         the universe
    ``shape_ids``         (n_terms,)            shape id of each term
    ``params``            (n_terms, P) float64  term parameters, NaN-padded to the widest term
    ``n_params``          (n_terms,)            how many entries of each ``params`` row are real
    inputs:  ``clamp``    True: clamp to [low, high]; False: out-of-range input is an error
    outputs: ``sugeno``   constant/linear terms; then ``coefficients`` (n_terms, n_inputs + 1)
                          float64 gives z = Σᵢ cᵢ·inputᵢ + c₀ (inputs in declaration order, the
                          constant last; a ``constant(v)`` term is zeros + v; a ``function``
                          term is zeros, its z the formula whose key is its one parameter,
                          ``fuzzydsl.formula.lookup(key)``, of the inputs by name)
             ``defuzzifier``  canonical name; ``exact`` True → closed-form centroid, else
                          ``resolution`` samples (see ``fuzzydsl.defuzz`` for the sampling rule)
             ``default``  the declared no-rule value or NaN; ``fallback`` what is used when no
                          rule fires: the default, else the middle of the range (MATLAB's choice)
             ``poly_x, poly_y`` (n_terms, V) float64 and ``poly_len`` (n_terms,): for
                          piecewise-linear terms, the vertices of μ clipped to [low, high] (a
                          vertical edge is two vertices at one x), NaN-padded; ``poly_len`` 0 for
                          smooth shapes

Rules (n_rules rows, in source order; tables expand row by row, cell by cell)
    ``weights``       (n_rules,) float64: firing strength = weight · degree of the antecedent
    ``consequents``   (n_rules, n_outputs): term index of each output's conclusion, −1 = none
    ``kind``          (n_rules,) int8: ``AND`` (0) / ``OR`` (1): the antecedent is the t-norm /
                      s-norm of the literals in ``terms``/``chains`` below; ``PROGRAM`` (2): a
                      general and/or/not tree, only ``program`` describes it
    ``terms``         (n_rules, n_inputs): per input, the term tested, −1 = input not tested
                      (identity: 1 for AND, 0 for OR)
    ``chains``        (n_rules, n_inputs): per input, the modifier chain applied to that term's μ
                      (index into ``chain_table``; 0 = none)
    ``chain_table``   (n_chains, H) int8: modifier codes applied left to right (innermost first),
                      0-padded. ``x is not very T`` is [very, not]: μ ↦ 1 − μ².
    ``program``       (n_instructions, 4): postfix code for every rule (also the AND/OR ones, so a
                      backend may use the program alone); rule r is
                      ``program[program_start[r]:program_start[r + 1]]``. Instructions
                      (op, a, b, c): ``LOAD`` (0, input, term, chain) pushes a literal's degree;
                      ``AND`` (1, n, 0, 0) / ``OR`` (2, n, 0, 0) pop n values, push their
                      t-norm / s-norm; ``NOT`` (3, 0, 0, 0) replaces the top x by 1 − x.
    ``program_start`` (n_rules + 1,)
    ``rule_lines``    (n_rules, 2): source line and column of each rule, for messages/comments

System
    ``and_, or_, implication, aggregation`` canonical operator names; ``n_inputs, n_outputs``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Sequence

import numpy as np

from .errors import FuzzyValueError
from .membership import SHAPES
from .type2.fou import refusal
from .model import (EXACT_AGGREGATIONS, EXACT_IMPLICATIONS, HEDGES, And, Expression, Is,
                    Not, Or, System, Variable, exact_obstacle)

SHAPE_NAMES: tuple[str, ...] = tuple(SHAPES)
MODIFIERS: tuple[str, ...] = ("", *HEDGES, "not")
MOD_NOT = MODIFIERS.index("not")

AND, OR, PROGRAM = 0, 1, 2
OP_LOAD, OP_AND, OP_OR, OP_NOT = 0, 1, 2, 3
DEFAULT_RESOLUTION = 101  # MATLAB's default number of samples



def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class InputIR:
    name: str
    low: float
    high: float
    term_names: tuple[str, ...]
    shape_ids: np.ndarray
    params: np.ndarray
    n_params: np.ndarray
    clamp: bool

    @property
    def n_terms(self) -> int:
        return len(self.term_names)

    def shape(self, t: int) -> str:
        return SHAPE_NAMES[int(self.shape_ids[t])]

    def term_params(self, t: int) -> tuple[float, ...]:
        return tuple(float(v) for v in self.params[t, : self.n_params[t]])


@dataclass(frozen=True, eq=False)
class OutputIR(InputIR):
    sugeno: bool = False
    coefficients: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    defuzzifier: str = "centroid"
    exact: bool = False
    resolution: int = DEFAULT_RESOLUTION
    default: float = float("nan")
    fallback: float = 0.0
    poly_x: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    poly_y: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    poly_len: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int32))

    @property
    def has_default(self) -> bool:
        return not np.isnan(self.default)

    @property
    def piecewise_linear(self) -> bool:
        return bool(np.all(self.poly_len > 0))

    def polyline(self, t: int) -> tuple[np.ndarray, np.ndarray]:
        n = int(self.poly_len[t])
        return self.poly_x[t, :n], self.poly_y[t, :n]


@dataclass(frozen=True, eq=False)
class IR:
    name: str
    inputs: tuple[InputIR, ...]
    outputs: tuple[OutputIR, ...]
    and_: str
    or_: str
    implication: str
    aggregation: str
    weights: np.ndarray
    consequents: np.ndarray
    kind: np.ndarray
    terms: np.ndarray
    chains: np.ndarray
    chain_table: np.ndarray
    program: np.ndarray
    program_start: np.ndarray
    rule_lines: np.ndarray

    @property
    def n_inputs(self) -> int:
        return len(self.inputs)

    @property
    def n_outputs(self) -> int:
        return len(self.outputs)

    @property
    def n_rules(self) -> int:
        return int(self.weights.shape[0])

    @property
    def input_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.inputs)

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.outputs)

    def rule_program(self, r: int) -> np.ndarray:
        return self.program[self.program_start[r]: self.program_start[r + 1]]

    def chain(self, c: int) -> tuple[str, ...]:
        """The modifier names of chain c, innermost first."""
        return tuple(MODIFIERS[k] for k in self.chain_table[c] if k)


# --- lowering --------------------------------------------------------------------------------


def _term_arrays(var: Variable) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    width = max((len(t.params) for t in var.terms), default=0)  # an input may have no terms
    params = np.full((len(var.terms), width), np.nan)
    for i, t in enumerate(var.terms):
        params[i, : len(t.params)] = t.params
    shape_ids = np.array([SHAPE_NAMES.index(t.shape) for t in var.terms], dtype=np.int32)
    n_params = np.array([len(t.params) for t in var.terms], dtype=np.int32)
    return _frozen(shape_ids), _frozen(params), _frozen(n_params)


def _polylines(var: Variable) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    polys = []
    for t in var.terms:
        shape = SHAPES[t.shape]
        polys.append(shape.polyline(t.params, var.low, var.high) if shape.polyline is not None
                     else (np.zeros(0), np.zeros(0)))
    width = max(1, max(len(x) for x, _ in polys))
    px = np.full((len(polys), width), np.nan)
    py = np.full((len(polys), width), np.nan)
    for i, (x, y) in enumerate(polys):
        px[i, : len(x)] = x
        py[i, : len(y)] = y
    lens = np.array([len(x) for x, _ in polys], dtype=np.int32)
    return _frozen(px), _frozen(py), _frozen(lens)


def _output(system: System, out: Variable) -> OutputIR:
    shape_ids, params, n_params = _term_arrays(out)
    n_in = len(system.inputs)
    coefficients = np.zeros((len(out.terms), n_in + 1))
    if out.is_sugeno:
        for i, t in enumerate(out.terms):
            if t.shape == "constant":
                coefficients[i, -1] = t.params[0]
            elif t.shape == "function":
                pass  # z is its formula of the inputs (``term_params`` holds its key)
            else:
                coefficients[i] = t.params
    resolution = system.resolution_of(out)
    obstacle = exact_obstacle(system, out)
    if resolution == "exact" and obstacle is not None:
        span = (system.settings.spans.get("resolution") if out.resolution is None else None) \
            or out.span
        raise FuzzyValueError(f"resolution = exact is impossible for output '{out.name}': "
                              f"{obstacle}", span, path=system.path,
                              hint="give a number of samples, e.g. resolution = 101")
    exact = obstacle is None and not isinstance(resolution, int)
    n_samples = resolution if isinstance(resolution, int) else DEFAULT_RESOLUTION
    default = float("nan") if out.default is None else float(out.default)
    fallback = default if out.default is not None else 0.5 * (out.low + out.high)
    px, py, plen = _polylines(out)
    return OutputIR(name=out.name, low=float(out.low), high=float(out.high),
                    term_names=out.term_names, shape_ids=shape_ids, params=params,
                    n_params=n_params, clamp=True, sugeno=out.is_sugeno,
                    coefficients=_frozen(coefficients), defuzzifier=system.defuzzifier_of(out),
                    exact=exact, resolution=n_samples, default=default, fallback=fallback,
                    poly_x=px, poly_y=py, poly_len=plen)


class _RuleLowering:
    """Collects modifier chains and postfix programs while the rules are lowered."""

    def __init__(self, system: System) -> None:
        self.system = system
        self.inputs = {v.name: i for i, v in enumerate(system.inputs)}
        self.term_index = [{t: j for j, t in enumerate(v.term_names)} for v in system.inputs]
        self.chain_ids: dict[tuple[int, ...], int] = {(): 0}

    def chain(self, codes: Sequence[int]) -> int:
        key = tuple(codes)
        return self.chain_ids.setdefault(key, len(self.chain_ids))

    def literal(self, p: Is, negate: bool = False) -> tuple[int, int, int]:
        """(input, term, chain) of a proposition; hedges written outermost-first apply last."""
        codes = [MODIFIERS.index(h) for h in reversed(p.hedges)]
        if p.negated:
            codes.append(MOD_NOT)
        if negate:
            codes.append(MOD_NOT)
        codes = _cancel_double_not(codes)
        i = self.inputs[p.variable]
        return i, self.term_index[i][p.term], self.chain(codes)

    def program(self, expr: Expression, out: list[tuple[int, int, int, int]]) -> None:
        if isinstance(expr, Is):
            out.append((OP_LOAD, *self.literal(expr)))
        elif isinstance(expr, Not):
            if isinstance(expr.operand, Is):
                out.append((OP_LOAD, *self.literal(expr.operand, negate=True)))
            else:
                self.program(expr.operand, out)
                out.append((OP_NOT, 0, 0, 0))
        else:
            for op in expr.operands:
                self.program(op, out)
            if len(expr.operands) > 1:
                out.append((OP_AND if isinstance(expr, And) else OP_OR, len(expr.operands), 0, 0))

    def flat(self, expr: Expression) -> tuple[int, list[tuple[int, int, int]]] | None:
        """(AND|OR, literals) when the antecedent is one connective over literals of distinct
        inputs (nested same-connective groups flattened), else None."""
        if isinstance(expr, (Is, Not)):
            lit = self._literal_of(expr)
            return (AND, [lit]) if lit is not None else None
        kind = AND if isinstance(expr, And) else OR
        lits: list[tuple[int, int, int]] = []
        stack = list(expr.operands)
        while stack:
            e = stack.pop(0)
            if (kind == AND and isinstance(e, And)) or (kind == OR and isinstance(e, Or)):
                stack[:0] = list(e.operands)
                continue
            lit = self._literal_of(e)
            if lit is None:
                return None
            lits.append(lit)
        if len({lit[0] for lit in lits}) != len(lits):
            return None  # one input tested twice: needs the program form
        return kind, lits

    def _literal_of(self, e: Expression) -> tuple[int, int, int] | None:
        if isinstance(e, Is):
            return self.literal(e)
        if isinstance(e, Not) and isinstance(e.operand, Is):
            return self.literal(e.operand, negate=True)
        return None


def _cancel_double_not(codes: list[int]) -> list[int]:
    # 'not' twice in a row is the identity; dropping it keeps chains short and canonical.
    out: list[int] = []
    for c in codes:
        if c == MOD_NOT and out and out[-1] == MOD_NOT:
            out.pop()
        else:
            out.append(c)
    return out


def lower(system: System) -> IR:
    """Lower a validated model to arrays (see the module docstring for the layout)."""
    type2 = refusal(system)  # the IR holds type-1 terms only; fuzzydsl.type2 evaluates the rest
    if type2 is not None:
        raise FuzzyValueError(type2[0], type2[1], path=system.path)
    inputs = []
    for v in system.inputs:
        shape_ids, params, n_params = _term_arrays(v)
        mode = v.out_of_range or system.settings.out_of_range
        inputs.append(InputIR(name=v.name, low=float(v.low), high=float(v.high),
                              term_names=v.term_names, shape_ids=shape_ids, params=params,
                              n_params=n_params, clamp=mode == "clamp"))
    outputs = [_output(system, o) for o in system.outputs]

    rules = system.rules
    n_r, n_i, n_o = len(rules), len(system.inputs), len(system.outputs)
    lw = _RuleLowering(system)
    weights = np.array([r.weight for r in rules], dtype=float)
    consequents = np.full((n_r, n_o), -1, dtype=np.int32)
    kind = np.full(n_r, PROGRAM, dtype=np.int8)
    terms = np.full((n_r, n_i), -1, dtype=np.int32)
    chains = np.zeros((n_r, n_i), dtype=np.int32)
    program: list[tuple[int, int, int, int]] = []
    starts = [0]
    out_index = {o.name: j for j, o in enumerate(system.outputs)}
    for r, rule in enumerate(rules):
        for c in rule.consequents:
            j = out_index[c.variable]
            consequents[r, j] = system.outputs[j].term_names.index(c.term)
        flat = lw.flat(rule.antecedent)
        if flat is not None:
            kind[r] = flat[0]
            for i, t, ch in flat[1]:
                terms[r, i] = t
                chains[r, i] = ch
        lw.program(rule.antecedent, program)
        starts.append(len(program))
    width = max(1, max(len(k) for k in lw.chain_ids))
    chain_table = np.zeros((len(lw.chain_ids), width), dtype=np.int8)
    for codes, idx in lw.chain_ids.items():
        chain_table[idx, : len(codes)] = codes
    prog = np.array(program, dtype=np.int32).reshape(-1, 4)
    lines = np.array([(r.span.line, r.span.column) for r in rules], dtype=np.int32).reshape(-1, 2)
    s = system.settings
    return IR(name=system.name, inputs=tuple(inputs), outputs=tuple(outputs), and_=s.and_,
              or_=s.or_, implication=s.implication, aggregation=s.aggregation,
              weights=_frozen(weights), consequents=_frozen(consequents), kind=_frozen(kind),
              terms=_frozen(terms), chains=_frozen(chains), chain_table=_frozen(chain_table),
              program=_frozen(prog), program_start=_frozen(np.array(starts, dtype=np.int32)),
              rule_lines=_frozen(lines))


def modifier_codes(names: Iterable[str]) -> tuple[int, ...]:
    """Codes of modifier names (innermost first), for backends that build chains by hand."""
    return tuple(MODIFIERS.index(n) for n in names)
