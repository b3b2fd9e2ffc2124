"""FuzzyLite Language (FLL) text -> model (``loads``); errors carry the line and column in the
``.fll`` file."""

from __future__ import annotations

import math
import re
from typing import Any

from ... import formula
from ...errors import FuzzyError, FuzzyNameError, FuzzySyntaxError, FuzzyValueError
from ...model import exact_obstacle
from ...model import Rule, RuleBlock, Settings, Span, System, Term, Variable
from ..common import (Kind, LOST, NOTE, Imported, Loss, Namer, UnsupportedError, clamp_is_invisible,
                      line_span, num, source_lines, unclamped_note)
from .lines import Block, Line, number
from .names import (ACTIVATIONS_BACK, DEFUZZ_BACK, EXACT_MARK, FUZZYLITE_DEFAULT_RESOLUTION, INTEGRAL, PARAM_COUNT, SHAPES_BACK,
                    SNORM_NAMES, SNORMS_BACK, TNORMS_BACK, UNSUPPORTED_TERMS)
from .rules import RuleParser


_FZ_KEYWORDS = ("system", "input", "output", "unit", "default", "rules", "if", "then", "is", "and",
                "or", "not", "weight", "with", "table", "when")


def loads(text: str, path: str | None = None) -> Imported:
    """Read ``.fll`` text into a model; errors carry the line and column in the ``.fll`` file."""
    try:
        return _Reader(text).read()
    except FuzzyError as err:
        raise err.located(path, text) from None


class _Reader:
    def __init__(self, text: str) -> None:
        self.text = text
        self.losses: list[Loss] = []
        self.namer = Namer(self.losses)

    def _blocks(self) -> list[Block]:
        blocks: list[Block] = []
        for no, line, start in source_lines(self.text):
            comment = ""
            if "#" in line:
                line, comment = line[: line.index("#")], line[line.index("#") + 1:].strip()
            if not line.strip():
                continue
            lead = len(line) - len(line.lstrip())
            colon = line.find(":")
            if colon < 0:
                raise FuzzySyntaxError("expected 'key: value'", line_span(no, lead, len(line.rstrip()), start))
            key = line[lead:colon].strip()
            rest = line[colon + 1:]
            vstart = colon + 1 + (len(rest) - len(rest.lstrip()))
            value = rest.strip()
            entry = Line(key, value, no, line_span(no, lead, colon, start),
                          line_span(no, vstart, vstart + len(value), start), comment, vstart,
                          start)
            if key in ("Engine", "InputVariable", "OutputVariable", "RuleBlock"):
                blocks.append(Block(key, entry))
            elif not blocks:
                raise FuzzySyntaxError(f"'{key}' outside any section; an .fll file starts with "
                                       "'Engine: name'", entry.key_span)
            else:
                blocks[-1].lines.append(entry)
        return blocks

    def read(self) -> Imported:
        blocks = self._blocks()
        if not blocks:
            raise FuzzySyntaxError("empty file: expected 'Engine: name'", Span(1, 1, 1, 2))
        engine = next((b for b in blocks if b.kind == "Engine"), None)
        raw_name = engine.head.value if engine and engine.head.value else "engine"
        name = self.namer(raw_name, (), "engine", engine.head.value_span if engine else None)
        doc = None
        if engine:
            d = engine.get("description")
            doc = d.value or None if d else None
            self._unknown(engine, ("description",))
        taken: list[str] = []
        self.var_names: dict[str, str] = {}
        ins = [b for b in blocks if b.kind == "InputVariable"]
        outs = [b for b in blocks if b.kind == "OutputVariable"]
        n_inputs = len(ins)
        self.output_raw = {b.head.value for b in outs}  # the output names a Function may read
        inputs = [self._variable(b, "input", taken, n_inputs) for b in ins]
        outputs = [self._variable(b, "output", taken, n_inputs) for b in outs]
        if not outputs:
            raise FuzzyValueError("the engine has no OutputVariable",
                                  engine.head.key_span if engine else Span(1, 1, 1, 2))
        rule_blocks = [b for b in blocks if b.kind == "RuleBlock"]
        rules, ops = self._rule_blocks(rule_blocks, inputs, outputs)
        settings, outputs = self._settings(ops, outputs)
        system = System(name=name, doc=doc, settings=settings, inputs=tuple(inputs),
                        outputs=tuple(outputs), rules=tuple(rules), blocks=self.blocks,
                        span=engine.head.key_span if engine else line_span(1, 0, 1),
                        name_span=engine.head.value_span if engine else line_span(1, 0, 1))
        system = self._resolutions(system)
        self._sugeno_losses(system)
        return Imported(system, self.losses)

    def _unknown(self, block: Block, known: tuple[str, ...]) -> None:
        for l in block.lines:
            if l.key not in known:
                raise FuzzySyntaxError(f"unknown key '{l.key}' in {block.kind}", l.key_span)

    def _words(self, l: Line) -> list[tuple[str, Span]]:
        return [(m.group(), line_span(l.line, l.offset + m.start(), l.offset + m.end(),
                                      l.line_start))
                for m in re.finditer(r"\S+", l.value)]

    def _bool(self, l: Line | None, default: bool) -> bool:
        if l is None:
            return default
        if l.value.lower() not in ("true", "false"):
            raise FuzzySyntaxError(f"'{l.key}' takes true or false; got '{l.value}'", l.value_span)
        return l.value.lower() == "true"

    # -- variables --

    def _variable(self, b: Block, kind: Kind, taken: list[str], n_inputs: int) -> Variable:
        known: tuple[str, ...] = ("enabled", "range", "lock-range", "term", "description")
        if kind == "output":
            known += ("aggregation", "defuzzifier", "default", "lock-previous", "lock-valid",
                      "accumulation")
        self._unknown(b, known)
        raw = b.head.value
        if not raw:
            raise FuzzySyntaxError(f"{b.kind} needs a name", b.head.value_span)
        if raw in self.var_names:
            raise FuzzyNameError(f"a variable named '{raw}' is declared twice; its rules would "
                                 "be ambiguous", b.head.value_span)
        name = self.namer(raw, taken, kind, b.head.value_span)
        taken.append(name)
        self.var_names[raw] = name
        enabled = self._bool(b.get("enabled"), True)
        d = b.get("description")
        doc = d.value.strip() if d is not None and d.value and d.value.strip() else None
        rng = b.get("range")
        if rng is None:
            raise FuzzySyntaxError(f"{kind} '{raw}' has no 'range'", b.head.key_span)
        words = self._words(rng)
        if len(words) != 2:
            raise FuzzySyntaxError("range takes two numbers: 'range: low high'", rng.value_span)
        lo, hi = (number(w, s) for w, s in words)
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise UnsupportedError("an infinite range cannot be sampled or clamped",
                                   rng.value_span)
        empty = not lo < hi
        if empty and (kind != "output" or lo != hi):
            raise UnsupportedError(f"range [{num(lo)}, {num(hi)}] is empty; a .fz range needs "
                                   "low < high", rng.value_span)
        terms: list[Term] = []
        names: list[str] = []
        for tl in b.all("term"):
            t = self._term(tl, kind, n_inputs, names, name)
            names.append(t.name)
            terms.append(t)
        self.term_names = getattr(self, "term_names", {})
        mapping: dict[str, str] = {}
        for tl, t in zip(b.all("term"), terms):
            # fuzzylite 8's rules look terms up in a dict by name: a repeated name means the last
            mapping[self._words(tl)[0][0]] = t.name
        self.term_names[name] = mapping
        if not terms and kind == "output":
            raise UnsupportedError(f"{kind} '{raw}' has no terms; a .fz output needs at least "
                                   "one", b.head.value_span)
        if empty:
            # a Takagi-Sugeno output computes its value from its terms, not its range: a point
            # range [v, v] becomes [v - 1, v + 1], whose middle (the no-rule value) is still v
            if not terms[0].is_sugeno or self._bool(b.get("lock-range"), False):
                raise UnsupportedError(f"range [{num(lo)}, {num(hi)}] is empty; a .fz range "
                                       "needs low < high", rng.value_span)
            self.losses.append(Loss(f"output '{raw}': the empty range [{num(lo)}, {num(hi)}] "
                                    f"becomes [{num(lo - 1)}, {num(hi + 1)}] (a Takagi-Sugeno "
                                    "output computes without its range)", rng.value_span, NOTE))
            lo, hi = lo - 1.0, hi + 1.0
        attrs: dict[str, Any] = {} if enabled else {"enabled": False}
        if kind == "input":
            lock = b.get("lock-range")
            if lock is not None and lock.comment.startswith("fuzzydsl: out_of_range error"):
                attrs["out_of_range"] = "error"
            elif not self._bool(lock, False):
                pending = Variable(kind=kind, name=name, low=lo, high=hi, terms=tuple(terms))
                if not clamp_is_invisible(pending):
                    self.losses.append(unclamped_note(pending, "fuzzylite (lock-range: false)",
                                                      b.head.value_span))
        else:
            self._output_attrs(b, attrs, raw, lo, hi, terms)
        if doc is not None:  # the .fz variable's quoted description
            attrs["doc"] = doc
        return Variable(kind=kind, name=name, low=lo, high=hi, terms=tuple(terms),
                        span=b.head.key_span, name_span=b.head.value_span, range_span=rng.value_span,
                        **attrs)

    def _output_attrs(self, b: Block, attrs: dict[str, Any], raw: str, lo: float, hi: float,
                      terms: list[Term]) -> None:
        sugeno = bool(terms) and terms[0].is_sugeno
        dl = b.get("default")
        if dl is not None:
            v = number(dl.value, dl.value_span)
            if math.isnan(v):
                self.losses.append(Loss(
                    f"output '{raw}': default nan — fuzzylite returns nan where no rule fires, "
                    f"fuzzydsl the middle of the range ({num((lo + hi) / 2)})", dl.value_span, LOST))
            elif not lo <= v <= hi:
                raise UnsupportedError(f"default {dl.value} lies outside the range "
                                       f"[{num(lo)}, {num(hi)}]; a .fz default must lie inside",
                                       dl.value_span)
            else:
                attrs["default"] = v
                attrs["default_span"] = dl.value_span
        else:
            self.losses.append(Loss(f"output '{raw}' has no default (fuzzylite: nan); fuzzydsl "
                                    "gives the middle of the range where no rule fires",
                                    b.head.value_span, LOST))
        if any(self._bool(b.get(key), False) for key in ("lock-previous", "lock-valid")):
            attrs["lock_previous"] = True
        if self._bool(b.get("lock-range"), False):
            attrs["lock_range"] = True
        df = b.get("defuzzifier")
        if df is None or df.value.lower() == "none":
            raise UnsupportedError(f"output '{raw}' has no defuzzifier",
                                   df.value_span if df else b.head.value_span)
        words = self._words(df)
        cls = words[0][0]
        if cls not in DEFUZZ_BACK:
            raise UnsupportedError(f"defuzzifier '{cls}' is not supported; fuzzydsl reads "
                                   f"{', '.join(DEFUZZ_BACK)}", words[0][1])
        defuzz = DEFUZZ_BACK[cls]
        self._defuzz = getattr(self, "_defuzz", {})
        if defuzz in INTEGRAL:
            if sugeno:
                raise UnsupportedError(f"{cls} needs membership functions, not Constant/Linear "
                                       "terms", words[0][1])
            res = FUZZYLITE_DEFAULT_RESOLUTION
            if len(words) > 1:
                text, span = words[1]
                digits = text.split(".")[0]
                if not re.fullmatch(r"\d+(?:\.0*)?", text, re.ASCII) or len(digits) > 9 \
                        or int(digits) < 2:
                    shown = text if len(text) <= 20 else text[:12] + "…"
                    raise FuzzyValueError(f"resolution must be a whole number from 2 to "
                                          f"999999999; got {shown}", span)
                res = int(digits)
            exact_mark = df.comment.startswith(EXACT_MARK.lstrip("# "))
            self._defuzz[raw] = (defuzz, res, df.value_span, exact_mark)
        else:
            kind = words[1][0] if len(words) > 1 else "Automatic"
            if kind not in ("TakagiSugeno", "Tsukamoto", "Automatic"):
                raise FuzzySyntaxError(f"expected TakagiSugeno, Tsukamoto or Automatic; got "
                                       f"'{kind}'", words[1][1])
            if kind == "TakagiSugeno" and not sugeno:
                raise UnsupportedError(f"output '{raw}': {cls} TakagiSugeno needs Constant or "
                                       "Linear terms", df.value_span)
            if kind == "Tsukamoto" and sugeno:
                raise UnsupportedError(f"output '{raw}': {cls} Tsukamoto needs monotonic "
                                       "membership functions, not Constant or Linear terms",
                                       df.value_span)
            if not sugeno:
                attrs["defuzzifier"] = defuzz  # Tsukamoto: the model checks the terms
            self._defuzz[raw] = (defuzz, None, df.value_span, False)
        agg = b.get("aggregation") or b.get("accumulation")
        value = agg.value if agg else "none"
        if agg is not None and value != "none" and value not in SNORMS_BACK:
            raise UnsupportedError(f"aggregation '{value}' is not supported; fuzzydsl reads "
                                   f"{', '.join(SNORMS_BACK)} and none", agg.value_span)
        self._aggs = getattr(self, "_aggs", {})
        self._aggs[raw] = (None if value == "none" else SNORMS_BACK[value],
                           agg.value_span if agg else b.head.value_span, sugeno)

    def _term(self, l: Line, kind: str, n_inputs: int, taken: list[str], var: str) -> Term:
        words = self._words(l)
        if len(words) < 2:
            raise FuzzySyntaxError("expected 'term: name Class parameters...'", l.value_span)
        (raw, nspan), (cls, cspan), *args = words
        name = self.namer(raw, taken, f"term of '{var}'", nspan)
        span = l.value_span
        if cls == "Function":
            return self._function(l, kind, name, cspan, nspan)
        if cls in UNSUPPORTED_TERMS:
            raise UnsupportedError(f"fuzzylite's {cls} term has no fuzzydsl shape", cspan)
        if cls not in SHAPES_BACK:
            raise UnsupportedError(f"unknown term class '{cls}'; fuzzydsl reads "
                                   f"{', '.join(SHAPES_BACK)}", cspan)
        shape = SHAPES_BACK[cls]
        if shape == "binary" and len(args) >= 2:
            args = [args[0], (_binary_direction(args[0][0], args[1][0]), args[1][1]), *args[2:]]
        params = [number(w, s) for w, s in args]
        if shape == "points":
            if len(params) % 2:
                params, height = params[:-1], params[-1]
                self._height(height, args[-1][1])
            return Term(name=name, shape="points", params=tuple(params), span=span, name_span=nspan)
        if shape == "linear":
            if kind != "output":
                raise FuzzyValueError("Linear terms belong to outputs", cspan)
            if len(params) == n_inputs:
                params = params + [0.0]
            if len(params) != n_inputs + 1:
                raise FuzzyValueError(f"Linear takes {n_inputs} coefficients (one per input) and "
                                      f"an optional constant; got {len(params)}", span)
            return Term(name=name, shape="linear", params=tuple(params), span=span,
                        name_span=nspan)
        count = PARAM_COUNT[shape]
        if len(params) == count + 1:
            self._height(params[-1], args[-1][1])
            params = params[:-1]
        if len(params) != count:
            raise FuzzyValueError(f"{cls} takes {count} parameters (and an optional height); got "
                                  f"{len(params)}", span)
        if shape == "semi_ellipse" and params[0] > params[1]:  # fuzzylite takes either order
            params = [params[1], params[0]]
        if shape == "rectangle" and params[0] == params[1]:
            return Term(name=name, shape="singleton", params=(params[0],), span=span,
                        name_span=nspan)
        return Term(name=name, shape=shape, params=tuple(params), span=span, name_span=nspan)

    def _function(self, l: Line, kind: str, name: str, cspan: Span, nspan: Span) -> Term:
        """``term: name Function formula``: the rest of the line, read by fuzzydsl's formula
        grammar (fuzzydsl/formula.py), located in the .fll line."""
        rest = l.value[cspan.end_column - 1 - l.offset:]  # after the class word
        lead = len(rest) - len(rest.lstrip())
        text = rest.strip()
        start = cspan.end_column - 1 + lead
        at = line_span(l.line, start, start + len(text), l.line_start)
        if not text:
            raise FuzzySyntaxError("a Function term needs a formula", cspan)
        root = formula.parse(text, at)
        for ref in formula.walk(root):
            if not isinstance(ref, formula.Ref) or ref.name in formula.CONSTANTS:
                continue
            # an output's name is fine: the model checks it was declared before (System)
            if ref.name != "x" and self.var_names.get(ref.name, ref.name) != ref.name:
                raise UnsupportedError(f"the formula reads '{ref.name}', which fuzzydsl renames "
                                       f"to '{self.var_names[ref.name]}'", ref.span)
        return Term(name=name, shape="function", params=(), span=l.value_span, name_span=nspan,
                    formula_tree=root, formula=formula.text(root), formula_span=at)

    @staticmethod
    def _height(h: float, span: Span) -> None:
        if h != 1.0:
            raise UnsupportedError(f"a term of height {num(h)} cannot be imported: fuzzydsl "
                                   "terms have height 1", span)

    # -- rules --

    def _rule_blocks(self, blocks: list[Block], inputs: list[Variable],
                     outputs: list[Variable]) -> tuple[list[Rule], dict[str, Any]]:
        """The rules, and the system's operators; ``self.blocks`` the RuleBlocks when the blocks
        differ (operators, activation, enabled), else empty: one block, as a plain .fz system."""
        rules: list[Rule] = []
        used: dict[str, dict[str, Span]] = {"conjunction": {}, "disjunction": {}, "implication": {}}
        declared: dict[str, str] = {}
        self.inputs = {v.name: v for v in inputs}
        self.outputs = {v.name: v for v in outputs}
        made: list[RuleBlock] = []
        plain = True
        for index, b in enumerate(blocks):
            self._unknown(b, ("enabled", "conjunction", "disjunction", "implication", "activation",
                              "rule", "description"))
            enabled = self._bool(b.get("enabled"), True)
            act = b.get("activation")
            activation = self._activation(act) if act is not None else {}
            ops: dict[str, str | None] = {}
            for key, table in (("conjunction", TNORMS_BACK), ("disjunction", SNORMS_BACK),
                               ("implication", TNORMS_BACK)):
                l = b.get(key)
                v = l.value if l else "none"
                if v in ("none", ""):
                    ops[key] = None
                    continue
                assert l is not None  # v is "none" without a line
                if v not in table or (key == "disjunction" and v == "UnboundedSum"):
                    raise UnsupportedError(f"{key} '{v}' is not supported", l.value_span)
                ops[key] = table[v]
                declared.setdefault(key, table[v])
            block_used: dict[str, str] = {}
            for l in b.all("rule"):
                rule, needs = self._rule(l)
                for key, span in needs.items():
                    op = ops[key]
                    if op is None:
                        raise FuzzyValueError(f"this rule needs a {key} but rule block "
                                              f"'{b.head.value}' declares none", span)
                    used[key].setdefault(op, span)
                    block_used[key] = op
                rules.append(rule.model_copy(update={"block": index}))
            raw = b.head.value.strip()
            name = raw if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", raw, re.ASCII) \
                and raw.lower() not in _FZ_KEYWORDS else None
            made.append(RuleBlock(name=name, enabled=enabled, and_=ops["conjunction"],
                                  or_=ops["disjunction"], implication=ops["implication"],
                                  span=b.head.key_span, **activation))
            if not enabled or activation:
                plain = False
        if any(len(found) > 1 for found in used.values()):
            plain = False
        result: dict[str, Any] = {}
        for key, found in used.items():
            result[key] = next(iter(found), None) or declared.get(key)
        self.blocks: tuple[RuleBlock, ...] = ()
        if not plain:
            self.blocks = tuple(made)
        else:
            rules = [r.model_copy(update={"block": 0}) for r in rules]
        return rules, result

    def _activation(self, l: Line) -> dict[str, Any]:
        """fuzzylite's activation line: ``General``, ``First 2 0.5``, ``Highest 3``,
        ``Threshold >= 0.4``, ...; {} for General (the default)."""
        words = self._words(l)
        if not words or words[0][0] in ("General", "none"):
            return {}
        cls, cspan = words[0]
        kind = ACTIVATIONS_BACK.get(cls)
        if kind is None:
            raise UnsupportedError(f"activation '{cls}' is not supported; fuzzydsl reads "
                                   f"{', '.join(ACTIVATIONS_BACK)}", cspan)
        args = words[1:]
        out: dict[str, Any] = {"activation": kind}
        if kind in ("first", "last") and args:
            out["rules"] = int(number(*args[0]))
            if len(args) > 1:
                out["threshold"] = number(*args[1])
        elif kind in ("highest", "lowest") and args:
            out["rules"] = int(number(*args[0]))
        elif kind == "threshold":
            if len(args) != 2:
                raise FuzzySyntaxError("Threshold takes a comparison and a value: 'Threshold > 0.5'",
                                       l.value_span)
            out["comparison"] = args[0][0]
            out["threshold"] = number(*args[1])
        return out

    def _rule(self, l: Line) -> tuple[Rule, dict[str, Span]]:
        toks = [(m.group(), line_span(l.line, l.offset + m.start(), l.offset + m.end(),
                                      l.line_start))
                for m in re.finditer(r"\(|\)|[^\s()]+", l.value)]
        p = RuleParser(toks, self, l.value_span)
        return p.rule()

    # -- settings, resolutions --

    def _settings(self, ops: dict[str, Any], outputs: list[Variable]
                  ) -> tuple[Settings, list[Variable]]:
        aggs = getattr(self, "_aggs", {})
        defuzz = getattr(self, "_defuzz", {})
        raw_of = {v: k for k, v in self.var_names.items()}
        mamdani = [o for o in outputs if not o.is_sugeno and not o.is_tsukamoto]
        agg_values = {aggs[raw_of[o.name]][0] for o in mamdani}
        if None in agg_values:
            o = next(o for o in mamdani if aggs[raw_of[o.name]][0] is None)
            raise UnsupportedError(f"Mamdani output '{o.name}' needs an aggregation",
                                   aggs[raw_of[o.name]][1])
        if len(agg_values) > 1:
            o = mamdani[-1]
            raise UnsupportedError("the outputs use different aggregations; a .fz system has one",
                                   aggs[raw_of[o.name]][1])
        aggregation = agg_values.pop() if agg_values else "max"
        first = (mamdani or [o for o in outputs if o.is_sugeno] or outputs)[0]
        system_defuzz = defuzz[raw_of[first.name]][0]
        new_outputs = []
        for o in outputs:
            d = defuzz[raw_of[o.name]][0]
            if o.is_sugeno and system_defuzz in INTEGRAL and d == "weighted_average":
                d = None  # a Sugeno output under a Mamdani system default takes weighted_average
            if o.is_tsukamoto:  # its weighted defuzzifier is what makes it Tsukamoto
                new_outputs.append(o)
                continue
            new_outputs.append(o.model_copy(update={"defuzzifier": None if d == system_defuzz else d}))
        settings = Settings(and_=ops.get("conjunction") or "min", or_=ops.get("disjunction") or "max",
                            implication=ops.get("implication") or "min", aggregation=aggregation,
                            defuzzifier=system_defuzz)
        return settings, new_outputs

    def _resolutions(self, system: System) -> System:
        defuzz = getattr(self, "_defuzz", {})
        raw_of = {v: k for k, v in self.var_names.items()}
        chosen: dict[str, int | None] = {}
        for o in system.outputs:
            d, res, span, exact_mark = defuzz[raw_of[o.name]]
            if res is None:
                continue
            if exact_mark and exact_obstacle(system, o) is None:
                chosen[o.name] = None  # fuzzydsl's own export of an exact centroid
                self.losses.append(Loss(
                    f"output '{o.name}': '{EXACT_MARK}' — the exact centroid, which fuzzylite "
                    f"approximates on {res} midpoints (~1e-6 of the range)", span, NOTE))
                continue
            # fuzzylite integrates on the midpoints of `res` cells: the system samples the same
            # way (sampling = midpoint), so the numbers are fuzzylite's, not an approximation
            chosen[o.name] = res
        sampled = {r for r in chosen.values() if r is not None}
        common = sampled.pop() if len(sampled) == 1 and all(
            r is not None for r in chosen.values()) else None
        outputs = []
        for o in system.outputs:
            r = chosen.get(o.name)
            outputs.append(o.model_copy(update={"resolution": None if common is not None else r}))
        update: dict[str, Any] = {"resolution": common}
        if any(r is not None for r in chosen.values()):
            update["sampling"] = "midpoint"
        settings = system.settings.model_copy(update=update)
        return System(name=system.name, doc=system.doc, settings=settings, inputs=system.inputs,
                      outputs=tuple(outputs), rules=system.rules, blocks=system.blocks,
                      span=system.span, name_span=system.name_span)

    def _sugeno_losses(self, system: System) -> None:
        aggs = getattr(self, "_aggs", {})
        raw_of = {v: k for k, v in self.var_names.items()}
        for o in system.outputs:
            if not (o.is_sugeno or o.is_tsukamoto):
                continue
            agg, span, _ = aggs[raw_of[o.name]]
            if agg in (None, "sum"):
                continue
            count: dict[str, int] = {}
            for r in system.rules:
                for c in r.consequents:
                    if c.variable == o.name:
                        count[c.term] = count.get(c.term, 0) + 1
            shared = [t for t, n in count.items() if n > 1]
            if shared:
                self.losses.append(Loss(
                    f"output '{o.name}': fuzzylite merges the rules that conclude "
                    f"{', '.join(shared[:3])} with {SNORM_NAMES[agg]} before weighting; fuzzydsl "
                    "weighs each rule (as with aggregation: none)", span, LOST))


def _binary_direction(start: str, direction: str) -> str:
    """fuzzylite writes Binary's direction as inf or -inf; only its side of start matters
    (membership.binary), so an infinite one becomes start ± 1, which .fz numbers can hold."""
    d = direction.lower().lstrip("+")
    if d in ("inf", "-inf", "infinity", "-infinity"):
        try:
            s = float(start)
        except ValueError:
            return direction  # number() reports the start
        return repr(s - 1.0 if d.startswith("-") else s + 1.0)
    return direction
