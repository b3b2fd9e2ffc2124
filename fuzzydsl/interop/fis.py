"""MATLAB / Octave Fuzzy Logic Toolbox ``.fis`` files: import and export.

A ``.fis`` file is INI-like: ``[System]``, ``[Input1..n]``, ``[Output1..m]`` sections of
``Key=value`` lines, then ``[Rules]``, one index rule per line::

    1 -2 0, 3 1 (0.5) : 1      input1 is MF1 and input2 is not MF2 (input3 unused)
                               then output1 is MF3, output2 is MF1, weight 0.5, connective AND

(connective 1 = AND, 2 = OR; index 0 = the variable takes no part; negative = NOT).

What MATLAB means and the model carries (``evalfis`` semantics, see DESIGN.md):

- centroid, bisector, mom, som, lom sample the output at ``linspace(lo, hi, 101)``: an imported
  Mamdani system gets ``resolution = 101`` (the file has no such field; 101 is evalfis' default);
- where no rule fires the output is the middle of its range: every imported output gets that
  ``default``;
- MATLAB does not clamp inputs (it warns and evaluates the membership functions as they are);
  ours clamps, so an imported input whose terms are not flat beyond the range gets a NOTE.

Membership functions (MATLAB → ours): trimf, trapmf, gaussmf [σ c] → gaussian(c, σ), gauss2mf
[σ1 c1 σ2 c2] → gaussian2(c1, σ1, c2, σ2), gbellmf [a b c] → bell(c, a, b), sigmf [a c] →
sigmoid(c, a), dsigmf / psigmf [a1 c1 a2 c2] → sigmoid_difference / sigmoid_product(c1, a1, a2,
c2) (dsigmf is f1 − f2 in MATLAB and |f1 − f2| in ours: they differ only where a badly ordered
pair makes f2 > f1), smf, zmf, pimf, linsmf [a b] → ramp(a, b), linzmf [a b] → ramp(b, a);
Sugeno outputs: constant [v], linear [c1 … cn c0].

Export writes the same vocabulary back (rectangle as trapmf [s s e e]; points(...) that are a
triangle, trapezoid or ramp as trimf / trapmf / linsmf / linzmf) and refuses, naming the
construct, what a ``.fis`` cannot say: hedges, ``not`` over a compound unless and/or are De Morgan
duals, a rule mixing and/or or testing one input twice, operators outside MATLAB's set, per-output
defuzzifiers, Mamdani and Sugeno outputs in one system, shapes MATLAB lacks (cosine, spike,
singleton, general points). What it can say only approximately (another resolution, a default
other than the middle of the range, som/lom on a range with negative values, where MATLAB
compares |x|) is a LOST entry; the description and units travel as ``%`` comments MATLAB ignores.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

from ..errors import FuzzyError, FuzzySyntaxError, FuzzyValueError, Span
from ..model import (And, Consequent, Expression, Is, Not, Or, Rule, Settings, System, Term,
                     Variable)
from .common import (LOST, NOTE, NUMBER, Exported, Imported, Loss, Namer, UnsupportedError,
                      clamp_is_invisible, finite, line_span, num, resampled_difference,
                      source_lines, unclamped_note)

MATLAB_RESOLUTION = 101  # evalfis' default numPts
WHOLE = re.compile(r"\d+(?:\.0*)?", re.ASCII)  # a count: 2, or 2.0 as some writers put it
INDEX = re.compile(r"-?\d+(?:\.0*)?", re.ASCII)  # an MF index in a rule; negative = NOT

AND_METHODS = {"min": "min", "prod": "prod"}
OR_METHODS = {"max": "max", "probor": "probor"}
IMP_METHODS = {"min": "min", "prod": "prod"}
AGG_METHODS = {"max": "max", "sum": "sum", "probor": "probor"}
MAMDANI_DEFUZZ = {"centroid": "centroid", "bisector": "bisector", "mom": "mom", "som": "som",
                  "lom": "lom"}
SUGENO_DEFUZZ = {"wtaver": "weighted_average", "wtsum": "weighted_sum"}
DUALS = {"min": "max", "prod": "probor"}

# MATLAB type → (our shape, how MATLAB's parameter vector maps to ours)
MF_IMPORT: dict[str, tuple[str, int, Any]] = {
    "trimf": ("triangle", 3, lambda p: p),
    "trapmf": ("trapezoid", 4, lambda p: p),
    "gaussmf": ("gaussian", 2, lambda p: (p[1], p[0])),
    "gauss2mf": ("gaussian2", 4, lambda p: (p[1], p[0], p[3], p[2])),
    "gbellmf": ("bell", 3, lambda p: (p[2], p[0], p[1])),
    "sigmf": ("sigmoid", 2, lambda p: (p[1], p[0])),
    "dsigmf": ("sigmoid_difference", 4, lambda p: (p[1], p[0], p[2], p[3])),
    "psigmf": ("sigmoid_product", 4, lambda p: (p[1], p[0], p[2], p[3])),
    "smf": ("s_shape", 2, lambda p: p),
    "zmf": ("z_shape", 2, lambda p: p),
    "pimf": ("pi_shape", 4, lambda p: p),
    "linsmf": ("ramp", 2, lambda p: p),
    "linzmf": ("ramp", 2, lambda p: (p[1], p[0])),
    "constant": ("constant", 1, lambda p: p),
}


# --- import ------------------------------------------------------------------------------------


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
                 "ormethod", "impmethod", "aggmethod", "defuzzmethod"}
        for key, e in system.entries.items():
            if key not in known:
                self.losses.append(Loss(f"[System] field '{e.key}' has no meaning in fuzzydsl and "
                                        "is dropped", e.key_span, LOST))
        name_e = system.entries.get("name")
        raw_name = self._string(name_e) if name_e else "fis"
        name = self.namer(raw_name, (), "system", name_e.value_span if name_e else None)
        type_e = self._need(system, "Type")
        kind = self._string(type_e).lower()
        if kind not in ("mamdani", "sugeno"):
            raise UnsupportedError(f"FIS type '{kind}' is not supported; fuzzydsl reads 'mamdani' "
                                   "and 'sugeno' systems", type_e.value_span)
        sugeno = kind == "sugeno"
        settings = self._settings(system, sugeno)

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

    def _variable(self, sec: _Section, kind: str, taken: list[str], sugeno: bool,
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
        if rest.strip():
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
                    span=e.value_span, name_span=e.value_span)

    _dropped = 0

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


# --- export ------------------------------------------------------------------------------------


def dumps(system: System) -> Exported:
    """The model as ``.fis`` text; raises UnsupportedError (at the .fz span) for what a .fis
    cannot say, and lists what it can say only approximately."""
    return _Writer(system).write()


class _Writer:
    def __init__(self, system: System) -> None:
        self.s = system
        self.losses: list[Loss] = []

    def write(self) -> Exported:
        s, st = self.s, self.s.settings
        sugeno_flags = {o.is_sugeno for o in s.outputs}
        if len(sugeno_flags) > 1:
            o = next(o for o in s.outputs if o.is_sugeno)
            raise UnsupportedError("a .fis system is either Mamdani or Sugeno; this one mixes "
                                   f"Sugeno output '{o.name}' with Mamdani outputs", o.span)
        sugeno = sugeno_flags == {True}
        defuzz = {s.defuzzifier_of(o) for o in s.outputs}
        if len(defuzz) > 1:
            o = next(o for o in s.outputs if s.defuzzifier_of(o) != s.defuzzifier_of(s.outputs[0]))
            raise UnsupportedError(
                f"a .fis system has one DefuzzMethod; output '{o.name}' uses "
                f"'{s.defuzzifier_of(o)}' and '{s.outputs[0].name}' '{s.defuzzifier_of(s.outputs[0])}'",
                o.span)
        method = defuzz.pop()
        and_m = self._method(st.and_, AND_METHODS, "and", "AndMethod")
        or_m = self._method(st.or_, OR_METHODS, "or", "OrMethod")
        if sugeno:
            imp_m, agg_m = "prod", "sum"  # evalfis' fixed Sugeno operators; ours ignore them too
        else:
            imp_m = self._method(st.implication, IMP_METHODS, "implication", "ImpMethod")
            agg_m = self._method(st.aggregation, AGG_METHODS, "aggregation", "AggMethod")
        dm = {v: k for k, v in {**MAMDANI_DEFUZZ, **SUGENO_DEFUZZ}.items()}[method]

        rule_lines = [line for r in s.rules for line in self._rule(r).split("\n")]
        out: list[str] = []
        if s.doc:
            out.append(f"% description: {' '.join(s.doc.split())}")
        for v in s.inputs + s.outputs:
            if v.unit:
                out.append(f"% unit {v.name}: {v.unit}")
            if v.doc:  # like the units: a comment MATLAB ignores and our importer reads
                out.append(f"% description {v.name}: {' '.join(v.doc.split())}")
        out += ["[System]", f"Name='{self._name(s.name, s.name_span, 'system')}'",
                f"Type='{'sugeno' if sugeno else 'mamdani'}'", "Version=2.0",
                f"NumInputs={len(s.inputs)}", f"NumOutputs={len(s.outputs)}",
                f"NumRules={len(rule_lines)}", f"AndMethod='{and_m}'", f"OrMethod='{or_m}'",
                f"ImpMethod='{imp_m}'", f"AggMethod='{agg_m}'", f"DefuzzMethod='{dm}'", ""]
        for i, v in enumerate(s.inputs, 1):
            out += self._variable(f"Input{i}", v)
            mode = v.out_of_range or st.out_of_range
            if mode == "error":
                self.losses.append(Loss(f"input '{v.name}' has out_of_range = error; MATLAB warns "
                                        "and evaluates such a value as it is", v.span, NOTE))
            elif not clamp_is_invisible(v):
                self.losses.append(Loss(f"input '{v.name}': fuzzydsl clamps a value outside "
                                        f"[{num(v.low)}, {num(v.high)}], MATLAB evaluates it as "
                                        "it is; results differ only for such inputs", v.span,
                                        NOTE))
        for i, v in enumerate(s.outputs, 1):
            out += self._variable(f"Output{i}", v)
            self._output_losses(v, method)
        out += ["[Rules]", *rule_lines]
        return Exported("\n".join(out) + "\n", self.losses)

    def _name(self, name: str, span: Span, what: str) -> str:
        if "'" in name:
            raise UnsupportedError(f"{what} name {name!r} contains a quote", span)
        return name

    def _method(self, value: str, table: dict[str, str], what: str, field_name: str) -> str:
        back = {v: k for k, v in table.items()}
        if value not in back:
            raise UnsupportedError(
                f"MATLAB's {field_name} is one of {', '.join(table)}; '{what} = {value}' has no "
                ".fis equivalent", self.s.settings.spans.get(what, self.s.span))
        return back[value]

    def _output_losses(self, v: Variable, method: str) -> None:
        mid = (v.low + v.high) / 2.0
        if v.default is not None and v.default != mid:
            self.losses.append(Loss(
                f"output '{v.name}': default {num(v.default)} is lost; where no rule fires MATLAB "
                f"returns the middle of the range, {num(mid)}", v.default_span, LOST))
        if v.is_sugeno:
            return
        res = self.s.resolution_of(v)
        if res != MATLAB_RESOLUTION:
            what = "the exact centroid" if res in (None, "exact") and method == "centroid" else (
                f"{res} samples" if isinstance(res, int) else f"{MATLAB_RESOLUTION} samples")
            if isinstance(res, int) or method == "centroid":
                # a loss: the numbers change (by how much is measured, not guessed); writing
                # 'resolution = 101' in the .fz makes both tools compute the same sums
                if not hasattr(self, "_resampled"):
                    self._resampled = resampled_difference(self.s, MATLAB_RESOLUTION)
                diff = self._resampled.get(v.name)
                size = (f"; on 2000 random inputs the outputs differ by up to {diff:.2g} of the "
                        f"range" if diff is not None else "")
                self.losses.append(Loss(
                    f"output '{v.name}': fuzzydsl uses {what}, a .fis has no resolution and "
                    f"evalfis samples {MATLAB_RESOLUTION} points{size} (write 'resolution "
                    f"{MATLAB_RESOLUTION}' on the output, or pass numPts="
                    f"{res if isinstance(res, int) else 'N'} to evalfis, to match)", v.span, LOST))
        if method in ("som", "lom") and v.low < 0:
            self.losses.append(Loss(
                f"output '{v.name}': MATLAB's {method} picks the maximum of {'smallest' if method == 'som' else 'largest'} "
                "|x|, fuzzydsl's the smallest/largest x; they differ where the maxima lie below 0",
                v.span, LOST))

    def _variable(self, header: str, v: Variable) -> list[str]:
        lines = [f"[{header}]", f"Name='{self._name(v.name, v.name_span, v.kind)}'",
                 f"Range=[{num(v.low)} {num(v.high)}]", f"NumMFs={len(v.terms)}"]
        for i, t in enumerate(v.terms, 1):
            mf, params = self._mf(v, t)
            lines.append(f"MF{i}='{self._name(t.name, t.name_span, 'term')}':'{mf}',"
                         f"[{' '.join(num(p) for p in params)}]")
        return lines + [""]

    def _mf(self, v: Variable, t: Term) -> tuple[str, tuple[float, ...]]:
        p = t.params
        simple = {"triangle": "trimf", "trapezoid": "trapmf", "s_shape": "smf", "z_shape": "zmf",
                  "pi_shape": "pimf", "constant": "constant", "linear": "linear"}
        if t.shape in simple:
            return simple[t.shape], p
        if t.shape == "gaussian":
            return "gaussmf", (p[1], p[0])
        if t.shape == "gaussian2":
            return "gauss2mf", (p[1], p[0], p[3], p[2])
        if t.shape == "bell":
            return "gbellmf", (p[1], p[2], p[0])
        if t.shape == "sigmoid":
            return "sigmf", (p[1], p[0])
        if t.shape == "sigmoid_difference":
            return "dsigmf", (p[1], p[0], p[2], p[3])
        if t.shape == "sigmoid_product":
            return "psigmf", (p[1], p[0], p[2], p[3])
        if t.shape == "rectangle":
            return "trapmf", (p[0], p[0], p[1], p[1])
        if t.shape == "ramp":
            return ("linsmf", p) if p[0] < p[1] else ("linzmf", (p[1], p[0]))
        if t.shape == "points":
            fit = _points_as_matlab(p)
            if fit:
                return fit
        raise UnsupportedError(
            f"term '{t.name}' of '{v.name}': MATLAB has no membership function for "
            f"{t.shape}({', '.join(num(x) for x in p)})", t.span)

    def _rule(self, rule: Rule) -> str:
        s, st = self.s, self.s.settings
        try:
            conn, lits = _flatten(rule.antecedent, st.and_, st.or_, False)
        except _Mixed:
            # (a and (b or c)) → two rules (a and b), (a and c): exact when 'or' and the
            # aggregation are both max, because every t-norm and implication is monotone, so
            # max over the split rules equals the rule with the max inside.
            if not (st.or_ == "max" and st.aggregation == "max"
                    and not any(o.is_sugeno for o in s.outputs)):
                raise UnsupportedError(
                    "a .fis rule joins all its terms with one connective (AND or OR); this one "
                    "mixes them, and splitting it into several rules is exact only with or = max "
                    "and aggregation = max", rule.antecedent.span) from None
            terms = _dnf(rule.antecedent, st.and_, st.or_, False)
            self.losses.append(Loss(f"a rule mixing and/or is written as {len(terms)} .fis rules "
                                    "(exact: or and aggregation are max)", rule.span, NOTE))
            return "\n".join(self._index_rule(rule, "and", c) for c in terms)
        return self._index_rule(rule, conn, lits)

    def _index_rule(self, rule: Rule, conn: str, lits: list[tuple[Is, bool]]) -> str:
        s = self.s
        index = {v.name: i for i, v in enumerate(s.inputs)}
        ante = [0] * len(s.inputs)
        for lit, neg in lits:
            i = index[lit.variable]
            if ante[i] != 0:
                raise UnsupportedError(f"a .fis rule tests each input once; '{lit.variable}' is "
                                       "tested twice in this rule", lit.span)
            k = s.inputs[i].term_names.index(lit.term) + 1
            ante[i] = -k if neg else k
        cons = [0] * len(s.outputs)
        oindex = {v.name: i for i, v in enumerate(s.outputs)}
        for c in rule.consequents:
            i = oindex[c.variable]
            cons[i] = s.outputs[i].term_names.index(c.term) + 1
        return (f"{' '.join(map(str, ante))}, {' '.join(map(str, cons))} ({num(rule.weight)}) : "
                f"{1 if conn == 'and' else 2}")


def _flatten(e: Expression, tnorm: str, snorm: str, negate: bool
             ) -> tuple[str, list[tuple[Is, bool]]]:
    """The antecedent as one connective over (literal, negated) pairs, or UnsupportedError."""
    if isinstance(e, Is):
        if e.hedges:
            raise UnsupportedError(f"a .fis rule cannot apply the hedge '{e.hedges[0]}'", e.span)
        return "and", [(e, e.negated != negate)]
    if isinstance(e, Not):
        return _flatten(e.operand, tnorm, snorm, not negate)
    op = "and" if isinstance(e, And) else "or"
    if negate:
        if DUALS.get(tnorm) != snorm:
            raise UnsupportedError(
                f"a .fis rule writes 'not' only on one term; 'not (... {op} ...)' can be rewritten "
                f"only when and/or are De Morgan duals (min/max, prod/probor), not "
                f"{tnorm}/{snorm}", e.span)
        op = "or" if op == "and" else "and"
    lits: list[tuple[Is, bool]] = []
    for operand in e.operands:
        sub_op, sub = _flatten(operand, tnorm, snorm, negate)
        if len(sub) > 1 and sub_op != op:
            raise _Mixed()
        lits.extend(sub)
    return op, lits


class _Mixed(Exception):
    """The antecedent mixes and/or (see _dnf)."""


def _dnf(e: Expression, tnorm: str, snorm: str, negate: bool) -> list[list[tuple[Is, bool]]]:
    """The antecedent as an OR of ANDs of (literal, negated), negations pushed to the leaves."""
    if isinstance(e, Is):
        if e.hedges:
            raise UnsupportedError(f"a .fis rule cannot apply the hedge '{e.hedges[0]}'", e.span)
        return [[(e, e.negated != negate)]]
    if isinstance(e, Not):
        return _dnf(e.operand, tnorm, snorm, not negate)
    is_and = isinstance(e, And) != negate
    if negate and DUALS.get(tnorm) != snorm:
        raise UnsupportedError("'not (...)' over a compound needs De Morgan dual and/or",
                               e.span)
    parts = [_dnf(o, tnorm, snorm, negate) for o in e.operands]
    if not is_and:
        return [c for p in parts for c in p]
    out: list[list[tuple[Is, bool]]] = [[]]
    for p in parts:
        out = [a + b for a in out for b in p]
        if len(out) > 256:
            raise UnsupportedError("this rule expands into more than 256 .fis rules", e.span)
    result = []
    for conj in out:
        seen: dict[str, tuple[Is, bool]] = {}
        for lit, neg in conj:
            prev = seen.get(lit.variable)
            if prev is None:
                seen[lit.variable] = (lit, neg)
            elif (prev[0].term, prev[1]) != (lit.term, neg) or tnorm != "min":
                raise UnsupportedError(
                    f"splitting this rule for .fis tests '{lit.variable}' twice in one rule",
                    lit.span)
        result.append(list(seen.values()))
    return result


def _points_as_matlab(p: tuple[float, ...]) -> tuple[str, tuple[float, ...]] | None:
    """points(...) that are exactly a trimf, trapmf, linsmf or linzmf (flat beyond the ends)."""
    xs, ys = list(p[0::2]), list(p[1::2])
    if len(set(xs)) != len(xs):
        return None
    if ys == [0.0, 1.0, 0.0]:
        return "trimf", tuple(xs)
    if ys == [0.0, 1.0, 1.0, 0.0]:
        return "trapmf", tuple(xs)
    if ys == [0.0, 1.0]:
        return "linsmf", tuple(xs)
    if ys == [1.0, 0.0]:
        return "linzmf", tuple(xs)
    return None


__all__ = ["loads", "dumps", "MATLAB_RESOLUTION"]
