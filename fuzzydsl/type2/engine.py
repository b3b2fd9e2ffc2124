"""Evaluation of interval type-2 systems, as MATLAB's ``evalfis`` does for ``mamfistype2`` and
``sugfistype2``.

1. Each input term gives an interval [lower, upper] of degrees (``fou.lower_mu``); hedges, being
   monotone, map both ends; ``not`` maps [l, u] to [1 − u, 1 − l].
2. A rule's firing interval is the system's t-norm / s-norm of the lower ends and of the upper
   ends (every norm is monotone), times the rule's weight.
3. Mamdani: on the output's samples (``resolution``, 101 by default) the upper set is
   S_r I(f̄_r, UMF_t(x)) and the lower set S_r I(f_r, LMF_t(x)); type reduction
   (``type_reduction``, ``fuzzydsl.type2.reduce``) gives [yl, yr] and the output is (yl + yr) / 2.
4. Sugeno: each rule's output z_r (constant or linear in the clamped inputs) with its firing
   interval; type reduction over the rules gives [yl, yr], the output (yl + yr) / 2.
5. Where no rule fires (every upper firing 0, or the upper set empty): the output's default,
   else the middle of its range — as for type-1 systems.

Type-1 terms of a type-2 system are intervals of zero width (lower = upper).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal, cast, overload

import numpy as np
from numpy.typing import NDArray

from .. import norms
from ..engine.core import register_system_kind
from ..errors import FuzzyValueError, Span
from ..evaluation import Evaluation, Inputs, Value
from ..inputs import (InputSpec, check_names, matrix_inputs, matrix_outputs, read_arrays, read_point,
                      warns_when_clamped)
from ..membership import evaluate as membership
from ..model import And, Expression, Is, Not, Or, System, Variable
from ..model.system import Matrix
from .fou import is_type2, lower_mu, refusal
from .plan import OutputPlan

Array = NDArray[np.float64]
Pair = tuple[Array, Array]
CHUNK = 1024  # points per block: (samples × points) sets stay small


@dataclass
class Interval:
    """What ``Type2Engine.interval`` returns for one output: the type-reduced set [yl, yr] and
    where a rule fired (elsewhere yl and yr are NaN and the output is its fallback)."""

    yl: Array
    yr: Array
    fired: NDArray[np.bool_]


class Type2Engine:
    """Evaluate an interval type-2 system on batches of points (module docstring)."""

    def __init__(self, system: System, *, resolution: int | None = None,
                 backend: str = "numpy") -> None:
        self.system = system
        self.method = system.settings.type_reduction
        self.input_names = tuple(v.name for v in system.inputs)
        self.output_names = tuple(v.name for v in system.outputs)
        self._specs = tuple(
            InputSpec(v.name, v.low, v.high,
                      (v.out_of_range or system.settings.out_of_range) == "clamp",
                      warns_when_clamped(system, v)) for v in system.inputs)
        self._rules = system.rules
        self._weights = np.array([r.weight for r in system.rules], dtype=float)
        self._outputs = [OutputPlan(system, o, resolution) for o in system.outputs]
        self._kernel: Any = None  # backend "c": the generated C (fuzzydsl.type2.c) via ctypes
        if backend == "c":
            from ..compile.native import NativeKernel  # builds fuzzydsl.type2.c's C, once
            self._kernel = NativeKernel(system)
        elif backend != "numpy":
            raise ValueError(f"unknown backend {backend!r}; expected numpy or c")

    # -- public API ----------------------------------------------------------------------------

    @overload
    def evaluate(self, inputs: Inputs, *, firing: bool = False) -> Evaluation: ...

    @overload
    def evaluate(self, inputs: Matrix, *, firing: Literal[False] = False) -> Array: ...

    def evaluate(self, inputs: Inputs | Matrix, *, firing: bool = False) -> Evaluation | Array:
        """As ``fuzzydsl.engine.Engine.evaluate``; ``firing=True`` gives the rules' upper firing
        strengths (``interval`` gives both ends)."""
        matrix = (None if type(inputs) is dict else
                  matrix_inputs(inputs, self.input_names, self.system.name, self._input_error))
        if matrix is not None:
            res = self.evaluate(matrix[0], firing=firing)
            return res if firing else matrix_outputs(res, self.output_names, matrix[1])
        X, shape, scalar = self.read_inputs(cast(Inputs, inputs))
        if self._kernel is not None and not firing:
            y = self._kernel(X)  # (N, n_outputs)
            return Evaluation({name: float(y[0, j]) if scalar else y[:, j].reshape(shape)
                               for j, name in enumerate(self.output_names)})
        values, fired, (_, hi) = self._run(X)
        result: dict[str, Value] = {}
        fallback: dict[str, Any] = {}
        for plan in self._outputs:
            yl, yr, ok = values[plan.name]
            v = np.where(ok, 0.5 * (yl + yr), plan.fallback)
            result[plan.name] = float(v[0]) if scalar else v.reshape(shape)
            fallback[plan.name] = bool(~ok[0]) if scalar else (~ok).reshape(shape)
        fire = None
        if firing:
            fire = hi.T[0].copy() if scalar else hi.T.reshape(shape + (len(self._rules),))
        return Evaluation(result, fire, fallback)

    def firing(self, inputs: Inputs) -> Array:
        return self.evaluate(inputs, firing=True).firing

    def interval(self, inputs: Inputs) -> dict[str, Interval]:
        """Each output's type-reduced interval [yl, yr] at the points (flattened)."""
        X, _, _ = self.read_inputs(inputs)
        values, _, _ = self._run(X)
        return {name: Interval(yl, yr, ok) for name, (yl, yr, ok) in values.items()}

    def firing_interval(self, inputs: Inputs) -> Pair:
        """(lower, upper) firing strengths, each (n_rules, N)."""
        X, _, _ = self.read_inputs(inputs)
        return self._fire(X)

    def read_inputs(self, inputs: Inputs) -> tuple[Array, tuple[int, ...], bool]:
        check_names(inputs, self.input_names, self.system.name, self._input_error)
        values = [inputs[name] for name in self.input_names]
        if all(isinstance(v, (float, int)) for v in values):
            return read_point(values, self._specs, self._input_error), (), True
        return read_arrays(inputs, self._specs, self._input_error)

    # -- internals -----------------------------------------------------------------------------

    def _run(self, X: Array) -> tuple[dict[str, tuple[Array, Array, NDArray[np.bool_]]],
                                      NDArray[np.bool_], Pair]:
        n = X.shape[1]
        out = {p.name: (np.empty(n), np.empty(n), np.empty(n, dtype=bool)) for p in self._outputs}
        lo_all = np.empty((len(self._rules), n))
        hi_all = np.empty((len(self._rules), n))
        for s in range(0, n, CHUNK):
            e = min(n, s + CHUNK)
            lo, hi = self._fire(X[:, s:e])
            lo_all[:, s:e], hi_all[:, s:e] = lo, hi
            for plan in self._outputs:
                yl, yr, ok = plan.reduce(lo, hi, X[:, s:e], self.method)
                out[plan.name][0][s:e], out[plan.name][1][s:e], out[plan.name][2][s:e] = yl, yr, ok
        return out, np.any(hi_all > 0, axis=0), (lo_all, hi_all)

    def _fire(self, X: Array) -> Pair:
        """(lower, upper) firing strength of every rule, (n_rules, N), weights applied."""
        degrees: dict[tuple[str, str], Pair] = {}
        for i, v in enumerate(self.system.inputs):
            for t in v.terms:
                up = membership(t.shape, t.params, X[i])
                degrees[(v.name, t.name)] = (lower_mu(t, X[i], up), up)
        n = X.shape[1]
        lo = np.empty((len(self._rules), n))
        hi = np.empty((len(self._rules), n))
        tnorm, snorm = norms.TNORMS[self.system.settings.and_], norms.SNORMS[self.system.settings.or_]
        for r, rule in enumerate(self._rules):
            lo[r], hi[r] = _antecedent(rule.antecedent, degrees, tnorm, snorm)
        w = self._weights[:, None]
        return lo * w, hi * w

    def _input_error(self, message: str, i: int | None, hint: str | None) -> FuzzyValueError:
        span: Span = self.system.inputs[i].span if i is not None else self.system.name_span
        return FuzzyValueError(message, span, path=self.system.path, hint=hint)


def _antecedent(e: Expression, degrees: dict[tuple[str, str], Pair], tnorm: norms.Norm,
                snorm: norms.Norm) -> Pair:
    if isinstance(e, Is):
        lo, hi = degrees[(e.variable, e.term)]
        for h in reversed(e.hedges):  # written outermost first: the innermost applies first
            lo, hi = norms.HEDGES[h](lo), norms.HEDGES[h](hi)
        return (1.0 - hi, 1.0 - lo) if e.negated else (lo, hi)
    if isinstance(e, Not):
        lo, hi = _antecedent(e.operand, degrees, tnorm, snorm)
        return 1.0 - hi, 1.0 - lo
    parts = [_antecedent(o, degrees, tnorm, snorm) for o in e.operands]
    norm = tnorm if isinstance(e, And) else snorm
    assert isinstance(e, (And, Or))
    return norms.fold(norm, [p[0] for p in parts]), norms.fold(norm, [p[1] for p in parts])


def _claims(system: System) -> bool:
    return is_type2(system)


def _build(system: System, backend: str) -> Type2Engine:
    return Type2Engine(system, backend=backend)


def _why(system: System) -> tuple[str, Span] | None:
    return refusal(system)


register_system_kind(_claims, _build, _why)
