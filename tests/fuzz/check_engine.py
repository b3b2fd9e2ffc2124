"""Engine against the exact reference, point by point, in one batch and one point at a time.

Tolerances (``scale`` = the output's range width; for Takagi-Sugeno outputs the largest of that,
|value| and the |z| of the rules that fired, since a weighted average of z values is only as
accurate as their size):
- every output value: |engine − reference| ≤ 1e-9 · scale, exact and sampled modes alike (the
  sampled defuzzifiers are computed on the engine's own grid, so only rounding separates them);
- ``fallback`` (no rule fired) must equal the reference's "nothing fired" exactly;
- every rule's firing strength: |engine − reference| ≤ 1e-9 (degrees live in [0, 1]);
- out_of_range = error: the engine raises FuzzyValueError exactly where the reference does.
The batch (all points in one call) and the single-point path are checked separately, because
they are different code paths in the engine.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .failures import Failure, tie_note
from .reference import OutOfRange, Reference, Result

VALUE_TOL = 1e-9
FIRING_TOL = 1e-9


def reference_results(ref: Reference, pts: list[dict[str, float]]) -> list[Result | OutOfRange]:
    out: list[Result | OutOfRange] = []
    for p in pts:
        try:
            out.append(ref.evaluate(p))
        except OutOfRange as exc:
            out.append(exc)
    return out


def check(system: Any, pts: list[dict[str, float]],
          expected: list[Result | OutOfRange]) -> list[Failure]:
    from fuzzydsl import FuzzyValueError

    fails: list[Failure] = []
    engine = system.engine
    good = [i for i, r in enumerate(expected) if isinstance(r, Result)]
    for i, r in enumerate(expected):
        if isinstance(r, OutOfRange):
            try:
                engine.evaluate(pts[i])
            except FuzzyValueError:
                continue
            except Exception as exc:  # noqa: BLE001 - any other exception is the finding
                fails.append(Failure("engine", "exception", f"{type(exc).__name__}: {exc}",
                                     point=pts[i]))
                continue
            fails.append(Failure("engine", "error-mode", f"no error for input '{r.name}' "
                                 "outside its range with out_of_range = error", point=pts[i]))
    if not good:
        return fails
    paths: list[tuple[str, list[Any]]] = []  # (name, per good point: (values, firing, fallback))
    try:
        cols = {v.name: np.array([pts[i][v.name] for i in good]) for v in system.inputs}
        ev = engine.evaluate(cols, firing=True)
        paths.append(("batch", [({k: ev[k][j] for k in ev}, ev.firing[j],
                                 {k: v[j] for k, v in ev.fallback.items()})
                                for j in range(len(good))]))
    except Exception as exc:  # noqa: BLE001
        fails.append(Failure("engine", "exception", f"batch: {type(exc).__name__}: {exc}"))
    single: list[Any] = []
    for i in good:
        try:
            one = engine.evaluate(pts[i], firing=True)
            single.append((dict(one), one.firing, dict(one.fallback)))
        except Exception as exc:  # noqa: BLE001
            fails.append(Failure("engine", "exception", f"{type(exc).__name__}: {exc}",
                                 point=pts[i]))
            single.append(None)
    paths.insert(0, ("point", single))
    for j, i in enumerate(good):
        r = expected[i]
        assert isinstance(r, Result)
        seen: set[tuple[str, str]] = set()
        for name, results in paths:
            if results[j] is None:
                continue
            values, firing, fallback = results[j]
            for f in _compare(system, r, pts[i], values, firing, fallback):
                if (f.category, f.output or "") in seen:
                    continue  # the same disagreement on both paths: report it once
                seen.add((f.category, f.output or ""))
                if name == "batch":
                    f.extra["path"] = "batch only"
                fails.append(f)
    return fails


def breakpoint_hint(system: Any, point: dict[str, float]) -> str:
    """Which input sits on, or within two doubles of, a parameter of one of its terms (feet,
    peaks, shoulder corners: where issue 11's item 1 lives), as 'x0 = foot-ish of t1 (+1 ulp)'."""
    import math

    hints = []
    for v in system.inputs:
        x = min(max(point[v.name], v.low), v.high)  # where the engine evaluates (clamped)
        for t in v.terms:
            for p in t.params:
                if x == p or abs(x - p) <= 2 * math.ulp(max(abs(p), abs(x), 1e-300)):
                    ulps = round((x - p) / math.ulp(p)) if x != p and p else 0
                    hints.append(f"{v.name} {'on' if x == p else f'{ulps:+d} ulp from'} "
                                 f"{t.shape} {t.name} parameter {p!r}")
                    break
    return "; ".join(hints[:3])


def _compare(system: Any, r: Result, point: dict[str, float], values: dict[str, Any],
             firing: Any, fallback: dict[str, Any]) -> list[Failure]:
    fails = []
    hint = breakpoint_hint(system, point)
    tie = tie_note(r.near, r.ties)
    norm_tie = tie_note(r.near_norm, r.ties_norm)  # whether a rule fires depends on these only
    for o in system.outputs:
        want = r.outputs[o.name]
        got = float(values[o.name])
        construct = f"{want.mode.split(' ')[0]}/{want.defuzzifier}"
        scale = float(max(want.scale, abs(want.value)))
        exp_f = float(want.value)
        if not math.isfinite(got) or abs(got - exp_f) > VALUE_TOL * scale:
            fails.append(Failure("engine", "value", f"engine {got!r}, reference {exp_f!r} "
                                 f"(|diff| {abs(got - exp_f):.3g} > {VALUE_TOL:g}·{scale:.3g}; "
                                 f"{want.mode}, reference {'fired' if want.fired else 'fell back'})",
                                 o.name, point, exp_f, got, construct, tie))
        if bool(fallback[o.name]) != (not want.fired):
            fails.append(Failure("engine", "fired", f"engine fallback={bool(fallback[o.name])}, "
                                 f"reference {'fired' if want.fired else 'nothing fired'}",
                                 o.name, point, construct=construct, tie=norm_tie))
    firing = np.asarray(firing, dtype=float)
    want_f = [float(w) for w in r.firing]
    if firing.shape != (len(want_f),):
        fails.append(Failure("engine", "firing", f"firing has shape {firing.shape}, "
                             f"{len(want_f)} rules", point=point))
        return fails
    bad = [k for k in range(len(want_f))
           if not math.isfinite(firing[k]) or abs(firing[k] - want_f[k]) > FIRING_TOL]
    if bad:
        k = bad[0]
        fails.append(Failure("engine", "firing", f"rule {k + 1} (line {system.rules[k].span.line}): "
                             f"engine {float(firing[k])!r}, reference {want_f[k]!r}"
                             + (f" (and {len(bad) - 1} more rules)" if len(bad) > 1 else ""),
                             point=point, expected=want_f[k], got=float(firing[k]), tie=norm_tie))
    for f in fails:
        if hint:
            f.extra["breakpoint"] = hint
            f.detail += f" [{hint}]"
    return fails
