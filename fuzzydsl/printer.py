"""Model → canonical ``.fz`` text: ``to_fz(system)``.

The contract is exact round-tripping, ``loads(to_fz(s)) == s``, so every number is printed with
``repr`` precision (the shortest text that reads back as the same float) and trimmed (``0.5``,
``1``, ``1e-05`` → ``1e-5``), and every choice the model records is re-emitted: the settings that
were written, the variable options, ``partition(...)`` where ``Term.partition`` says the terms came
from one, the order of free rules and tables.

The small functions below (one statement each) are shared with the formatter (``fmt.py``), which
re-emits a file statement by statement around its comments.

``regroup_tables=True`` is for importers, whose rule lists are flat: rules of the exact form
``if a is A and b is B [and c is C] then outs...`` that fill most of an ``a × b`` grid become a
table (a stack of tables for the third input), with ``-`` for the missing cells.
"""

from __future__ import annotations

import math
import re
from typing import Iterable, Sequence

from .model import (And, Cell, Consequent, Is, Name, Not, Or, Rule, RuleBlock, Settings, System, Table,
                    TableRow, Term, Variable)

__all__ = ["to_fz", "number", "expression", "rule_line", "setting_lines", "system_header",
           "variable_header", "term_groups", "term_def", "align_terms", "table_header",
           "table_grid", "quote"]

INDENT = "    "

# system settings in their canonical order: (key as written, Settings field)
SETTING_ORDER = (("and", "and_"), ("or", "or_"), ("implication", "implication"),
                 ("aggregation", "aggregation"), ("defuzzifier", "defuzzifier"),
                 ("resolution", "resolution"), ("out_of_range", "out_of_range"),
                 ("type_reduction", "type_reduction"), ("sampling", "sampling"))

_UNIT = re.compile(r"[A-Za-z%°µ][A-Za-z0-9%°µ/^*.·-]*")
_KEYWORDS = {"system", "input", "output", "unit", "default", "rules", "if", "then", "is", "and",
             "or", "not", "weight", "with", "table", "when"}


# --- atoms ------------------------------------------------------------------------------------


def number(x: float | int) -> str:
    """The shortest text that reads back as the same number: 0.5, 3, -0.667, 1e-5, 2.5e20."""
    if isinstance(x, bool):
        raise TypeError("a boolean is not a number here")
    if isinstance(x, int):
        return str(x)
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"{x} cannot be written in a .fz file")
    if x == 0:
        return "0"
    if x.is_integer() and abs(x) < 1e16:
        return str(int(x))
    text = repr(x)
    if "e" in text:
        mantissa, exponent = text.split("e")
        if mantissa.endswith(".0"):
            mantissa = mantissa[:-2]
        text = f"{mantissa}e{int(exponent)}"
    return text


def quote(text: str) -> str:
    """A STRING token that the parser reads back as ``text``."""
    out = []
    for ch in text:
        if ch == "\\":
            out.append("\\\\")
        elif ch == '"':
            out.append('\\"')
        elif ch == "\n":
            out.append("\\n")
        elif ch == "\r":
            out.append("\\r")
        elif ch == "\t":
            out.append("\\t")
        elif ord(ch) < 0x20 or ord(ch) == 0x7f:
            out.append(f"\\x{ord(ch):02x}")
        elif ch in "\x85\u2028\u2029":  # line breaks to some tools: escaped, never raw
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _unit(unit: str) -> str:
    if _UNIT.fullmatch(unit) and unit.lower() not in _KEYWORDS:
        return unit
    return quote(unit)


# --- system and variables ---------------------------------------------------------------------


def system_header(system: System) -> str:
    doc = f" {quote(system.doc)}" if system.doc is not None else ""
    return f"system {system.name}{doc} {{"


def written_settings(settings: Settings) -> list[str]:
    """The setting keys to print: those the source wrote, and any that differ from the default."""
    default = Settings()
    keys = []
    for key, field in SETTING_ORDER:
        if key in settings.spans or getattr(settings, field) != getattr(default, field):
            keys.append(key)
    return keys


def setting_line(key: str, settings: Settings) -> str:
    field = dict(SETTING_ORDER)[key]
    value = getattr(settings, field)
    return f"{key} = {number(value) if isinstance(value, int) else value}"


def setting_lines(settings: Settings) -> list[str]:
    return [setting_line(k, settings) for k in written_settings(settings)]


def variable_header(v: Variable) -> str:
    parts = [v.kind, v.name, *([quote(v.doc)] if v.doc is not None else []),
             f"[{number(v.low)}, {number(v.high)}]"]
    if v.unit is not None:
        parts += ["unit", _unit(v.unit)]
    if v.default is not None:
        parts += ["default", number(v.default)]
    if v.defuzzifier is not None:
        parts += ["defuzzifier", v.defuzzifier]
    if v.resolution is not None:
        parts += ["resolution", number(v.resolution) if v.resolution != "exact" else "exact"]
    if v.out_of_range is not None:
        parts += ["out_of_range", v.out_of_range]
    if not v.enabled:
        parts += ["enabled", "false"]
    if v.lock_previous:
        parts += ["lock_previous", "true"]
    if v.lock_range:
        parts += ["lock_range", "true"]
    return " ".join(parts) + " {"


def _partition_matches(terms: Sequence[Term], lo: float, hi: float) -> bool:
    from .text.partition import partition_term

    if any(t.lower is not None for t in terms):
        return False  # partition(...) makes type-1 terms
    tag = terms[0].partition or ""
    shape, _, rest = tag.partition(",")
    shoulders = "false" not in rest
    n = len(terms)
    for i, t in enumerate(terms):
        want = partition_term(shape.strip(), i, n, lo, hi, shoulders)
        if t.shape != want["shape"] or tuple(t.params) != tuple(float(p) for p in want["params"]):
            return False
    return True


def term_groups(v: Variable) -> list[list[Term]]:
    """The variable's terms as term definitions: one term each, or a run made by partition(...).

    A run of terms with the same ``partition`` tag is split greedily into the longest prefixes that
    ``partition`` regenerates exactly (two partitions may sit back to back).
    """
    groups: list[list[Term]] = []
    terms = list(v.terms)
    i = 0
    while i < len(terms):
        tag = terms[i].partition
        if tag is None:
            groups.append([terms[i]])
            i += 1
            continue
        j = i
        while j < len(terms) and terms[j].partition == tag:
            j += 1
        for end in range(j, i + 1, -1):  # longest first; a partition has at least two terms
            if _partition_matches(terms[i:end], v.low, v.high):
                groups.append(terms[i:end])
                i = end
                break
        else:
            groups.append([terms[i]])  # the tag does not match its parameters: write it out
            i += 1
    return groups


def _call(term: Term) -> str:
    if term.shape == "function":  # the formula's canonical text (fuzzydsl/formula.py)
        return f"function({term.formula})"
    p = term.params
    if term.shape == "points" and len(p) % 2 == 0:
        args = ", ".join(f"({number(p[k])}, {number(p[k + 1])})" for k in range(0, len(p), 2))
    else:
        args = ", ".join(number(x) for x in p)
    if term.lower is not None:  # interval type-2 (fuzzydsl.type2): MATLAB's name-value pairs
        args += _lower_args(term)
    return f"{term.shape}({args})"


def _lower_args(term: Term) -> str:
    lw = term.lower
    assert lw is not None
    parts = []
    if lw.shape is not None:
        inner = ", ".join(number(x) for x in lw.params)
        parts.append(f"lower={lw.shape}({inner})")
    if lw.scale != 1.0 or lw.is_identity:
        parts.append(f"lower_scale={number(lw.scale)}")
    left, right = lw.lag
    if left != right:
        parts.append(f"lower_lag=({number(left)}, {number(right)})")
    elif left != 0.0:
        parts.append(f"lower_lag={number(left)}")
    return "".join(", " + part for part in parts)


def term_def(group: Sequence[Term]) -> tuple[str, str]:
    """(left side, right side) of one term definition: ``NB`` / ``triangle(-1, -0.5, 0)``."""
    if len(group) > 1:
        tag = group[0].partition or "triangle"
        shape, _, rest = tag.partition(",")
        args = shape.strip() + (", shoulders=false" if "false" in rest else "")
        return " ".join(t.name for t in group), f"partition({args})"
    return group[0].name, _call(group[0])


def align_terms(defs: Sequence[tuple[str, str]]) -> list[str]:
    """``name = call`` lines with the ``=`` aligned over the single-name definitions."""
    singles = [len(lhs) for lhs, _ in defs if " " not in lhs]
    width = max(singles, default=0)
    return [f"{lhs.ljust(width)} = {rhs}" for lhs, rhs in defs]


def variable_lines(v: Variable) -> list[str]:
    body = align_terms([term_def(g) for g in term_groups(v)])
    return [variable_header(v)] + [INDENT + line for line in body] + ["}"]


# --- rules ------------------------------------------------------------------------------------


def proposition(p: Is) -> str:
    words = [p.variable, "is"] + (["not"] if p.negated else []) + list(p.hedges) + [p.term]
    return " ".join(words)


def expression(e: Is | Not | And | Or) -> str:
    """An antecedent with the parentheses its tree needs, plus those around 'and' inside 'or'."""
    if isinstance(e, Is):
        return proposition(e)
    if isinstance(e, Not):
        inner = expression(e.operand)
        return f"not ({inner})" if isinstance(e.operand, (And, Or)) else f"not {inner}"
    if isinstance(e, And):
        return " and ".join(f"({expression(o)})" if isinstance(o, (And, Or)) else expression(o)
                            for o in e.operands)
    # 'and' binds tighter than 'or', but a reader should not have to know it: (a and b) or c
    return " or ".join(f"({expression(o)})" if isinstance(o, (And, Or)) else expression(o)
                       for o in e.operands)


def consequents(cons: Iterable[Consequent]) -> str:
    return ", ".join(" ".join([c.variable, "is", *c.hedges, c.term]) for c in cons)


# --- rule blocks ------------------------------------------------------------------------------

BLOCK_ORDER = ("and", "or", "implication", "activation", "enabled")


def activation_text(block: RuleBlock) -> str:
    """``general``, ``highest(2)``, ``first(2, 0.5)``, ``threshold(">=", 0.5)``."""
    a = block.activation
    if a == "threshold":
        return f"threshold({quote(block.comparison or '>')}, {number(block.threshold or 0.0)})"
    if a in ("first", "last") and block.threshold is not None:
        return f"{a}({block.rules or 1}, {number(block.threshold)})"
    if a in ("first", "last", "highest", "lowest") and block.rules is not None:
        return f"{a}({block.rules})"
    return a


def block_setting_line(key: str, block: RuleBlock) -> str:
    if key == "activation":
        return f"activation = {activation_text(block)}"
    if key == "enabled":
        return f"enabled = {'true' if block.enabled else 'false'}"
    value = getattr(block, {"and": "and_", "or": "or_"}.get(key, key))
    return f"{key} = {value}"


def block_settings(block: RuleBlock) -> list[str]:
    """The keys a block states: its own operators, a non-general activation, enabled = false."""
    keys = []
    for key in BLOCK_ORDER:
        value = getattr(block, {"and": "and_", "or": "or_"}.get(key, key))
        if (value is not None if key in ("and", "or", "implication") else
                value != "general" if key == "activation" else not value):
            keys.append(key)
    return keys


def rule_line(rule: Rule) -> str:
    text = f"if {expression(rule.antecedent)} then {consequents(rule.consequents)}"
    if rule.weight != 1.0:
        text += f" weight {number(rule.weight)}"
    return text


def table_header(table: Table) -> str:
    when = ""
    if table.when_variable is not None and table.when_term is not None:
        when = f" when {table.when_variable.value} is {table.when_term.value}"
    outs = " / ".join(o.value for o in table.outputs)
    return f"table {table.row_variable.value} \\ {table.column_variable.value}{when} -> {outs} {{"


def cell_text(cell: Cell) -> str:
    return "/".join("-" if v is None else v for v in cell.values)


def column_width(table: Table) -> int:
    """One width for every column (labels too): the widest entry plus two, rounded up to 4."""
    words = [h.value for h in table.header] + [r.term.value for r in table.rows]
    words += [cell_text(c) for r in table.rows for c in r.cells]
    widest = max((len(w) for w in words), default=1)
    return -(-(widest + 2) // 4) * 4


def table_grid(table: Table, width: int | None = None) -> list[str]:
    """The header line and one line per row, columns aligned (no indentation)."""
    w = width or column_width(table)
    lines = [(" " * w + "".join(h.value.ljust(w) for h in table.header)).rstrip()]
    for row in table.rows:
        lines.append((row.term.value.ljust(w)
                      + "".join(cell_text(c).ljust(w) for c in row.cells)).rstrip())
    return lines


def table_lines(table: Table) -> list[str]:
    return [table_header(table)] + [INDENT + line for line in table_grid(table)] + ["}"]


def _rule_entries(system: System) -> list[Rule | Table]:
    """Free rules and tables in the order their rules appear in ``system.rules``."""
    entries: list[Rule | Table] = []
    emitted = 0  # tables are numbered in the order they were written
    for rule in system.rules:
        if rule.cell is None:
            entries.append(rule)
            continue
        while emitted <= rule.cell.table:
            entries.append(system.tables[emitted])
            emitted += 1
    entries.extend(system.tables[emitted:])  # tables whose every cell is '-'
    return entries


def rules_lines(entries: Sequence[Rule | Table]) -> list[str]:
    lines: list[str] = ["rules {"]
    previous: Rule | Table | None = None
    for entry in entries:
        if isinstance(entry, Table):
            if previous is not None:
                lines.append("")
            lines += [INDENT + line for line in table_lines(entry)]
        else:
            if isinstance(previous, Table):
                lines.append("")
            lines.append(INDENT + rule_line(entry))
        previous = entry
    return lines + ["}"]


# --- regrouping flat rule lists into tables ---------------------------------------------------

MIN_FILL = 0.5  # a grid at least this full becomes a table
MIN_CELLS = 4


def _table_shape(rule: Rule) -> tuple[tuple[Is, ...], tuple[str, ...]] | None:
    """(propositions, outputs) when the rule reads ``a is A and b is B [and c is C] then ...``."""
    if rule.cell is not None or rule.weight != 1.0 or not isinstance(rule.antecedent, And):
        return None
    props = rule.antecedent.operands
    if len(props) not in (2, 3):
        return None
    if not all(isinstance(p, Is) and not p.negated and not p.hedges for p in props):
        return None
    names = [p.variable for p in props]  # type: ignore[union-attr]
    if len(set(names)) != len(names):
        return None
    return tuple(props), tuple(c.variable for c in rule.consequents)  # type: ignore[arg-type]


def regroup(system: System) -> list[Rule | Table]:
    """The system's rules with the table-shaped ones gathered into tables (see module doc)."""
    # (row variable, column variable, the 'when' proposition if any, the outputs) -> its rules
    groups: dict[tuple[str, str, tuple[str, str] | None, tuple[str, ...]],
                 list[tuple[int, Rule, tuple[Is, ...]]]] = {}
    for i, rule in enumerate(system.rules):
        shape = _table_shape(rule)
        if shape is None:
            continue
        props, outs = shape
        when = (props[2].variable, props[2].term) if len(props) == 3 else None
        key = (props[0].variable, props[1].variable, when, outs)
        groups.setdefault(key, []).append((i, rule, props))
    made: dict[int, Table] = {}  # index of the group's first rule → its table
    absorbed: set[int] = set()
    variables = system.variables
    for (row_var, col_var, when, outs), members in groups.items():
        cells: dict[tuple[str, str], Rule] = {}
        for _, rule, props in members:
            at = (props[0].term, props[1].term)
            if at in cells:
                break  # two rules for one cell: not a table
            cells[at] = rule
        else:
            rows = [t for t in variables[row_var].term_names if any(r == t for r, _ in cells)]
            cols = [t for t in variables[col_var].term_names if any(c == t for _, c in cells)]
            if len(cells) < MIN_CELLS or len(cells) < MIN_FILL * len(rows) * len(cols):
                continue
            table_rows = []
            for r in rows:
                row_cells = []
                for c in cols:
                    found = cells.get((r, c))
                    if found is None:
                        values: tuple[str | None, ...] = (None,)
                    else:
                        values = tuple(con.term for con in found.consequents)
                    row_cells.append(Cell(values=values))
                table_rows.append(TableRow(term=Name(value=r), cells=tuple(row_cells)))
            made[members[0][0]] = Table(
                row_variable=Name(value=row_var), column_variable=Name(value=col_var),
                when_variable=Name(value=when[0]) if when else None,
                when_term=Name(value=when[1]) if when else None,
                outputs=tuple(Name(value=o) for o in outs),
                header=tuple(Name(value=c) for c in cols), rows=tuple(table_rows))
            absorbed.update(i for i, _, _ in members)
    entries: list[Rule | Table] = []
    for i, rule in enumerate(system.rules):
        if i in made:
            entries.append(made[i])
        elif i not in absorbed:
            entries.append(rule)
    return entries


# --- the whole file ---------------------------------------------------------------------------


def to_fz(system: System, *, regroup_tables: bool = False) -> str:
    """Canonical ``.fz`` text for a system; ``loads(to_fz(s)) == s`` (without regrouping)."""
    blocks: list[list[str]] = []
    settings = setting_lines(system.settings)
    if settings:
        blocks.append([system_header(system)] + [INDENT + s for s in settings] + ["}"])
    else:
        blocks.append([system_header(system) + "}"])
    for v in system.inputs + system.outputs:
        blocks.append(variable_lines(v))
    if regroup_tables and not system.tables and not system.blocks:
        entries = regroup(system)
    else:
        entries = _rule_entries(system)
    if system.blocks:  # one section per rule block, in order, each with its settings
        # blocks that state nothing would read back as one plain block: then each says enabled
        silent = all(not block_settings(b) for b in system.blocks)
        for index, block in enumerate(system.blocks):
            mine = [e for e in entries if e.block == index]
            lines = rules_lines(mine)
            lines[0] = "rules" + (f" {block.name}" if block.name else "") + " {"
            keys = ["enabled"] if silent else block_settings(block)
            lines[1:1] = [INDENT + block_setting_line(k, block) for k in keys]
            blocks.append(lines)
    elif entries:
        blocks.append(rules_lines(entries))
    return "\n\n".join("\n".join(b) for b in blocks) + "\n"
