"""The built-in controllers in batched form: state arrays over the live runs.

Each class is the array version of its one-run counterpart in ``controllers.py`` /
``fuzzy_controllers.py`` (same parameters, same equations, same order of operations), so the
one-run classes stay the readable reference and a test checks the two agree step by step.
One step of N robots is one rule-base call on N points.

Rule bases are called through :func:`evaluate_rows`: a lookup table's array path gives the
same value for a point whatever the batch (checked in the tests), the engine's does not (its
sampled centroid sums in a batch-dependent order, a few ulp), so engine-backed bases are
called one point at a time to keep a run's numbers independent of its batch.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Mapping

import numpy as np
import numpy.typing as npt

from .batch import BatchController, BatchObservation, ScalarBatch, wrap
from .controllers import CONTROLLERS, PIParams, make_controller
from .fuzzy_controllers import (
    ANGULAR_POINTS,
    AVOID_SENSORS,
    BEST_DEFAULTS,
    AvoidanceParams,
    FuzzyPIParams,
    RuleBase,
    StraightParams,
    TwoFuzzyPIParams,
    _AVOID_INDEX,
    load_rule_base,
)
from .robot import RobotParams

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
Out = tuple[FloatArray, FloatArray, FloatArray, npt.NDArray[np.int64]]


def evaluate_rows(rb: RuleBase, inputs: Mapping[str, FloatArray]) -> dict[str, FloatArray]:
    """Evaluate a rule base on arrays, batch-independently (see module docstring)."""
    from ..model import System

    if isinstance(rb, System):
        n = len(next(iter(inputs.values())))
        rows = [rb.evaluate({k: v[i:i + 1] for k, v in inputs.items()}) for i in range(n)]
        return {k: np.concatenate([np.asarray(r[k], dtype=float).reshape(1) for r in rows]) for k in rows[0]} \
            if rows else {}
    out = rb.evaluate(dict(inputs))
    return {k: np.asarray(v, dtype=float).reshape(-1) for k, v in out.items()}


def _to_robot(vx: FloatArray, vy: FloatArray, phi: FloatArray) -> tuple[FloatArray, FloatArray]:
    c, s = np.cos(phi), np.sin(phi)
    return c * vx + s * vy, -s * vx + c * vy


def _errors(obs: BatchObservation) -> tuple[FloatArray, FloatArray, FloatArray]:
    return obs.x - obs.target_x, obs.y - obs.target_y, wrap(obs.phi - obs.target_phi)


class _State:
    """Named state arrays over the runs; ``keep`` compresses all of them at once."""

    _fields: tuple[str, ...] = ()

    def keep(self, mask: BoolArray) -> None:
        for f in self._fields:
            setattr(self, f, getattr(self, f)[mask])


# ------------------------------------------------------------------ classical PI
class BatchPI(_State):
    """:class:`~fuzzydsl.sim.controllers.PIController` for n runs."""

    _fields = ("sum",)

    def __init__(self, p: PIParams) -> None:
        self.p = p
        self.sum = np.zeros((0, 3))

    def reset(self, n: int) -> None:
        self.sum = np.zeros((n, 3))

    def __call__(self, obs: BatchObservation) -> Out:
        ex, ey, ephi = _errors(obs)
        kp, ki, T = self.p.kp, self.p.ki, obs.dt
        s = self.sum
        sx, sy, sp = s[:, 0] + ex, s[:, 1] + ey, s[:, 2] + ephi
        vx_w = -(kp[0] * ex + ki[0] * T * sx)
        vy_w = -(kp[1] * ey + ki[1] * T * sy)
        w = -(kp[2] * ephi + ki[2] * T * sp)
        n = np.hypot(vx_w, vy_w)
        sat = n > self.p.v_max
        f = np.where(sat, self.p.v_max / np.where(sat, n, 1.0), 1.0)
        vx_w, vy_w = np.where(sat, vx_w * f, vx_w), np.where(sat, vy_w * f, vy_w)
        s[:, 0] = np.where(sat, s[:, 0], sx)
        s[:, 1] = np.where(sat, s[:, 1], sy)
        wsat = np.abs(w) > self.p.omega_max
        w = np.where(wsat, np.copysign(self.p.omega_max, w), w)
        s[:, 2] = np.where(wsat, s[:, 2], sp)
        vx, vy = _to_robot(vx_w, vy_w, obs.phi)
        return vx, vy, w, np.zeros(obs.n, dtype=np.int64)


# ------------------------------------------------------------------ tuned PI axis
class BatchTunedPI(_State):
    """:class:`~fuzzydsl.sim.fuzzy_controllers.TunedPI` for n runs (eqs. (7)–(9))."""

    _fields = ("integral", "prev", "has_prev", "tent")

    def __init__(self, kp0: float, ki0: float, e_scale: float, ed_scale: float) -> None:
        self.kp0, self.ki0, self.e_scale, self.ed_scale = kp0, ki0, e_scale, ed_scale
        self.reset(0)

    def reset(self, n: int) -> None:
        self.integral = np.zeros(n)
        self.prev = np.zeros(n)
        self.has_prev = np.zeros(n, dtype=bool)
        self.tent = np.zeros(n)

    def rate(self, e: FloatArray, dt: float) -> FloatArray:
        return np.where(self.has_prev, (e - self.prev) / dt, 0.0)

    def output(self, e: FloatArray, dt: float, dkp: FloatArray, dki: FloatArray) -> FloatArray:
        kp = np.maximum(self.kp0 + dkp, 0.0)
        ki = np.maximum(self.ki0 + dki, 0.0)
        self.tent = self.integral + ki * dt * e
        self.prev = e
        self.has_prev = np.ones_like(self.has_prev)
        return kp * e + self.tent

    def commit(self, ok: BoolArray) -> None:
        self.integral = np.where(ok, self.tent, self.integral)


def _tune(tuner: RuleBase, e: FloatArray, ed: FloatArray) -> tuple[FloatArray, FloatArray]:
    out = evaluate_rows(tuner, {"e": np.clip(e, -1.0, 1.0), "ed": np.clip(ed, -1.0, 1.0)})
    return out["dKp"], out["dKi"]


# ------------------------------------------------------------------ section 3
class BatchFuzzyPI(_State):
    """:class:`~fuzzydsl.sim.fuzzy_controllers.FuzzyPI` for n runs."""

    _fields = ("hold", "hist")

    def __init__(self, p: FuzzyPIParams, tuner: RuleBase | None = None) -> None:
        self.p = p
        self.tuner = tuner if tuner is not None else load_rule_base(p.tuner, p.backend)
        self.axes = [BatchTunedPI(p.kp0[i], p.ki0[i], p.e_scale[i], p.ed_scale[i]) for i in range(3)]
        self.reset(0)

    def reset(self, n: int) -> None:
        for a in self.axes:
            a.reset(n)
        self.hold = np.zeros(n, dtype=bool)
        self.hist = np.zeros((n, 1))

    def keep(self, mask: BoolArray) -> None:
        super().keep(mask)
        for a in self.axes:
            a.keep(mask)

    def _axis(self, i: int, e: FloatArray, dt: float) -> FloatArray:
        a = self.axes[i]
        dkp, dki = _tune(self.tuner, e / a.e_scale, a.rate(e, dt) / a.ed_scale)
        return -a.output(e, dt, dkp, dki)

    def linear(self, obs: BatchObservation) -> tuple[FloatArray, FloatArray]:
        ex, ey, _ = _errors(obs)
        vx, vy = self._axis(0, ex, obs.dt), self._axis(1, ey, obs.dt)
        n = np.hypot(vx, vy)
        sat = n > self.p.v_max
        vx = np.where(sat, vx * self.p.v_max / np.where(sat, n, 1.0), vx)
        vy = np.where(sat, vy * self.p.v_max / np.where(sat, n, 1.0), vy)
        ok = ~sat & ~self.hold
        self.axes[0].commit(ok)
        self.axes[1].commit(ok)
        return vx, vy

    def angular(self, obs: BatchObservation) -> FloatArray:
        w = self._axis(2, _errors(obs)[2], obs.dt)
        sat = np.abs(w) > self.p.omega_max
        self.axes[2].commit(~sat & ~self.hold)
        return np.clip(w, -self.p.omega_max, self.p.omega_max)

    def to_robot(self, vx_w: FloatArray, vy_w: FloatArray, obs: BatchObservation) -> tuple[FloatArray, FloatArray]:
        c = self.p.coupling
        if c == "robot":
            return vx_w, vy_w
        if c == "world":
            return _to_robot(vx_w, vy_w, obs.phi)
        lag = int(round(self.p.lag / obs.dt))
        if self.hist.shape[1] != lag + 1:
            self.hist = np.zeros((obs.n, lag + 1))
        self.hist[:, obs.k % (lag + 1)] = obs.phi
        old = self.hist[:, max(0, obs.k - lag) % (lag + 1)]
        return _to_robot(vx_w, vy_w, old)

    def __call__(self, obs: BatchObservation) -> Out:
        vx_w, vy_w = self.linear(obs)
        w = self.angular(obs)
        vx, vy = self.to_robot(vx_w, vy_w, obs)
        return vx, vy, w, np.zeros(obs.n, dtype=np.int64)


# ------------------------------------------------------------------ section 4
class BatchAngularTuner(_State):
    """:class:`~fuzzydsl.sim.fuzzy_controllers.AngularTuner` for n runs."""

    _fields = ("hold",)

    def __init__(self, rb: RuleBase, kp0: float, ki0: float, omega_max: float) -> None:
        self.rb, self.omega_max = rb, omega_max
        self.pi = BatchTunedPI(kp0, ki0, math.pi, omega_max)
        self.reset(0)

    def reset(self, n: int) -> None:
        self.pi.reset(n)
        self.hold = np.zeros(n, dtype=bool)

    def keep(self, mask: BoolArray) -> None:
        super().keep(mask)
        self.pi.keep(mask)

    def step(self, e: FloatArray, d_norm: FloatArray, dt: float, feedforward: FloatArray | float = 0.0) -> FloatArray:
        pi = self.pi
        out = evaluate_rows(self.rb, {"e": np.clip(e / math.pi, -1.0, 1.0),
                                      "de": np.clip(pi.rate(e, dt) / self.omega_max, -1.0, 1.0),
                                      "d": np.minimum(np.maximum(d_norm, 0.0), 1.0)})
        w = feedforward - pi.output(e, dt, out["KpW"], out["KiW"])
        sat = np.abs(w) > self.omega_max
        pi.commit(~sat & ~self.hold)
        return np.maximum(-self.omega_max, np.minimum(self.omega_max, w))


class BatchTwoFuzzyPI(BatchFuzzyPI):
    """:class:`~fuzzydsl.sim.fuzzy_controllers.TwoFuzzyPI` for n runs."""

    _fields = ("hold", "hist", "d0")

    def __init__(self, p: TwoFuzzyPIParams, tuner: RuleBase | None = None, angular: RuleBase | None = None) -> None:
        rb = angular if angular is not None else load_rule_base(p.angular, p.backend, ANGULAR_POINTS)
        self.ang = BatchAngularTuner(rb, p.kp0_omega, p.ki0_omega, p.omega_max)
        super().__init__(p, tuner)
        self.p: TwoFuzzyPIParams = p

    def reset(self, n: int) -> None:
        super().reset(n)
        self.ang.reset(n)
        self.d0 = np.full(n, np.nan)

    def keep(self, mask: BoolArray) -> None:
        super().keep(mask)
        self.ang.keep(mask)

    def angular(self, obs: BatchObservation) -> FloatArray:
        dist = obs.distance
        unset = np.isnan(self.d0)
        if unset.any():
            first = self.p.d_scale if self.p.d_scale else np.maximum(dist, 1e-6)
            self.d0 = np.where(unset, first, self.d0)
        self.ang.hold = self.hold
        return self.ang.step(_errors(obs)[2], dist / self.d0, obs.dt)


# ------------------------------------------------------------------ ours: straight line
class BatchStraight(_State):
    """:class:`~fuzzydsl.sim.fuzzy_controllers.StraightLine` for n runs."""

    _fields = ("hold", "h0", "d0", "started", "progress")

    def __init__(self, p: StraightParams, tuner: RuleBase | None = None, angular: RuleBase | None = None) -> None:
        self.p = p
        self.tuner = tuner if tuner is not None else load_rule_base(p.tuner, p.backend)
        rb = angular if angular is not None else load_rule_base(p.angular, p.backend, ANGULAR_POINTS)
        self.lin = BatchTunedPI(p.kp0, p.ki0, p.e_scale, p.v_max)
        self.ang = BatchAngularTuner(rb, p.kp0_omega, p.ki0_omega, p.omega_max)
        self.reset(0)

    def reset(self, n: int) -> None:
        self.lin.reset(n)
        self.ang.reset(n)
        self.hold = np.zeros(n, dtype=bool)
        self.h0 = np.zeros(n)
        self.d0 = np.zeros(n)
        self.started = np.zeros(n, dtype=bool)
        self.progress = np.zeros(n)

    def keep(self, mask: BoolArray) -> None:
        super().keep(mask)
        self.lin.keep(mask)
        self.ang.keep(mask)

    def reference(self, obs: BatchObservation, d: FloatArray) -> tuple[FloatArray, FloatArray]:
        new = ~self.started
        if new.any():
            self.h0 = np.where(new, obs.phi, self.h0)
            self.d0 = np.where(new, d, self.d0)
            self.started = np.ones_like(self.started)
        h0, d0 = self.h0, self.d0
        tiny = d0 < 1e-3
        safe_d0 = np.where(tiny, 1.0, d0)
        self.progress = np.where(tiny, self.progress,
                                 np.maximum(self.progress, np.minimum(1.0, 1.0 - d / safe_d0)))
        p1 = self.p.turn_from
        f = max(self.p.finish, p1 + 1e-3)
        dphi = wrap(obs.target_phi - h0)
        p = self.progress
        done, before = p >= f, p <= p1
        ref = np.where(done, obs.target_phi, np.where(before, h0, h0 + dphi * (p - p1) / (f - p1)))
        slope = np.where(done | before, 0.0, dphi / ((f - p1) * safe_d0))
        return np.where(tiny, obs.target_phi, ref), np.where(tiny, 0.0, slope)

    def __call__(self, obs: BatchObservation) -> Out:
        d = obs.distance
        e = -d
        dkp, dki = _tune(self.tuner, e / self.p.e_scale, self.lin.rate(e, obs.dt) / self.p.v_max)
        s = -self.lin.output(e, obs.dt, dkp, dki)
        sat = (s > self.p.v_max) | (s < 0.0)
        s = np.minimum(np.maximum(s, 0.0), self.p.v_max)
        self.lin.commit(~sat & ~self.hold)

        phi_ref, slope = self.reference(obs, d)
        self.ang.hold = self.hold
        d_norm = np.where(self.d0 > 0, d / np.where(self.d0 > 0, self.d0, 1.0), 0.0)
        w = self.ang.step(wrap(obs.phi - phi_ref), d_norm, obs.dt, feedforward=slope * s)
        far = d > 1e-9
        safe = np.where(far, d, 1.0)
        ux = np.where(far, (obs.target_x - obs.x) / safe, 0.0)
        uy = np.where(far, (obs.target_y - obs.y) / safe, 0.0)
        vx, vy = _to_robot(s * ux, s * uy, obs.phi + w * obs.dt)
        return vx, vy, w, np.zeros(obs.n, dtype=np.int64)


# ------------------------------------------------------------------ section 5
class BatchAvoidance(_State):
    """:class:`~fuzzydsl.sim.fuzzy_controllers.Avoidance` for n runs."""

    _fields = ("w", "shift")

    def __init__(self, p: AvoidanceParams, goal: BatchController, rules: RuleBase | None = None) -> None:
        self.p, self.goal = p, goal
        self.rules = rules if rules is not None else load_rule_base(p.rules, p.backend, None)
        self.reset_state(0)

    def reset_state(self, n: int) -> None:
        self.w = np.zeros(n)
        self.shift = np.zeros(n, dtype=np.int64)

    def reset(self, n: int) -> None:
        self.goal.reset(n)
        self.reset_state(n)

    def keep(self, mask: BoolArray) -> None:
        super().keep(mask)
        self.goal.keep(mask)

    def _update_shift(self, vx: FloatArray, vy: FloatArray, where: BoolArray) -> None:
        move = where & (np.hypot(vx, vy) >= 1e-3)
        beta = np.degrees(np.arctan2(vy, vx))
        off = np.abs(wrap(np.radians(beta - 40.0 * self.shift))) > math.radians(25.0)
        new = np.round(beta / 40.0).astype(np.int64) % 9
        self.shift = np.where(move & off, new, self.shift)

    def weight(self, ir: FloatArray, dt: float) -> FloatArray:
        rows = np.arange(ir.shape[0])
        v = np.max(np.stack([ir[rows, (i + self.shift) % 9] for i in _AVOID_INDEX], axis=1), axis=1)
        if not self.p.blend:
            return np.where(v > self.p.threshold, 1.0, 0.0)
        lo, hi = self.p.blend_from, self.p.threshold
        x = np.minimum(np.maximum((v - lo) / (hi - lo), 0.0), 1.0) if hi > lo else (v > hi).astype(float)
        target = x * x * (3.0 - 2.0 * x)
        return np.maximum(target, self.w - self.p.release * dt)

    def __call__(self, obs: BatchObservation) -> Out:
        self.w = w = self.weight(obs.ir, obs.dt)
        active = w > 0.0
        if hasattr(self.goal, "hold"):
            self.goal.hold = active  # type: ignore[attr-defined]
        gx, gy, gw, _ = self.goal(obs)
        if self.p.travel_frame:
            self._update_shift(gx, gy, ~active)
        if not active.any():
            return gx, gy, gw, np.zeros(obs.n, dtype=np.int64)
        j = np.flatnonzero(active)
        k = self.shift[j]
        ir = obs.ir[j]
        rows = np.arange(j.shape[0])
        out = evaluate_rows(self.rules, {name: ir[rows, (i + k) % 9] for name, i in zip(AVOID_SENSORS, _AVOID_INDEX)})
        ax, ay, aw = out["Vxob"], out["Vyob"], out["Omegaob"]
        turn = k != 0
        c, s = np.cos(np.radians(40.0 * k)), np.sin(np.radians(40.0 * k))
        ax, ay = np.where(turn, c * ax - s * ay, ax), np.where(turn, s * ax + c * ay, ay)
        wj = w[j]
        vx, vy, om = gx.copy(), gy.copy(), gw.copy()
        vx[j] = (1.0 - wj) * gx[j] + wj * ax
        vy[j] = (1.0 - wj) * gy[j] + wj * ay
        om[j] = (1.0 - wj) * gw[j] + wj * aw
        mode = active.astype(np.int64)
        return vx, vy, om, mode


# ------------------------------------------------------------------ registry
BatchFactory = Callable[[Mapping[str, Any], RobotParams], BatchController]
BATCH_CONTROLLERS: dict[str, BatchFactory] = {}


def _register(name: str) -> Callable[[BatchFactory], BatchFactory]:
    def deco(f: BatchFactory) -> BatchFactory:
        BATCH_CONTROLLERS[name] = f
        return f
    return deco


@_register("pi")
def _pi(params: Mapping[str, Any], robot: RobotParams) -> BatchController:
    return BatchPI(PIParams.model_validate(dict(params)))


@_register("fuzzy_pi")
def _fuzzy_pi(params: Mapping[str, Any], robot: RobotParams) -> BatchController:
    return BatchFuzzyPI(FuzzyPIParams.model_validate(dict(params)))


@_register("two_fuzzy_pi")
def _two_fuzzy_pi(params: Mapping[str, Any], robot: RobotParams) -> BatchController:
    return BatchTwoFuzzyPI(TwoFuzzyPIParams.model_validate(dict(params)))


@_register("straight")
def _straight(params: Mapping[str, Any], robot: RobotParams) -> BatchController:
    return BatchStraight(StraightParams.model_validate(dict(params)))


@_register("avoidance")
def _avoidance(params: Mapping[str, Any], robot: RobotParams) -> BatchController:
    p = AvoidanceParams.model_validate(dict(params))
    if p.goal in ("avoidance", "best"):
        raise ValueError(f"goal controller {p.goal!r} already avoids obstacles")
    return BatchAvoidance(p, make_batch_controller(p.goal, p.goal_params, robot))


@_register("best")
def _best(params: Mapping[str, Any], robot: RobotParams) -> BatchController:
    merged = {**BEST_DEFAULTS, **dict(params)}
    merged["goal_params"] = {**BEST_DEFAULTS["goal_params"], **dict(params).get("goal_params", {})}
    return _avoidance(merged, robot)


def make_batch_controller(name: str, params: Mapping[str, Any] | None = None,
                          robot: RobotParams | None = None) -> BatchController:
    """The batched form of a registered controller; a controller registered only in its one-run
    form (``register_controller``) is wrapped in :class:`ScalarBatch`. Raises like
    :func:`make_controller` (KeyError, ValidationError, ValueError)."""
    robot = robot or RobotParams()
    params = dict(params or {})
    if name in BATCH_CONTROLLERS and CONTROLLERS.get(name) is not None and _builtin(name):
        return BATCH_CONTROLLERS[name](params, robot)
    make_controller(name, params, robot)  # validates now, raising the user's error here
    return ScalarBatch(lambda: make_controller(name, params, robot))


def _builtin(name: str) -> bool:
    """Still the project's own factory (a user may not re-register a name, but be safe)."""
    f = CONTROLLERS[name]
    return f.__module__ in ("fuzzydsl.sim.controllers", "fuzzydsl.sim.fuzzy_controllers", "fuzzydsl.sim.rule_nav")
