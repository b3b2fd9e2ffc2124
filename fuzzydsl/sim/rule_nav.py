"""``best`` (also ``rules_best``): a go-to-goal controller whose decisions come from ``.fz`` rule bases.

Speed from ``nav_speed.fz`` (distance to the goal, how far the heading lags its reference, and
k, how sharply the heading schedule turns per metre driven), turn rate from ``nav_heading.fz``
(that heading error and the distance), avoidance from the IR rule base ``avoidance.fz`` (the
:class:`~fuzzydsl.sim.avoidance.BatchAvoidance` wrapper of ``best_geometric``, same blending),
whose voltages are the sensors' own or, where larger, those of remembered hits
(:mod:`~fuzzydsl.sim.ir_memory`, ``memory`` points per run; 0 turns it off). What is left
outside the rules is geometry and sensing, not decisions:

* the robot drives along the straight line to the goal (world-frame direction, turned into the
  robot frame at the heading it will have after this period, so rotation does not bend the path);
* the heading reference turns from the start heading to the goal's between ``turn_from`` and
  ``finish`` of the progress along the line (the rotation spread over the path, paper
  section 4), with the reference's own rate added as feed-forward.

The rule bases are tuned by ``fuzzyc tune examples/tune/navigation.toml`` and committed in
``rules/``; ``ablate = true`` replaces both rule bases' outputs with constants (their value at
mid-course) to show what the rules contribute.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np
import numpy.typing as npt
from pydantic import BaseModel, ConfigDict, Field

from .avoidance import AvoidanceParams, BatchAvoidance
from .batch_api import BatchController, BatchObservation
from .ir_memory import BatchIRMemory
from .controllers import Command, Controller, Observation, register_controller
from .registry import register_batch_controller
from .robot import RobotParams
from .rulebases import evaluate_rows, load_rule_base
from .runs import wrap

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
Out = tuple[FloatArray, FloatArray, FloatArray, npt.NDArray[np.int64]]
#: Grid of the navigation rule bases' lookup tables (nodes per input, breakpoints included).
NAV_POINTS = 81
#: Saturation of the speed rules' k input (rad/m): the schedule's turn per metre driven.
K_MAX = 10.0


class RuleNavParams(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    speed: str = "nav_speed.fz"
    heading: str = "nav_heading.fz"
    backend: str = "grid"
    # the heading schedule as tuned by examples/tune/navigation.toml (its start: 0.05, 0.8)
    turn_from: float = Field(default=0.00119794, ge=0, le=1)
    finish: float = Field(default=0.935457, gt=0, le=1)
    v_max: float = Field(default=0.3, gt=0)
    omega_max: float = Field(default=1.0, gt=0)
    ablate: bool = False
    # remembered IR hits fill the sensors' blind wedges (sim/ir_memory.py); points per run
    memory: int = Field(default=48, ge=0, le=1000)


def _eval(rb: Any, inputs: Mapping[str, FloatArray], name: str) -> FloatArray:
    return evaluate_rows(rb, inputs)[name]


class BatchRuleNav:
    """The goal-seeking part for n runs; ``hold`` (set by the avoidance wrapper) is accepted and
    ignored: there is no integrator to freeze."""

    def __init__(self, p: RuleNavParams) -> None:
        self.p = p
        self.speed_rb = load_rule_base(p.speed, p.backend, NAV_POINTS)  # type: ignore[arg-type]
        self.heading_rb = load_rule_base(p.heading, p.backend, NAV_POINTS)  # type: ignore[arg-type]
        if p.ablate:
            mid = {"d": np.array([1.0]), "e": np.array([0.0])}
            self.v_const = float(_eval(self.speed_rb, {**mid, "k": np.array([0.0])}, "v")[0])
            self.w_const = float(_eval(self.heading_rb, mid, "w")[0])
        self.reset(0)

    def reset(self, n: int) -> None:
        self.hold = np.zeros(n, dtype=bool)
        self.h0 = np.zeros(n)
        self.d0 = np.zeros(n)
        self.started = np.zeros(n, dtype=bool)
        self.progress = np.zeros(n)

    def keep(self, mask: BoolArray) -> None:
        for f in ("hold", "h0", "d0", "started", "progress"):
            setattr(self, f, getattr(self, f)[mask])

    def reference(self, obs: BatchObservation, d: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Heading reference and its rate per metre of progress (0 outside the turning stretch)."""
        new = ~self.started
        if new.any():
            self.h0 = np.where(new, obs.phi, self.h0)
            self.d0 = np.where(new, d, self.d0)
            self.started = np.ones_like(self.started)
        tiny = self.d0 < 1e-3
        safe_d0 = np.where(tiny, 1.0, self.d0)
        self.progress = np.where(tiny, 1.0, np.maximum(self.progress, np.minimum(1.0, 1.0 - d / safe_d0)))
        p1, f = self.p.turn_from, max(self.p.finish, self.p.turn_from + 1e-3)
        dphi = wrap(obs.target_phi - self.h0)
        p = self.progress
        done, before = p >= f, p <= p1
        ref = np.where(done, obs.target_phi, np.where(before, self.h0, self.h0 + dphi * (p - p1) / (f - p1)))
        slope = np.where(done | before, 0.0, dphi / ((f - p1) * safe_d0))
        return ref, slope

    def __call__(self, obs: BatchObservation) -> Out:
        d = obs.distance
        ref, slope = self.reference(obs, d)
        e = wrap(obs.phi - ref)
        dd = np.minimum(d, 3.0)
        if self.p.ablate:
            v = np.full(obs.n, self.v_const)
            w_fb = np.full(obs.n, self.w_const)
        else:
            k = np.minimum(np.abs(slope), K_MAX)
            v = _eval(self.speed_rb, {"d": dd, "e": np.abs(e), "k": k}, "v")
            w_fb = _eval(self.heading_rb, {"e": e, "d": dd}, "w")
        v = np.clip(v, 0.0, self.p.v_max)
        w = np.clip(w_fb + slope * v, -self.p.omega_max, self.p.omega_max)
        far = d > 1e-9
        safe = np.where(far, d, 1.0)
        ux = np.where(far, (obs.target_x - obs.x) / safe, 0.0)
        uy = np.where(far, (obs.target_y - obs.y) / safe, 0.0)
        phi = obs.phi + w * obs.dt
        c, s = np.cos(phi), np.sin(phi)
        vx, vy = v * ux, v * uy
        return c * vx + s * vy, -s * vx + c * vy, w, np.zeros(obs.n, dtype=np.int64)


#: The avoidance layer's settings: those of ``best``.
AVOID_DEFAULTS: dict[str, Any] = {"rules": "avoidance.fz", "blend": True, "blend_from": 0.45, "release": 3.0,
                                  "travel_frame": True}
_NAV_KEYS = set(RuleNavParams.model_fields)


@register_batch_controller("best")
@register_batch_controller("rules_best")
def make_batch(params: Mapping[str, Any], robot: RobotParams) -> BatchController:
    """``best`` for n runs: the rule navigator inside the IR rule base's avoidance layer."""
    params = dict(params)
    nav = RuleNavParams.model_validate({k: v for k, v in params.items() if k in _NAV_KEYS})
    avoid = AvoidanceParams.model_validate({**AVOID_DEFAULTS, "goal": "straight",
                                            **{k: v for k, v in params.items() if k not in _NAV_KEYS}})
    layer = BatchAvoidance(avoid, BatchRuleNav(nav))
    return BatchIRMemory(layer, robot.body_radius, nav.memory) if nav.memory else layer


class OneRun:
    """The one-run :class:`~fuzzydsl.sim.controllers.Controller`: the batch form on one run."""

    def __init__(self, params: Mapping[str, Any], robot: RobotParams) -> None:
        self.batch = make_batch(params, robot)

    def reset(self) -> None:
        self.batch.reset(1)

    def __call__(self, obs: Observation) -> Command:
        def a(x: float) -> FloatArray:
            return np.array([float(x)])

        v = obs.velocity
        b = BatchObservation(obs.k, obs.t, obs.dt, a(obs.x), a(obs.y), a(obs.phi), a(obs.target_x),
                             a(obs.target_y), a(obs.target_phi), np.asarray(obs.ir, dtype=float).reshape(1, -1),
                             np.array([bool(obs.bumper)]), np.array([[v[0], v[1], v[2]]], dtype=float))
        vx, vy, w, mode = self.batch(b)
        return Command(float(vx[0]), float(vy[0]), float(w[0]), int(mode[0]))


@register_controller("best")
@register_controller("rules_best")
def _make(params: Mapping[str, Any], robot: RobotParams) -> Controller:
    return OneRun(params, robot)

del math
