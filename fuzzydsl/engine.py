"""The reference engine: exact, batched evaluation of a lowered system (``fuzzydsl.ir``).

``Engine(system).evaluate({"e": e, "ed": ed})`` evaluates any number of points at once: inputs
are scalars or arrays (broadcast together), outputs come back with the broadcast shape (floats
for all-scalar input). The hot path is numpy over (rows × points) blocks: one pass per term,
input and output, never a Python loop over points or (for and/or-of-literals rules) over rules.

Semantics, in evaluation order:

1. Inputs: every declared input is required (a missing or unknown name is an error listing the
   expected ones). NaN is an error. Out of [low, high]: clamped, or an error naming the input and
   the value when ``out_of_range = error`` (system-wide or on the input).
2. Literals: μ of the term, then the hedges innermost first (``very somewhat T`` = (√μ)²), then
   ``not`` (1 − μ). Hedge formulas are fuzzylite's (``fuzzydsl.norms``).
3. Antecedents: ``and`` = the system's t-norm, ``or`` its s-norm, folded over the operands.
   Firing strength of rule r: w_r = weight_r · antecedent_r.
4. Mamdani outputs: rule r shapes its term as I(w_r, μ_t(x)) (I = implication t-norm); the
   aggregation s-norm (or MATLAB's unbounded ``sum``) combines the rules; the defuzzifier turns
   the aggregate into a number — exactly (closed-form centroid) when possible, else on samples
   (``fuzzydsl.defuzz`` documents the sampling rule, MATLAB's).
5. Takagi-Sugeno outputs (constant/linear terms): z_t = Σ cᵢ·inputᵢ + c₀ on the (clamped)
   inputs, then Σ w_r z_r / Σ w_r (weighted_average) or Σ w_r z_r (weighted_sum), one term per
   rule as MATLAB does (implication and aggregation do not apply).
6. No rule fires for an output (every w_r = 0, or the aggregate has zero area): the output's
   ``default``; without one, the middle of its range (MATLAB's choice). Never NaN. With
   ``firing=True`` the result's ``fallback`` flags where that happened.

Every degree, firing strength and norm result lies in [0, 1] by construction (``fuzzydsl.norms``);
a non-finite firing strength or output value is a bug, never turned into the default:
``NumericalError`` (the CLI reports it as an internal error).
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field
from typing import Any, Iterator, Literal, Mapping

import numpy as np

from . import defuzz, norms
from .errors import FuzzyValueError
from .inputs import (InputSpec, check_names, matrix_inputs, matrix_outputs, read_arrays, read_point,
                     warns_when_clamped)
from .ir import (AND, IR, MODIFIERS, OP_AND, OP_LOAD, OP_NOT, OR, PROGRAM, OutputIR,
                 exact_obstacle, lower)
from .membership import evaluate as membership
from .membership import sides
from .model import System

Array = np.ndarray
CHUNK = 2048  # points per block: keeps every (rows × points) array inside the CPU caches
SAMPLED_BLOCK = 1 << 17  # samples × points per block on the sampled path (~1 MB per buffer)
TINY_AREA = 2.0 ** -800  # exact centroids with a smaller area are recomputed with scaled levels
SMALL = 16  # up to this many points, fewer and larger numpy calls (one-point calls are overhead)

_TRAPEZOIDS = ("triangle", "trapezoid")
_UFUNCS: dict[Any, np.ufunc] = {norms.t_min: np.minimum, norms.t_prod: np.multiply,
                                norms.s_max: np.maximum}


class NumericalError(ArithmeticError):
    """A firing strength or an output came out non-finite: an engine bug (or a number overflowing
    double precision), reported rather than hidden behind the output's default."""


@dataclass
class Evaluation(Mapping[str, Any]):
    """What ``evaluate(..., firing=True)`` returns: a mapping output name → value, plus

    ``firing``    firing strength of every rule, shape (*input_shape, n_rules), rule order as in
                  ``system.rules`` (weights applied)
    ``fallback``  output name → bool (array): True where no rule fired and the output took its
                  default (or the middle of its range when it declares none)
    """

    outputs: dict[str, Any]
    firing: Array
    fallback: dict[str, Any] = field(default_factory=dict)

    def __getitem__(self, key: str) -> Any:
        return self.outputs[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self.outputs)

    def __len__(self) -> int:
        return len(self.outputs)


class _InputPlan:
    """How one input becomes rows of membership degrees: its terms, then every hedged/negated
    literal the rules use, then a row of ones and a row of zeros (the identities of and / or)."""

    def __init__(self, ir: IR, i: int) -> None:
        v = ir.inputs[i]
        self.var = v
        self.n_terms = v.n_terms
        self.trap = [t for t in range(v.n_terms) if v.shape(t) in _TRAPEZOIDS]
        self.other = [t for t in range(v.n_terms) if v.shape(t) not in _TRAPEZOIDS]
        if self.trap:
            self._init_sides([_as_trapezoid(v.shape(t), v.term_params(t)) for t in self.trap])
        self.trap_prefix = self.trap == list(range(len(self.trap)))
        self.derived: dict[tuple[int, int], int] = {}
        used = {(int(t), int(ch)) for t, ch in zip(ir.terms[:, i], ir.chains[:, i]) if t >= 0}
        for r in range(ir.n_rules):
            for op, inp, t, ch in ir.rule_program(r):
                if op == OP_LOAD and inp == i:
                    used.add((int(t), int(ch)))
        for t, ch in sorted(used):
            if ch:
                self.derived[(t, ch)] = v.n_terms + len(self.derived)
        self.chains = {ch: [MODIFIERS[k] for k in ir.chain_table[ch] if k] for _, ch in used}
        self.one = v.n_terms + len(self.derived)
        self.zero = self.one + 1
        self.n_rows = self.zero + 1

    def _init_sides(self, params: list[tuple[float, float, float, float]]) -> None:
        """(A, WA, D, WD) of each trapezoid term as columns (``membership.sides``)."""
        A, WA, D, WD = np.array([sides(*p) for p in params]).T
        self.A, self.WA = A[:, None], WA[:, None]
        self.D, self.WD = D[:, None], WD[:, None]

    def _trapezoids(self, x: Array, out: Array, ws: defuzz.Workspace) -> None:
        """out (k, N) = the trapezoid terms' degrees, clip(min((x − A)/WA, (D − x)/WD), 0, 1): the
        formula of ``membership.trapezoid`` (bit for bit), exactly 0 outside the support and 1 on
        the plateau."""
        down = ws(self, "down", out.shape)
        with np.errstate(over="ignore"):  # a vertical side divides by a subnormal: ±inf is fine
            np.subtract(x, self.A, out=out)
            np.divide(out, self.WA, out=out)
            np.subtract(self.D, x, out=down)
            np.divide(down, self.WD, out=down)
        np.minimum(out, down, out=out)
        np.maximum(out, 0.0, out=out)  # = np.clip(out, 0, 1) (no NaN here), without its
        np.minimum(out, 1.0, out=out)  # wrapper's overhead

    def row(self, t: int, ch: int) -> int:
        return t if ch == 0 else self.derived[(t, ch)]

    def rows(self, x: Array, ws: defuzz.Workspace) -> Array:
        """(n_rows, N) degrees for the points x (N,)."""
        n = x.shape[0]
        out = ws(self, "rows", (self.n_rows, n))
        if self.trap:
            k = len(self.trap)
            up = out[:k] if self.trap_prefix else ws(self, "up", (k, n))
            self._trapezoids(x, up, ws)
            if not self.trap_prefix:
                out[self.trap] = up
        for t in self.other:
            out[t] = membership(self.var.shape(t), self.var.term_params(t), x)
        for (t, ch), k in self.derived.items():
            mu = out[t]
            for name in self.chains[ch]:
                mu = norms.HEDGES[name](mu)
            out[k] = mu
        out[self.one] = 1.0
        out[self.zero] = 0.0
        return out


def _as_trapezoid(shape: str, p: tuple[float, ...]) -> tuple[float, float, float, float]:
    return (p[0], p[1], p[1], p[2]) if shape == "triangle" else (p[0], p[1], p[2], p[3])


class _OutputPlan:
    """Everything precomputed to turn the rules' firing strengths into one output's values."""

    def __init__(self, ir: IR, o: int, out: OutputIR, exact: bool, resolution: int,
                 grid: str) -> None:
        self.out = out
        self.name = out.name
        terms = ir.consequents[:, o]
        rules = np.nonzero(terms >= 0)[0]
        order = rules[np.argsort(terms[rules], kind="stable")]
        self.rules_sorted = order.astype(np.intp)
        self.rules = rules.astype(np.intp)
        self.rule_terms = terms[rules].astype(np.intp)
        sorted_terms = terms[order]
        self.present = np.unique(sorted_terms).astype(np.intp)  # terms some rule concludes
        self.starts = np.searchsorted(sorted_terms, self.present).astype(np.intp)
        self.n_terms = out.n_terms
        ends = list(self.starts[1:]) + [len(order)]
        self.blocks = [(int(t), int(a), int(b)) for t, a, b in zip(self.present, self.starts, ends)]
        self.all_present = len(self.present) == self.n_terms
        self.sugeno = out.sugeno
        self.exact = exact
        self.mid = 0.5 * (out.low + out.high)
        self.impl = ir.implication
        self.agg = ir.aggregation
        if self.sugeno:
            self.coef = out.coefficients[:, :-1]
            self.const = out.coefficients[:, -1:]
            self.defuzz = defuzz.SUGENO[out.defuzzifier]
            return
        shapes = [(out.shape(t), out.term_params(t)) for t in range(out.n_terms)]
        if exact:
            verts = [out.polyline(t)[0] for t in range(out.n_terms)]
            if self.agg == "max":
                split = self.impl == "min"
                pieces = defuzz.Pieces(shapes, verts, out.low, out.high, split_crossings=split)
                self.exact_form: Any = (defuzz.ExactMaxMin(pieces, self.mid) if split
                                        else defuzz.ExactMaxProd(pieces, self.mid))
            else:
                pieces = defuzz.Pieces(shapes, verts, out.low, out.high, split_crossings=False)
                self.exact_form = defuzz.ExactSum(pieces, self.mid, self.impl, self.rule_terms)
        else:
            self._init_sampled(shapes, resolution, grid)

    def _init_sampled(self, shapes: list[tuple[str, tuple[float, ...]]], resolution: int,
                      grid: str) -> None:
        """The sample grid, each term's samples as a column and the plan of the aggregation.

        A term is zero outside the samples [a, b) from its first to its last nonzero sample, and
        there I(w, 0) = 0 for every t-norm and S(μ, 0) = μ for every aggregation (exactly, in
        floating point too), so each term/rule only touches its own support."""
        self.x = defuzz.sample_grid(self.out.low, self.out.high, resolution, grid)
        self.samples = np.array([membership(s, p, self.x) for s, p in shapes])  # (T, R)
        self.columns = self.samples[:, :, None]  # (T, R, 1): term t's samples as a column
        self.defuzz = defuzz.SAMPLED[self.out.defuzzifier]
        self.block = max(1, min(CHUNK, SAMPLED_BLOCK // resolution))
        support: list[tuple[int, int] | None] = []
        for row in self.samples:
            nz = np.flatnonzero(row)
            support.append((int(nz[0]), int(nz[-1]) + 1) if len(nz) else None)
        self.ufunc = _UFUNCS.get(norms.TNORMS[self.impl])  # min/prod in place, else None
        if self.agg == "max":
            # max_r I(w_r, m) = I(max_r w_r, m) (t-norms are monotone): one pass per term, on
            # its support. The first term to reach a sample writes I there directly; later ones
            # max into it; samples no term reaches are zeroed.
            terms = sorted((support[t][0], int(t)) for t in self.present if support[t])
            covered = np.zeros(resolution, dtype=bool)
            self.steps: list[tuple[int, int, int, bool]] = []  # (term, a, b, direct)
            for a, t in terms:
                b = support[t][1]  # type: ignore[index]
                for lo, hi, seen in _runs(covered[a:b]):
                    self.steps.append((t, a + lo, a + hi, not seen))
                covered[a:b] = True
            self.zero_runs = [(lo, hi) for lo, hi, seen in _runs(covered) if not seen]
            self.kind = "max"
            self.present_columns = self.columns[self.present]  # (P, R, 1)
        elif self.agg == "sum" and self.impl == "prod":
            self.samples_t = np.ascontiguousarray(self.samples.T)  # (R, T)
            self.kind = "sum-prod"
        else:
            self.rule_steps = [(int(r), int(t)) + support[t]  # type: ignore[operator]
                               for r, t in zip(self.rules, self.rule_terms) if support[t]]
            self.kind = "rules"

    def levels(self, firing: Array, how: str, ws: defuzz.Workspace) -> Array:
        """(n_terms, N): per term, the max (or sum) of the firing of the rules concluding it."""
        n = firing.shape[1]
        h = ws(self, "h", (self.n_terms, n))
        if len(self.rules_sorted) == 0:
            h[...] = 0.0
            return h
        ufunc = np.maximum if how == "max" else np.add
        src = ws(self, "sorted", (len(self.rules_sorted), n))
        np.take(firing, self.rules_sorted, axis=0, out=src, mode="clip")
        if not self.all_present:
            h[...] = 0.0
        if n <= SMALL:  # one call for all terms: cheaper for a few points
            if self.all_present:
                ufunc.reduceat(src, self.starts, axis=0, out=h)
            else:
                h[self.present] = ufunc.reduceat(src, self.starts, axis=0)
            return h
        # one reduce per term over its contiguous block of rules (ufunc.reduceat along axis 0 is
        # ~10x slower than this loop on large blocks)
        for t, a, b in self.blocks:
            ufunc.reduce(src[a:b], axis=0, out=h[t])
        return h

    def evaluate(self, firing: Array, X: Array, ws: defuzz.Workspace) -> tuple[Array, Array]:
        """(values, valid) for the N points of a block; valid False where no rule fired."""
        if self.sugeno:
            W = self.levels(firing, "sum", ws)
            z = self.coef @ X + self.const
            return self.defuzz(W, z)
        if self.exact:
            form = self.exact_form
            v = (self.levels(firing, form.needs, ws) if form.needs in ("max", "sum")
                 else firing[self.rules])
            area, moment = form.area_moment(v, ws)
            ok = (area > 0) & np.any(v > 0, axis=0)
            tiny = ok & (area < TINY_AREA)
            if tiny.any():
                # levels so weak that the products reach subnormals: again with the heights
                # scaled by a power of two (exact; the centroid does not depend on it)
                cols = np.flatnonzero(tiny)
                vt = np.ascontiguousarray(v[:, cols])
                area[cols], moment[cols] = form.area_moment(vt, None, defuzz.level_scale(vt))
            return self.mid + np.divide(moment, area, out=np.zeros_like(area), where=ok), ok
        return self.sampled(firing, ws)

    def sampled(self, firing: Array, ws: defuzz.Workspace) -> tuple[Array, Array]:
        """Aggregate on the samples and defuzzify, ``block`` points at a time, in scratch
        buffers of (resolution × block) that stay in cache and are reused between blocks."""
        n = firing.shape[1]
        if self.kind == "max":
            v = self.levels(firing, "max", ws)
        elif self.kind == "sum-prod":
            v = self.levels(firing, "sum", ws)
        else:
            v = firing
        if n <= self.block:
            return self.defuzz(self.x, self.aggregate(v, ws), ws)
        value = ws(self, "value", (n,))
        ok = ws(self, "ok", (n,), bool)
        size = -(-n // -(-n // self.block))  # equal blocks: 2048 → 2 × 1024, not 1297 + 751
        for s in range(0, n, size):
            e = min(n, s + size)
            value[s:e], ok[s:e] = self.defuzz(self.x, self.aggregate(v[:, s:e], ws), ws)
        return value, ok

    def aggregate(self, v: Array, ws: defuzz.Workspace) -> Array:
        """The sampled aggregate (R, N): S_r I(w_r, μ_{t_r}(x_k)), from the per-term max levels
        (kind "max"), the per-term summed firing ("sum-prod") or the rules' firing ("rules")."""
        n = v.shape[1]
        shape = (self.samples.shape[1], n)
        mu = ws(self, "mu", shape)
        cols = self.columns
        if self.kind == "sum-prod":
            # Σ_r w_r μ_{t_r} = Σ_t (Σ_{r→t} w_r) μ_t: one matrix product
            return np.matmul(self.samples_t, v, out=mu)
        imp, ufunc = norms.TNORMS[self.impl], self.ufunc
        if self.kind == "max" and n <= SMALL:
            # a few points: all terms in one (P, R, N) call, then the max over them
            if len(self.present) == 0:
                mu[...] = 0.0
                return mu
            return np.max(imp(v[self.present][:, None, :], self.present_columns), axis=0, out=mu)
        if self.kind == "max":
            tmp = ws(self, "tmp", shape) if ufunc is not None else None
            for a, b in self.zero_runs:
                mu[a:b] = 0.0
            for t, a, b, direct in self.steps:
                if ufunc is not None:
                    if direct:
                        ufunc(cols[t, a:b], v[t], out=mu[a:b])
                    else:
                        ufunc(cols[t, a:b], v[t], out=tmp[a:b])
                        np.maximum(mu[a:b], tmp[a:b], out=mu[a:b])
                elif direct:
                    mu[a:b] = imp(v[t], cols[t, a:b])
                else:
                    np.maximum(mu[a:b], imp(v[t], cols[t, a:b]), out=mu[a:b])
            return mu
        mu[...] = 0.0
        if self.agg == "sum" and ufunc is not None:
            tmp = ws(self, "tmp", shape)
            for r, t, a, b in self.rule_steps:
                ufunc(cols[t, a:b], v[r], out=tmp[a:b])
                np.add(mu[a:b], tmp[a:b], out=mu[a:b])
            return mu
        agg = norms.AGGREGATIONS[self.agg]
        for r, t, a, b in self.rule_steps:
            mu[a:b] = agg(mu[a:b], imp(v[r], cols[t, a:b]))
        return mu


def _runs(flags: Array) -> list[tuple[int, int, bool]]:
    """Maximal runs of equal values: (start, end, value)."""
    if len(flags) == 0:
        return []
    cuts = np.flatnonzero(flags[1:] != flags[:-1]) + 1
    edges = [0, *cuts.tolist(), len(flags)]
    return [(a, b, bool(flags[a])) for a, b in zip(edges[:-1], edges[1:])]


class Engine:
    """Evaluate one system on batches of points (see the module docstring for the semantics).

    ``resolution`` overrides every output's resolution (``"exact"``, a number of samples, or None
    to keep the file's); ``grid`` picks the sample points (``"linspace"``, MATLAB's and the
    language's, or ``"midpoint"``, pyfuzzylite's) — both for cross-checks against other tools.
    """

    def __init__(self, system: System, *, resolution: int | Literal["exact"] | None = None,
                 grid: str = "linspace") -> None:
        if grid not in ("linspace", "midpoint"):
            raise ValueError(f"grid must be 'linspace' or 'midpoint', not {grid!r}")
        self.system = system
        self._local = threading.local()
        self.ir = ir = lower(system)
        self.input_names = ir.input_names
        self._specs = tuple(InputSpec(v.name, v.low, v.high, bool(i.clamp),
                                      warns_when_clamped(system, v))
                            for v, i in zip(system.inputs, ir.inputs))
        self.output_names = ir.output_names
        self.inputs = [_InputPlan(ir, i) for i in range(ir.n_inputs)]
        self.outputs = []
        for o, out in enumerate(ir.outputs):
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
            self.outputs.append(_OutputPlan(ir, o, out, exact and not out.sugeno, n, grid))
        self._weights = None if np.all(ir.weights == 1.0) else ir.weights[:, None]
        # rows of each input's degree table that each and/or rule reads (ones/zeros = not tested)
        self._groups = []
        for kind, tnorm in ((AND, True), (OR, False)):
            idx = np.nonzero(ir.kind == kind)[0]
            if len(idx) == 0:
                continue
            gathers = []
            for i, plan in enumerate(self.inputs):
                col = ir.terms[idx, i]
                if np.all(col < 0):
                    continue  # this input is tested by none of these rules
                ident = plan.one if tnorm else plan.zero
                rows = [plan.row(int(t), int(c)) if t >= 0 else ident
                        for t, c in zip(col, ir.chains[idx, i])]
                gathers.append((i, np.array(rows, dtype=np.intp)))
            norm = norms.TNORMS[ir.and_] if tnorm else norms.SNORMS[ir.or_]
            norm = _UFUNCS.get(norm, norm)  # min/max/prod run in place on the hot path
            self._groups.append((idx, gathers, norm, len(idx) == ir.n_rules, tnorm))
        self._programs = [r for r in range(ir.n_rules) if ir.kind[r] == PROGRAM]

    # -- public API ------------------------------------------------------------------------------

    def evaluate(self, inputs: Mapping[str, Any], *, firing: bool = False) -> Any:
        """Outputs at the given points: dict name → array (input shape), or float for scalars.

        With ``firing=True`` an ``Evaluation``: the same mapping plus ``firing`` (…, n_rules) and
        ``fallback`` (where no rule fired).

        ``inputs`` may also be an (N, M) array, one row per point and one column per input in
        declaration order (as MATLAB's ``evalfis``): the result is then an (N, K) array, one
        column per output (``output_names``); a 1-D array of M numbers gives K numbers. With
        ``firing=True`` a matrix gives the ``Evaluation`` of the mapping form."""
        matrix = matrix_inputs(inputs, self.input_names, self.system.name, self._input_error)
        if matrix is not None:
            res = self.evaluate(matrix[0], firing=firing)
            return res if firing else matrix_outputs(res, self.output_names, matrix[1])
        X, shape, scalar = self._read_inputs(inputs)
        if scalar:
            return self._evaluate_point(X, firing)
        n = X.shape[1]
        values = {o.name: np.empty(n) for o in self.outputs}
        valid = {o.name: np.empty(n, dtype=bool) for o in self.outputs}
        fire_all = np.empty((n, self.ir.n_rules)) if firing else None
        ws = self._workspace()
        for s in range(0, max(n, 1), CHUNK):
            e = min(n, s + CHUNK)
            if e <= s:
                break
            Xb = X[:, s:e]
            w = self._firing(Xb, ws)
            self._check_finite(w, Xb)
            if fire_all is not None:
                fire_all[s:e] = w.T
            for plan in self.outputs:
                v, ok = plan.evaluate(w, Xb, ws)
                values[plan.name][s:e] = v
                valid[plan.name][s:e] = ok
        result: dict[str, Any] = {}
        fallback: dict[str, Any] = {}
        for plan in self.outputs:
            ok = valid[plan.name]
            bad = ok & ~np.isfinite(values[plan.name])
            if bad.any():
                k = int(np.argmax(bad))
                raise self._numerical(f"output '{plan.name}' is {float(values[plan.name][k])!r}",
                                      X[:, k])
            v = np.where(ok, values[plan.name], plan.out.fallback)
            result[plan.name] = float(v[0]) if scalar else v.reshape(shape)
            fallback[plan.name] = bool(~ok[0]) if scalar else (~ok).reshape(shape)
        if not firing:
            return result
        assert fire_all is not None
        fire = fire_all[0] if scalar else fire_all.reshape(shape + (self.ir.n_rules,))
        return Evaluation(result, fire, fallback)

    def sampled_aggregate(self, inputs: Mapping[str, Any], output: str) -> tuple[Array, Array]:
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

    def firing(self, inputs: Mapping[str, Any]) -> Array:
        """Firing strength of every rule, shape (*input_shape, n_rules)."""
        return self.evaluate(inputs, firing=True).firing

    # -- internals ------------------------------------------------------------------------------

    def _evaluate_point(self, X: Array, firing: bool) -> Any:
        """``evaluate`` for one point (all-scalar input), without the batch bookkeeping."""
        ws = self._workspace()
        w = self._firing(X, ws)
        self._check_finite(w, X)
        result: dict[str, Any] = {}
        fallback: dict[str, Any] = {}
        for plan in self.outputs:
            v, ok = plan.evaluate(w, X, ws)
            value = float(v[0])
            good = bool(ok[0])
            if good and not math.isfinite(value):
                raise self._numerical(f"output '{plan.name}' is {value!r}", X[:, 0])
            result[plan.name] = value if good else float(plan.out.fallback)
            fallback[plan.name] = not good
        if not firing:
            return result
        return Evaluation(result, w[:, 0].copy(), fallback)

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
        ws = getattr(self._local, "ws", None)
        if ws is None or len(ws) > 256:  # many distinct batch sizes: start afresh
            ws = self._local.ws = defuzz.Workspace()
        return ws

    def _error(self, message: str, span: Any = None, hint: str | None = None) -> FuzzyValueError:
        return FuzzyValueError(message, span or self.system.name_span, path=self.system.path,
                               hint=hint)

    def _read_inputs(self, inputs: Mapping[str, Any]) -> tuple[Array, tuple[int, ...], bool]:
        check_names(inputs, self.input_names, self.system.name, self._input_error)
        values = [inputs[name] for name in self.input_names]
        if all(isinstance(v, (float, int)) for v in values):  # one point of plain numbers
            return read_point(values, self._specs, self._input_error), (), True
        return read_arrays(inputs, self._specs, self._input_error)

    def _input_error(self, message: str, i: int | None, hint: str | None) -> FuzzyValueError:
        # an error about one input points at its declaration, others at the system's name
        span = self.system.inputs[i].span if i is not None else None
        return self._error(message, span, hint)

    def _firing(self, X: Array, ws: defuzz.Workspace | None = None) -> Array:
        """(n_rules, N) firing strengths (weights applied)."""
        ws = defuzz.Workspace() if ws is None else ws
        n = X.shape[1]
        rows = [plan.rows(X[i], ws) for i, plan in enumerate(self.inputs)]
        w: Array | None = None
        for k, (idx, gathers, norm, everything, tnorm) in enumerate(self._groups):
            shape = (len(idx), n)
            acc = ws(self, f"acc{k}", shape)
            if gathers:
                np.take(rows[gathers[0][0]], gathers[0][1], axis=0, out=acc, mode="clip")
                tmp = ws(self, "tmp", shape)
                for i, g in gathers[1:]:
                    np.take(rows[i], g, axis=0, out=tmp, mode="clip")
                    if isinstance(norm, np.ufunc):
                        norm(acc, tmp, out=acc)
                    else:
                        acc[...] = norm(acc, tmp)
            else:
                acc[...] = 1.0 if tnorm else 0.0
            if everything:
                w = acc
            else:
                if w is None:
                    w = ws(self, "w", (self.ir.n_rules, n))
                    w[...] = 0.0
                w[idx] = acc
        if w is None:
            w = ws(self, "w", (self.ir.n_rules, n))
            w[...] = 0.0
        for r in self._programs:
            w[r] = self._run_program(r, rows, n)
        if self._weights is not None:
            w *= self._weights
        return w

    def _run_program(self, r: int, rows: list[Array], n: int) -> Array:
        """Interpret rule r's postfix program (general and/or/not antecedents)."""
        stack: list[Array] = []
        tnorm, snorm = norms.TNORMS[self.ir.and_], norms.SNORMS[self.ir.or_]
        for op, a, b, c in self.ir.rule_program(r):
            if op == OP_LOAD:
                stack.append(rows[a][self.inputs[a].row(int(b), int(c))])
            elif op == OP_NOT:
                stack.append(1.0 - stack.pop())
            else:
                args = stack[-a:]
                del stack[-a:]
                stack.append(norms.fold(tnorm if op == OP_AND else snorm, args))
        return stack[0] if stack else np.zeros(n)


def evaluate(system: System, inputs: Mapping[str, Any], **options: Any) -> Any:
    """``Engine(system).evaluate(inputs, **options)`` with the engine cached on the system."""
    return system.evaluate(inputs, **options)


__all__ = ["Engine", "Evaluation", "NumericalError", "evaluate"]
