"""What the language server knows about one document, with no LSP types in it.

``analyse(text, path)`` parses the text (and lints it when ``fuzzydsl.lint`` is importable) and
returns an ``Analysis``: the model, the findings (parser error or lint diagnostics, each with an
optional ``Fix``), and an index of every place a variable or term is written — its definition,
the rules' propositions and consequents, a table's head, labels and cells. Hover, go to
definition, references and rename are questions to that index. Positions are character offsets
into the text; ``LineIndex`` converts to and from LSP's (line, UTF-16 column).
"""

from __future__ import annotations

import bisect
import re
from dataclasses import dataclass, field
from typing import Any

from .. import printer
from ..errors import LINE_END, FuzzyError, Span
from ..lint import fixes as quickfix
from ..lint.fixes import Edit, Fix  # noqa: F401  (the server's and rename's edit types)
from ..model import System, propositions
from ..parser import parse
from ..text.lexer import KEYWORDS

NAME_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


# --- positions --------------------------------------------------------------------------------


class LineIndex(quickfix.Source):
    """Offsets ↔ (0-based line, UTF-16 column), and 1-based spans → offsets (``span_offsets``,
    ``line_text`` and the line table come from the quick fixes' ``Source``).

    Lines end at \\n, \\r\\n or \\r (``errors.LINE_END``, what LSP counts), so these positions
    agree with the parser's line:col on any file."""

    def offset(self, line: int, column16: int) -> int:
        """Offset of an LSP position (line 0-based, column in UTF-16 code units)."""
        if line >= len(self.starts):
            return len(self.text)
        start, end = self.starts[line], self.ends[line]
        units = 0
        i = start
        while i < end and units < column16:
            units += 2 if ord(self.text[i]) > 0xFFFF else 1
            i += 1
        return i

    def position(self, offset: int) -> tuple[int, int]:
        offset = max(0, min(offset, len(self.text)))
        line = bisect.bisect_right(self.starts, offset) - 1
        start = self.starts[line]
        segment = self.text[start:min(offset, self.ends[line])]  # inside \\r\\n: the line's end
        return line, len(segment) + sum(1 for ch in segment if ord(ch) > 0xFFFF)


# --- the index of names -----------------------------------------------------------------------


@dataclass(frozen=True)
class Occurrence:
    """One place a variable or a term is written."""

    start: int
    end: int
    kind: str  # "variable" or "term"
    variable: str
    term: str | None
    definition: bool
    role: str  # "definition", "rule", "consequent", "table head", "table label", "table cell"

    @property
    def key(self) -> tuple[str, str, str | None]:
        return (self.kind, self.variable, self.term)


@dataclass(frozen=True)
class Finding:
    """A diagnostic as the server publishes it."""

    start: int
    end: int
    severity: str  # "error", "warning", "info"
    code: str
    message: str
    source: str
    fixes: tuple[Fix, ...] = ()


@dataclass
class Analysis:
    text: str
    path: str | None
    system: System | None
    error: FuzzyError | None
    lines: LineIndex
    occurrences: list[Occurrence] = field(default_factory=list)
    findings: list[Finding] = field(default_factory=list)
    linted: bool = False

    # -- questions --

    @property
    def newline(self) -> str:
        """The document's own line end (its first), for the text that fixes insert."""
        m = LINE_END.search(self.text)
        return m.group() if m else "\n"

    def at(self, offset: int) -> Occurrence | None:
        """The name under the cursor (a cursor just after a name counts as on it)."""
        best = None
        for occ in self.occurrences:
            if occ.start <= offset <= occ.end:
                if best is None or occ.start > best.start:
                    best = occ
        return best

    def definition(self, occ: Occurrence) -> Occurrence | None:
        return next((o for o in self.occurrences if o.key == occ.key and o.definition), None)

    def references(self, occ: Occurrence, include_definition: bool = True) -> list[Occurrence]:
        return [o for o in self.occurrences
                if o.key == occ.key and (include_definition or not o.definition)]

    def rename(self, occ: Occurrence, new_name: str) -> list[Edit]:
        """Edits renaming the variable or term everywhere; ValueError when the name won't do."""
        assert self.system is not None
        if not NAME_RE.fullmatch(new_name):
            raise ValueError(f"'{new_name}' is not a name: letters, digits and '_', not starting "
                             "with a digit")
        if new_name.lower() in KEYWORDS:
            raise ValueError(f"'{new_name}' is a keyword")
        if occ.kind == "term":
            var = self.system.variables[occ.variable]
            if new_name != occ.term and new_name in var.term_names:
                raise ValueError(f"'{occ.variable}' already has a term '{new_name}'")
        elif new_name != occ.variable and new_name in self.system.variables:
            raise ValueError(f"there is already a variable '{new_name}'")
        return [Edit(o.start, o.end, new_name) for o in self.references(occ)]

    def hover(self, occ: Occurrence) -> str:
        """Markdown: what the name is, its shape and parameters or range and unit, where used."""
        assert self.system is not None
        var = self.system.variables[occ.variable]
        uses = [o for o in self.references(occ, include_definition=False)]
        lines_used = sorted({self.lines.position(o.start)[0] + 1 for o in uses})
        where = _where(lines_used)
        unit = f" {var.unit}" if var.unit else ""
        if occ.kind == "variable":
            head = f"**{var.kind}** `{var.name}` [{printer.number(var.low)}, " \
                   f"{printer.number(var.high)}]{unit}"
            extra = []
            if var.default is not None:
                extra.append(f"default {printer.number(var.default)}")
            if var.defuzzifier:
                extra.append(f"defuzzifier {var.defuzzifier}")
            if var.kind == "output":
                extra.append(f"defuzzified by {self.system.defuzzifier_of(var)}")
            body = [head + (" — " + ", ".join(extra) if extra else ""),
                    f"terms: {', '.join(f'`{t}`' for t in var.term_names)}",
                    f"used {len(uses)} time{'s' if len(uses) != 1 else ''}{where}"]
            return "\n\n".join(body)
        term = var.term(occ.term or "")
        origin = f" (from `partition({term.partition})`)" if term.partition else ""
        body = [f"**term** `{term.name}` of {var.kind} `{var.name}`{unit}",
                f"`{printer._call(term)}`{origin}",
                f"used {len(uses)} time{'s' if len(uses) != 1 else ''}{where}"]
        return "\n\n".join(body)


def _where(lines: list[int]) -> str:
    if not lines:
        return ""
    shown = ", ".join(str(n) for n in lines[:12])
    more = f" and {len(lines) - 12} more" if len(lines) > 12 else ""
    return f" (line{'s' if len(lines) > 1 else ''} {shown}{more})"


def _index(system: System, lines: LineIndex) -> list[Occurrence]:
    out: list[Occurrence] = []

    def add(span: Span, kind: str, var: str, term: str | None, role: str) -> None:
        start, end = lines.span_offsets(span)
        if end > start:
            out.append(Occurrence(start, end, kind, var, term, role == "definition", role))

    for v in system.inputs + system.outputs:
        add(v.name_span, "variable", v.name, None, "definition")
        for t in v.terms:
            add(t.name_span, "term", v.name, t.name, "definition")
    for rule in system.rules:
        if rule.cell is not None:
            continue  # tables are indexed below, where the spans are the labels and cells
        for p in propositions(rule.antecedent):
            add(p.variable_span, "variable", p.variable, None, "rule")
            add(p.term_span, "term", p.variable, p.term, "rule")
        for c in rule.consequents:
            add(c.variable_span, "variable", c.variable, None, "consequent")
            add(c.term_span, "term", c.variable, c.term, "consequent")
    for table in system.tables:
        rv, cv = table.row_variable.value, table.column_variable.value
        add(table.row_variable.span, "variable", rv, None, "table head")
        add(table.column_variable.span, "variable", cv, None, "table head")
        if table.when_variable is not None and table.when_term is not None:
            add(table.when_variable.span, "variable", table.when_variable.value, None, "table head")
            add(table.when_term.span, "term", table.when_variable.value, table.when_term.value,
                "table head")
        for o in table.outputs:
            add(o.span, "variable", o.value, None, "table head")
        for h in table.header:
            add(h.span, "term", cv, h.value, "table label")
        for row in table.rows:
            add(row.term.span, "term", rv, row.term.value, "table label")
            for cell in row.cells:
                for out_name, value, span in zip(table.outputs, cell.values, cell.value_spans):
                    if value is not None:
                        add(span, "term", out_name.value, value, "table cell")
    return out


# --- diagnostics and their fixes --------------------------------------------------------------


def _lint_module() -> Any:
    try:
        from .. import lint
    except Exception:  # the linter is optional: diagnostics then come from the parser alone
        return None
    return lint


def analyse(text: str, path: str | None = None, *, lint: bool = True) -> Analysis:
    lines = LineIndex(text)
    from ..chain.load import is_chain_text

    if is_chain_text(text):  # a chain file (fuzzydsl.chain): its own findings, no name index
        return _analyse_chain(text, path, lines, lint)
    system: System | None = None
    error: FuzzyError | None = None
    try:
        system = parse(text, path)  # the linter reports the rest
    except FuzzyError as err:
        error = err
    except Exception as exc:  # a parser bug: say so on the first line rather than publish nothing
        error = FuzzyError(f"internal error while reading the file: {type(exc).__name__}: "
                           f"{str(exc)[:200]}", path=path, text=text)
    a = Analysis(text, path, system, error, lines)
    if system is not None:
        a.occurrences = _index(system, lines)
    linter = _lint_module() if lint else None
    if linter is not None:
        a.linted = True
        try:
            config = linter.config_for(path) if path else None
            diags = linter.lint_text(text, path, config=config)
        except Exception:  # a linter bug must not take the editor down: fall back to the parser
            diags = None
        if diags is not None:
            a.findings = [_from_lint(a, d) for d in diags]
            return a
    if error is not None:
        a.findings = [_from_error(a, error)]
    return a


def _analyse_chain(text: str, path: str | None, lines: LineIndex, lint: bool) -> Analysis:
    from ..chain.lint import lint_chain_text
    from ..lint.config import config_for

    a = Analysis(text, path, None, None, lines)
    a.linted = lint
    config = config_for(path) if path else None
    diags = lint_chain_text(text, path, config=config) if lint else []
    # an imported file's findings belong to that file, not to this document's lines
    a.findings = [_from_lint(a, d) for d in diags if d.path in (path, None)]
    return a


_RULES = re.compile(r"^[ \t]*rules\b", re.IGNORECASE | re.MULTILINE)


def declarations(text: str) -> System | None:
    """The model of the declarations alone, for completion while a rule is half-typed.

    Everything from the first ``rules`` block on is cut off; ``None`` if the rest does not parse.
    """
    m = _RULES.search(text)
    if m is None:
        return None
    try:
        return parse(text[: m.start()])
    except FuzzyError:
        return None


def _from_error(a: Analysis, err: FuzzyError) -> Finding:
    start, end = a.lines.span_offsets(err.span)
    msg = err.message + (f" ({err.hint})" if err.hint else "")
    return Finding(start, max(end, start + 1), "error", err.kind, msg, "fuzzyc",
                   tuple(quickfix.for_error(a.text, err)))


def _from_lint(a: Analysis, d: Any) -> Finding:
    start, end = a.lines.span_offsets(d.span)
    msg = d.message + (f" ({d.fix})" if d.fix and d.code.startswith("FZ1") else "")
    if d.code.startswith("FZ1"):
        fixes = quickfix.for_error(a.text, a.error) if a.error is not None else []
    else:  # the fixes `fuzzyc lint --fix` applies, then "mark as deliberate"
        fixes = quickfix.for_diagnostic(a.text, a.system, d)
        noqa = quickfix.noqa(a.text, d.code, start)
        if noqa is not None:
            fixes.append(noqa)
    return Finding(start, max(end, start + 1), d.severity, d.code, msg, "fuzzyc lint",
                   tuple(fixes))
