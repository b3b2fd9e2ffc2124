"""Lookup tables against the engine: the recorded ``max_error`` must bound the error on points the
compiler never saw (or the compiler must refuse, or warn that it is not a bound, naming why).

The table is compiled on a small grid (the bound must hold whatever the grid), then checked on the
system's test points (term breakpoints and their neighbouring doubles, range ends, random) and
on fresh uniform points from another seed. A violation is |LUT − engine| > max_error of that
output at some point, reported with the worst point.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .failures import Failure

N_FRESH = 2000
NODES_BUDGET = 4000  # nodes in the whole table: n per input = max(5, budget^(1/d))


def grid_for(system: Any) -> int:
    d = max(1, len(system.inputs))
    return max(5, int(round(NODES_BUDGET ** (1.0 / d))))


def disclaimer(table: Any) -> str | None:
    """The compiler's own statement that ``max_error`` is not a bound, if it makes one (a
    warning list, or a ``bound: false`` entry in the table's metadata)."""
    for attr in ("warnings", "unbounded", "caveats"):
        v = getattr(table, attr, None)
        if v:
            return "; ".join(map(str, v)) if isinstance(v, (list, tuple)) else str(v)
    err = table.meta.get("error", {}) if isinstance(table.meta, dict) else {}
    if isinstance(err, dict) and (err.get("bound") is False or err.get("warnings")):
        return str(err.get("warnings") or err.get("why") or "recorded error is not a bound")
    return None


def check(system: Any, pts: list[dict[str, float]], seed: int, form: str = "output"
          ) -> tuple[list[Failure], str | None]:
    """(failures, refusal or disclaimer). A refusal/disclaimer means no bound is claimed.
    ``form`` "firing": the firing table of ``fuzzydsl.compile.lut_firing`` (the rules'
    strengths on the same grid, the exact output stage), held to its recorded bound alike."""
    import warnings

    from fuzzydsl import FuzzyValueError
    from fuzzydsl.compile.errors import CompileError
    from fuzzydsl.compile.lut import compile_lut

    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            if form == "firing":
                from fuzzydsl.compile.lut_firing import compile_firing

                table = compile_firing(system, grid_for(system), seed=seed, max_bytes=1 << 24)
            else:
                table = compile_lut(system, grid_for(system), seed=seed)
    except CompileError as exc:
        return [], f"refused: {str(exc).splitlines()[0]}"
    except Exception as exc:  # noqa: BLE001 - the finding
        return [Failure("lut", "exception", f"compile ({form}): {type(exc).__name__}: {exc}")], None
    said = disclaimer(table) or ("; ".join(str(w.message) for w in caught) if caught else None)
    rng = np.random.default_rng(seed + 7919)
    names = [v.name for v in system.inputs]
    cols = {v.name: np.concatenate([[p[v.name] for p in pts],
                                    rng.uniform(v.low, v.high, N_FRESH)]) for v in system.inputs}
    inside = np.ones(len(cols[names[0]]), dtype=bool)
    for v in system.inputs:
        if (v.out_of_range or system.settings.out_of_range) == "error":
            inside &= (cols[v.name] >= v.low) & (cols[v.name] <= v.high)
    cols = {n: c[inside] for n, c in cols.items()}
    try:
        want = system.engine.evaluate(cols)
    except FuzzyValueError:
        return [], said
    try:
        got = table.evaluate(cols)
    except Exception as exc:  # noqa: BLE001
        return [Failure("lut", "exception", f"evaluate: {type(exc).__name__}: {exc}")], said
    fails = []
    # a firing table's strengths are exact to rounding, so its measured error says nothing
    # about an output that jumps (a mom tie, a foot): those it labels "not a bound" are not
    # held to one (the output form's tables are, as before: their sample sees the jumps)
    skip = table.unbounded_outputs() if form == "firing" else set()
    for k, o in enumerate(system.outputs):
        if o.name in skip:
            continue
        err = np.abs(np.asarray(got[o.name]) - np.asarray(want[o.name]))
        bound = float(table.max_error[k])
        j = int(np.argmax(err))
        if (not np.all(np.isfinite(err)) or err[j] > bound) and not said:
            point = {n: float(cols[n][j]) for n in names}
            fails.append(Failure("lut", "bound",
                                 f"|LUT − engine| = {err[j]:.3g} > recorded max_error {bound:.3g} "
                                 f"({err[j] / (o.high - o.low):.3g} of range; "
                                 f"{int(np.sum(err > bound))} of {len(err)} points)",
                                 o.name, point, float(np.asarray(want[o.name])[j]),
                                 float(np.asarray(got[o.name])[j]),
                                 construct="sugeno" if o.is_sugeno else system.defuzzifier_of(o)))
    return fails, said
