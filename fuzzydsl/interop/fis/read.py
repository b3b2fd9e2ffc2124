"""``.fis`` text -> model (``loads``): sections of ``Key=value`` lines, then the index rules;
errors carry the line and column in the ``.fis`` file."""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from ...errors import FuzzyError, FuzzySyntaxError, FuzzyValueError
from ...type2 import fis as fis2
from ...model import (And, Consequent, Expression, Is, Or, Rule, Settings, Span, System, Term,
                      Variable)
from ..common import (Kind, LOST, NOTE, NUMBER, Imported, Loss, Namer, UnsupportedError,
                      clamp_is_invisible, finite, line_span, source_lines, unclamped_note)
from .names import (AGG_METHODS, AND_METHODS, IMP_METHODS, INDEX, MAMDANI_DEFUZZ, MATLAB_RESOLUTION,
                    MF_IMPORT, OR_METHODS, SUGENO_DEFUZZ, WHOLE)


def _whole(text: str, what: str, span: Span) -> int:
    """A count or index already matched by WHOLE / INDEX; read exactly (no float rounding,
    no overflow), and refused beyond what any real file holds."""
    digits = text.split(".")[0]
    if len(digits.lstrip("-")) > 9:
        shown = text if len(text) <= 20 else text[:12] + "…"
        raise FuzzyValueError(f"{what} {shown} is too large", span)
    return int(digits)


@dataclass
class _Entry:
    key: str
    value: str
    line: int
    key_span: Span
    value_span: Span


@dataclass
class _Section:
    name: str
    span: Span
    entries: dict[str, _Entry] = field(default_factory=dict)
    lines: list[tuple[int, str, int]] = field(default_factory=list)  # [Rules]: (line, text, offset)


def loads(text: str, path: str | None = None) -> Imported:
    """Read ``.fis`` text into a model; errors carry the line and column in the ``.fis`` file."""
    try:
        return _Reader(text).read()
    except FuzzyError as err:
        raise err.located(path, text) from None


class _Reader:
    def __init__(self, text: str) -> None:
        self.text = text
        self.losses: list[Loss] = []
        self.namer = Namer(self.losses)
        self.doc: str | None = None
        self.units: dict[str, str] = {}
        self.docs: dict[str, str] = {}

    # -- sections and entries --

    def _sections(self) -> list[_Section]:
        sections: list[_Section] = []
        for no, line, start in source_lines(self.text):
            stripped = line.strip()
            if not stripped:
                continue
            lead = len(line) - len(line.lstrip())
            if stripped.startswith(("%", "#")):
                self._comment(stripped[1:].strip())
                continue
            m = re.fullmatch(r"\[\s*([A-Za-z]+\d{0,9})\s*\]", stripped, re.ASCII)
            if m:
                sections.append(_Section(m.group(1), line_span(no, lead, lead + len(stripped), start)))
                continue
            if not sections:
                raise FuzzySyntaxError("expected a section header such as '[System]'",
                                       line_span(no, lead, len(line), start))
            sec = sections[-1]
            if sec.name.lower() == "rules":
                sec.lines.append((no, line, start))
                continue
            eq = line.find("=")
            if eq < 0:
                raise FuzzySyntaxError(f"expected 'Key=value' in [{sec.name}]",
                                       line_span(no, lead, len(line), start))
            key = line[:eq].strip()
            vstart = eq + 1 + (len(line[eq + 1:]) - len(line[eq + 1:].lstrip()))
            value = line[eq + 1:].strip()
            if not re.fullmatch(r"[A-Za-z]+\d{0,9}", key, re.ASCII):
                raise FuzzySyntaxError(f"'{key}' is not a field name",
                                       line_span(no, lead, eq, start))
            entry = _Entry(key, value, no, line_span(no, lead, lead + len(key), start),
                           line_span(no, vstart, vstart + len(value), start))
            if key.lower() in sec.entries:
                raise FuzzySyntaxError(f"'{key}' is given twice in [{sec.name}]", entry.key_span)
            sec.entries[key.lower()] = entry
        return sections

    def _comment(self, body: str) -> None:
        # Our exporter's comments (MATLAB ignores them): the description and the units.
        m = re.match(r"description:\s*(.*)$", body)
        if m and self.doc is None:
            self.doc = m.group(1).strip() or None
        m = re.match(r"unit\s+(\S+):\s*(.+)$", body)
        if m:
            self.units[m.group(1)] = m.group(2).strip()
        m = re.match(r"description\s+(\S+):\s*(.+)$", body)
        if m:
            self.docs[m.group(1)] = m.group(2).strip()

    @staticmethod
    def _string(e: _Entry) -> str:
        m = re.fullmatch(r"'([^']*)'", e.value)
        if not m:
            raise FuzzySyntaxError(f"{e.key} takes a quoted string such as '{e.key.lower()}'; got "
                                   f"{e.value or 'nothing'}", e.value_span)
        return m.group(1)

    @staticmethod
    def _int(e: _Entry) -> int:
        if not WHOLE.fullmatch(e.value):
            raise FuzzySyntaxError(f"{e.key} takes a whole number such as 2; got "
                                   f"'{e.value}'", e.value_span)
        return _whole(e.value, e.key, e.value_span)

    @staticmethod
    def _vector(text: str, span: Span, what: str, at: int = 0) -> list[float]:
        """The numbers of ``[a b c]``; ``text`` starts ``at`` characters into the value whose
        span is ``span``, so that an error points at the number itself."""
        m = re.fullmatch(r"\[([^\]]*)\]", text)
        if not m:
            raise FuzzySyntaxError(f"{what} takes a vector such as [0 1]; got '{text}'", span)
        line_start = span.start - (span.column - 1)
        out = []
        for tok in re.finditer(r"[^\s,;]+", m.group(1)):
            col = span.column - 1 + at + m.start(1) + tok.start()
            out.append(finite(tok.group(), line_span(span.line, col, col + len(tok.group()),
                                                     line_start), what))
        return out

    def _need(self, sec: _Section, key: str) -> _Entry:
        e = sec.entries.get(key.lower())
        if e is None:
            raise FuzzySyntaxError(f"[{sec.name}] has no '{key}' field", sec.span)
        return e

    # -- the whole file --

    def read(self) -> Imported:
        sections = self._sections()
        by_name = {s.name.lower(): s for s in sections}
        system = by_name.get("system")
        if system is None:
            raise FuzzySyntaxError("no [System] section: is this a .fis file?", Span(1, 1, 1, 2))
        known = {"name", "type", "version", "numinputs", "numoutputs", "numrules", "andmethod",
                 "ormethod", "impmethod", "aggmethod", "defuzzmethod", "typereductionmethod"}
        for key, e in system.entries.items():
            if key not in known:
                self.losses.append(Loss(f"[System] field '{e.key}' has no meaning in fuzzydsl and "
                                        "is dropped", e.key_span, LOST))
        name_e = system.entries.get("name")
        raw_name = self._string(name_e) if name_e else "fis"
        name = self.namer(raw_name, (), "system", name_e.value_span if name_e else None)
        type_e = self._need(system, "Type")
        kind, self.type2 = fis2.read_kind(self._string(type_e).lower())
        if kind not in ("mamdani", "sugeno"):
            raise UnsupportedError(f"FIS type '{kind}' is not supported; fuzzydsl reads 'mamdani' "
                                   "and 'sugeno' systems", type_e.value_span)
        sugeno = kind == "sugeno"
        settings = self._settings(system, sugeno)
        tr = system.entries.get("typereductionmethod")
        if tr is not None and self.type2:  # interval type-2 (fuzzydsl.type2.fis)
            settings = settings.model_copy(update={"type_reduction": fis2.read_reduction(
                self._string(tr), tr.value_span)})

        n_in = self._count(system, "NumInputs", by_name, "input")
        n_out = self._count(system, "NumOutputs", by_name, "output")
        taken: list[str] = []
        inputs = [self._variable(by_name[f"input{i}"], "input", taken, sugeno)
                  for i in range(1, n_in + 1)]
        outputs = [self._variable(by_name[f"output{i}"], "output", taken, sugeno, len(inputs))
                   for i in range(1, n_out + 1)]
        for sec in sections:
            m = re.fullmatch(r"(input|output)(\d+)", sec.name.lower())
            if m and int(m.group(2)) > (n_in if m.group(1) == "input" else n_out):
                raise FuzzyValueError(f"[{sec.name}] is beyond Num{m.group(1).title()}s",
                                      sec.span)
        rules_sec = by_name.get("rules")
        rules = self._rules(rules_sec, inputs, outputs) if rules_sec else []
        nr = system.entries.get("numrules")
        if nr is not None and self._int(nr) != len(rules) + self._dropped:
            raise FuzzyValueError(f"NumRules={nr.value} but [Rules] has "
                                  f"{len(rules) + self._dropped} rules", nr.value_span)
        for v in inputs:
            if not clamp_is_invisible(v):
                self.losses.append(unclamped_note(v, "MATLAB", v.span))
        model = System(name=name, doc=self.doc, settings=settings, inputs=tuple(inputs),
                       outputs=tuple(outputs), rules=tuple(rules), span=system.span,
                       name_span=name_e.value_span if name_e else system.span)
        return Imported(model, self.losses)

    def _count(self, system: _Section, key: str, by_name: dict[str, _Section], what: str) -> int:
        e = system.entries.get(key.lower())
        n = self._int(e) if e else sum(1 for k in by_name if re.fullmatch(rf"{what}\d+", k))
        for i in range(1, n + 1):
            if f"{what}{i}" not in by_name:
                raise FuzzySyntaxError(f"{key}={n} but there is no [{what.title()}{i}] section",
                                       e.value_span if e else system.span)
        if what == "output" and n == 0:
            raise FuzzyValueError("the system has no output", e.value_span if e else system.span)
        return n

    def _settings(self, sec: _Section, sugeno: bool) -> Settings:
        def pick(key: str, table: dict[str, str], default: str, what: str) -> str:
            e = sec.entries.get(key.lower())
            if e is None:
                return default
            value = self._string(e)
            if value.lower() not in table:
                raise UnsupportedError(
                    f"{key} '{value}' is not supported: fuzzydsl reads {what} "
                    f"{', '.join(repr(k) for k in table)} (a custom MATLAB function cannot be "
                    "imported)", e.value_span)
            return table[value.lower()]

        defuzz = pick("DefuzzMethod", SUGENO_DEFUZZ if sugeno else MAMDANI_DEFUZZ,
                      "weighted_average" if sugeno else "centroid",
                      "Sugeno methods" if sugeno else "Mamdani methods")
        return Settings(and_=pick("AndMethod", AND_METHODS, "min", "and methods"),
                        or_=pick("OrMethod", OR_METHODS, "max", "or methods"),
                        implication=pick("ImpMethod", IMP_METHODS, "prod" if sugeno else "min",
                                         "implication methods"),
                        aggregation=pick("AggMethod", AGG_METHODS, "sum" if sugeno else "max",
                                         "aggregation methods"),
                        defuzzifier=defuzz,
                        resolution=None if sugeno else MATLAB_RESOLUTION)

    def _variable(self, sec: _Section, kind: Kind, taken: list[str], sugeno: bool,
                  n_inputs: int = 0) -> Variable:
        name_e = self._need(sec, "Name")
        raw = self._string(name_e)
        name = self.namer(raw, taken, kind, name_e.value_span)
        taken.append(name)
        range_e = self._need(sec, "Range")
        rng = self._vector(range_e.value, range_e.value_span, "Range")
        if len(rng) != 2:
            raise FuzzyValueError(f"Range takes two numbers [low high]; got {len(rng)}",
                                  range_e.value_span)
        lo, hi = rng
        mf_keys = sorted((k for k in sec.entries if re.fullmatch(r"mf\d+", k)),
                         key=lambda k: int(k[2:]))
        n_e = sec.entries.get("nummfs")
        n = self._int(n_e) if n_e else len(mf_keys)
        if n_e is not None and n != len(mf_keys):
            raise FuzzyValueError(f"NumMFs={n} but [{sec.name}] defines {len(mf_keys)} MFs",
                                  n_e.value_span)
        for i, k in enumerate(mf_keys, 1):
            if k != f"mf{i}":
                raise FuzzySyntaxError(f"MF{i} is missing; the MFs must be numbered 1..{n}",
                                       sec.entries[k].key_span)
        for key, e in sec.entries.items():
            if key not in ("name", "range", "nummfs") and not re.fullmatch(r"mf\d+", key):
                self.losses.append(Loss(f"[{sec.name}] field '{e.key}' has no meaning in fuzzydsl "
                                        "and is dropped", e.key_span, LOST))
        terms: list[Term] = []
        term_names: list[str] = []
        for k in mf_keys:
            t = self._term(sec.entries[k], kind, sugeno, n_inputs, term_names, name)
            term_names.append(t.name)
            terms.append(t)
        if not terms:
            raise FuzzyValueError(f"'{raw}' has no membership functions", sec.span)
        default = (lo + hi) / 2.0 if kind == "output" else None
        span = sec.span
        return Variable(kind=kind, name=name, low=lo, high=hi, terms=tuple(terms),
                        unit=self.units.get(name), doc=self.docs.get(name), default=default,
                        default_span=range_e.value_span, span=span, name_span=name_e.value_span,
                        range_span=range_e.value_span)

    def _term(self, e: _Entry, kind: str, sugeno: bool, n_inputs: int, taken: list[str],
              var: str) -> Term:
        m = re.fullmatch(r"'([^']*)'\s*:\s*'([^']*)'\s*,\s*(\[[^\]]*\])(.*)", e.value)
        if not m:
            raise FuzzySyntaxError(f"{e.key} takes 'name':'type',[params]; got '{e.value}'",
                                   e.value_span)
        raw_name, mf_type, vec, rest = m.groups()
        lower = fis2.read_lower(rest, e.value_span, self._vector) if self.type2 else None
        if rest.strip() and not self.type2:
            # Seen in hand-edited files: a trailing ", 2" after the vector. MATLAB rejects it.
            raise FuzzySyntaxError(f"unexpected '{rest.strip()}' after the parameters of {e.key}",
                                   e.value_span)
        name = self.namer(raw_name, taken, f"term of '{var}'", e.value_span)
        params = self._vector(vec, e.value_span, e.key, m.start(3))
        t = mf_type.lower()
        if kind == "output" and sugeno:
            if t == "constant":
                if len(params) != 1:
                    raise FuzzyValueError(f"constant takes one parameter; got {len(params)}",
                                          e.value_span)
                return Term(name=name, shape="constant", params=tuple(params), span=e.value_span,
                            name_span=e.value_span)
            if t == "linear":
                if len(params) != n_inputs + 1:
                    raise FuzzyValueError(
                        f"linear takes {n_inputs + 1} coefficients (one per input, then the "
                        f"constant); got {len(params)}", e.value_span)
                return Term(name=name, shape="linear", params=tuple(params), span=e.value_span,
                            name_span=e.value_span)
            raise UnsupportedError(f"a Sugeno output takes 'constant' or 'linear' MFs; got "
                                   f"'{mf_type}'", e.value_span)
        if t in ("constant", "linear"):
            raise FuzzyValueError(f"'{mf_type}' MFs belong to Sugeno outputs", e.value_span)
        spec = MF_IMPORT.get(t)
        if spec is None:
            raise UnsupportedError(
                f"membership function type '{mf_type}' is not supported; fuzzydsl reads "
                f"{', '.join(k for k in MF_IMPORT if k != 'constant')}", e.value_span)
        shape, count, mapping = spec
        if len(params) != count:
            raise FuzzyValueError(f"{t} takes {count} parameters; got {len(params)}",
                                  e.value_span)
        return Term(name=name, shape=shape, params=tuple(float(v) for v in mapping(params)),
                    span=e.value_span, name_span=e.value_span, lower=lower)

    _dropped = 0
    type2 = False  # Type='mamdanitype2' / 'sugenotype2'

    def _rules(self, sec: _Section, inputs: list[Variable], outputs: list[Variable]) -> list[Rule]:
        rules: list[Rule] = []
        n_in, n_out = len(inputs), len(outputs)
        for no, line, offset in sec.lines:
            toks = [(m.group(), m.start(), m.end())
                    for m in re.finditer(r"[^\s,():]+|[,():]", line)]
            span = line_span(no, toks[0][1], toks[-1][2], offset)

            def at(i: int) -> Span:
                return line_span(no, toks[i][1], toks[i][2], offset)

            try:
                colon = [t[0] for t in toks].index(":")
                lpar = [t[0] for t in toks].index("(")
                rpar = [t[0] for t in toks].index(")")
            except ValueError:
                raise FuzzySyntaxError("expected a rule like '1 2, 1 (1) : 1'", span) from None
            if not lpar < rpar < colon or rpar != lpar + 2 or colon != len(toks) - 2:
                raise FuzzySyntaxError("expected a rule like '1 2, 1 (1) : 1'", span)
            idx = [(i, t) for i, t in enumerate(toks[:lpar]) if t[0] != ","]
            commas = [i for i, t in enumerate(toks[:lpar]) if t[0] == ","]
            if len(idx) != n_in + n_out:
                raise FuzzyValueError(
                    f"a rule needs {n_in} antecedent and {n_out} consequent indices; got "
                    f"{len(idx)} numbers", span)
            if commas and not (len(commas) == 1 and sum(1 for i, _ in idx if i < commas[0]) == n_in):
                raise FuzzySyntaxError(f"the comma must follow the {n_in} antecedent indices",
                                       at(commas[0]))

            def index(i: int) -> int:
                tok = toks[i][0]
                if INDEX.fullmatch(tok):
                    return _whole(tok, "an MF index", at(i))
                if NUMBER.fullmatch(tok):
                    raise UnsupportedError(
                        f"fractional index {tok}: fuzzydsl reads whole MF indices (old MATLAB "
                        "hedge encodings are not supported)", at(i))
                raise FuzzySyntaxError(f"'{tok}' is not an MF index (a whole number)", at(i))

            literals: list[Is] = []
            for (i, _), var in zip(idx[:n_in], inputs):
                k = index(i)
                if k == 0:
                    continue
                if abs(k) > len(var.terms):
                    raise FuzzyValueError(f"'{var.name}' has {len(var.terms)} MFs; index {k} is "
                                          "out of range", at(i))
                term = var.terms[abs(k) - 1].name
                literals.append(Is(variable=var.name, term=term, negated=k < 0, span=at(i),
                                   variable_span=at(i), term_span=at(i)))
            consequents: list[Consequent] = []
            for (i, _), var in zip(idx[n_in:], outputs):
                k = index(i)
                if k == 0:
                    continue
                if k < 0:
                    raise UnsupportedError("a negative output index (MATLAB's NOT on a "
                                           "consequent) has no fuzzydsl equivalent", at(i))
                if k > len(var.terms):
                    raise FuzzyValueError(f"'{var.name}' has {len(var.terms)} MFs; index {k} is "
                                          "out of range", at(i))
                t = var.terms[k - 1].name
                consequents.append(Consequent(variable=var.name, term=t, span=at(i),
                                              variable_span=at(i), term_span=at(i)))
            weight = finite(toks[lpar + 1][0], at(lpar + 1), "the rule weight")
            if not 0.0 <= weight <= 1.0:
                raise FuzzyValueError(f"rule weight must lie in [0, 1]; got {toks[lpar + 1][0]}",
                                      at(lpar + 1))
            conn = toks[colon + 1][0]
            if conn not in ("1", "2"):
                raise FuzzyValueError(f"the connective is 1 (AND) or 2 (OR); got '{conn}'",
                                      at(colon + 1))
            if not literals:
                raise FuzzyValueError("the rule tests no input (every antecedent index is 0)",
                                      span)
            if not consequents:
                self._dropped += 1
                self.losses.append(Loss("the rule concludes no output (every consequent index is "
                                        "0) and is dropped; it had no effect", span, NOTE))
                continue
            antecedent: Expression
            if len(literals) == 1:
                antecedent = literals[0]
            elif conn == "1":
                antecedent = And(operands=tuple(literals), span=span)
            else:
                antecedent = Or(operands=tuple(literals), span=span)
            rules.append(Rule(antecedent=antecedent, consequents=tuple(consequents),
                              weight=weight, span=span, weight_span=at(lpar + 1)))
        return rules
