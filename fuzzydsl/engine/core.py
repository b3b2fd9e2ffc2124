"""``Engine``: reads and checks the inputs, runs the firing and output plans block by block
(or hands the checked points to a compiled backend), and assembles the ``Evaluation``."""

from __future__ import annotations

import math
import threading
from typing import Any, Callable, Literal, Protocol, cast, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import defuzz
from ..defuzz.pairwise import ExactPairwise
from ..errors import FuzzyValueError, Span
from ..evaluation import Evaluation, Inputs, Value
from ..inputs import (InputSpec, check_names, matrix_inputs, matrix_outputs, read_arrays, read_point,
                      warns_when_clamped)
from ..ir import lower
from ..model import Evaluator, System, exact_obstacle, provide_engine
from ..model.system import Matrix
from .exact_firing import ExactStrengths
from .firing import RuleFiring
from .outputs import CHUNK, TINY_AREA, OutputPlan
from .point import PointPlan
from .sequential import Sequential, State
from .sparse import SPARSE_CHUNK, SparseFiring, SparseLevels

Array = NDArray[Any]


class NumericalError(ArithmeticError):
    """A firing strength or an output came out non-finite: an engine bug (or a number overflowing
    double precision), reported rather than hidden behind the output's default."""


class Kernel(Protocol):
    """A compiled evaluator of checked points: X (n_inputs, N) clamped → (N, n_outputs)."""

    def __call__(self, X: Array) -> Array: ...


#: backend name → what builds its kernel for a system (``fuzzydsl.compile.native`` adds "c")
BACKENDS: dict[str, Callable[[System], Kernel]] = {}


def register_backend(name: str, build: Callable[[System], Kernel]) -> None:
    """Make ``Engine(system, backend=name)`` run its batches through ``build(system)``."""
    BACKENDS[name] = build


#: (claims, build, why) of the systems this engine does not evaluate, registered by the layer that
#: does (``fuzzydsl.type2``: interval type-2): ``System.evaluate`` builds theirs, ``Engine``
#: refuses them with ``why``'s located message.
SystemKind = tuple[Callable[[System], bool], Callable[[System, str], Evaluator],
                   Callable[[System], "tuple[str, Span] | None"]]
SYSTEM_KINDS: list[SystemKind] = []


def register_system_kind(claims: Callable[[System], bool],
                         build: Callable[[System, str], Evaluator],
                         why: Callable[[System], "tuple[str, Span] | None"]) -> None:
    SYSTEM_KINDS.append((claims, build, why))


class Engine:
    """Evaluate one system on batches of points (see ``fuzzydsl.engine`` for the semantics).

    ``resolution`` overrides every output's resolution (``"exact"``, a number of samples, or None
    to keep the file's); ``grid`` picks the sample points (``"linspace"``, MATLAB's and the
    language's default, or ``"midpoint"``, pyfuzzylite's); None: the system's ``sampling``.
    ``backend`` ``"numpy"`` (the reference) or ``"c"``: the generated C, compiled once and called
    on the points this engine has read and checked (``fuzzydsl.compile.native``); ``firing=True``
    still runs the reference, which alone knows the rules' strengths.
    """

    def __init__(self, system: System, *, resolution: int | Literal["exact"] | None = None,
                 grid: str | None = None, backend: str = "numpy") -> None:
        grid = grid or system.settings.sampling  # the system's own sampling unless overridden
        if grid not in ("linspace", "midpoint"):
            raise ValueError(f"grid must be 'linspace' or 'midpoint', not {grid!r}")
        if backend != "numpy" and backend not in BACKENDS:
            known = ", ".join(["numpy", *BACKENDS])
            raise ValueError(f"unknown backend {backend!r}; expected one of {known}")
        for claims, _, refusal in SYSTEM_KINDS:
            reason = refusal(system) if claims(system) else None
            if reason is not None:
                raise FuzzyValueError(reason[0], reason[1], path=system.path)
        self.system = system
        self.backend = backend
        self._local = threading.local()
        # fuzzylite's rule-by-rule semantics where the system needs them (System.sequential);
        # the IR then carries the variables only, the rules are read from the model
        self.sequential = system.sequential
        self.stateful = system.stateful
        self.ir = ir = lower(system if self.sequential is None else
                             system.model_copy(update={"rules": (), "tables": ()}))
        self.input_names: tuple[str, ...] = ir.input_names
        self.output_names: tuple[str, ...] = ir.output_names
        self._specs = tuple(InputSpec(v.name, v.low, v.high, bool(i.clamp),
                                      warns_when_clamped(system, v))
                            for v, i in zip(system.inputs, ir.inputs))
        self._firing = RuleFiring(ir)
        self.inputs = self._firing.inputs
        self.outputs: list[OutputPlan] = []
        strengths = ExactStrengths(ir)  # for the sampled near-ties (``defuzz.ties``)
        for o, out in enumerate(ir.outputs if self.sequential is None else ()):
            exact, n = out.exact, out.resolution
            if resolution == "exact":
                why = exact_obstacle(system, system.outputs[o])
                if why is not None:
                    raise FuzzyValueError(f"resolution = exact is impossible for output "
                                          f"'{out.name}': {why}", system.outputs[o].span,
                                          path=system.path)
                exact = not out.sugeno
            elif isinstance(resolution, int):
                exact, n = False, resolution
            self.outputs.append(OutputPlan(ir, o, out, exact and not out.sugeno, n, grid,
                                           strengths))
        self._seq = (None if self.sequential is None
                     else Sequential(system, ir, resolution, grid))
        self._point = None if self._seq is not None else PointPlan.build(ir, self._firing,
                                                                          self.outputs)
        self._kernel = None if backend == "numpy" else BACKENDS[backend](system)
        # a rule grid over partition-like inputs: only the few candidate rules fire (sparse.py)
        self._sparse = (SparseFiring.build(ir, self.inputs) if self.sequential is None
                        else None)
        self._sparse_levels = [SparseLevels(ir, o, plan.n_terms)
                               if plan.exact and plan.exact_form.needs == "max" else None
                               for o, plan in enumerate(self.outputs)]
        # one point in floats from the candidates where every output is a pairwise centroid
        self._sparse_point = (self._sparse is not None and bool(self.outputs) and all(
            isinstance(getattr(p, "exact_form", None), ExactPairwise)
            and lv is not None for p, lv in zip(self.outputs, self._sparse_levels)))

    def new_state(self) -> State:
        """A fresh state for ``evaluate(..., state=...)``: no previous values yet."""
        return State({name: float("nan") for name in self.output_names})

    # -- public API ------------------------------------------------------------------------------

    @overload
    def evaluate(self, inputs: Inputs, *, firing: bool = False,
                 state: State | None = None) -> Evaluation: ...

    @overload
    def evaluate(self, inputs: Matrix, *, firing: Literal[False] = False,
                 state: State | None = None) -> NDArray[np.float64]: ...

    def evaluate(self, inputs: Inputs | Matrix, *, firing: bool = False,
                 state: State | None = None) -> Evaluation | NDArray[np.float64]:
        """Outputs at the given points: name → array (input shape), or float for scalars, as an
        ``Evaluation`` (a dict) whose ``fallback`` says where no rule fired; with
        ``firing=True`` also ``firing`` (…, n_rules).

        ``inputs`` may also be an (N, M) array, one row per point and one column per input in
        declaration order (as MATLAB's ``evalfis``): the result is then an (N, K) array, one
        column per output (``output_names``); a 1-D array of M numbers gives K numbers. With
        ``firing=True`` a matrix gives the ``Evaluation`` of the mapping form.

        ``state`` (``new_state()``) matters only to a system with ``lock_previous`` outputs: the
        points are taken in order (row-major) as a time series, each holding the value before
        where no rule fires, and the state keeps the last value for the next call. Without a
        state every call starts afresh (no previous value: the default applies)."""
        # a plain dict is no matrix (and typing.Mapping's isinstance is slow on the one-point path)
        matrix = (None if type(inputs) is dict else
                  matrix_inputs(inputs, self.input_names, self.system.name, self._input_error))
        if matrix is not None:
            res = self.evaluate(matrix[0], firing=firing, state=state)
            return res if firing else matrix_outputs(res, self.output_names, matrix[1])
        # a kernel evaluates a batch from a fresh state: a caller's state needs the reference
        kernel = (self._kernel is not None and not firing
                  and not (self._seq is not None and state is not None and self.stateful))
        # a kernel's points go to a reused (N, n_inputs) buffer, which is what it reads
        X, shape, scalar = self._read_inputs(cast(Inputs, inputs),  # a mapping (checked there)
                                             self._kernel_buffer if kernel else None)
        if kernel:
            return self._evaluate_kernel(X, shape, scalar)
        if self._seq is not None:
            return self._evaluate_sequential(X, shape, scalar, firing, state)
        if scalar:
            return self._evaluate_point(X, firing)
        return self._evaluate_batch(X, shape, firing)

    def firing(self, inputs: Inputs) -> NDArray[np.float64]:
        """Firing strength of every rule, shape (*input_shape, n_rules)."""
        return self.evaluate(inputs, firing=True).firing

    def sampled_aggregate(self, inputs: Inputs, output: str) -> tuple[Array, Array]:
        """(x (R,), μ (R, N)): a sampled Mamdani output's sample points and its aggregated set at
        each of the N points (inputs as for ``evaluate``, flattened), what the defuzzifier
        reduces; for cross-checks and plots."""
        plan = next((p for p in self.outputs if p.name == output), None)
        if plan is None or plan.sugeno or plan.exact:
            raise ValueError(f"'{output}' is not a sampled Mamdani output")
        X, _, _ = self._read_inputs(inputs)
        ws = self._workspace()
        w = self._firing(X, ws)
        kind = plan.kind
        v = (plan.levels(w, "max", ws) if kind == "max" else
             plan.levels(w, "sum", ws) if kind == "sum-prod" else w)
        return plan.x.copy(), plan.aggregate(v, ws).copy()

    # -- internals ------------------------------------------------------------------------------

    def _evaluate_batch(self, X: Array, shape: tuple[int, ...], firing: bool) -> Evaluation:
        n = X.shape[1]
        values = {o.name: np.empty(n) for o in self.outputs}
        valid = {o.name: np.empty(n, dtype=bool) for o in self.outputs}
        fire_all = np.empty((n, self.ir.n_rules)) if firing else None
        ws = self._workspace()
        sparse = self._sparse if fire_all is None else None
        # the sparse path's arrays have a few rows: larger blocks amortise numpy's per-call cost
        chunk = SPARSE_CHUNK if sparse is not None else CHUNK
        for s in range(0, n, chunk):
            e = min(n, s + chunk)
            Xb = X[:, s:e]
            if sparse is not None:
                self._sparse_block(sparse, Xb, ws, values, valid, s, e)
                continue
            w = self._firing(Xb, ws)
            self._check_finite(w, Xb)
            if fire_all is not None:
                fire_all[s:e] = w.T
            for plan in self.outputs:
                v, ok = plan.evaluate(w, Xb, ws, own=True)
                values[plan.name][s:e] = v
                valid[plan.name][s:e] = ok
        result: dict[str, Value] = {}
        fallback: dict[str, Any] = {}
        for plan in self.outputs:
            ok = valid[plan.name]
            bad = ok & ~np.isfinite(values[plan.name])
            if bad.any():
                k = int(np.argmax(bad))
                raise self._numerical(f"output '{plan.name}' is {float(values[plan.name][k])!r}",
                                      X[:, k])
            result[plan.name] = np.where(ok, values[plan.name], plan.out.fallback).reshape(shape)
            fallback[plan.name] = (~ok).reshape(shape)
        fire = None if fire_all is None else fire_all.reshape(shape + (self.ir.n_rules,))
        return Evaluation(result, fire, fallback)

    def _sparse_block(self, sparse: SparseFiring, Xb: Array, ws: defuzz.Workspace,
                      values: dict[str, Array], valid: dict[str, Array], s: int, e: int) -> None:
        """One block by the candidate rules (``sparse.py``): the max outputs' levels straight
        from them, the dense strengths only for the outputs that read every rule."""
        rules, w = sparse(Xb, ws)
        self._check_finite(w, Xb)
        dense: Array | None = None
        for plan, levels in zip(self.outputs, self._sparse_levels):
            if levels is not None:
                v, ok = plan.exact_of(levels(rules, w, ws), ws)
            else:
                if dense is None:
                    dense = sparse.dense(rules, w, ws)
                v, ok = plan.evaluate(dense, Xb, ws, own=True)
            values[plan.name][s:e] = v
            valid[plan.name][s:e] = ok

    def _evaluate_sequential(self, X: Array, shape: tuple[int, ...], scalar: bool, firing: bool,
                             state: State | None) -> Evaluation:
        seq = self._seq
        assert seq is not None
        n = X.shape[1]
        n_rules = len(self.system.rules)
        fire_all = np.empty((n, n_rules)) if firing else None
        ws = self._workspace()
        chunks: list[tuple[int, int, Array]] = []  # (start, end, pseudo strengths)
        for s in range(0, n, CHUNK):
            e = min(n, s + CHUNK)
            P, D = seq.strengths(X[:, s:e])
            self._check_finite(D, X[:, s:e])
            if fire_all is not None:
                fire_all[s:e] = D.T
            chunks.append((s, e, P))
        # output by output in declaration order: a formula reads the outputs before its own,
        # finished (held, defaulted, clamped) over the whole series
        seen: dict[str, Array] = {}
        final, fell = [], []
        for j, (name, out) in enumerate(zip(self.output_names, self.ir.outputs)):
            v, ok = np.empty(n), np.empty(n, dtype=bool)
            for s, e, P in chunks:
                Xb = X[:, s:e]
                vb, okb = seq.output_of(j, P, Xb, ws, {k: a[s:e] for k, a in seen.items()})
                bad = okb & np.isinf(vb)  # NaN is fuzzylite's "no value" (finish_one)
                if bad.any():
                    k = int(np.argmax(bad))
                    raise self._numerical(f"output '{name}' is {float(vb[k])!r}", Xb[:, k])
                v[s:e], ok[s:e] = vb, okb
            value, fallback, seen[name] = seq.finish_one(j, v, ok, float(out.fallback), state)
            final.append(value)
            fell.append(fallback)
        if scalar:
            return Evaluation({name: float(final[j][0]) for j, name in enumerate(self.output_names)},
                              None if fire_all is None else fire_all[0].copy(),
                              {name: bool(fell[j][0]) for j, name in enumerate(self.output_names)})
        fire = None if fire_all is None else fire_all.reshape(shape + (n_rules,))
        return Evaluation({name: final[j].reshape(shape) for j, name in enumerate(self.output_names)},
                          fire, {name: fell[j].reshape(shape)
                                 for j, name in enumerate(self.output_names)})

    def _evaluate_point(self, X: Array, firing: bool) -> Evaluation:
        """``evaluate`` for one point (all-scalar input), without the batch bookkeeping: in
        plain floats where ``PointPlan`` applies, else the batch plans on one column."""
        if self._sparse_point and not firing:
            got = self._sparse_point_eval(X[:, 0].tolist())
            if got is not None:
                return got
        ws = self._workspace()
        point = self._point
        if point is None:
            col = self._firing(X, ws)
            self._check_finite(col, X)
            w = col[:, 0]
        else:
            w = point.firing(X[:, 0].tolist())
            if not math.isfinite(float(np.sum(w))):
                self._check_finite(w[:, None], X)
        cache: list[Array] = []

        def column() -> Array:  # the strengths as the batch plans take them, made once
            if not cache:
                cache.append(w.reshape(-1, 1))
            return cache[0]

        x = X[:, 0].tolist()
        result: dict[str, Value] = {}
        fallback: dict[str, bool] = {}
        for o, plan in enumerate(self.outputs):
            if point is not None:
                value, good = point.output(o, w, x, column, X, ws)
            else:
                v, ok = plan.evaluate(column(), X, ws, own=True)
                value, good = float(v[0]), bool(ok[0])
            if good and not math.isfinite(value):
                raise self._numerical(f"output '{plan.name}' is {value!r}", X[:, 0])
            result[plan.name] = value if good else float(plan.out.fallback)
            fallback[plan.name] = not good
        return Evaluation(result, column()[:, 0].copy() if firing else None, fallback)

    def _sparse_point_eval(self, x: list[float]) -> Evaluation | None:
        """One point by the candidate rules in plain floats (every output a pairwise centroid),
        or None where an output needs the general path (levels too weak for the products)."""
        assert self._sparse is not None
        cands = self._sparse.point(x)
        result: dict[str, Value] = {}
        fallback: dict[str, Any] = {}
        for plan, levels in zip(self.outputs, self._sparse_levels):
            assert levels is not None
            h = levels.point(cands)
            area, moment = plan.exact_form.point(h)
            if area > 0 and any(v > 0 for v in h):
                if area < TINY_AREA:
                    return None
                value = plan.mid + moment / area
                if not math.isfinite(value):
                    return None  # the general path reports it
                result[plan.name], fallback[plan.name] = value, False
            else:
                result[plan.name], fallback[plan.name] = float(plan.out.fallback), True
        return Evaluation(result, None, fallback)

    def _evaluate_kernel(self, X: Array, shape: tuple[int, ...], scalar: bool) -> Evaluation:
        assert self._kernel is not None
        out = self._kernel(X)  # (N, n_outputs)
        if scalar:
            return Evaluation({name: float(out[0, j]) for j, name in enumerate(self.output_names)})
        return Evaluation({name: out[:, j].reshape(shape)
                           for j, name in enumerate(self.output_names)})

    def _check_finite(self, w: Array, X: Array) -> None:
        """Raise ``NumericalError`` if a firing strength is not finite (one sum: NaN and inf
        propagate into it, and strengths in [0, 1] cannot overflow it)."""
        if math.isfinite(float(np.sum(w))):
            return
        r, k = np.argwhere(~np.isfinite(w))[0]
        raise self._numerical(f"rule {int(r) + 1}'s firing strength is {float(w[r, k])!r}",
                              X[:, k])

    def _numerical(self, what: str, x: Array) -> NumericalError:
        at = ", ".join(f"{n}={float(v)!r}" for n, v in zip(self.input_names, x))
        return NumericalError(f"{self.system.name}: {what} at {at}")

    def _workspace(self) -> defuzz.Workspace:
        # one per thread, kept between calls: repeated small evaluations skip the allocations
        ws: defuzz.Workspace | None = getattr(self._local, "ws", None)
        if ws is None or len(ws) > 256:  # many distinct batch sizes: start afresh
            ws = self._local.ws = defuzz.Workspace()
        return ws

    def _error(self, message: str, span: Span | None = None,
               hint: str | None = None) -> FuzzyValueError:
        return FuzzyValueError(message, span or self.system.name_span, path=self.system.path,
                               hint=hint)

    def read_inputs(self, inputs: Inputs) -> tuple[Array, tuple[int, ...], bool]:
        """(X (n_inputs, N), shape, scalar): the inputs checked, clamped and flattened, or the
        error a user sees (names, numbers, NaN, ranges); what every backend runs on."""
        return self._read_inputs(inputs)

    def _read_inputs(self, inputs: Inputs, buffer: Callable[[int], Array] | None = None
                     ) -> tuple[Array, tuple[int, ...], bool]:
        check_names(inputs, self.input_names, self.system.name, self._input_error)
        values = [inputs[name] for name in self.input_names]
        if all(isinstance(v, (float, int)) for v in values):  # one point of plain numbers
            return read_point(values, self._specs, self._input_error), (), True
        return read_arrays(inputs, self._specs, self._input_error, buffer)

    def _kernel_buffer(self, n: int) -> Array:
        """(n_inputs, n): the transpose of this thread's reused (n, n_inputs) array, the layout
        of the C's ``fz_<sys>_in[n]``, so that the kernel reads it without a copy (and no new
        pages are touched per call)."""
        buf: Array = self._workspace()(self, "kernel_in", (n, len(self.input_names))).T
        return buf

    def _input_error(self, message: str, i: int | None, hint: str | None) -> FuzzyValueError:
        # an error about one input points at its declaration, others at the system's name
        span = self.system.inputs[i].span if i is not None else None
        return self._error(message, span, hint)


def evaluate(system: System, inputs: Inputs, *, firing: bool = False) -> Evaluation:
    """``Engine(system).evaluate(inputs)`` with the engine cached on the system."""
    return system.evaluate(inputs, firing=firing)


def engine_of(system: System) -> Engine:
    """The system's cached reference engine, typed as such (``System.engine`` is an
    ``Evaluator``: the model does not know this class)."""
    e = system.engine
    if not isinstance(e, Engine):
        return Engine(system)  # a system of another kind (type-2): its located refusal
    return e


def _build(system: System, backend: str) -> Evaluator:
    for claims, build, _ in SYSTEM_KINDS:
        if claims(system):
            return build(system, backend)
    return Engine(system, backend=backend)


provide_engine(_build)
