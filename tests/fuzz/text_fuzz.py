"""The `.fz` text fuzzer: generated, mutated and random texts through every command's front end.

Each text goes through ``loads`` (parse + check), ``lint``, the language server's analysis and,
when it loads, ``fmt`` (the output must load to an equal model and be a fixed point), the
compilers (C in both modes and both float types, and a lookup table: generation only) and the
engine at a few points (range ends, the middle, out-of-range values). A text fails when any of
them raises something that is not a ``FuzzyError``, or when an error's reported line:col, the
source line it shows and its caret disagree with each other or with the language server's
position for the same span.

    python -m tests.fuzz.text_fuzz --count 100000 --seed 1 --out failures/

writes each failure, shrunk to a minimal text that fails the same way, as ``failures/NNNN-<stage>-
<exception>.fz`` with the traceback next to it (``.txt``), and prints the counts. The default test
run uses a seeded few thousand (``tests/fuzz/text_fuzz_test.py``).
"""

from __future__ import annotations

import argparse
import random
import sys
import time
import traceback
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterator

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from fuzzydsl.errors import FuzzyError, Span, line_column, shown_line, split_lines  # noqa: E402

SEEDS = sorted((ROOT / "rules").glob("*.fz")) + sorted((ROOT / "tests" / "systems").glob("*.fz"))

# --- what texts are made of ------------------------------------------------------------------

LINE_ENDS = ["\n", "\r\n", "\r"]
#: whitespace and line breaks that editors, LSP and Python's splitlines disagree on
ODD_SPACE = ["\f", "\v", "\t", "\x85", "\u2028", "\u2029", "\u00a0", "\u3000", "\x1c", "\x1e",
             "\ufeff", "\u200b"]
NUMBERS = ["0", "-0", "1", "-1.5", ".5", "5.", "1e308", "-1e308", "1e100", "1e101", "-1e100",
           "99999999999999999999", "1000000000", "100001", "100002", "1e-320", "4.9e-324",
           "2.2250738585072014e-308", "1e-300", "0.1", "1e9", "nan", "inf", "-inf", "1e", "1.2.3",
           "0x10", "1_000", "+3"]
ESCAPES = ['"\\u"', '"\\uD800"', '"\\uDFFF"', '"\\x"', '"\\xZZ"', '"\\N{BOGUS}"', '"\\N{MICRO SIGN}"',
           '"\\U0001F600"', '"\\U00110000"', '"\\q"', '"\\\\"', '"\\""', '"\\0"', '"\\n"', '"a\\',
           '"é°µ"', '"\U0001F600"', '"tab\there"']
KEYWORDS = ["system", "input", "output", "unit", "default", "rules", "if", "then", "is", "and",
            "or", "not", "weight", "with", "table", "when", "very", "somewhat", "any", "exact",
            "resolution", "defuzzifier", "out_of_range", "partition", "shoulders"]
PUNCT = ["{", "}", "[", "]", "(", ")", ",", "=", "/", "\\", "-", "->", "#", '"', ":", ";", "*"]
SHAPES = ["triangle(0, 1, 2)", "trapezoid(0, 1, 1, 1)", "gaussian(0.5, 0.1)", "partition()",
          "partition(gaussian)", "points((0, 0), (1, 1))", "singleton(0.5)", "constant(3)",
          "linear(1, 2, 3)", "ramp(1, 0)", "bell(0, 1, 2)", "sigmoid(0, 1e300)", "cosine(0, 0)"]
SETTINGS = ["and = einstein_product", "or = hamacher_sum", "defuzzifier = weighted_average",
            "defuzzifier = bisector", "resolution = exact", "resolution = 2",
            "resolution = 99999999999999999999", "aggregation = sum", "implication = prod",
            "out_of_range = error"]
PIECES = LINE_ENDS + ODD_SPACE + NUMBERS + ESCAPES + KEYWORDS + PUNCT + SHAPES + SETTINGS + [
    " ", "\x00", "\ud800", "é", "x", "NB", "lo"]


def _seed_texts() -> list[str]:
    return [p.read_text(encoding="utf-8") for p in SEEDS]


def _generated(rng: random.Random) -> str:
    """A valid, messily written file from the printer tests' generator."""
    from tests.test_printer import random_fz

    return random_fz(rng, comments=rng.random() < 0.7)


def _deep(rng: random.Random) -> str:
    """A rule nested around the limit (or far beyond it): not-chains, parentheses, and/or."""
    n = rng.choice([1, 10, 63, 64, 65, 100, 500, 3000])
    kind = rng.choice(["not", "paren", "andor", "mixed"])
    atom = "x is lo"
    if kind == "not":
        expr = "not " * n + atom
    elif kind == "paren":
        expr = "(" * n + atom + ")" * n
    elif kind == "andor":
        expr = atom
        for i in range(n):
            expr = f"({expr} {'and' if i % 2 else 'or'} x is hi)"
    else:
        expr = atom
        for i in range(n):
            expr = f"not ({expr} and x is hi)" if i % 3 == 0 else f"({expr} or not x is lo)"
    return ("system deep { }\ninput x [0, 1] { lo = triangle(0, 0, 1) hi = triangle(0, 1, 1) }\n"
            "output y [0, 1] { a = triangle(0, 0, 1) }\n" f"rules {{ if {expr} then y is a }}\n")


def _line_ends(text: str, rng: random.Random) -> str:
    """Every line end made one kind (\\n, \\r\\n, \\r), or each a random one of the three, or
    odd whitespace and Unicode line breaks put between tokens, into comments and into strings."""
    lines = text.split("\n")
    r = rng.random()
    if r < 0.5:
        return rng.choice(LINE_ENDS).join(lines)
    if r < 0.8:
        return "".join(l + rng.choice(LINE_ENDS) for l in lines[:-1]) + lines[-1]
    if r < 0.9:  # a whole file ended by an odd break: it must fail at a sensible place
        return rng.choice(["\x85", "\u2028", "\u2029", "\f", "\v"]).join(lines)
    for _ in range(rng.randint(1, 3)):  # odd characters where whitespace, comments, strings are
        spots = [i for i, ch in enumerate(text) if ch in ' #"\n'] or [0]
        at = rng.choice(spots) + rng.choice([0, 1])
        text = text[:at] + rng.choice(ODD_SPACE) + text[at:]
    return text


def _mutate(text: str, rng: random.Random) -> str:
    for _ in range(rng.randint(1, 4)):
        op = rng.random()
        n = len(text)
        at = rng.randint(0, n)
        if op < 0.30:  # insert a piece
            text = text[:at] + rng.choice(PIECES) + text[at:]
        elif op < 0.45:  # delete a stretch
            text = text[:at] + text[at + rng.randint(1, 12):]
        elif op < 0.55:  # replace a number
            nums = [i for i, ch in enumerate(text) if ch.isdigit()]
            if nums:
                i = rng.choice(nums)
                j = i
                while j < n and (text[j].isdigit() or text[j] in ".eE+-"):
                    j += 1
                text = text[:i] + rng.choice(NUMBERS) + text[j:]
        elif op < 0.65:  # line ends and odd whitespace
            text = _line_ends(text, rng)
        elif op < 0.75:  # duplicate, drop or swap lines
            lines = text.split("\n")
            i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
            r = rng.random()
            if r < 0.4:
                lines.insert(j, lines[i])
            elif r < 0.7 and len(lines) > 1:
                del lines[i]
            else:
                lines[i], lines[j] = lines[j], lines[i]
            text = "\n".join(lines)
        elif op < 0.85:  # duplicate a stretch
            k = rng.randint(1, 40)
            text = text[:at] + text[at:at + k] + text[at:]
        elif op < 0.92:  # a setting into the system block
            i = text.find("{")
            if i >= 0:
                text = text[:i + 1] + " " + rng.choice(SETTINGS) + " " + text[i + 1:]
        else:  # a string with an escape as a unit or doc
            i = text.find("{")
            if i >= 0:
                text = text[:i] + " " + rng.choice(ESCAPES) + " " + text[i:]
    return text


def _soup(rng: random.Random) -> str:
    words = PIECES + ["x", "y", "lo", "hi", "a", "0", "1"]
    return rng.choice([" ", "", "\n"]).join(rng.choice(words) for _ in range(rng.randint(0, 80)))


def texts(seed: int, count: int) -> Iterator[tuple[str, str]]:
    """(kind, text) pairs: generated files, mutations of the seeds and of generated files,
    line-end variants, deep nesting and token soup, in a fixed mix."""
    rng = random.Random(seed)
    seeds = _seed_texts()
    for _ in range(count):
        r = rng.random()
        if r < 0.12:
            yield "generated", _generated(rng)
        elif r < 0.25:
            yield "line-ends", _line_ends(rng.choice(seeds + [_generated(rng)]), rng)
        elif r < 0.55:
            yield "mutated-seed", _mutate(rng.choice(seeds), rng)
        elif r < 0.75:
            yield "mutated-generated", _mutate(_generated(rng), rng)
        elif r < 0.82:
            yield "deep", _deep(rng) if rng.random() < 0.7 else _mutate(_deep(rng), rng)
        else:
            yield "soup", _soup(rng)


# --- the oracle ------------------------------------------------------------------------------


class Disagreement(AssertionError):
    """An error's line:col, caret, source line or LSP position do not agree."""


def check_span(span: Span, text: str, what: str) -> None:
    """A reported span agrees with the text, the parser's offsets and the language server."""
    from fuzzydsl.lsp.analysis import LineIndex

    lines = split_lines(text) or [""]
    if not (1 <= span.line <= max(len(lines), 1)):
        raise Disagreement(f"{what}: line {span.line} outside 1..{len(lines)}")
    line = lines[span.line - 1]
    if not (1 <= span.column <= len(line) + 1):
        raise Disagreement(f"{what}: column {span.column} outside 1..{len(line) + 1} of line "
                           f"{span.line} {line!r}")
    if span.end > span.start and line_column(text, span.start) != (span.line, span.column):
        raise Disagreement(f"{what}: offset {span.start} is at "
                           f"{line_column(text, span.start)}, the span says {span}")
    index = LineIndex(text)
    start, _ = index.span_offsets(span)
    if line_column(text, start) != (span.line, span.column):
        raise Disagreement(f"{what}: LSP offset {start} is {line_column(text, start)}, not {span}")
    lsp_line, lsp_col = index.position(start)
    prefix = line[:span.column - 1]
    want = len(prefix) + sum(1 for ch in prefix if ord(ch) > 0xFFFF)
    if (lsp_line, lsp_col) != (span.line - 1, want) or index.line_text(lsp_line) != line:
        raise Disagreement(f"{what}: LSP position {lsp_line}:{lsp_col} for {span}")


def check_error(err: FuzzyError, text: str, what: str) -> None:
    """A located error renders as headline, the source line, and a caret under the column."""
    rendered = err.render()
    if "Traceback" in rendered:
        raise Disagreement(f"{what}: a traceback in the message")
    if err.kind == "file" or err.text is None:
        return  # one line by design (a compile refusal, a missing file)
    check_span(err.span, text, what)
    head = f"{err.path or '<string>'}:{err.span.line}:{err.span.column}: "
    out = rendered.split("\n")
    if not out[0].startswith(head):
        raise Disagreement(f"{what}: headline {out[0]!r} does not start with {head!r}")
    src = split_lines(text)[err.span.line - 1] if split_lines(text) else ""
    if len(out) != 3 or out[1] != "    " + shown_line(src):
        raise Disagreement(f"{what}: shown line {out[1:2]!r} is not source line {src!r}")
    caret = out[2][4:]
    if caret.index("^") != err.span.column - 1 or set(caret.strip()) != {"^"}:
        raise Disagreement(f"{what}: caret {caret!r} is not under column {err.span.column}")


@dataclass
class Outcome:
    stage: str = ""  # where it failed; "" when the text passed
    error: str = ""
    detail: str = ""
    loaded: bool = False


def _points(system) -> dict[str, np.ndarray]:
    """Range ends, the middle, just outside both ends."""
    pts = {}
    for v in system.inputs:
        lo, hi = v.low, v.high
        w = hi - lo
        pts[v.name] = np.array([lo, hi, lo + w / 2, lo - w / 10, hi + w / 10, lo + w / 3])
    return pts


def _stages(text: str, deep: bool, full: bool = True) -> Iterator[tuple[str, Callable[[], object]]]:
    """The commands' front ends, in pipeline order; later ones need the model. ``deep`` adds
    the slow checks: fmt's idempotence and a lookup table; ``full=False`` stops after load, lint
    and the language server (the long run does fmt, eval and compile on every other text)."""
    from fuzzydsl.lint import lint as lint_model
    from fuzzydsl.lsp.analysis import analyse
    from fuzzydsl.loading import loads

    state: dict[str, object] = {}

    def load() -> None:
        state["system"] = loads(text, "fuzz.fz")

    yield "load", load

    def lsp() -> None:
        a = analyse(text, "fuzz.fz", lint=False)  # the lint stage below covers the linter
        state["parsed"] = a.system
        for f in a.findings:
            if not 0 <= f.start <= f.end <= len(text) + 1:
                raise Disagreement(f"LSP finding at {f.start}..{f.end} outside the text")
        if a.error is not None:
            check_error(a.error.located("fuzz.fz", text), text, "lsp")

    yield "lsp", lsp

    def lint() -> None:
        # A loaded system carries the linter's findings (loads validates with it), and a text
        # that does not parse gives the parser's error, already checked: lint only the rest.
        system, parsed = state.get("system"), state.get("parsed")
        if system is not None:
            found = system.diagnostics
        elif parsed is not None:
            found = lint_model(parsed, text=text)
        else:
            return
        for d in found:
            check_span(d.span, text, f"lint {d.code}")

    yield "lint", lint
    if "system" not in state or not full:
        return
    system = state["system"]

    def fmt() -> None:
        from fuzzydsl.fmt import format_text

        out = format_text(text, "fuzz.fz")
        again = loads(out, "fuzz.fz")
        if again != system:
            raise Disagreement("fmt output loads to a different model")
        if deep and format_text(out, "fuzz.fz") != out:
            raise Disagreement("fmt is not idempotent")

    yield "fmt", fmt

    def evaluate() -> None:
        pts = _points(system)
        system.evaluate(pts)  # a batch, and one point on its own
        system.evaluate({n: float(v[2]) for n, v in pts.items()})

    yield "eval", evaluate

    def compile_c() -> None:
        _cache_templates()
        from fuzzydsl.compile.c import generate_c

        for ft in ("double", "float") if deep else ("double",):
            generate_c(system, float_type=ft, mode="exact")

    yield "compile-c", compile_c
    if deep:
        def compile_lut() -> None:
            from fuzzydsl.compile.c import generate_c
            from fuzzydsl.compile.lut import compile_lut as build

            table = build(system, grid=5 if len(system.inputs) <= 3 else 3)
            generate_c(system, float_type="double", mode="lut", table=table)

        yield "compile-lut", compile_lut


def _cache_templates() -> None:
    """One jinja2 environment for all texts: ``compile.c._env`` makes a new one per call, which
    recompiles every template (0.7 s per system, most of this fuzzer's time otherwise)."""
    import functools

    from fuzzydsl.compile import c

    if not hasattr(c._env, "cache_info"):
        c._env = functools.lru_cache(maxsize=1)(c._env)


def run_text(text: str, deep: bool = True, full: bool = True) -> Outcome:
    """Every stage on one text; the first failure (a non-FuzzyError or a disagreement)."""
    out = Outcome()
    for stage, step in _stages(text, deep, full):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                step()
            if stage == "load":
                out.loaded = True
        except Disagreement as exc:
            return Outcome(stage, "Disagreement", str(exc), out.loaded)
        except FuzzyError as err:
            if stage in ("fmt",) and type(err).__name__ == "FormatError":
                return Outcome(stage, "FormatError", err.render(), out.loaded)
            try:
                if err.text is None and stage not in ("compile-c", "compile-lut", "eval"):
                    err.located("fuzz.fz", text)
                check_error(err, text, stage)
            except Disagreement as exc:
                return Outcome(stage, "Disagreement", str(exc), out.loaded)
            if stage == "load":
                continue  # lint and the language server still run on a text that does not load
            if stage != "load" and stage not in ("eval", "compile-c", "compile-lut"):
                return Outcome(stage, "unexpected FuzzyError", err.render(), out.loaded)
            return out  # a located refusal ends the pipeline for this text
        except BaseException as exc:  # noqa: BLE001 — anything else is the bug we look for
            if isinstance(exc, KeyboardInterrupt):
                raise
            return Outcome(stage, type(exc).__name__, traceback.format_exc(limit=-8), out.loaded)
    return out


# --- shrinking and the command ---------------------------------------------------------------


def shrink(text: str, failure: Outcome, budget: int = 400) -> str:
    """A smaller text that fails at the same stage with the same exception (delta debugging
    over lines, then over characters)."""
    def same(t: str) -> bool:
        nonlocal budget
        if budget <= 0:
            return False
        budget -= 1
        o = run_text(t)
        return o.stage == failure.stage and o.error == failure.error

    for unit in ("line", "char"):
        parts = text.splitlines(keepends=True) if unit == "line" else list(text)
        chunk = max(1, len(parts) // 2)
        while chunk >= 1 and budget > 0:
            i, changed = 0, False
            while i < len(parts) and budget > 0:
                trial = parts[:i] + parts[i + chunk:]
                if trial and same("".join(trial)):
                    parts, changed = trial, True
                else:
                    i += chunk
            if not changed:
                chunk //= 2
        text = "".join(parts)
    return text


@dataclass
class Report:
    texts: int = 0
    loaded: int = 0
    by_kind: dict[str, int] = field(default_factory=dict)
    failures: list[tuple[str, str, Outcome]] = field(default_factory=list)  # kind, text, outcome
    seconds: float = 0.0

    def merge(self, other: "Report") -> None:
        self.texts += other.texts
        self.loaded += other.loaded
        for k, n in other.by_kind.items():
            self.by_kind[k] = self.by_kind.get(k, 0) + n
        self.failures += other.failures

    def summary(self) -> str:
        kinds = ", ".join(f"{k} {n}" for k, n in sorted(self.by_kind.items()))
        sig: dict[tuple[str, str], int] = {}
        for _, _, o in self.failures:
            sig[(o.stage, o.error)] = sig.get((o.stage, o.error), 0) + 1
        lines = [f"{self.texts} texts ({kinds}); {self.loaded} loaded; {len(self.failures)} "
                 f"failures; {self.seconds:.0f} s"]
        lines += [f"  {n:6d}  {stage}: {err}" for (stage, err), n in sorted(sig.items())]
        return "\n".join(lines)


def fuzz(seed: int, count: int, deep_every: int = 10, progress: Callable[[Report], None] | None
         = None, raw_dir: Path | None = None) -> Report:
    """Run ``count`` texts; the slow checks (fmt idempotence, a lookup table) on every
    ``deep_every``-th. With ``raw_dir``, each failing text is written there as soon as found
    (so a run that is stopped still leaves its failures)."""
    rep = Report()
    t0 = time.perf_counter()
    for i, (kind, text) in enumerate(texts(seed, count)):
        rep.texts += 1
        rep.by_kind[kind] = rep.by_kind.get(kind, 0) + 1
        o = run_text(text, deep=(i % deep_every == 0), full=(i % 2 == 0))
        rep.loaded += o.loaded
        if o.stage:
            rep.failures.append((kind, text, o))
            if raw_dir is not None:
                raw_dir.mkdir(parents=True, exist_ok=True)
                stem = raw_dir / f"raw-{seed}-{i:06d}-{o.stage}-{o.error.replace(' ', '_')}"
                stem.with_suffix(".fz").write_bytes(text.encode("utf-8", "surrogatepass"))
                stem.with_suffix(".txt").write_text(o.detail, encoding="utf-8")
        if progress is not None and rep.texts % 1000 == 0:
            rep.seconds = time.perf_counter() - t0
            progress(rep)
    rep.seconds = time.perf_counter() - t0
    return rep


def _worker(job: tuple[int, int, int, Path | None]) -> Report:
    seed, count, deep_every, raw_dir = job
    return fuzz(seed, count, deep_every, raw_dir=raw_dir, progress=lambda r: print(
        f"... seed {seed}: {r.texts} texts, {len(r.failures)} failures, {r.seconds:.0f} s",
        file=sys.stderr, flush=True))


def fuzz_parallel(seed: int, count: int, jobs: int, deep_every: int = 10,
                  raw_dir: Path | None = None) -> Report:
    """``jobs`` processes, each with its own seed (seed·1000 + k) and a share of the texts."""
    import multiprocessing as mp

    shares = [count // jobs + (1 if k < count % jobs else 0) for k in range(jobs)]
    work = [(seed * 1000 + k, n, deep_every, raw_dir) for k, n in enumerate(shares) if n]
    t0 = time.perf_counter()
    total = Report()
    if jobs == 1:
        parts = [_worker(work[0])]
    else:
        with mp.get_context("spawn").Pool(len(work)) as pool:
            parts = pool.map(_worker, work)
    for p in parts:
        total.merge(p)
    total.seconds = time.perf_counter() - t0
    return total


def write_failures(rep: Report, out: Path, per_kind: int = 5) -> None:
    """A few of each distinct (stage, exception) failure, shrunk, as NNNN-stage-exception.fz
    with what happened in NNNN-stage-exception.txt."""
    out.mkdir(parents=True, exist_ok=True)
    written: dict[tuple[str, str], int] = {}
    for kind, text, o in rep.failures:
        key = (o.stage, o.error)
        written[key] = written.get(key, 0) + 1
        if written[key] > per_kind:
            continue
        small = shrink(text, o)
        final = run_text(small)
        stem = f"{sum(written.values()):04d}-{o.stage}-{o.error.replace(' ', '_')}"
        (out / f"{stem}.fz").write_bytes(small.encode("utf-8", "surrogatepass"))
        (out / f"{stem}.txt").write_text(f"kind: {kind}\nstage: {final.stage or o.stage}\n"
                                         f"error: {final.error or o.error}\n\n"
                                         f"{final.detail or o.detail}\n", encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tests.fuzz.text_fuzz", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--count", type=int, default=10_000, help="texts to run (default 10000)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=1, help="worker processes (default 1)")
    ap.add_argument("--out", type=Path, default=None,
                    help="directory for the failures: raw ones as found, shrunk ones at the end")
    ap.add_argument("--deep-every", type=int, default=10,
                    help="slow checks (lookup table, fmt idempotence) on every Nth text")
    args = ap.parse_args(argv)
    raw = args.out / "raw" if args.out is not None else None
    rep = fuzz_parallel(args.seed, args.count, max(1, args.jobs), args.deep_every, raw)
    print(rep.summary(), flush=True)
    if args.out is not None and rep.failures:
        write_failures(rep, args.out)
        print(f"failures written to {args.out}/")
    return 1 if rep.failures else 0


if __name__ == "__main__":
    sys.exit(main())
