"""Text → the JSON the page draws, from the same loader, linter and engine as the CLI.

Every function takes the editor's current text, not a file: the page shows what is typed. The
loaded system and its engine are cached by text, so that the probe and the surface of one
version share one ``Engine``."""

from __future__ import annotations

import bisect
import functools
import io
import threading
import zipfile
from typing import Any, Callable, Mapping, TypeVar

import numpy as np

from .. import formula, lint, loading, membership, norms
from ..engine import Engine
from ..errors import FuzzyError, Span
from ..lint import fixes as quickfix
from ..lint.config import LintConfig, config_for
from ..lint.diagnostic import Diagnostic, from_error
from ..model import System, Variable

CURVE_POINTS = 201
MAX_SURFACE = 101
T = TypeVar("T")


def _cached(fn: Callable[..., T]) -> Callable[..., T]:
    """``lru_cache`` whose concurrent calls with the same text wait for one computation: the
    page asks for curves, probe, surface and diagnostics of one text at once."""
    cached = functools.lru_cache(maxsize=8)(fn)
    lock = threading.Lock()

    @functools.wraps(fn)
    def call(*args: Any) -> T:
        with lock:  # loading one version takes ~0.1 s; a second thread would only redo it
            return cached(*args)

    call.cache_clear = cached.cache_clear  # type: ignore[attr-defined]
    return call


class ViewError(Exception):
    """A request that cannot be answered for this text (it does not load, a bad name)."""

    def __init__(self, message: str, status: int = 422) -> None:
        super().__init__(message)
        self.message = message
        self.status = status


def _span_json(span: Span) -> dict[str, int]:
    return {"line": span.line, "column": span.column, "end_line": span.end_line,
            "end_column": span.end_column}


class _Utf16:
    """Python offsets (code points) → the page's (UTF-16 units, as CodeMirror counts)."""

    def __init__(self, text: str) -> None:
        self.astral = [i for i, ch in enumerate(text) if ord(ch) > 0xFFFF]

    def __call__(self, offset: int) -> int:
        return offset + bisect.bisect_left(self.astral, offset)


def _fix_json(fix: quickfix.Fix, utf16: _Utf16) -> dict[str, Any]:
    return {"title": fix.title, "edits": [{"from": utf16(e.start), "to": utf16(e.end),
                                           "insert": e.text} for e in fix.edits]}


def _fixes_of(text: str, system: System | None, error: FuzzyError | None,
              d: Diagnostic, start: int) -> list[quickfix.Fix]:
    """The quick fixes the language server offers for ``d`` (``lint.fixes``, shared with
    ``fuzzyc lint --fix``), then "mark as deliberate" for a lint finding."""
    if d.is_parse_error:
        return quickfix.for_error(text, error) if error is not None else []
    found = quickfix.for_diagnostic(text, system, d)
    noqa = quickfix.noqa(text, d.code, start)
    return found + ([noqa] if noqa is not None else [])


@_cached
def diagnostics(text: str, path: str | None) -> list[dict[str, Any]]:
    """The linter's findings (a parse error is one FZ1xx finding), as ``fuzzyc lint`` gives,
    each with its span as the page's offsets and its quick fixes."""
    config = config_for(path) if path else None
    system, error = _parsed(text, path)
    found = [from_error(error)] if error is not None else []
    if system is not None:
        try:
            found = lint.lint(system, config=config, text=text)
        except FuzzyError as err:
            error = err.located(path, text)
            found = [from_error(error)]
    src, utf16 = quickfix.Source(text), _Utf16(text)
    out = []
    for d in found:
        start, end = src.span_offsets(d.span)
        fixes = _fixes_of(text, system, error, d, start)
        out.append({"code": d.code, "severity": d.severity, "message": d.message, "fix": d.fix,
                    "witness": dict(d.witness) if d.witness is not None else None,
                    **_span_json(d.span), "from": utf16(start), "to": utf16(max(end, start)),
                    "fixes": [_fix_json(f, utf16) for f in fixes]})
    return out


@_cached
def _parsed(text: str, path: str | None) -> tuple[System | None, FuzzyError | None]:
    """The parsed model before validation, shared by the loader and the linter (one parse per
    text: the parse is most of a view's time)."""
    try:
        return lint.parse(text, path), None
    except FuzzyError as err:
        return None, err.located(path, text)


# The load-time validation runs only the checks that can refuse a model (``INVALIDATING``): the
# same refusals as ``loading.loads`` in a fraction of the time (the coverage proofs are most of a
# full lint; the page's findings come from ``diagnostics`` after the panels are drawn).
_FATAL_ONLY = LintConfig(select=lint.INVALIDATING)


@_cached
def _load(text: str, path: str | None) -> tuple[System | None, str | None]:
    """The system ``loading.loads`` accepts for a ``.fz`` text, or its error message."""
    parsed, error = _parsed(text, path)
    try:
        if parsed is None:
            raise error or FuzzyError("does not parse")
        lint.validate(parsed, text=text, config=_FATAL_ONLY)
        return parsed, None
    except FuzzyError as err:
        return None, err.located(path, text).render()


@_cached
def _engine(text: str, path: str | None) -> Engine:
    return Engine(system(text, path))


def system(text: str, path: str | None) -> System:
    """The validated system of ``text``, or a ``ViewError`` with the CLI's message."""
    sys_, error = _load(text, path)
    if sys_ is None:
        raise ViewError(error or "does not load")
    return sys_


def warm(text: str, path: str | None) -> None:
    """Load, lint and build the engine of ``text`` ahead of the page's first requests."""
    analyse(text, path)
    if _load(text, path)[0] is not None:
        _engine(text, path)


def analyse(text: str, path: str | None) -> dict[str, Any]:
    sys_, error = _load(text, path)
    out: dict[str, Any] = {"ok": sys_ is not None, "error": error,
                           "diagnostics": diagnostics(text, path)}
    if sys_ is not None:
        out["inputs"] = [_var_json(v) for v in sys_.inputs]
        out["outputs"] = [_var_json(v) for v in sys_.outputs]
        out["name"] = sys_.name
    return out


def _var_json(v: Variable) -> dict[str, Any]:
    return {"name": v.name, "low": v.low, "high": v.high, "unit": v.unit,
            "terms": [t.name for t in v.terms]}


def _is_sugeno_term(shape: str) -> bool:
    return bool(getattr(membership.SHAPES[shape], "sugeno", False))


def curves(text: str, path: str | None, points: int = CURVE_POINTS) -> dict[str, Any]:
    """Every variable's terms sampled on its range (Sugeno outputs' constants as spikes)."""
    sys_ = system(text, path)
    result = []
    for v in (*sys_.inputs, *sys_.outputs):
        xs = np.linspace(v.low, v.high, points)
        terms = []
        for t in v.terms:
            if _is_sugeno_term(t.shape) or t.is_sugeno:  # a function of the inputs too
                terms.append({"name": t.name, "shape": t.shape, "params": list(t.params),
                              "sugeno": True})
                continue
            ys = membership.evaluate(t.shape, t.params, xs)
            terms.append({"name": t.name, "shape": t.shape, "ys": np.round(ys, 6).tolist()})
        result.append({"name": v.name, "kind": v.kind, "low": v.low, "high": v.high,
                       "unit": v.unit, "xs": xs.tolist(), "terms": terms})
    return {"variables": result}


def _point(sys_: System, given: Mapping[str, Any]) -> dict[str, float]:
    """Every input's value: the given one, else the middle of its range."""
    point = {}
    for v in sys_.inputs:
        value = given.get(v.name, 0.5 * (v.low + v.high))
        try:
            point[v.name] = float(value)
        except (TypeError, ValueError):
            raise ViewError(f"input {v.name}: {value!r} is not a number", 400) from None
    return point


def surface(text: str, path: str | None, x: str, y: str, output: str,
            fixed: Mapping[str, Any], n: int = 41) -> dict[str, Any]:
    """``output`` on an n×n grid of inputs ``x`` and ``y``, the other inputs at ``fixed``."""
    sys_ = system(text, path)
    names = [v.name for v in sys_.inputs]
    for name in (x, y):
        if name not in names:
            raise ViewError(f"no input named {name!r}", 400)
    if x == y:
        raise ViewError("the surface needs two different inputs", 400)
    if output not in [v.name for v in sys_.outputs]:
        raise ViewError(f"no output named {output!r}", 400)
    n = max(2, min(int(n), MAX_SURFACE))
    vx, vy = sys_.input(x), sys_.input(y)
    xs, ys = np.linspace(vx.low, vx.high, n), np.linspace(vy.low, vy.high, n)
    gx, gy = np.meshgrid(xs, ys)  # rows are y, columns x
    point: dict[str, Any] = _point(sys_, fixed)
    grid = {k: np.full(gx.shape, val) for k, val in point.items()}
    grid[x], grid[y] = gx, gy
    z = _engine(text, path).evaluate(grid)[output]
    out = sys_.output(output)
    return {"x": x, "y": y, "output": output, "xs": xs.tolist(), "ys": ys.tolist(),
            "z": np.asarray(z).tolist(), "low": out.low, "high": out.high}


def _rule_text(text: str, rule: Any) -> str:
    lines = text.splitlines()
    span = rule.span
    if 1 <= span.line <= len(lines):
        return " ".join(line.strip() for line in lines[span.line - 1:span.end_line])
    return ""


def _aggregate(sys_: System, out: Variable, strengths: np.ndarray, xs: np.ndarray) -> list[float]:
    """The output's aggregated fuzzy set on ``xs``: each concluding rule's term cut by the
    implication at its strength, combined by the aggregation (the system's operators)."""
    implication = norms.TNORMS[sys_.settings.implication]
    agg_name = sys_.settings.aggregation
    total = np.zeros_like(xs)
    for r, rule in enumerate(sys_.rules):
        for c in rule.consequents:
            if c.variable != out.name:
                continue
            term = next(t for t in out.terms if t.name == c.term)
            mu = membership.evaluate(term.shape, term.params, xs)
            cut = implication(np.full_like(xs, strengths[r]), mu)
            total = total + cut if agg_name == "sum" else norms.SNORMS[agg_name](total, cut)
    rounded: list[float] = np.round(total, 6).tolist()
    return rounded


def _sugeno(sys_: System, out: Variable, strengths: np.ndarray,
            point: Mapping[str, float], outputs: Mapping[str, float]) -> dict[str, Any]:
    """A Sugeno output's aggregated "set": each term's value z_t at the (clamped) point and the
    summed strength W_t of the rules concluding it — the spikes whose weighted average (or sum)
    is the output."""
    x = np.array([min(max(point[v.name], v.low), v.high) for v in sys_.inputs])
    weights = dict.fromkeys(out.term_names, 0.0)
    for r, rule in enumerate(sys_.rules):
        for c in rule.consequents:
            if c.variable == out.name:
                weights[c.term] += float(strengths[r])
    spikes = []
    for t in out.terms:
        p = np.asarray(t.params, dtype=float)
        if t.shape == "function":  # z is its formula of the inputs
            root = formula.lookup(p[0]).root
            values = {v.name: x[i] for i, v in enumerate(sys_.inputs)}
            values.update(outputs)  # the outputs before it, as the formula read them
            z = float(formula.evaluate(root, values))
        else:
            z = float(p[0]) if t.shape == "constant" else float(p[:-1] @ x + p[-1])
        spikes.append({"term": t.name, "z": z, "weight": weights[t.name]})
    return {"defuzzifier": sys_.defuzzifier_of(out), "spikes": spikes}


def probe(text: str, path: str | None, inputs: Mapping[str, Any]) -> dict[str, Any]:
    """What the engine does at one point: rule strengths, each output's aggregated set (a
    Mamdani output's sampled set, a Sugeno output's weighted consequents) and defuzzified value,
    which inputs were clamped and which outputs fell back to their default."""
    sys_ = system(text, path)
    point = _point(sys_, inputs)
    clamped = {v.name: not (v.low <= point[v.name] <= v.high) for v in sys_.inputs}
    try:
        ev = _engine(text, path).evaluate(point, firing=True)
    except FuzzyError as err:  # out_of_range = error and a value outside
        raise ViewError(err.message, 400) from None
    strengths = np.asarray(ev.firing, dtype=float)
    rules = [{"index": r, "line": rule.span.line, "text": _rule_text(text, rule),
              "strength": float(strengths[r])} for r, rule in enumerate(sys_.rules)]
    outputs = []
    for out in sys_.outputs:
        entry: dict[str, Any] = {"name": out.name, "value": float(ev[out.name]),
                                 "fallback": bool(ev.fallback[out.name]),
                                 "low": out.low, "high": out.high}
        if out.is_sugeno:
            # a formula reads an earlier output's value, NaN where it had none (no rule, no
            # default; a probe holds no state): engine/sequential.py's finish_one
            seen = {o.name: (float("nan") if ev.fallback[o.name] and o.default is None
                             else float(ev[o.name])) for o in sys_.outputs}
            entry["sugeno"] = _sugeno(sys_, out, strengths, point, seen)
        else:
            xs = np.linspace(out.low, out.high, CURVE_POINTS)
            entry["xs"] = xs.tolist()
            entry["aggregate"] = _aggregate(sys_, out, strengths, xs)
        outputs.append(entry)
    return {"inputs": point, "clamped": clamped, "rules": rules, "outputs": outputs}


def _in_range(sys_: System, given: Mapping[str, Any]) -> dict[str, float]:
    """The page's point for this text. An input that refuses values outside its range
    (``out_of_range = error``) and no longer holds its value after an edit of the range goes
    back to the middle; the others keep their value and the probe shows it clamped."""
    point = _point(sys_, given)
    for v in sys_.inputs:
        strict = (v.out_of_range or sys_.settings.out_of_range) == "error"
        if strict and not v.low <= point[v.name] <= v.high:
            point[v.name] = 0.5 * (v.low + v.high)
    return point


def view(text: str, path: str | None, inputs: Mapping[str, Any],
         surface_of: Mapping[str, Any] | None) -> dict[str, Any]:
    """Everything the panels draw for one text in one answer (one load, one round trip): the
    curves, the probe at the sliders' point (``_in_range``) and the surface through it. The surface's x, y and
    output are the page's choice when this text has them, else its first two inputs and first
    output (an edit may rename them); no surface for fewer than two inputs."""
    sys_ = system(text, path)
    point = _in_range(sys_, inputs)
    out: dict[str, Any] = {"curves": curves(text, path), "probe": probe(text, path, point)}
    ins, outs = [v.name for v in sys_.inputs], [v.name for v in sys_.outputs]
    want = surface_of or {}
    x, y, output = want.get("x"), want.get("y"), want.get("output")
    if len(ins) >= 2:
        x = x if x in ins else (ins[0] if y != ins[0] else ins[1])
        y = y if y in ins and y != x else next(n for n in ins if n != x)
        output = output if output in outs else outs[0]
        out["surface"] = surface(text, path, x, y, output, point, int(want.get("n", 41)))
    return out


def format_text(text: str, path: str | None) -> str:
    from ..fmt import format_text as fmt

    try:
        return fmt(text, path)
    except FuzzyError as err:
        raise ViewError(err.render()) from None


def compile_download(text: str, path: str | None, target: str) -> tuple[bytes, str, str]:
    """(bytes, file name, recorded error) of ``fuzzyc compile --target lut|c`` for ``text``."""
    from ..compile.c import generate_c
    from ..compile.lut import compile_lut

    sys_ = system(text, path)
    try:
        if target == "lut":
            table = compile_lut(sys_)
            return table.to_bytes(), f"{sys_.name}.npz", table.summary()
        if target == "c":
            files = generate_c(sys_)
            buf = io.BytesIO()
            with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
                for name, body in files.items():
                    zf.writestr(name, body)
            return buf.getvalue(), f"{sys_.name}-c.zip", "exact (no interpolation error)"
    except FuzzyError as err:
        raise ViewError(err.render()) from None
    raise ViewError(f"unknown target {target!r}; lut or c", 400)
