"""``LookupTable``: a sampled system with the engine's ``evaluate`` interface, and its ``.npz`` file
(``save`` / ``load_lut``; the format is described in ``fuzzydsl.compile.lut``)."""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np
import json
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import FuzzyFileError, FuzzyValueError, Span
from ..inputs import InputSpec, check_names, matrix_inputs, matrix_outputs, read_arrays
from .atomic import write_bytes
from .lut_file import npz_bytes as _npz_bytes
from .lut_file import read_table
from .lut_grid import _mib
from .lut_interp import Interpolator, ScalarPath

Array = np.ndarray

# --- the table -----------------------------------------------------------------------------------


@dataclass
class LookupTable:
    """A sampled system with the engine's ``evaluate`` interface (see the module docstring)."""

    values: Array  # (*size, n_outputs)
    low: Array
    high: Array
    clamp: Array
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    out_low: Array
    out_high: Array
    fallback: Array
    max_error: Array = field(default_factory=lambda: np.zeros(0))
    measured_max: Array = field(default_factory=lambda: np.zeros(0))
    rms_error: Array = field(default_factory=lambda: np.zeros(0))
    meta: dict[str, Any] = field(default_factory=dict)
    path: str | None = None
    axes: Sequence[Array] = ()  # node coordinates per input (empty or None: uniform)
    #: why max_error is not a bound (``fuzzydsl.compile.jumps.Jump``s), found when compiled
    jumps: Sequence[Any] = ()

    def __post_init__(self) -> None:
        self.values = np.ascontiguousarray(self.values, dtype=np.float64)
        self.low = np.asarray(self.low, dtype=np.float64)
        self.high = np.asarray(self.high, dtype=np.float64)
        self.clamp = np.asarray(self.clamp, dtype=bool)
        self.size = tuple(int(n) for n in self.values.shape[:-1])
        if self.axes is None or len(self.axes) == 0:
            self.axes = [np.linspace(lo, hi, n) for lo, hi, n in zip(self.low, self.high, self.size)]
        axes = [np.ascontiguousarray(a, dtype=np.float64) for a in self.axes]
        if len(axes) != len(self.size):
            raise ValueError(f"{len(axes)} node arrays for {len(self.size)} inputs")
        for i, a in enumerate(axes):
            if a.shape != (self.size[i],):
                raise ValueError(f"input {i}: {a.size} nodes for a table of {self.size[i]}")
            if not (a[0] == self.low[i] and a[-1] == self.high[i] and np.all(np.diff(a) > 0)):
                raise ValueError(f"input {i}: nodes must increase strictly from low to high")
        self.axes = axes
        #: per input: nodes equal to linspace(low, high, n) (arithmetic cell indexing)
        self.uniform = tuple(bool(np.array_equal(a, np.linspace(lo, hi, len(a))))
                             for a, lo, hi in zip(axes, self.low, self.high))
        self._interp = Interpolator(self.values, axes, self.uniform)
        self._scalar = ScalarPath(self)

    # -- descriptive ------------------------------------------------------------------------------

    @property
    def n_inputs(self) -> int:
        return len(self.input_names)

    @property
    def n_outputs(self) -> int:
        return len(self.output_names)

    @property
    def nbytes(self) -> int:
        return int(self.values.nbytes)

    @property
    def units(self) -> dict[str, str | None]:
        return {v["name"]: v.get("unit") for v in self.meta.get("inputs", []) +
                self.meta.get("outputs", [])}

    @property
    def warns(self) -> list[bool]:
        """Per input: clamping it gives a FuzzyRangeWarning (tables from before this was
        recorded: no warning, as they behaved)."""
        ins = self.meta.get("inputs", [])
        return [bool(ins[i].get("warn_out_of_range", False)) if i < len(ins)
                and isinstance(ins[i], dict) else False for i in range(len(self.input_names))]

    def axis(self, name: str) -> Array:
        """The node coordinates of one input."""
        return np.array(self.axes[self.input_names.index(name)], copy=True)

    def summary(self) -> str:
        grid = " x ".join(f"{n}={k}" for n, k in zip(self.input_names, self.size))
        rect = [n for n, u in zip(self.input_names, self.uniform) if not u]
        if rect:
            grid += f" (non-uniform, nodes on the breakpoints: {', '.join(rect)})"
        jumpy = self.unbounded_outputs()
        errs = ", ".join(f"{n} {'~' if n in jumpy else '≤'} {e:.3g} ({100 * e / (h - l):.3g}% "
                         f"of range{', not a bound' if n in jumpy else ''})"
                         for n, e, l, h in zip(self.output_names, self.max_error, self.out_low,
                                               self.out_high))
        return f"{self.meta.get('system', '?')}: grid {grid}, {_mib(self.nbytes)}; max error {errs}"

    def unbounded_outputs(self) -> set[str]:
        """The outputs whose recorded max_error is no bound (they can jump: see ``jumps``)."""
        found = self.meta.get("error", {}).get("not_a_bound") or []
        names: set[str] = set()
        for j in found:
            names |= set(j.get("outputs") or self.output_names) if isinstance(j, dict) else set()
        return names

    # -- evaluation -------------------------------------------------------------------------------

    def evaluate(self, inputs: Mapping[str, Any]) -> Any:
        """Outputs at the given points (dict name → array of the broadcast input shape, or float
        for all-scalar input), inputs clamped or rejected as the engine does. An (N, M) array
        (one column per input) gives an (N, K) array (one column per output), as the engine."""
        fast = self._scalar(inputs)
        if fast is not None:
            return fast
        error = lambda msg, i, hint: self._error(msg, i, hint)  # noqa: E731
        matrix = matrix_inputs(inputs, self.input_names, self.meta.get("system", "?"), error)
        if matrix is not None:  # an N×M array, as the engine takes it
            return matrix_outputs(self.evaluate(matrix[0]), self.output_names, matrix[1])
        X, shape, scalar = self._read_inputs(inputs)
        out = self._interp(X)
        if scalar:
            return {name: float(out[k, 0]) for k, name in enumerate(self.output_names)}
        return {name: out[k].reshape(shape) for k, name in enumerate(self.output_names)}

    def evaluate_array(self, X: Array) -> Array:
        """(n_outputs, N) at the points X (n_inputs, N), already validated (no clamping check)."""
        return self._interp(np.asarray(X, dtype=np.float64))

    def _error(self, message: str, i: int | None = None, hint: str | None = None) -> FuzzyValueError:
        ins = self.meta.get("inputs", [])
        at = ins[i] if i is not None and i < len(ins) else self.meta
        line, col = int(at.get("line", 1)), int(at.get("column", 1))
        return FuzzyValueError(message, Span(line, col, line, col + 1),
                               path=self.meta.get("source") or self.path, hint=hint)

    def _read_inputs(self, inputs: Mapping[str, Any]) -> tuple[Array, tuple[int, ...], bool]:
        specs = [InputSpec(name, float(lo), float(hi), bool(c), w)
                 for name, lo, hi, c, w in zip(self.input_names, self.low, self.high, self.clamp,
                                               self.warns)]
        error = lambda msg, i, hint: self._error(msg, i, hint)  # noqa: E731
        check_names(inputs, self.input_names, self.meta.get("system", "?"), error)
        return read_arrays(inputs, specs, error)

    # -- files ------------------------------------------------------------------------------------

    def to_bytes(self) -> bytes:
        return _npz_bytes({
            "values": self.values, "nodes": np.concatenate(self.axes), "low": self.low,
            "high": self.high, "size": np.asarray(self.size, dtype=np.int64), "clamp": self.clamp,
            "out_low": np.asarray(self.out_low, dtype=np.float64),
            "out_high": np.asarray(self.out_high, dtype=np.float64),
            "fallback": np.asarray(self.fallback, dtype=np.float64),
            "max_error": np.asarray(self.max_error, dtype=np.float64),
            "measured_max": np.asarray(self.measured_max, dtype=np.float64),
            "rms_error": np.asarray(self.rms_error, dtype=np.float64),
            "meta": np.array(json.dumps(self.meta, sort_keys=True, ensure_ascii=False))})

    def save(self, path: str | Path) -> None:
        """Write the table as .npz atomically (an earlier file stays intact if this fails)."""
        write_bytes(path, self.to_bytes())


def load_lut(path: str | Path) -> LookupTable:
    """Read a table written by ``fuzzyc compile --target lut`` (or ``LookupTable.save``); any
    file that is not one is a one-line ``FuzzyFileError`` (``lut_file`` checks it first). A
    ``--form firing`` file gives a ``lut_firing.FiringTable``: the same ``evaluate``,
    ``evaluate_array``, names, ``max_error`` and ``summary``, but no ``values`` of outputs."""
    p = str(path)
    data, meta = read_table(p)
    if meta.get("form") == "firing":  # rule strengths + the exact output stage
        from .lut_firing import from_file

        return from_file(data, meta, p)  # type: ignore[return-value]  # the same interface
    nodes = data.get("nodes")  # version 1: uniform axes
    axes = [] if nodes is None else np.split(nodes.astype(np.float64),
                                               np.cumsum(data["size"])[:-1])
    try:
        return LookupTable(axes=axes,
            values=data["values"], low=data["low"], high=data["high"], clamp=data["clamp"],
            input_names=tuple(v["name"] for v in meta["inputs"]),
            output_names=tuple(v["name"] for v in meta["outputs"]),
            out_low=data["out_low"], out_high=data["out_high"], fallback=data["fallback"],
            max_error=data["max_error"], measured_max=data["measured_max"],
            rms_error=data["rms_error"], meta=meta, path=p)
    except ValueError as exc:
        raise FuzzyFileError(f"not a fuzzydsl lookup table: {exc}", path=p) from None

