"""Text → the JSON the page draws, from the same loader, linter and engine as the CLI.

Every function takes the editor's current text, not a file: the page shows what is typed. The
loaded system and its engine are cached by text, so that the probe and the surface of one
version share one ``Engine``."""

from __future__ import annotations

import functools
import io
import threading
import zipfile
from typing import Any, Callable, Mapping, TypeVar

import numpy as np

from .. import lint, loading, membership, norms
from ..engine import Engine
from ..errors import FuzzyError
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


def _span_json(span: Any) -> dict[str, int]:
    return {"line": span.line, "column": span.column, "end_line": span.end_line,
            "end_column": span.end_column}


@_cached
def diagnostics(text: str, path: str | None) -> list[dict[str, Any]]:
    """The linter's findings (a parse error is one FZ1xx finding), as ``fuzzyc lint`` gives."""
    config = lint.config_for(path) if path else None
    found = lint.lint_text(text, path, config=config)
    return [{"code": d.code, "severity": d.severity, "message": d.message, "fix": d.fix,
             "witness": dict(d.witness) if d.witness is not None else None, **_span_json(d.span)}
            for d in found]


@_cached
def _load(text: str, path: str | None) -> tuple[System | None, str | None]:
    try:
        return loading.loads(text, path), None
    except FuzzyError as err:
        return None, err.render()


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
            if _is_sugeno_term(t.shape):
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
    return np.round(total, 6).tolist()


def probe(text: str, path: str | None, inputs: Mapping[str, Any]) -> dict[str, Any]:
    """What the engine does at one point: rule strengths, each output's aggregated set and
    defuzzified value, which inputs were clamped and which outputs fell back to their default."""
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
        if not any(_is_sugeno_term(t.shape) for t in out.terms):
            xs = np.linspace(out.low, out.high, CURVE_POINTS)
            entry["xs"] = xs.tolist()
            entry["aggregate"] = _aggregate(sys_, out, strengths, xs)
        outputs.append(entry)
    return {"inputs": point, "clamped": clamped, "rules": rules, "outputs": outputs}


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
