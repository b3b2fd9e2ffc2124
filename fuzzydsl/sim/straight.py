"""Ours: a straight line in the world frame with the rotation spread over it (``straight``),
one-run and batched."""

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
from .straight_native import StraightKernel, straight_kernel
from .tuned_pi import AngularTuner, BatchAngularTuner, BatchTunedPI, TunedPI, tune, tune_rows


class StraightParams(Params):
    """Parameters of :class:`StraightLine` (SI).

    kp0, ki0: base gains of the distance PI (Table 1 tuner on e = −d/e_scale,
    ed = ḋ/v_max); with Kp0 = 0.8 the robot cruises at v_max until ≈ 0.4 m from the goal.
    kp0_omega, ki0_omega: base gains of the heading-tracking PI (``angular_pi.fz``); the
    reference already carries a feed-forward rate, so the PI only removes a small tracking
    error and the 0.5 1/s of section 4 is plenty. finish: the fraction of the start distance
    after which the heading reference sits at the final angle (0.85: the rotation is over
    while ≈ 0.6 m remain, so the heading has settled before the position tolerance is met).
    turn_from: the progress at which the rotation starts (the heading is held before it).
    0 spreads the turn over the whole drive; ``best`` uses 0.5, so the robot crosses the
    obstacle field of the paper's scenarios with the heading it started with, which keeps
    the avoidance's sensor frame steady, and still settles the final angle.
    """

    kp0: float = 0.8
    ki0: float = 0.02
    e_scale: float = 1.0
    kp0_omega: float = Field(default=0.5, ge=0)
    ki0_omega: float = Field(default=0.1, ge=0)
    finish: float = Field(default=0.85, gt=0, le=1)
    turn_from: float = Field(default=0.0, ge=0, lt=1)
    v_max: float = Field(default=0.3, gt=0)
    omega_max: float = Field(default=1.0, gt=0)
    tuner: str = "fuzzy_pi.fz"
    angular: str = "angular_pi.fz"
    backend: Backend = "grid"


class StraightLine:
    """Our goal controller: a straight line in the world frame, rotation spread over it.

    Linear: the speed along the unit vector u from the robot to the target is a tuned PI of
    the distance d (Table 1 tuner, eqs. (7)–(9), with e = −d, the error of eq. (3) projected
    on u), clipped to [0, v_max]. The world velocity s·u is turned into the robot frame with
    the heading the odometry will apply, φ + ω·T (it updates the heading first), so the
    robot's world velocity points at the target exactly and the path is straight.

    Angular: with progress p = 1 − d/d₀ (kept monotone), p₁ = turn_from and f = finish, the
    heading reference is φ_ref = φ₀ + Δφ·clip((p − p₁)/(f − p₁), 0, 1), Δφ = wrap(φ_d − φ₀),
    and its rate at the current speed is the feed-forward ω_ff = Δφ·s/((f − p₁)·d₀) inside
    the window, 0 outside. The angular tuner (``angular_pi.fz``, d input = d/d₀) corrects
    the tracking error e = wrap(φ − φ_ref) around it. The rotation thus lasts as long as
    (a chosen part of) the drive, does not saturate for the paper's angles, and — the
    velocity being rotated into the robot frame every step — never bends the path.
    """

    def __init__(self, p: StraightParams | None = None, tuner: RuleBase | None = None,
                 angular: RuleBase | None = None) -> None:
        self.p = p or StraightParams()
        self.tuner = tuner if tuner is not None else load_rule_base(self.p.tuner, self.p.backend)
        rb = angular if angular is not None else load_rule_base(self.p.angular, self.p.backend, ANGULAR_POINTS)
        self.lin = TunedPI(self.p.kp0, self.p.ki0, self.p.e_scale, self.p.v_max)
        self.ang = AngularTuner(rb, self.p.kp0_omega, self.p.ki0_omega, self.p.omega_max)
        self.hold = False
        self.reset()

    @classmethod
    def from_params(cls, params: Mapping[str, Any], robot: RobotParams) -> StraightLine:
        return cls(StraightParams.model_validate(dict(params)))

    def reset(self) -> None:
        self.lin.reset()
        self.ang.reset()
        self.hold = False
        self._start: tuple[float, float] | None = None  # (φ₀, d₀)
        self._progress = 0.0

    def reference(self, obs: Observation) -> tuple[float, float]:
        """(φ_ref, dφ_ref/ds): the scheduled heading and its slope per metre driven."""
        if self._start is None:
            self._start = (obs.phi, obs.distance)
        h0, d0 = self._start
        if d0 < 1e-3:
            return obs.target_phi, 0.0
        self._progress = max(self._progress, min(1.0, 1.0 - obs.distance / d0))
        p1 = self.p.turn_from
        f = max(self.p.finish, p1 + 1e-3)
        dphi = wrap_angle(obs.target_phi - h0)
        p = self._progress
        if p >= f:
            return obs.target_phi, 0.0
        if p <= p1:
            return h0, 0.0
        return h0 + dphi * (p - p1) / (f - p1), dphi / ((f - p1) * d0)

    def __call__(self, obs: Observation) -> Command:
        d = obs.distance
        e = -d
        dkp, dki = tune(self.tuner, e / self.p.e_scale, self.lin.rate(e, obs.dt) / self.p.v_max)
        s = -self.lin.output(e, obs.dt, dkp, dki)
        sat = s > self.p.v_max or s < 0.0
        s = min(max(s, 0.0), self.p.v_max)
        self.lin.commit(not sat and not self.hold)

        phi_ref, slope = self.reference(obs)
        self.ang.hold = self.hold
        d0 = self._start[1] if self._start is not None else 0.0  # set by reference()
        w = self.ang.step(wrap_angle(obs.phi - phi_ref), d / d0 if d0 > 0 else 0.0,
                          obs.dt, feedforward=slope * s)
        if d > 1e-9:
            ux, uy = (obs.target_x - obs.x) / d, (obs.target_y - obs.y) / d
        else:
            ux = uy = 0.0
        vx, vy = world_to_robot(s * ux, s * uy, obs.phi + w * obs.dt)
        return Command(vx, vy, w, 0)


class BatchStraight(State):
    """:class:`~fuzzydsl.sim.fuzzy_controllers.StraightLine` for n runs."""

    _fields = ("hold", "h0", "d0", "started", "progress")

    def __init__(self, p: StraightParams, tuner: RuleBase | None = None, angular: RuleBase | None = None) -> None:
        self.p = p
        self.tuner = tuner if tuner is not None else load_rule_base(p.tuner, p.backend)
        rb = angular if angular is not None else load_rule_base(p.angular, p.backend, ANGULAR_POINTS)
        self.lin = BatchTunedPI(p.kp0, p.ki0, p.e_scale, p.v_max)
        self.ang = BatchAngularTuner(rb, p.kp0_omega, p.ki0_omega, p.omega_max)
        self.native = straight_kernel(self.tuner, rb)  # the same step in C, on lookup tables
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

    def lockstep_kernel(self) -> StraightKernel | None:
        """The C form of this controller for the lockstep loop to run whole steps in C
        (:func:`~fuzzydsl.sim.batch_native.simulate`), or None: no C form, or a subclass that
        changes the step."""
        return self.native if type(self).__call__ is BatchStraight.__call__ else None

    def __call__(self, obs: BatchObservation) -> Out:
        if self.native is not None:
            fast = self.native(self, obs)
            if fast is not None:
                return fast
        d = obs.distance
        e = -d
        dkp, dki = tune_rows(self.tuner, e / self.p.e_scale, self.lin.rate(e, obs.dt) / self.p.v_max)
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
        vx, vy = to_robot(s * ux, s * uy, obs.phi + w * obs.dt)
        return vx, vy, w, np.zeros(obs.n, dtype=np.int64)


@register_controller("straight")
def _make_straight(params: Mapping[str, Any], robot: RobotParams) -> Controller:
    return StraightLine.from_params(params, robot)


@register_batch_controller("straight")
def _batch_straight(params: Mapping[str, Any], robot: RobotParams) -> BatchStraight:
    return BatchStraight(StraightParams.model_validate(dict(params)))
