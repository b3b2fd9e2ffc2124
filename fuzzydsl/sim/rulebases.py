"""Rule bases for the simulator's controllers: loading a ``.fz`` on a backend, and evaluating
one on the arrays of a batch.

``backend`` picks how the ``.fz`` files are run: ``engine`` (the reference engine), ``native``
(the generated C through its batch entry point, ``fuzzydsl.compile.native``), or ``grid``
(default) / ``lut``, which are the same thing: the official lookup table
(``fuzzydsl.compile.lut.compile_lut``) compiled in memory once per process (or a ``.npz`` from
``fuzzyc compile --target lut`` read with ``load_lut``), its nodes on every breakpoint of the
terms, because a per-step engine call is far slower than a lookup.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal, Mapping, Protocol

import numpy as np
import numpy.typing as npt

from .. import data
from ..compile.lut import LookupTable
from .lut_native import table_kernel

FloatArray = npt.NDArray[np.float64]
#: The built-in rule bases (paper Table 1, the angular tuner, the avoidance base): package data.
RULES_DIR = data.rules_dir()
Backend = Literal["grid", "engine", "lut", "native"]


class RuleBase(Protocol):
    """What a controller needs from a rule base."""

    def evaluate(self, inputs: Mapping[str, Any]) -> Mapping[str, Any]: ...


_CACHE: dict[tuple[str, int, str, str], RuleBase] = {}
#: Grid of the angular tuner: e and de like Table 1's, d (three wide terms) coarser.
ANGULAR_POINTS = {"e": 41, "de": 41, "d": 21}


def resolve_rules(path: str | Path) -> Path:
    """A bare built-in name (``fuzzy_pi.fz``, ``fuzzy_pi``) is the shipped rule base, found as
    package data and never in the working directory; anything else is a path to a file of the
    user's own (``./fuzzy_pi.fz`` for one of the same name in the current folder)."""
    if data.is_builtin_name(path):
        return data.rule_base(str(path))
    return Path(path)


def load_rule_base(path: str | Path, backend: Backend = "grid",
                   points: int | Mapping[str, int] | None = 41) -> RuleBase:
    """Load a ``.fz`` rule base for a controller, cached per (file, mtime, backend, points).

    ``engine``: the parsed :class:`fuzzydsl.System` (its ``evaluate`` runs the reference
    engine); ``grid`` or ``lut``: its lookup table, ``compile_lut(system, grid=points)``
    (``points`` nodes per input, breakpoints included; None: the compiler's default grid), or
    ``fuzzydsl.load_lut(path)`` for a ``.npz``. Raises ``fuzzydsl.FuzzyError`` for a bad file
    and ValueError for an unknown backend.
    """
    import fuzzydsl

    p = resolve_rules(path)
    try:
        mtime = p.stat().st_mtime_ns
    except OSError:
        mtime = 0
    if backend == "grid":
        backend = "lut"  # the same compiled table: share the cache entry
    key = (str(p.resolve()), mtime, backend, repr(sorted(points.items()) if isinstance(points, Mapping) else points))
    if key in _CACHE:
        return _CACHE[key]
    if backend == "lut":
        # A compiled table (.npz from `fuzzyc compile --target lut`) is read as it is; a .fz
        # file is compiled in memory by the same compiler, on the same grid sizes.
        from ..compile.lut import compile_lut

        if p.suffix == ".npz":
            rb: RuleBase = fuzzydsl.load_lut(p)
        else:
            rb = compile_lut(fuzzydsl.load(p), grid=points)
    elif backend == "engine":
        rb = fuzzydsl.load(p)
    elif backend == "native":
        # the generated C, compiled once per rule base (fuzzydsl.compile.native)
        from ..compile.native import NativeSystem

        rb = NativeSystem(fuzzydsl.load(p))
    else:
        raise ValueError(f"unknown backend {backend!r}; expected grid, engine, lut or native")
    _CACHE[key] = rb
    return rb


def evaluate_rows(rb: RuleBase, inputs: Mapping[str, FloatArray]) -> dict[str, FloatArray]:
    """Evaluate a rule base on the arrays of a batch (one row per run), in one call.

    Each output row depends only on its own input row, whatever the batch: the lookup table and
    the generated C compute point by point; the reference engine's sampled paths are made
    row-independent by the engine itself (``tests/sim/test_batch.py`` checks all three on
    batches of different sizes)."""
    if isinstance(rb, LookupTable):
        fast = _table_rows(rb, inputs)
        if fast is not None:
            return fast
    out = rb.evaluate(dict(inputs))
    return {k: np.asarray(v, dtype=float).reshape(-1) for k, v in out.items()}


def _table_rows(table: LookupTable, inputs: Mapping[str, FloatArray]) -> dict[str, FloatArray] | None:
    """A lookup table on a batch without the general input checks (10–20 % of the table's time
    on a batch): the same clamp (``np.clip``) and interpolation as ``evaluate`` (in C by
    :mod:`~fuzzydsl.sim.lut_native` where it can), so the same floats. None (take ``evaluate``, which raises or warns as it should) unless every input is
    present, finite and clamped silently."""
    if set(inputs) != set(table.input_names) or not all(table.clamp) or any(table.warns):
        return None
    n = len(next(iter(inputs.values())))
    X = np.empty((len(table.input_names), n))
    for i, name in enumerate(table.input_names):
        np.clip(np.asarray(inputs[name], dtype=np.float64).reshape(-1), table.low[i], table.high[i], out=X[i])
    if not np.isfinite(X).all():
        return None
    kern = table_kernel(table)  # the same interpolation in C, where a compiler exists
    out = kern(X) if kern is not None else table.evaluate_array(X)
    return {name: out[k] for k, name in enumerate(table.output_names)}
