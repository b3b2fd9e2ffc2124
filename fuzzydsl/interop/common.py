"""What every converter shares: the results (``Imported``, ``Exported``), what did not carry over
(``Loss``) and the helpers the readers and writers use (numbers, positions, names).

What a target cannot express at all raises ``UnsupportedError`` naming the construct, located in
the file it came from; what it can express only approximately is reported as a ``Loss``:

- ``LOST``: the converted system computes different numbers somewhere inside the declared input
  ranges (another defuzzification grid, another no-rule value, ...) or drops content. ``fuzzyc
  convert`` refuses these unless given ``--allow-lossy``, and then lists them.
- ``NOTE``: nothing inside the declared ranges changes: an input outside its range is evaluated
  unclamped by the other tool and clamped by ours (or the reverse), a name was made a valid
  identifier. Always printed, never blocking.

The format modules import this one; the registry of formats (``formats.py``) imports them.
"""

from __future__ import annotations

import bisect
import math
import re
from dataclasses import dataclass, field
from typing import Iterable, Literal
import numpy as np

from ..errors import LINE_END, FuzzySyntaxError, FuzzyValueError
from ..membership import SHAPES, evaluate
from ..model import Span, System, Variable, span_of
from ..text.lexer import UNSAFE_CHARACTERS

Severity = Literal["lost", "note"]
Kind = Literal["input", "output"]  # a variable's kind, as ``model.Variable.kind``
LOST: Literal["lost"] = "lost"
NOTE: Literal["note"] = "note"


@dataclass(frozen=True)
class Loss:
    """One thing that did not carry over exactly, with where it was written (when known)."""

    message: str
    span: Span | None = None
    severity: Severity = LOST

    def render(self, path: str | None = None) -> str:
        where = f"{path}:{self.span.line}:{self.span.column}: " if path and self.span else (
            f"{path}: " if path else "")
        return f"{where}{self.severity}: {self.message}"


class UnsupportedError(FuzzyValueError):
    """The target format cannot express something the source says (named in the message)."""

    kind = "unsupported"


@dataclass
class Imported:
    system: System
    losses: list[Loss] = field(default_factory=list)


@dataclass
class Exported:
    text: str
    losses: list[Loss] = field(default_factory=list)


def lost(losses: Iterable[Loss]) -> list[Loss]:
    return [l for l in losses if l.severity == LOST]




def require_finite(system: System) -> None:
    """UnsupportedError at the first range, default, term parameter or weight that is not a
    finite number."""
    def bad(values: Iterable[float]) -> float | None:
        return next((v for v in values if not math.isfinite(v)), None)

    for v in system.inputs + system.outputs:
        x = bad([v.low, v.high] + ([v.default] if v.default is not None else []))
        if x is not None or not math.isfinite(v.high - v.low):
            what = num(x) if x is not None else f"{num(v.high)} - {num(v.low)}, too wide"
            raise UnsupportedError(f"{v.kind} '{v.name}': {what} is not a finite number; "
                                   "fuzzydsl takes finite numbers only", v.range_span or v.span)
        for t in v.terms:
            x = bad(t.params)
            if x is not None:
                raise UnsupportedError(f"term '{t.name}' of '{v.name}': parameter {num(x)} is "
                                       "not a finite number; fuzzydsl takes finite numbers only",
                                       t.span)
    for r in system.rules:
        if not math.isfinite(r.weight):
            raise UnsupportedError(f"rule weight {num(r.weight)} is not a finite number",
                                   r.weight_span or r.span)


def require_text(system: System) -> None:
    """UnsupportedError when the description or a unit holds a character that no .fz string can
    carry (NUL, U+0085, U+2028, U+2029, a lone surrogate: ``text.lexer.UNSAFE_CHARACTERS``; NUL
    neither can a C string)."""

    for what, text, span in [("the description", system.doc, system.span)] + [
            (f"the unit of '{v.name}'", v.unit, v.span) for v in system.inputs + system.outputs] + [
            (f"the description of '{v.name}'", getattr(v, "doc", None), v.span)
            for v in system.inputs + system.outputs]:
        bad = UNSAFE_CHARACTERS.search(text) if text is not None else None
        if bad is not None:
            raise UnsupportedError(f"{what} contains U+{ord(bad.group()):04X}, which no .fz "
                                   "string may contain", span)


# --- helpers the readers and writers share -----------------------------------------------------


def num(x: float) -> str:
    """Shortest text that reads back as the same double."""
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if x == int(x) and abs(x) < 1e15:
        return str(int(x))
    return repr(float(x))


NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?", re.ASCII)


def finite(text: str, span: Span, what: str = "") -> float:
    """A number token of a foreign file as a float: plain decimal notation (not ``1_000``,
    ``0x10`` or other digits that ``float`` accepts), and finite, since a .fz file holds only
    finite numbers (``1e309`` overflows to inf). ``what`` names the place, e.g. 'Range'."""
    where = f"{what}: " if what else ""
    if not NUMBER.fullmatch(text):
        if text.strip().lower().lstrip("+-") in ("nan", "inf", "infinity"):
            raise UnsupportedError(f"{where}'{text}' is not a finite number (fuzzydsl takes "
                                   "finite numbers only)", span)
        raise FuzzySyntaxError(f"{where}'{text}' is not a number", span)
    value = float(text)
    if not math.isfinite(value):
        raise UnsupportedError(f"{where}'{text}' is too large for a double (fuzzydsl takes "
                               "finite numbers only)", span)
    return value


def source_lines(text: str) -> list[tuple[int, str, int]]:
    """(1-based number, text without its line break, offset of its first character) of every
    line, with the line ends an error's rendering counts (``errors.LINE_END``: \\n, \\r\\n,
    \\r), so a reader's line numbers and the caret agree."""
    out, at = [], 0
    for no, m in enumerate(LINE_END.finditer(text), 1):
        out.append((no, text[at:m.start()], at))
        at = m.end()
    if at < len(text) or not out:
        out.append((len(out) + 1, text[at:], at))
    return out


class Positions:
    """Character offsets of a text as 1-based (line, column), counted on ``source_lines``. An
    offset inside a line break or past the end of the text is the column just after its line's
    last character."""

    def __init__(self, text: str) -> None:
        lines = source_lines(text) or [(1, "", 0)]
        self.starts = [start for _, _, start in lines]
        self.lengths = [len(body) for _, body, _ in lines]

    def at(self, pos: int) -> tuple[int, int]:
        i = max(0, bisect.bisect_right(self.starts, pos) - 1)
        return i + 1, min(pos - self.starts[i], self.lengths[i]) + 1

    def span(self, start: int, end: int) -> Span:
        line, col = self.at(start)
        end_line, end_col = self.at(max(start, end - 1))
        return span_of(Span(line, col, end_line, end_col + 1, start, end))


def line_span(line: int, start: int, end: int, offset: int = 0) -> Span:
    """The span of columns [start, end) (0-based, end exclusive) of 1-based ``line``; ``offset``
    is the character offset of the line's start in the file."""
    end = max(end, start + 1)
    return span_of(Span(line, start + 1, line, end + 1, offset + start, offset + end))


_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
FZ_KEYWORDS = frozenset({"system", "input", "output", "unit", "default", "rules", "if", "then",
                         "is", "and", "or", "not", "weight", "with", "table", "when"})


class Namer:
    """Foreign names made into .fz identifiers, each rename reported once as a NOTE."""

    def __init__(self, losses: list[Loss]) -> None:
        self.losses = losses

    def __call__(self, name: str, taken: Iterable[str], what: str, span: Span | None) -> str:
        fixed = re.sub(r"[^A-Za-z0-9_]", "_", name.strip()) or "unnamed"
        if not re.match(r"[A-Za-z_]", fixed):
            fixed = "_" + fixed
        if fixed.lower() in FZ_KEYWORDS:
            fixed += "_"
        taken = set(taken)
        base, i = fixed, 2
        while fixed in taken:
            fixed, i = f"{base}_{i}", i + 1
        if fixed != name:
            self.losses.append(Loss(f"{what} '{name}' is renamed '{fixed}' (a .fz name is a "
                                    "letter or '_' then letters, digits, '_'; not a keyword)",
                                    span, NOTE))
        return fixed


def is_identifier(name: str) -> bool:
    return bool(_IDENT.match(name)) and name.lower() not in FZ_KEYWORDS


def clamp_is_invisible(var: Variable) -> bool:
    """True when clamping the input to [low, high] changes no membership degree, i.e. every term is
    flat beyond both ends of the range; then a tool that does not clamp computes the same thing.

    Checked by sampling each side out to ten range widths (shapes are monotone there, so a few
    samples suffice to see a slope)."""
    lo, hi = var.low, var.high
    w = hi - lo
    steps = np.array([1e-9, 1e-6, 1e-3, 0.01, 0.1, 0.5, 1.0, 2.0, 10.0]) * w
    for t in var.terms:
        if SHAPES[t.shape].sugeno:
            continue
        for edge, xs in ((lo, lo - steps), (hi, hi + steps)):
            at = evaluate(t.shape, t.params, np.array([edge]))[0]
            beyond = evaluate(t.shape, t.params, xs)
            if np.any(np.abs(beyond - at) > 1e-12):
                return False
    return True


def resampled_difference(system: System, resolution: int, points: int = 2000, seed: int = 0
                         ) -> dict[str, float]:
    """Per output, the largest |exact − sampled on ``resolution`` points| / range over ``points``
    random inputs (seeded): how much another tool's defuzzification grid changes the numbers,
    measured instead of guessed, for the loss message."""
    from ..engine import Engine

    rng = np.random.default_rng(seed)
    X = {v.name: v.low + (v.high - v.low) * rng.random(points) for v in system.inputs}
    try:
        exact = Engine(system).evaluate(X)
        sampled = Engine(system, resolution=resolution).evaluate(X)
    except Exception:  # a system the engine cannot run at that resolution: no figure to give
        return {}
    return {o.name: float(np.max(np.abs(np.asarray(exact[o.name]) - np.asarray(sampled[o.name])))
                          / (o.high - o.low)) for o in system.outputs}


def unclamped_note(var: Variable, tool: str, span: Span | None, *, ours_clamps: bool = True) -> Loss:
    what = "clamps it to the range" if ours_clamps else "raises an error"
    return Loss(f"input '{var.name}': {tool} evaluates a value outside [{num(var.low)}, "
                f"{num(var.high)}] as it is, fuzzydsl {what}; results differ only for such inputs",
                span, NOTE)
