"""Reading the inputs of an evaluation: one place for the checks every evaluator makes.

The engine and the lookup table take the same ``{name: number or array}`` mapping and must
refuse the same mistakes with the same words: not a mapping, an unknown or missing name, a value
that is not a real number (a bool, complex number, string, date, None, or an integer beyond the
float range is refused, never coerced), arrays that do not broadcast, NaN, and (where the file
says ``out_of_range = error``) a value outside the range; ±inf is a number, outside every range.
Clamping an input that did not ask for it in so many words gives one ``FuzzyRangeWarning`` per
call. Both also take an N×M array (one row per point, one column per input in declaration
order, as MATLAB's ``evalfis``) and then return an N×K array (one column per output). Each evaluator supplies ``error(message,
index, hint)``, which places the error (the engine at the variable's span, a table at the
position recorded in its file).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from .errors import FuzzyValueError, did_you_mean

Array = np.ndarray
#: ``error(message, input index or None, hint or None)`` → the error to raise
ErrorFactory = Callable[[str, "int | None", "str | None"], FuzzyValueError]


class FuzzyRangeWarning(UserWarning):
    """An input was outside its declared range and was clamped to it.

    Given once per evaluation (naming every input that was clamped), as MATLAB's evalfis warns;
    not given for an input that says ``out_of_range = clamp`` itself, or whose system block says
    so: writing it is the statement that saturating is intended. Silence it for a call with
    ``warnings.catch_warnings()``, or everywhere with ``warnings.simplefilter("ignore",
    fuzzydsl.FuzzyRangeWarning)``.
    """


@dataclass(frozen=True)
class InputSpec:
    """What an evaluator knows of one input: its name, range and out-of-range policy
    (``warn``: clamping it gives a ``FuzzyRangeWarning``)."""

    name: str
    low: float
    high: float
    clamp: bool
    warn: bool = False


def warns_when_clamped(system: Any, variable: Any) -> bool:
    """True when ``variable`` is clamped by default only: neither it nor its system says
    ``out_of_range = clamp`` (or ``error``) in so many words."""
    if variable.out_of_range is not None:
        return False
    settings = system.settings
    return "out_of_range" not in settings.model_fields_set and settings.out_of_range == "clamp"


# --- what counts as a number ---------------------------------------------------------------------

_KIND_WORDS = {"b": "a bool", "c": "a complex number", "U": "a string", "S": "bytes",
               "M": "a date/time", "m": "a time difference", "V": "a structured value"}


def _what(value: Any) -> str:
    if isinstance(value, bool):
        return "a bool"
    if isinstance(value, int):
        return f"an integer of {len(str(abs(value)))} digits, beyond the largest float (1.8e308)"
    if isinstance(value, (str, bytes)):
        return f"{'a string' if isinstance(value, str) else 'bytes'} {value!r:.40}"
    if isinstance(value, complex):
        return f"a complex number {value!r}"
    return f"{type(value).__name__} {value!r:.40}"


def _element_number(v: Any) -> float | str:
    """``v`` as a float, or the words for why it is not a real number."""
    import numbers

    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (numbers.Real, np.integer, np.floating)):
        from decimal import Decimal

        if not isinstance(v, Decimal):
            return _what(v)
    try:
        return float(v)
    except OverflowError:
        return _what(v)
    except (TypeError, ValueError):
        return _what(v)


def as_numbers(value: Any, name: str, error: ErrorFactory, i: int | None = None) -> Array:
    """``value`` as a float array, refusing what is not a real number (a bool, complex number,
    string, date, None, an integer beyond the float range) instead of coercing it."""
    def refuse(what: str) -> FuzzyValueError:
        return error(f"input '{name}' must be a real number or an array of real numbers; got "
                     f"{what}", i, None)

    try:
        a = np.asarray(value)
    except (TypeError, ValueError, OverflowError):
        raise refuse(f"{type(value).__name__} {value!r:.40}") from None
    kind = a.dtype.kind
    if kind in "fiu":
        return a.astype(np.float64, copy=False)
    if kind in _KIND_WORDS:
        if a.ndim == 0:
            raise refuse(f"{_KIND_WORDS[kind]} {value!r:.40}")
        raise refuse(f"an array of {a.dtype} ({_KIND_WORDS[kind]} per element)")
    if kind == "O":
        flat = a.reshape(-1)
        out = np.empty(flat.shape)
        for k, v in enumerate(flat):
            x = _element_number(v)
            if isinstance(x, str):
                raise refuse(x if a.ndim == 0 else f"{x} at index {k}")
            out[k] = x
        return out.reshape(a.shape)
    raise refuse(f"{type(value).__name__} {value!r:.40}")


def point_number(x: Any, spec: InputSpec, i: int, error: ErrorFactory) -> float:
    """One plain Python number as a float (a bool or an int beyond the float range refused)."""
    if type(x) is float:
        return x
    if isinstance(x, bool):
        raise error(f"input '{spec.name}' must be a real number or an array of real numbers; "
                    f"got a bool {x!r}", i, None)
    try:
        return float(x)
    except OverflowError:
        raise error(f"input '{spec.name}' must be a real number or an array of real numbers; "
                    f"got {_what(x)}", i, None) from None


# --- an N×M matrix, as MATLAB's evalfis takes -------------------------------------------------


def matrix_inputs(inputs: Any, names: Sequence[str], system: str, error: ErrorFactory
                  ) -> tuple[dict[str, Any], bool] | None:
    """None for a mapping; for an array the mapping it stands for and whether it was one point.

    An (N, M) array has one row per point and one column per input, in declaration order (as
    ``evalfis`` takes it); a 1-D array of M numbers is one point."""
    if isinstance(inputs, Mapping) or not isinstance(inputs, (np.ndarray, list, tuple)):
        return None
    X = as_numbers(inputs, "matrix", error)
    m = len(names)
    if X.ndim == 1 and X.shape[0] == m:
        return {n: float(X[j]) for j, n in enumerate(names)}, True
    if X.ndim == 2 and X.shape[1] == m:
        return {n: X[:, j] for j, n in enumerate(names)}, False
    raise error(f"an input array needs one column per input ({', '.join(names)}: {m}) and one "
                f"row per point; got shape {X.shape} (system '{system}')", None,
                "give an N×M array, or a mapping of input name → value")


def matrix_outputs(result: Mapping[str, Any], names: Sequence[str], point: bool) -> Array:
    """The outputs of a matrix evaluation: (N, K), one column per output in declaration order;
    (K,) for one point."""
    if point:
        return np.array([float(result[n]) for n in names])
    return np.column_stack([np.asarray(result[n], dtype=np.float64) for n in names]) if names \
        else np.empty((0, 0))


# --- checks ---------------------------------------------------------------------------------------


def check_names(inputs: Any, names: Sequence[str], system: str, error: ErrorFactory) -> None:
    """``inputs`` is a mapping that names exactly ``names``."""
    if not isinstance(inputs, Mapping):
        raise error(f"inputs must be a mapping of input name → value, or an N×M array (one "
                    f"column per input); got {type(inputs).__name__}", None, None)
    unknown = [k for k in inputs if k not in names]
    if unknown:
        raise error(f"unknown input '{unknown[0]}'; system '{system}' expects {', '.join(names)}",
                    None, did_you_mean(str(unknown[0]), names))
    missing = [k for k in names if k not in inputs]
    if missing:
        raise error(f"missing input{'s' if len(missing) > 1 else ''} "
                    f"{', '.join(repr(m) for m in missing)}; system '{system}' expects "
                    f"{', '.join(names)}", None, None)


def nan_error(spec: InputSpec, at: str, i: int, error: ErrorFactory) -> FuzzyValueError:
    return error(f"input '{spec.name}' is NaN{at}; give a number in [{spec.low:g}, {spec.high:g}]",
                 i, None)


def range_error(spec: InputSpec, x: float, at: str, i: int, error: ErrorFactory) -> FuzzyValueError:
    return error(f"input '{spec.name}' = {x:g} is outside its range [{spec.low:g}, "
                 f"{spec.high:g}]{at}", i, "out_of_range = error; use clamp to saturate instead")


def warn_clamped(clamped: Sequence[tuple[InputSpec, float, int]]) -> None:
    """One ``FuzzyRangeWarning`` for every input of one call that was clamped with a warning:
    (spec, first value outside, how many values)."""
    parts = []
    for spec, x, count in clamped:
        more = f" ({count} values)" if count > 1 else ""
        parts.append(f"input '{spec.name}' = {x:g} is outside its range [{spec.low:g}, "
                     f"{spec.high:g}]{more}")
    warnings.warn("; ".join(parts) + ": clamped to the range. Write 'out_of_range clamp' on the "
                  "input (or 'out_of_range = clamp' in the system block) to make that explicit "
                  "and silence this, or 'error' to refuse such values.", FuzzyRangeWarning, stacklevel=_outside_caller())


def _outside_caller() -> int:
    """The ``stacklevel`` that points a warning at the first frame outside fuzzydsl."""
    import os
    import sys
    from types import FrameType

    package = os.path.dirname(os.path.abspath(__file__))
    frame: FrameType | None = sys._getframe(2)  # 1: warn_clamped, the caller of this function
    level = 2
    while frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(package + os.sep):
        frame, level = frame.f_back, level + 1
    return level


def read_point(values: Sequence[Any], specs: Sequence[InputSpec], error: ErrorFactory) -> Array:
    """The (n_inputs, 1) matrix of one point given as Python numbers: ``read_arrays`` without the
    array machinery (same checks, same messages), for the one-point fast paths."""
    X = np.empty((len(values), 1))
    clamped = []
    for i, (x, spec) in enumerate(zip(values, specs)):
        x = point_number(x, spec, i, error)
        if x != x:  # NaN
            raise nan_error(spec, "", i, error)
        if x < spec.low or x > spec.high:
            if not spec.clamp:
                raise range_error(spec, x, "", i, error)
            if spec.warn:
                clamped.append((spec, x, 1))
            x = spec.low if x < spec.low else spec.high
        X[i, 0] = x
    if clamped:
        warn_clamped(clamped)
    return X


def read_arrays(inputs: Mapping[str, Any], specs: Sequence[InputSpec], error: ErrorFactory,
                buffer: Callable[[int], Array] | None = None
                ) -> tuple[Array, tuple[int, ...], bool]:
    """(X, shape, scalar): the inputs broadcast together and flattened into X (n_inputs, N),
    clamped or checked against their ranges; ``shape`` to give the outputs back in; ``scalar``
    when every input was a single number. Names must have been checked (``check_names``).
    ``buffer(N)``: where to write X (an (n_inputs, N) array, say the transpose of a reused
    (N, n_inputs) one that a compiled kernel reads as is), instead of a new array."""
    arrays = [as_numbers(inputs[spec.name], spec.name, error, i) for i, spec in enumerate(specs)]
    scalar = all(a.ndim == 0 for a in arrays)
    try:
        arrays = list(np.broadcast_arrays(*arrays))
    except ValueError:
        shapes = ", ".join(f"{s.name} {a.shape}" for s, a in zip(specs, arrays))
        raise error(f"input arrays have incompatible shapes: {shapes}", None, None) from None
    shape = arrays[0].shape if arrays else ()
    n = int(np.prod(shape, dtype=np.int64))
    X = np.empty((len(specs), n)) if buffer is None else buffer(n)
    clamped = []
    for i, (a, spec) in enumerate(zip(arrays, specs)):
        x = a.reshape(-1)
        bad = np.isnan(x)
        if bad.any():
            raise nan_error(spec, "" if scalar else f" at index {int(np.argmax(bad))}", i, error)
        if spec.clamp:
            if spec.warn:
                out = (x < spec.low) | (x > spec.high)
                if out.any():
                    clamped.append((spec, float(x[int(np.argmax(out))]), int(out.sum())))
            np.clip(x, spec.low, spec.high, out=X[i])
        else:
            out = (x < spec.low) | (x > spec.high)
            if out.any():
                k = int(np.argmax(out))
                at = "" if scalar else f" (index {k}; {int(out.sum())} values out of range)"
                raise range_error(spec, x[k], at, i, error)
            X[i] = x
    if clamped:
        warn_clamped(clamped)
    return X, shape, scalar
