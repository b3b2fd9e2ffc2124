"""Section 4 of the paper: the section-3 linear part plus the angular tuner for Ω
(``two_fuzzy_pi``), one-run and batched."""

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
from .fuzzy_pi import BatchFuzzyPI, FuzzyPI, FuzzyPIParams


class TwoFuzzyPIParams(FuzzyPIParams):
    """:class:`FuzzyPIParams` plus the angular tuner of section 4.

    kp0_omega, ki0_omega: base gains of the angular PI, to which ``angular_pi.fz`` adds
    KpW ∈ ±0.44 and KiW ∈ ±0.089 (shoulder centroids). Kp_Ω0 = 0.3 makes the far layer (d is
    VB, KpW ≤ −0.3 for the angle errors of Tables 2/3) clip Kp_Ω to ≈ 0: no rotation while the
    goal is far; the M layer gives 0.2–0.5 1/s, the VS layer 0.45–0.75 1/s. Ki_Ω0 = 0.01: the
    integral only trims the last degrees near the goal (Ki_Ω ≤ 0.08 there) — a larger Ki_Ω0
    integrates the large early angle error and overshoots the final angle.
    d_scale: full scale of the tuner's distance input d (m). ``None`` normalises by the start
    distance, as the rule file's header suggests; we default to 1.5 m, which places "far"
    (VB) beyond 1.5 m and M at 0.75 m, so the turn happens in the last 1.5 m. Normalised by
    the 4 m start distance, M sits at 2 m and the robot has finished turning before half the
    path — then Table 3 is no shorter than Table 2.
    """

    kp0_omega: float = Field(default=0.3, ge=0)
    ki0_omega: float = Field(default=0.01, ge=0)
    d_scale: float | None = Field(default=1.5, gt=0)
    angular: str = "angular_pi.fz"


class TwoFuzzyPI(FuzzyPI):
    """Section 4: the section-3 controller for Vx, Vy, and a second tuner for Ω.

    The linear part is :class:`FuzzyPI`'s, unchanged (same tuner, same coupling: "we have
    maintained the previous controller to control the robot linear velocities"). Ω comes
    from :class:`AngularTuner` with ``rules/angular_pi.fz``, whose far-from-goal layer (d is
    VB) cuts the angular gain: the robot keeps a small heading while it covers most of the
    distance and turns as it closes in, so the world/robot-frame coupling bends much less of
    the path (Table 3 shorter than Table 2).
    """

    def __init__(self, p: TwoFuzzyPIParams | None = None, tuner: RuleBase | None = None,
                 angular: RuleBase | None = None) -> None:
        p = p or TwoFuzzyPIParams()
        super().__init__(p, tuner)
        self.p: TwoFuzzyPIParams = p
        rb = angular if angular is not None else load_rule_base(p.angular, p.backend, ANGULAR_POINTS)
        self.ang = AngularTuner(rb, p.kp0_omega, p.ki0_omega, p.omega_max)
        self._d0: float | None = None

    @classmethod
    def from_params(cls, params: Mapping[str, Any], robot: RobotParams) -> TwoFuzzyPI:
        return cls(TwoFuzzyPIParams.model_validate(dict(params)))

    def reset(self) -> None:
        super().reset()
        self.ang.reset()
        self._d0 = None

    def angular(self, obs: Observation) -> float:
        if self._d0 is None:
            self._d0 = self.p.d_scale or max(obs.distance, 1e-6)
        self.ang.hold = self.hold
        return self.ang.step(obs.error[2], obs.distance / self._d0, obs.dt)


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
        return self.ang.step(errors(obs)[2], dist / self.d0, obs.dt)


@register_controller("two_fuzzy_pi")
def _make_two_fuzzy_pi(params: Mapping[str, Any], robot: RobotParams) -> Controller:
    return TwoFuzzyPI.from_params(params, robot)


@register_batch_controller("two_fuzzy_pi")
def _batch_two_fuzzy_pi(params: Mapping[str, Any], robot: RobotParams) -> BatchTwoFuzzyPI:
    return BatchTwoFuzzyPI(TwoFuzzyPIParams.model_validate(dict(params)))
