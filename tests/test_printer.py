"""The printer: ``loads(to_fz(s)) == s`` for every system we have and hundreds we make up.

``random_fz(rng)`` writes a random but valid .fz file in a deliberately messy layout (every
statement form, odd spacing, keyword case, number spellings, comments at line ends and between
statements); ``tests/test_fmt.py`` reuses it.
"""

from __future__ import annotations

import glob
import random
from pathlib import Path

import pytest

from fuzzydsl.errors import FuzzyValueError
from fuzzydsl import load
from fuzzydsl import loads as _loads
from fuzzydsl.model import And, Is, System, Term, Variable
from fuzzydsl.printer import number, quote, regroup, to_fz

def loads(text: str, path: str | None = None):
    """Structural validation only: generated rule bases may contradict themselves (FZ401), which
    is the linter's business, not the printer's or the formatter's."""
    return _loads(text, path, validate=False)


ROOT = Path(__file__).resolve().parent.parent
FILES = sorted(glob.glob(str(ROOT / "rules" / "*.fz")) + glob.glob(str(ROOT / "tests" / "systems" / "*.fz")))


# --- a generator of random, valid, messily written .fz files ----------------------------------

NAMES = ["NB", "NM", "NS", "Z", "PS", "PM", "PB", "lo", "mid", "hi", "Far", "Close", "a", "b_2",
         "very_low", "x1"]
COMMENT_WORDS = ["why", "note: x is lo", "#nested", "tab\there", "", "ünïcode —"]
HEDGES = ["very", "somewhat", "extremely", "seldom", "any"]


class Writer:
    """Accumulates code with random separators and numbered comments (c1, c2, ... in order)."""

    def __init__(self, rng: random.Random, comments: bool) -> None:
        self.rng, self.comments, self.parts, self.n = rng, comments, [], 0

    def comment(self) -> str:
        self.n += 1
        return f"# c{self.n} {self.rng.choice(COMMENT_WORDS)}"

    def sep(self, newline_ok: bool = True) -> str:
        r = self.rng
        if not newline_ok:
            return r.choice([" ", "  ", "\t"])
        choice = r.random()
        if self.comments and choice < 0.15:
            return f" {self.comment()}\n" + r.choice(["", "  ", "\t"])
        if self.comments and choice < 0.25:
            return "\n" + r.choice(["", "    ", "  "]) + self.comment() + "\n" + r.choice(["", "\n"])
        return r.choice([" ", "  ", "\n", "\n\n", "\n    ", " \n\t", "\n\n\n  "])

    def add(self, *tokens: str) -> None:
        for t in tokens:
            self.parts.append(t)
            self.parts.append(self.sep())

    def raw(self, text: str) -> None:
        self.parts.append(text)

    def text(self) -> str:
        return "".join(self.parts)


def num_text(rng: random.Random, x: float) -> str:
    forms = [repr(x), f"{x:.6f}", f"{x:g}", f"{x:e}"]
    if x == int(x):
        forms += [str(int(x)), f"{int(x)}.0"]
    if 0 < abs(x) < 1:
        forms.append(("-" if x < 0 else "") + repr(abs(x))[1:])  # .5
    t = rng.choice(forms)
    return t


def kw(rng: random.Random, word: str) -> str:
    return rng.choice([word, word, word.upper(), word.capitalize()])


def random_terms(rng: random.Random, lo: float, hi: float, output: bool) -> list[str]:
    """Term definitions (text) for a variable on [lo, hi]."""
    w = hi - lo
    n = rng.randint(2, 5)
    names = rng.sample(NAMES, n)
    if rng.random() < 0.4:
        shape = rng.choice(["triangle", "triangle", "trapezoid", "gaussian", "cosine"])
        shoulders = rng.choice(["", "", ", shoulders = false", ",shoulders=true"])
        return [" ".join(names) + f" = partition({shape}{shoulders})"]
    defs = []
    for name in names:
        kind = rng.choice(["triangle", "triangle", "trapezoid", "gaussian", "bell", "sigmoid",
                           "points", "ramp", "s_shape"])
        pts = sorted(round(rng.uniform(lo, hi), rng.choice([1, 3, 17])) for _ in range(4))
        if kind == "triangle":
            args = pts[:3]
        elif kind == "trapezoid":
            args = pts
        elif kind == "gaussian":
            args = [pts[1], w * rng.uniform(0.05, 0.5)]
        elif kind == "bell":
            args = [pts[1], w * rng.uniform(0.05, 0.5), rng.choice([1, 2, 3.5])]
        elif kind == "sigmoid":
            args = [pts[2], rng.uniform(-20, 20)]
        elif kind == "ramp":
            args = [pts[0], pts[3]] if pts[0] != pts[3] else [lo, hi]
        elif kind == "s_shape":
            args = [pts[0], pts[3]] if pts[0] < pts[3] else [lo, hi]
        else:
            ys = [round(rng.random(), 2) for _ in pts]
            args = [v for xy in zip(pts, ys) for v in xy]
            if rng.random() < 0.5:
                defs.append(f"{name} = points(" + ", ".join(
                    f"({num_text(rng, x)}, {num_text(rng, y)})" for x, y in zip(pts, ys)) + ")")
                continue
        if kind == "triangle" and args[0] == args[2]:
            args = [lo, (lo + hi) / 2, hi]
        if kind == "trapezoid" and args[0] == args[3]:
            args = [lo, lo, hi, hi]
        defs.append(f"{name} = {kind}(" + ", ".join(num_text(rng, a) for a in args) + ")")
    return defs


def random_fz(rng: random.Random, comments: bool = True) -> str:
    """A random valid .fz file, written messily."""
    wr = Writer(rng, comments)
    n_in, n_out = rng.randint(2, 4), rng.randint(1, 3)
    inputs: dict[str, list[str]] = {}
    outputs: dict[str, list[str]] = {}
    blocks: list[Writer] = []

    def block() -> Writer:
        b = Writer(rng, comments)
        blocks.append(b)
        return b

    # system
    b = block()
    doc = rng.choice([None, "A doc", 'quote " and \\ backslash', "unicode — µ"])
    b.add(kw(rng, "system"), f"sys_{rng.randint(0, 99)}" + (f" {quote(doc)}" if doc else ""), "{")
    settings = [("and", ["min", "prod", "product", "einstein"]), ("or", ["max", "probor", "maximum"]),
                ("implication", ["min", "prod"]), ("aggregation", ["max", "sum", "bounded_sum"]),
                ("defuzzifier", ["centroid", "bisector", "mom", "lom"]),
                ("resolution", ["101", "exact", "2.0"]), ("out_of_range", ["clamp", "error"])]
    for key, values in rng.sample(settings, rng.randint(0, len(settings))):
        b.add(kw(rng, key) if key in ("and", "or") else key, "=", rng.choice(values))
    b.add("}")

    sugeno = rng.random() < 0.2
    for i in range(n_in + n_out):
        is_in = i < n_in
        name = f"{'in' if is_in else 'out'}{i}"
        lo = rng.choice([-1.0, 0.0, -10.5, 0.001, -0.3])
        hi = lo + rng.choice([1.0, 2.0, 3.1, 0.6, 100.0])
        b = block()
        head = [kw(rng, "input" if is_in else "output"), name, "[", num_text(rng, lo), ",",
                num_text(rng, hi), "]"]
        opts = []
        if rng.random() < 0.3:
            opts.append(kw(rng, "unit") + " " + rng.choice(["V", "mm", "m/s", '"°/s"', '"deg C"']))
        if not is_in and rng.random() < 0.6:
            opts.append(kw(rng, "default") + " " + num_text(rng, lo))
        if not is_in and not sugeno and rng.random() < 0.2:
            opts.append(rng.choice(["defuzzifier som", "resolution 51", "resolution exact"]))
        if is_in and rng.random() < 0.2:
            opts.append("out_of_range error")
        rng.shuffle(opts)
        b.add(*head, *opts, "{")
        if not is_in and sugeno:
            k = rng.randint(1, 3)
            names = rng.sample(NAMES, k)
            defs = []
            for nm in names:
                if rng.random() < 0.5:
                    defs.append(f"{nm} = constant({num_text(rng, rng.uniform(lo, hi))})")
                else:
                    coeffs = [round(rng.uniform(-3, 3), 2) for _ in range(n_in + 1)]
                    defs.append(f"{nm} = linear(" + ", ".join(num_text(rng, c) for c in coeffs) + ")")
        else:
            defs = random_terms(rng, lo, hi, not is_in)
        for d in defs:
            b.add(d)
        b.add("}")
        terms = [n for d in defs for n in d.split("=")[0].split()]
        (inputs if is_in else outputs)[name] = terms

    def prop() -> str:
        var = rng.choice(list(inputs))
        words = [var, kw(rng, "is")]
        if rng.random() < 0.15:
            words.append(kw(rng, "not"))
        words += rng.sample(HEDGES, rng.choice([0, 0, 0, 1, 2]))
        words.append(rng.choice(inputs[var]))
        return " ".join(words)

    def expr(depth: int = 0) -> str:
        r = rng.random()
        if depth > 2 or r < 0.4:
            return prop() if rng.random() < 0.85 else f"({prop()})"
        if r < 0.5:
            return f"{kw(rng, 'not')} ({expr(depth + 1)})"
        op = kw(rng, rng.choice(["and", "or"]))
        parts = [expr(depth + 1) for _ in range(rng.randint(2, 3))]
        text = f" {op} ".join(f"({p})" if rng.random() < 0.5 else p for p in parts)
        return f"({text})" if rng.random() < 0.3 else text

    def rule() -> list[str]:
        outs = rng.sample(list(outputs), rng.randint(1, len(outputs)))
        cons = [f"{o} {kw(rng, 'is')} {rng.choice(outputs[o])}" for o in outs]
        joiner = rng.choice([", ", ",", f" {kw(rng, 'and')} ", " "])
        if joiner == " ":
            cons = [f"({c})" for c in cons]
        text = [kw(rng, "if"), expr(), kw(rng, "then"), joiner.join(cons)]
        if rng.random() < 0.3:
            text += [kw(rng, rng.choice(["weight", "with"])), num_text(rng, rng.choice([0.5, 0.25, 1.0, 0.0, 0.123456789]))]
        return text

    def table(bw: Writer) -> None:
        rv, cv, *rest = rng.sample(list(inputs), len(inputs))
        when = ""
        if rest and rng.random() < 0.4:
            wv = rest[0]
            when = f" {kw(rng, 'when')} {wv} {kw(rng, 'is')} {rng.choice(inputs[wv])}"
        outs = rng.sample(list(outputs), rng.randint(1, len(outputs)))
        cols = rng.sample(inputs[cv], rng.randint(1, len(inputs[cv])))
        rows = rng.sample(inputs[rv], rng.randint(1, len(inputs[rv])))
        bw.add(kw(rng, "table"), f"{rv} \\ {cv}{when} ->", " / ".join(outs), "{")
        lines = [" ".join(cols)]
        for r in rows:
            cells = []
            for _ in cols:
                if rng.random() < 0.15:
                    cells.append("-")
                else:
                    cells.append("/".join("-" if rng.random() < 0.1 else rng.choice(outputs[o])
                                          for o in outs))
            lines.append(r + " " + rng.choice([" ", "   ", "\t"]).join(cells))
        for k, line in enumerate(lines):
            bw.raw(rng.choice(["", "  ", "        "]) + line)
            if k < len(lines) - 1:
                r = rng.random()
                if comments and r < 0.2:
                    bw.raw(f"   {wr_comment()}\n")
                elif comments and r < 0.3:
                    bw.raw(f"\n  {wr_comment()}\n")
                else:
                    bw.raw(rng.choice(["\n", "\n\n", " \n"]))
        bw.raw(rng.choice(["\n", " ", f" {wr_comment()}\n" if comments else "\n"]))
        bw.add("}")

    def wr_comment() -> str:
        return bw.comment()

    for _ in range(rng.choice([1, 1, 1, 2])):
        bw = block()
        bw.add(kw(rng, "rules") + rng.choice(["", " named"]), "{")
        for _ in range(rng.randint(0, 6)):
            if rng.random() < 0.3:
                table(bw)
            else:
                bw.add(*rule())
        bw.add("}")

    # blocks in a random order now and then (the system need not come first)
    if rng.random() < 0.2:
        rng.shuffle(blocks)
    # renumber comments in file order so that "in the same order" can be checked by number
    out = []
    if comments and rng.random() < 0.5:
        out.append("# header comment\n#\n")
    for bl in blocks:
        out.append(bl.text())
        out.append(rng.choice(["\n", "\n\n", " "]))
    if comments and rng.random() < 0.5:
        out.append("\n# trailing comment")
    return renumber("".join(out))


def renumber(text: str) -> str:
    """Comments are numbered per block while writing; number them in file order instead."""
    import re

    count = iter(range(1, 10**6))
    return re.sub(r"# c\d+", lambda m: f"# c{next(count)}", text)


def random_systems(n: int, seed: int = 0, comments: bool = True) -> list[str]:
    rng = random.Random(seed)
    texts = []
    while len(texts) < n:
        text = random_fz(rng, comments)
        try:
            loads(text)
        except FuzzyValueError as exc:
            if "resolution = exact is impossible" not in exc.message:
                raise AssertionError(f"generator made an invalid file: {exc}\n{text}") from None
            continue  # 'resolution exact' next to a sampled defuzzifier or a smooth term: redraw
        except Exception as exc:  # the generator must only make valid files
            raise AssertionError(f"generator made an invalid file: {exc}\n{text}") from None
        texts.append(text)
    return texts


# --- numbers and strings ----------------------------------------------------------------------


@pytest.mark.parametrize("value, text", [
    (0.5, "0.5"), (1.0, "1"), (-0.0, "0"), (3, "3"), (-0.667, "-0.667"), (1e-05, "1e-5"),
    (2.5e20, "2.5e20"), (1e16, "1e16"), (0.1 + 0.2, "0.30000000000000004"), (123456.0, "123456"),
])
def test_numbers_are_trimmed_but_exact(value: float, text: str) -> None:
    assert number(value) == text
    assert float(text) == value


def test_doc_strings_with_quotes_backslashes_and_unicode_read_back() -> None:
    for doc in ['say "hi"', "back\\slash", "µ — °", "tab\tand\nnewline", "\\n literally", ""]:
        s = loads(f"system s {quote(doc)} {{}}\noutput y [0, 1] {{ a = ramp(0, 1) }}\n")
        assert s.doc == doc


# --- round trips ------------------------------------------------------------------------------


@pytest.mark.parametrize("path", FILES, ids=lambda p: Path(p).name)
def test_round_trip_every_shipped_file(path: str) -> None:
    s = load(path)
    text = to_fz(s)
    assert loads(text, path) == s
    assert to_fz(loads(text)) == text  # printing is a fixed point


def test_round_trip_hundreds_of_generated_systems() -> None:
    for text in random_systems(200, seed=1):
        s = loads(text)
        out = to_fz(s)
        assert loads(out) == s, out
        assert to_fz(loads(out)) == out


def test_canonical_layout_of_table_1() -> None:
    text = to_fz(load(ROOT / "rules" / "fuzzy_pi.fz"))
    assert "    NB NM NS Z PS PM PB = partition(triangle)\n" in text
    assert "    table e \\ ed -> dKp / dKi {\n" in text
    assert "                NB      NM      NS      Z       PS      PM      PB\n" in text
    assert "        NB      PB/NB   PB/NB   PM/NM   PM/NM   PS/NS   Z/Z     Z/Z\n" in text
    assert text.startswith('system fuzzy_pi "Fuzzy adaptive PI tuner (paper section 3, Table 1)" {\n'
                           "    and = min\n    or = max\n")


def test_settings_in_a_stable_order_and_only_those_written() -> None:
    s = loads("system s { defuzzifier = lom  and = product resolution = 51 }\n"
              "input x [0, 1] { a = ramp(1, 0) }\noutput y [0, 1] { a = ramp(0, 1) }\n")
    assert to_fz(s).startswith("system s {\n    and = prod\n    defuzzifier = lom\n"
                               "    resolution = 51\n}\n")
    bare = loads("system s {}\noutput y [0, 1] { a = ramp(0, 1) }\n")
    assert to_fz(bare).startswith("system s {}\n")


def test_aligned_terms_and_variable_options() -> None:
    s = loads('system s {}\ninput x [0, 3.1] out_of_range error unit "deg C" { Far = ramp(1, 0)\n'
              "m = triangle(0, .5, 1)\n a b = partition(gaussian) }\n"
              "output y [0, 1] resolution 51 default 0.5 defuzzifier som { a = ramp(0, 1) }\n")
    text = to_fz(s)
    assert ('input x [0, 3.1] unit "deg C" out_of_range error {\n'
            "    Far = ramp(1, 0)\n    m   = triangle(0, 0.5, 1)\n    a b = partition(gaussian)\n}\n"
            ) in text
    assert "output y [0, 1] default 0.5 defuzzifier som resolution 51 {\n" in text
    assert loads(text) == s


def test_back_to_back_partitions_stay_two_partitions() -> None:
    s = loads("system s {}\ninput x [0, 1] { a b = partition(triangle) c d e = partition(triangle) }\n"
              "output y [0, 1] { a = ramp(0, 1) }\n")
    text = to_fz(s)
    assert "a b = partition(triangle)\n" in text and "c d e = partition(triangle)\n" in text
    assert loads(text) == s


def test_parentheses_only_where_the_tree_needs_them() -> None:
    s = loads("system s {}\ninput x [0, 1] { lo hi = partition(triangle) }\n"
              "output y [0, 1] { a = ramp(0, 1) }\nrules {\n"
              "if ((x is lo)) or (x is hi and x is lo) then y is a\n"
              "if (x is lo or x is hi) and not (x is lo) then y is a\n"
              "if (x is lo and x is hi) and x is lo then y is a\n"
              "if not not x is lo then (y is a) with 0.5\n}\n")
    lines = to_fz(s).splitlines()
    assert "    if x is lo or (x is hi and x is lo) then y is a" in lines
    assert "    if (x is lo or x is hi) and not x is lo then y is a" in lines
    assert "    if (x is lo and x is hi) and x is lo then y is a" in lines
    assert "    if not not x is lo then y is a weight 0.5" in lines
    assert loads(to_fz(s)) == s


def test_empty_table_keeps_its_place() -> None:
    s = loads("system s {}\ninput x [0, 1] { lo hi = partition(triangle) }\n"
              "input z [0, 1] { lo hi = partition(triangle) }\noutput y [0, 1] { a = ramp(0, 1) }\n"
              "rules { table x \\ z -> y {\n lo hi\n lo - -\n}\n if x is lo then y is a\n"
              " table x \\ z -> y {\n lo\n hi a\n}\n}\n")
    assert loads(to_fz(s)) == s


# --- regrouping flat rule lists (importers) ---------------------------------------------------


def _flat(system: System) -> System:
    """The same rules with no table: what an importer builds."""
    rules = tuple(r.model_copy(update={"cell": None}) for r in system.rules)
    return system.model_copy(update={"rules": rules, "tables": ()})


def _rule_set(system: System) -> set[tuple]:
    from fuzzydsl.model import propositions

    return {(tuple((p.variable, p.term) for p in propositions(r.antecedent)),
             tuple((c.variable, c.term) for c in r.consequents), r.weight) for r in system.rules}


def test_regroup_turns_table_1_back_into_its_table() -> None:
    s = load(ROOT / "rules" / "fuzzy_pi.fz")
    flat = _flat(s)
    assert not flat.tables
    text = to_fz(flat, regroup_tables=True)
    again = loads(text)
    assert len(again.tables) == 1 and again.tables == s.tables
    assert _rule_set(again) == _rule_set(s)
    assert "if " not in text


def test_regroup_makes_a_stack_for_a_third_input() -> None:
    s = load(ROOT / "rules" / "angular_pi.fz")
    again = loads(to_fz(_flat(s), regroup_tables=True))
    assert [t.when_term.value for t in again.tables] == ["VS", "M", "VB"]
    assert again.rules == s.rules  # same order, same cells


def test_regroup_leaves_other_rules_free_and_fills_holes_with_dashes() -> None:
    text = ("system s {}\ninput x [0, 1] { a b c = partition(triangle) }\n"
            "input z [0, 1] { a b c = partition(triangle) }\noutput y [0, 1] { lo hi = partition(triangle) }\n"
            "rules {\n" + "".join(f"if x is {r} and z is {c} then y is lo\n"
                                  for r in "abc" for c in "abc" if (r, c) != ("b", "c"))
            + "if x is a or z is b then y is hi\nif x is very a and z is b then y is hi\n"
            "if x is a and z is b then y is hi weight 0.5\n}\n")
    s = loads(text)
    out = to_fz(s, regroup_tables=True)
    again = loads(out)
    assert len(again.tables) == 1
    assert "\n        b   lo  lo  -\n" in out
    assert sum(r.cell is None for r in again.rules) == 3
    assert _rule_set(again) == _rule_set(s)


def test_regroup_leaves_a_sparse_grid_alone() -> None:
    text = ("system s {}\ninput x [0, 1] { a b c = partition(triangle) }\n"
            "input z [0, 1] { a b c = partition(triangle) }\noutput y [0, 1] { lo hi = partition(triangle) }\n"
            "rules {\nif x is a and z is a then y is lo\nif x is b and z is b then y is lo\n"
            "if x is c and z is c then y is hi\nif x is a and z is c then y is hi\n}\n")
    s = loads(text)
    assert not loads(to_fz(s, regroup_tables=True)).tables
    assert regroup(s) == list(s.rules)


def test_regrouped_systems_evaluate_the_same() -> None:
    pytest.importorskip("fuzzydsl.engine")
    import numpy as np

    s = load(ROOT / "rules" / "avoidance.fz")
    again = loads(to_fz(_flat(s), regroup_tables=True))
    rng = np.random.default_rng(0)
    points = {v.name: rng.uniform(v.low, v.high, 50) for v in s.inputs}
    a, b = s.evaluate(points), again.evaluate(points)
    for k in a:
        np.testing.assert_allclose(a[k], b[k], rtol=0, atol=1e-12)


def test_importer_style_model_without_spans_round_trips() -> None:
    """A model built in code (no spans, no settings written) prints and reads back equal."""
    x = Variable(kind="input", name="x", low=0, high=1,
                 terms=(Term(name="lo", shape="triangle", params=(0, 0, 1)),
                        Term(name="hi", shape="triangle", params=(0, 1, 1))))
    y = Variable(kind="output", name="y", low=0, high=1, default=0.5,
                 terms=(Term(name="a", shape="gaussian", params=(0.25, 0.1)),))
    from fuzzydsl.model import Consequent, Rule

    s = System(name="built", inputs=(x,), outputs=(y,), rules=(
        Rule(antecedent=And(operands=(Is(variable="x", term="lo"), Is(variable="x", term="hi",
                                                                     hedges=("very",)))),
             consequents=(Consequent(variable="y", term="a"),), weight=0.3),))
    assert loads(to_fz(s)) == s
