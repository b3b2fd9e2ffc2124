"""A generated rule base as plain data (``SystemSpec``) and its ``.fz`` text (``render``).

The generator (``generate.py``) builds a spec, the shrinker (``shrink.py``) edits one, and
``render`` is the only place that knows the concrete syntax. Keeping the spec separate from the
text lets the shrinker delete a rule, a table row or a hedge and still produce valid text, and lets
``checks.spec_agrees`` compare what was written with what the parser understood.

Nothing here imports ``fuzzydsl``: the spec is what a user writes, not what the parser makes of it.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from typing import Union


@dataclass(frozen=True)
class TermSpec:
    name: str
    shape: str
    params: tuple[float, ...]
    pairs: bool = False  # points written as (x, y) pairs instead of a flat list
    formula: str | None = None  # function terms: the formula as written


@dataclass(frozen=True)
class PartitionSpec:
    names: tuple[str, ...]
    shape: str | None = None  # None: partition() (triangle by default)
    shoulders: bool | None = None  # None: not written (true by default)


Item = Union[TermSpec, PartitionSpec]


@dataclass(frozen=True)
class VarSpec:
    kind: str  # "input" | "output"
    name: str
    low: float
    high: float
    items: tuple[Item, ...]
    unit: str | None = None
    default: float | None = None
    defuzzifier: str | None = None
    resolution: int | str | None = None
    out_of_range: str | None = None
    doc: str | None = None  # the optional quoted description after the name

    @property
    def term_names(self) -> tuple[str, ...]:
        out: list[str] = []
        for it in self.items:
            out.extend(it.names if isinstance(it, PartitionSpec) else (it.name,))
        return tuple(out)

    @property
    def sugeno(self) -> bool:
        return any(isinstance(t, TermSpec) and (t.shape in ("constant", "linear") or (
            t.shape == "function" and t.formula is not None
            and re.search(r"\bx\d", t.formula) is not None))
            for t in self.items)


# Antecedents: a small tree mirroring the language (not the model).
@dataclass(frozen=True)
class IsSpec:
    variable: str
    term: str
    hedges: tuple[str, ...] = ()  # as written, outermost first
    negated: bool = False


@dataclass(frozen=True)
class NotSpec:
    operand: "ExprSpec"


@dataclass(frozen=True)
class AndSpec:
    operands: tuple["ExprSpec", ...]


@dataclass(frozen=True)
class OrSpec:
    operands: tuple["ExprSpec", ...]


@dataclass(frozen=True)
class ParenSpec:
    """Redundant parentheses as written; meaning-free."""

    operand: "ExprSpec"


ExprSpec = Union[IsSpec, NotSpec, AndSpec, OrSpec, ParenSpec]


@dataclass(frozen=True)
class RuleSpec:
    antecedent: ExprSpec
    consequents: tuple[tuple[str, str], ...]
    weight: float | None = None
    separator: str = ", "  # ", " | " and " | "parens"
    weight_word: str = "weight"  # "weight" | "with"


@dataclass(frozen=True)
class TableSpec:
    row: str
    column: str
    outputs: tuple[str, ...]
    header: tuple[str, ...]
    rows: tuple[tuple[str, tuple[tuple[str | None, ...] | None, ...]], ...]  # None cell = '-'
    when: tuple[str, str] | None = None


Block = tuple[Union[RuleSpec, TableSpec], ...]


@dataclass(frozen=True)
class SystemSpec:
    name: str
    settings: tuple[tuple[str, str], ...]  # (key, value as written), in writing order
    inputs: tuple[VarSpec, ...]
    outputs: tuple[VarSpec, ...]
    blocks: tuple[Block, ...]
    doc: str | None = None
    keyword_case: str = "lower"  # "lower" | "upper" | "title": keywords are case-insensitive
    block_names: tuple[str | None, ...] = field(default=())

    def setting(self, key: str) -> str | None:
        for k, v in self.settings:
            if k == key:
                return v
        return None

    def variable(self, name: str) -> VarSpec:
        return next(v for v in self.inputs + self.outputs if v.name == name)

    def with_(self, **changes: object) -> "SystemSpec":
        return replace(self, **changes)  # type: ignore[arg-type]


# --- rendering ---------------------------------------------------------------------------------


def number(x: float) -> str:
    """Shortest text that reads back as the same double (``repr``), ints without '.0'."""
    if not math.isfinite(x):
        raise ValueError(f"not a finite number: {x!r}")
    if x == int(x) and abs(x) < 1e15:
        return str(int(x)) if not (x == 0 and math.copysign(1.0, x) < 0) else "-0"
    return repr(float(x))


def _kw(spec: SystemSpec, word: str) -> str:
    if spec.keyword_case == "upper":
        return word.upper()
    if spec.keyword_case == "title":
        return word.title()
    return word


def render(spec: SystemSpec) -> str:
    kw = lambda w: _kw(spec, w)  # noqa: E731
    lines: list[str] = []
    doc = f' "{spec.doc}"' if spec.doc else ""
    settings = "  ".join(f"{k} = {v}" for k, v in spec.settings)
    lines.append(f"{kw('system')} {spec.name}{doc} {{ {settings} }}" if settings
                 else f"{kw('system')} {spec.name}{doc} {{ }}")
    for v in spec.inputs + spec.outputs:
        lines.append(_variable(spec, v))
    for i, block in enumerate(spec.blocks):
        name = spec.block_names[i] if i < len(spec.block_names) else None
        lines.append(f"{kw('rules')}{' ' + name if name else ''} {{")
        for item in block:
            lines.extend("    " + line for line in
                         (_rule(spec, item).split("\n") if isinstance(item, RuleSpec)
                          else _table(spec, item)))
        lines.append("}")
    return "\n".join(lines) + "\n"


def _variable(spec: SystemSpec, v: VarSpec) -> str:
    kw = lambda w: _kw(spec, w)  # noqa: E731
    doc = f' "{v.doc}"' if v.doc is not None else ""
    head = f"{kw(v.kind)} {v.name}{doc} [{number(v.low)}, {number(v.high)}]"
    if v.unit is not None:
        head += f" {kw('unit')} {v.unit}"
    if v.default is not None:
        head += f" {kw('default')} {number(v.default)}"
    if v.defuzzifier is not None:
        head += f" defuzzifier {v.defuzzifier}"
    if v.resolution is not None:
        head += f" resolution {v.resolution}"
    if v.out_of_range is not None:
        head += f" out_of_range {v.out_of_range}"
    body = []
    for it in v.items:
        if isinstance(it, PartitionSpec):
            args = []
            if it.shape is not None:
                args.append(it.shape)
            if it.shoulders is not None:
                args.append(f"shoulders={'true' if it.shoulders else 'false'}")
            body.append(f"    {' '.join(it.names)} = partition({', '.join(args)})")
        else:
            body.append(f"    {it.name} = {_call(it)}")
    return head + " {\n" + "\n".join(body) + "\n}"


def _call(t: TermSpec) -> str:
    if t.shape == "function":
        return f"function({t.formula})"
    if t.shape == "points" and t.pairs:
        p = t.params
        inner = ", ".join(f"({number(p[i])}, {number(p[i + 1])})" for i in range(0, len(p), 2))
    else:
        inner = ", ".join(number(x) for x in t.params)
    return f"{t.shape}({inner})"


def expression(spec: SystemSpec, e: ExprSpec, parent: str = "top") -> str:
    kw = lambda w: _kw(spec, w)  # noqa: E731
    if isinstance(e, IsSpec):
        words = [e.variable, kw("is")]
        if e.negated:
            words.append(kw("not"))
        words.extend(e.hedges)
        words.append(e.term)
        return " ".join(words)
    if isinstance(e, ParenSpec):
        return "(" + expression(spec, e.operand, "paren") + ")"
    if isinstance(e, NotSpec):
        inner = expression(spec, e.operand, "not")
        return f"{kw('not')} {inner}"
    op = "and" if isinstance(e, AndSpec) else "or"
    text = f" {kw(op)} ".join(expression(spec, o, op) for o in e.operands)
    # 'and' binds tighter than 'or'; 'not' applies to one atom: parenthesise what needs it
    needs = (parent == "not") or (parent == "and" and op == "or") or (parent == op)
    return f"({text})" if needs else text


def _rule(spec: SystemSpec, r: RuleSpec) -> str:
    kw = lambda w: _kw(spec, w)  # noqa: E731
    cons = [f"{o} {kw('is')} {t}" for o, t in r.consequents]
    if r.separator == "parens":
        then = "".join(f"({c})" for c in cons)
    elif r.separator == " and ":
        then = f" {kw('and')} ".join(cons)
    else:
        then = ", ".join(cons)
    text = f"{kw('if')} {expression(spec, r.antecedent)} {kw('then')} {then}"
    if r.weight is not None:
        text += f" {kw(r.weight_word)} {number(r.weight)}"
    return text


def _table(spec: SystemSpec, t: TableSpec) -> list[str]:
    kw = lambda w: _kw(spec, w)  # noqa: E731
    when = f" {kw('when')} {t.when[0]} {kw('is')} {t.when[1]}" if t.when else ""
    head = f"{kw('table')} {t.row} \\ {t.column}{when} -> {' / '.join(t.outputs)} {{"
    out = [head, "    " + "  ".join(t.header)]
    for label, cells in t.rows:
        texts = ["-" if c is None else "/".join("-" if v is None else v for v in c) for c in cells]
        out.append("    " + label + "  " + "  ".join(texts))
    out.append("}")
    return out
