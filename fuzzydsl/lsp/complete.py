"""Completion in context, from the text before the cursor (which need not parse yet).

The names come from the last model that parsed; the context comes from a light scan of the
tokens before the cursor: which block we are in (top level, ``system``, a variable, ``rules``, a
table's head or body) and, in a rule, whether we are in the antecedent or the consequents.

    if ▮ / and ▮ / or ▮ / not ▮ / ( ▮      input names
    X is ▮ (X an input)                    X's terms, hedges, not
    then ▮ / , ▮                           output names
    Y is ▮ (Y an output)                   Y's terms
    table ▮ \\ ▮ when ▮ -> ▮ / ▮           inputs, inputs, inputs, outputs
    table body                             header: column terms; row start: row terms; cells: outputs' terms
    NAME = ▮ (in a variable)               membership shapes and partition
    key = ▮ (in system)                    the operators that key takes
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ..formula import CONSTANTS, FUNCTIONS
from ..membership import SHAPES
from ..model import (AGGREGATIONS, CONSEQUENT_HEDGES, DEFUZZIFIERS, HEDGES, OUT_OF_RANGE, SNORMS,
                     TNORMS, TYPE_REDUCTIONS, System)
from ..text.lexer import lexable
from ..text.partition import PARTITION_SHAPES
from ..text.transform import BLOCK_KEYS, SETTING_KEYS

TOKEN = re.compile(r'"(?:[^"\\\n]|\\.)*"?|->|[A-Za-z_][A-Za-z0-9_]*|[+-]?\d[\d.eE+-]*|\n|\S')


@dataclass(frozen=True)
class Item:
    label: str
    kind: str  # "variable", "term", "keyword", "hedge", "shape", "value", "function", "constant"
    detail: str = ""


def _strip_comments(text: str) -> str:
    return re.sub(r"#[^\n]*", "", text)


def _tokens(text: str) -> list[str]:
    return [t for t in TOKEN.findall(_strip_comments(lexable(text)))]  # \r\n, \r: as \n


def complete(text_before: str, system: System | None) -> list[Item]:
    """Completion items for a cursor at the end of ``text_before``."""
    # the word being typed is the client's filter, not part of the context
    text_before = re.sub(r"[A-Za-z_][A-Za-z0-9_]*\Z", "", text_before)  # \Z: $ also matches before a final \n
    toks = _tokens(text_before)
    block, start = _block(toks)
    body = toks[start:]
    words = [t for t in body if t != "\n"]
    low = [w.lower() for w in words]
    if block is None:
        return _keywords("system", "input", "output", "rules", "chain", "import")
    if block == "chain":  # statements: input NAME -> sys.x, sys.y -> sys2.x, sys.y -> output NAME
        return _keywords("input", "output", "->")
    if block == "system":
        if low and low[-1] == "=" and len(low) >= 2:
            return _values(low[-2])
        return [Item(k, "keyword", "system setting") for k in SETTING_KEYS]
    if block == "variable":
        if _in_formula(words):  # inside function(...): its functions, x, constants, inputs
            inputs = [v.name for v in system.inputs] if system is not None else []
            # and on an output, the outputs declared before it (a Takagi-Sugeno formula's)
            inputs += _outputs_before(toks[:start], system)
            return ([Item(f, "function", f"{FUNCTIONS[f][0]} argument(s)") for f in FUNCTIONS]
                    + [Item(c, "constant", "constant") for c in CONSTANTS]
                    + [Item(n, "variable", "value") for n in ["x", *inputs]])
        if low and low[-1] == "=":
            return ([Item(s, "shape", ", ".join(SHAPES[s].params)) for s in SHAPES]
                    + [Item("partition", "shape", "evenly spaced terms over the range")])
        if len(low) >= 2 and low[-1] == "(" and low[-2] == "partition":
            return [Item(s, "shape", "partition shape") for s in PARTITION_SHAPES]
        return []
    if block == "table":
        return _table_body(toks, start, system)
    if not any(w in ("if", "table") for w in low):  # a rules section's head: block settings
        if low and low[-1] == "=" and len(low) >= 2:
            return _values(low[-2])
        return ([Item(k, "keyword", "rule block setting") for k in BLOCK_KEYS]
                + _keywords("if", "table"))
    return _rules(words, low, system)


def _outputs_before(head: list[str], system: System | None) -> list[str]:
    """The outputs declared before the output whose block the tokens ``head`` open."""
    if system is None:
        return []
    at = max(_last(head, "output"), _last(head, "input"))  # the block's own keyword
    if at + 1 >= len(head) or head[at].lower() != "output":
        return []
    names = [o.name for o in system.outputs]
    name = head[at + 1]
    return names[:names.index(name)] if name in names else []


def _in_formula(words: list[str]) -> bool:
    """The cursor is inside an open ``function(`` (its parentheses not yet closed)."""
    if "function" not in words:
        return False
    last = len(words) - 1 - words[::-1].index("function")
    depth = 0
    for w in words[last + 1:]:
        depth += (w == "(") - (w == ")")
        if depth == 0 and w == ")":
            return False
    return depth > 0


def _block(toks: list[str]) -> tuple[str | None, int]:
    """The innermost open block and the index of the first token inside it."""
    stack: list[tuple[str, int]] = []
    pending: str | None = None
    for i, t in enumerate(toks):
        lt = t.lower()
        if lt in ("system", "input", "output", "rules", "table", "chain") and pending is None:
            pending = {"input": "variable", "output": "variable"}.get(lt, lt)
        elif t == "{":
            stack.append((pending or "block", i + 1))
            pending = None
        elif t == "}":
            if stack:
                stack.pop()
            pending = None
    if pending == "table":
        return "table head", _last(toks, "table")
    if not stack:
        return None, 0
    return stack[-1]


def _last(toks: list[str], word: str) -> int:
    for i in range(len(toks) - 1, -1, -1):
        if toks[i].lower() == word:
            return i
    return 0


def _keywords(*words: str) -> list[Item]:
    return [Item(w, "keyword") for w in words]


def _values(key: str) -> list[Item]:
    table = {"and": TNORMS, "or": SNORMS, "implication": TNORMS, "aggregation": AGGREGATIONS,
             "defuzzifier": DEFUZZIFIERS, "resolution": ("exact", "101", "201"),
             "out_of_range": OUT_OF_RANGE, "type_reduction": TYPE_REDUCTIONS,
             "sampling": ("linspace", "midpoint"),
             "enabled": ("true", "false"),
             "activation": ("general", "first(1, 0)", "last(1, 0)", "highest(1)", "lowest(1)",
                            "proportional", 'threshold(">", 0.5)')}
    return [Item(v, "value", key) for v in table.get(key, ())]


def _inputs(system: System | None) -> list[Item]:
    if system is None:
        return []
    return [Item(v.name, "variable", _detail(v)) for v in system.inputs]


def _outputs(system: System | None) -> list[Item]:
    if system is None:
        return []
    return [Item(v.name, "variable", _detail(v)) for v in system.outputs]


def _detail(v) -> str:  # type: ignore[no-untyped-def]
    from ..printer import number

    unit = f" {v.unit}" if v.unit else ""
    return f"{v.kind} [{number(v.low)}, {number(v.high)}]{unit}"


def _terms(system: System | None, name: str) -> list[Item]:
    if system is None or name not in system.variables:
        return []
    from ..printer import _call

    v = system.variables[name]
    return [Item(t.name, "term", _call(t)) for t in v.terms]


def _rules(words: list[str], low: list[str], system: System | None) -> list[Item]:
    if "table" in low and "{" not in low[_last(words, "table"):] and \
            _last(words, "table") >= max(_last(words, "if"), _last(words, "then")) and \
            low[_last(words, "table")] == "table":
        return _table_head(words[_last(words, "table"):], system)
    # the current rule: from its last 'if' (a rule may span lines)
    i_if = max((i for i, w in enumerate(low) if w == "if"), default=-1)
    i_then = max((i for i, w in enumerate(low) if w == "then"), default=-1)
    if i_if < 0 or (low and low[-1] == "}"):
        return _keywords("if", "table")
    mods = set(HEDGES) | {"not"}
    k = len(low)
    while k > 0 and low[k - 1] in mods:
        k -= 1
    if k >= 2 and low[k - 1] == "is":
        var = words[k - 2]
        extra = [] if k < len(low) else [Item("not", "keyword")]
        if system is not None and var in {v.name for v in system.outputs} and k - 2 > i_then > i_if:
            # a consequent: its hedges modify the rule's degree
            return _terms(system, var) + [Item(h, "hedge") for h in CONSEQUENT_HEDGES
                                          if h != "not"] + extra
        return _terms(system, var) + [Item(h, "hedge") for h in HEDGES] + extra
    last = low[-1] if low else ""
    if i_then > i_if:  # in the consequents
        if last in ("then", ",", "and", "("):
            return _outputs(system)
        return _keywords("weight", "if", "table")
    if last in ("if", "and", "or", "not", "("):
        # a rule may test an output too: the degree earlier rules concluded
        return _inputs(system) + _outputs(system) + ([Item("not", "keyword")] if last != "not" else [])
    if last == "is":
        return []
    return _keywords("and", "or", "then")


def _table_head(words: list[str], system: System | None) -> list[Item]:
    low = [w.lower() for w in words]
    last = low[-1] if low else ""
    if last in ("table", "\\", "when"):
        return _inputs(system)
    if last == "is" and len(words) >= 2:
        return _terms(system, words[-2])
    if last in ("->", "/"):
        return _outputs(system)
    if "->" in low:
        return [Item("/", "keyword")]
    return _keywords("when", "->")


def _head(toks: list[str], start: int) -> tuple[str | None, str | None, list[str]]:
    """(row variable, column variable, outputs) of the table whose body starts at ``start``."""
    i = start - 1
    j = i
    while j > 0 and toks[j].lower() != "table":
        j -= 1
    head = [t for t in toks[j + 1:i] if t != "\n"]
    row = head[0] if head else None
    col = head[2] if len(head) > 2 and head[1] == "\\" else None
    outs: list[str] = []
    if "->" in head:
        outs = [t for t in head[head.index("->") + 1:] if t != "/"]
    return row, col, outs


def _table_body(toks: list[str], start: int, system: System | None) -> list[Item]:
    row_var, col_var, outs = _head(toks, start)
    body = toks[start:]
    lines: list[list[str]] = [[]]
    for t in body:
        if t == "\n":
            if lines[-1]:
                lines.append([])
        else:
            lines[-1].append(t)
    current = lines[-1]
    if len(lines) == 1:  # still on the header line
        return _terms(system, col_var or "")
    if not current:  # start of a row: its label
        return _terms(system, row_var or "")
    slot = _slot(current)  # which output of the cell under the cursor
    if slot >= len(outs):
        return []
    return _terms(system, outs[slot]) + [Item("-", "keyword", "no rule for this output")]


def _slot(current: list[str]) -> int:
    """The output slot being typed: 0 for a new cell, n after ``a / b / ... /`` (n slashes)."""
    n, k = 0, len(current) - 1
    while k >= 1 and current[k] == "/":
        n += 1
        k -= 2  # skip the value before the '/'
    return n
