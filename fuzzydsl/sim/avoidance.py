"""Section 5 of the paper: a goal controller handing over to ``rules/avoidance.fz`` near
obstacles (``avoidance``), and ``best_geometric`` (``best`` before issue 15): ``straight`` inside
blended avoidance. One-run and batched. Today's ``best`` is :mod:`~fuzzydsl.sim.rule_nav`."""

from __future__ import annotations

import math
from typing import Any, Literal, Mapping

import numpy as np
from pydantic import Field, field_validator

from .batch_api import BatchObservation, BoolArray, FloatArray, Out, State, errors, to_robot
from .runs import wrap
from .controllers import Command, Controller, Observation, Triple, register_controller, triple
from .params import Params
from .registry import register_batch_controller
from .robot import RobotParams, world_to_robot, wrap_angle
from .rulebases import ANGULAR_POINTS, Backend, RuleBase, evaluate_rows, load_rule_base
from .tuned_pi import AngularTuner, BatchAngularTuner, BatchTunedPI, TunedPI, tune, tune_rows
from .controllers import make_controller
from .registry import make_batch_controller
from .batch_api import BatchController


#: IR sensors the paper uses (RobotinoView numbering) and their array indices.
AVOID_SENSORS = ("IR1", "IR2", "IR3", "IR8", "IR9")
_AVOID_INDEX = (0, 1, 2, 7, 8)


class AvoidanceParams(Params):
    """Parameters of :class:`Avoidance`.

    threshold 0.7 V is the paper's rule (≈ 19 cm on the Sharp curve). With ``blend`` the
    avoidance weight is w = smoothstep((V − blend_from)/(threshold − blend_from)) of the
    highest of the five voltages — 0 while every sensor is Far (0.5 V, ≈ 26 cm), 1 at the
    threshold — and it falls back at most ``release`` per second, so the hand-back to the
    goal controller is gradual. Without ``blend`` the switch is the paper's hard one.

    travel_frame: the paper's base assumes the robot drives forward, so its five sensors
    look ahead. A holonomic robot that rotates while it drives moves up to ~90° off its
    heading, where those five sensors are blind (a sideways approach to an obstacle at
    −110° is seen by none of them). With ``travel_frame`` the base reads the five sensors
    centred on the direction of travel (the ring shifted by k = round(β/40°), β the goal
    command's direction in the robot frame; k is held while avoiding and changes only past
    a 25° hysteresis) and its (Vxob, Vyob) are turned back by k·40° into the robot frame.
    """

    goal: str = "two_fuzzy_pi"
    goal_params: dict[str, Any] = Field(default_factory=dict)
    rules: str = "avoidance.fz"
    backend: Literal["engine", "lut", "native"] = "engine"
    threshold: float = Field(default=0.7, gt=0)
    blend: bool = False
    blend_from: float = Field(default=0.5, ge=0)
    release: float = Field(default=1.0, gt=0)
    travel_frame: bool = False


class Avoidance:
    """Section 5: a goal controller, overridden by ``rules/avoidance.fz`` near obstacles.

    Each step the goal controller runs (so its error history stays current) with its
    integrators held while avoidance has any weight; the avoidance base maps the voltages of
    IR1, IR2, IR3, IR8, IR9 to robot-frame (Vxob, Vyob, Ωob). Command = (1 − w)·goal +
    w·avoid, with w ∈ {0, 1} (paper: any sensor above 0.7 V) or blended (see
    :class:`AvoidanceParams`). ``mode`` is 1 while w > 0.
    """

    def __init__(self, p: AvoidanceParams, goal: Controller, rules: RuleBase | None = None) -> None:
        self.p, self.goal = p, goal
        # 5 inputs: the compiler's default grid (41 nodes per input would not fit)
        self.rules = rules if rules is not None else load_rule_base(p.rules, p.backend, None)
        self.w = 0.0
        self.shift = 0

    @classmethod
    def from_params(cls, params: Mapping[str, Any], robot: RobotParams) -> Avoidance:
        p = AvoidanceParams.model_validate(dict(params))
        if p.goal in ("avoidance", "best", "best_geometric", "rules_best"):
            raise ValueError(f"goal controller {p.goal!r} already avoids obstacles")
        return cls(p, make_controller(p.goal, p.goal_params, robot))

    def reset(self) -> None:
        self.goal.reset()
        self.w = 0.0
        self.shift = 0

    def _update_shift(self, vx: float, vy: float) -> None:
        """Sensor-ring shift k for the travel direction of the goal command (hysteresis 25°)."""
        if math.hypot(vx, vy) < 1e-3:
            return
        beta = math.degrees(math.atan2(vy, vx))
        if abs(wrap_angle(math.radians(beta - 40.0 * self.shift))) > math.radians(25.0):
            self.shift = int(round(beta / 40.0)) % 9

    def weight(self, ir: np.ndarray, dt: float) -> float:
        v = max(float(ir[(i + self.shift) % 9]) for i in _AVOID_INDEX)
        if not self.p.blend:
            return 1.0 if v > self.p.threshold else 0.0
        lo, hi = self.p.blend_from, self.p.threshold
        x = min(max((v - lo) / (hi - lo), 0.0), 1.0) if hi > lo else float(v > hi)
        target = x * x * (3.0 - 2.0 * x)
        return max(target, self.w - self.p.release * dt)

    def __call__(self, obs: Observation) -> Command:
        self.w = w = self.weight(obs.ir, obs.dt)
        if hasattr(self.goal, "hold"):
            setattr(self.goal, "hold", w > 0.0)  # the goal's integrators pause while avoiding
        g = self.goal(obs)
        if w == 0.0:
            if self.p.travel_frame:
                self._update_shift(g[0], g[1])
            return Command(g[0], g[1], g[2], 0)
        k = self.shift
        out = self.rules.evaluate({name: float(obs.ir[(i + k) % 9]) for name, i in zip(AVOID_SENSORS, _AVOID_INDEX)})
        ax, ay = float(out["Vxob"]), float(out["Vyob"])
        if k:
            c, s = math.cos(math.radians(40.0 * k)), math.sin(math.radians(40.0 * k))
            ax, ay = c * ax - s * ay, s * ax + c * ay
        a = (ax, ay, float(out["Omegaob"]))
        vx, vy, om = ((1.0 - w) * gi + w * ai for gi, ai in zip(g[:3], a))
        return Command(vx, vy, om, 1)


class BatchAvoidance(State):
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
        return np.asarray(np.maximum(target, self.w - self.p.release * dt), dtype=np.float64)

    def __call__(self, obs: BatchObservation) -> Out:
        self.w = w = self.weight(obs.ir, obs.dt)
        active = w > 0.0
        if hasattr(self.goal, "hold"):
            setattr(self.goal, "hold", active)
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


#: Defaults of ``best_geometric``: the straight-line controller inside blended avoidance.
BEST_DEFAULTS: dict[str, Any] = {
    "goal": "straight",
    "goal_params": {"turn_from": 0.5},
    "blend": True,
    "blend_from": 0.45,
    "release": 3.0,
    "travel_frame": True,
}


def best_params(params: Mapping[str, Any]) -> dict[str, Any]:
    """``best_geometric``'s parameters: the user's over :data:`BEST_DEFAULTS` (goal_params merged too)."""
    merged = {**BEST_DEFAULTS, **dict(params)}
    merged["goal_params"] = {**BEST_DEFAULTS["goal_params"], **dict(params).get("goal_params", {})}
    return merged


def _avoidance_params(params: Mapping[str, Any]) -> AvoidanceParams:
    p = AvoidanceParams.model_validate(dict(params))
    if p.goal in ("avoidance", "best", "best_geometric", "rules_best"):
        raise ValueError(f"goal controller {p.goal!r} already avoids obstacles")
    return p


@register_controller("avoidance")
def _make_avoidance(params: Mapping[str, Any], robot: RobotParams) -> Controller:
    p = _avoidance_params(params)
    return Avoidance(p, make_controller(p.goal, p.goal_params, robot))


@register_batch_controller("avoidance")
def _batch_avoidance(params: Mapping[str, Any], robot: RobotParams) -> BatchController:
    p = _avoidance_params(params)
    return BatchAvoidance(p, make_batch_controller(p.goal, p.goal_params, robot))


@register_controller("best_geometric")
def _make_best(params: Mapping[str, Any], robot: RobotParams) -> Controller:
    return _make_avoidance(best_params(params), robot)


@register_batch_controller("best_geometric")
def _batch_best(params: Mapping[str, Any], robot: RobotParams) -> BatchController:
    return _batch_avoidance(best_params(params), robot)
