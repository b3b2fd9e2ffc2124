"""Section 3 of the paper: one Table-1 gain tuner per axis x, y, φ (``fuzzy_pi``), one-run and
batched."""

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


class FuzzyPIParams(Params):
    """Parameters of :class:`FuzzyPI` (SI; triples are per axis x, y, φ).

    kp0, ki0: the base gains of eqs. (7), (8). Table 1 moves Kp by at most ±0.27 1/s and Ki
    by ±0.053 1/s² (centroids of the shoulder terms), so Kp0 = 0.8 keeps Kp in
    [0.53, 1.07] and Ki0 = 0.06 keeps Ki in [0.007, 0.113]: always positive, and
    Ki < Kp²/4 at the nominal gains, i.e. an overdamped loop on the integrator plant.
    e_scale: full-scale error (1 m, 1 m, π rad) mapping the error onto the tuner's [−1, 1];
    ed_scale: full-scale error rate (v_max, v_max, omega_max).
    coupling: how the world-frame output reaches the robot-frame wheels —
    ``robot`` (the paper's behaviour as we model it: sent unrotated), ``lag`` (rotated
    with the heading of ``lag`` seconds ago), ``world`` (rotated correctly).
    """

    kp0: Triple = (0.8, 0.8, 0.8)
    ki0: Triple = (0.06, 0.06, 0.06)
    e_scale: Triple = (1.0, 1.0, math.pi)
    ed_scale: Triple = (0.3, 0.3, 1.0)
    v_max: float = Field(default=0.3, gt=0)
    omega_max: float = Field(default=1.0, gt=0)
    coupling: Literal["robot", "lag", "world"] = "robot"
    lag: float = Field(default=1.0, ge=0)
    tuner: str = "fuzzy_pi.fz"
    backend: Backend = "grid"

    @field_validator("kp0", "ki0", "e_scale", "ed_scale", mode="before")
    @classmethod
    def _expand(cls, v: Any) -> Triple:
        if isinstance(v, str):
            raise ValueError("expected a number or 3 numbers (x, y, phi)")
        return triple(v)


class FuzzyPI:
    """The single fuzzy-PI of section 3: one Table-1 tuner per axis x, y, φ.

    Each axis is a :class:`TunedPI` fed by the same rule base (``rules/fuzzy_pi.fz``) with the
    same base gains — one tuner shared by the linear and the angular speed. The planar output
    (Vx, Vy) = −(u_x, u_y) is a *world-frame* velocity (eq. (6)); it is scaled as a vector to
    ‖·‖ ≤ v_max and Ω = −u_φ is clipped to omega_max.

    Why the paths get longer with the final angle (Table 2). Eq. (5) maps the world-frame
    PI output to the wheels through P(φ); a controller that sends it to the robot's
    robot-frame velocity interface without the rotation by −φ (``coupling = "robot"``, the
    default) makes the robot move along Rot(φ)·(Vx, Vy) instead. The position loop still
    converges for |φ| < 90° (the symmetric part of Kp·Rot(φ) is Kp·cos φ > 0), but the
    error now turns while it shrinks: with the robot at a constant heading φ the path is a
    logarithmic spiral of length d₀/cos φ (×1.06 at 20°, ×1.31 at 40°, ×2 at 60°, ×5.8 at
    80°). Because the angular axis has the same gains as the linear ones, it turns the robot
    early in the run (about 1.5–4 s, against ≈ 14 s of driving), so most of the path is
    driven at nearly the final angle. ``coupling = "lag"`` is a milder variant (the rotation
    uses the heading ``lag`` seconds old, so the path bends only while the robot turns);
    ``world`` applies the rotation correctly and removes the effect.
    """

    def __init__(self, p: FuzzyPIParams | None = None, tuner: RuleBase | None = None) -> None:
        self.p = p or FuzzyPIParams()
        self.tuner = tuner if tuner is not None else load_rule_base(self.p.tuner, self.p.backend)
        self.hold = False
        self._axes = [TunedPI(self.p.kp0[i], self.p.ki0[i], self.p.e_scale[i], self.p.ed_scale[i]) for i in range(3)]
        self._phis: list[float] = []

    @classmethod
    def from_params(cls, params: Mapping[str, Any], robot: RobotParams) -> FuzzyPI:
        return cls(FuzzyPIParams.model_validate(dict(params)))

    def reset(self) -> None:
        for a in self._axes:
            a.reset()
        self.hold = False
        self._phis = []

    def _axis(self, i: int, e: float, dt: float) -> float:
        a = self._axes[i]
        dkp, dki = tune(self.tuner, e / a.e_scale, a.rate(e, dt) / a.ed_scale)
        return -a.output(e, dt, dkp, dki)

    def linear(self, obs: Observation) -> tuple[float, float]:
        """World-frame (Vx, Vy), vector-saturated; integrates x and y when unsaturated."""
        ex, ey, _ = obs.error
        vx, vy = self._axis(0, ex, obs.dt), self._axis(1, ey, obs.dt)
        n = math.hypot(vx, vy)
        sat = n > self.p.v_max
        if sat:
            vx, vy = vx * self.p.v_max / n, vy * self.p.v_max / n
        self._axes[0].commit(not sat and not self.hold)
        self._axes[1].commit(not sat and not self.hold)
        return vx, vy

    def angular(self, obs: Observation) -> float:
        w = self._axis(2, obs.error[2], obs.dt)
        sat = abs(w) > self.p.omega_max
        self._axes[2].commit(not sat and not self.hold)
        return max(-self.p.omega_max, min(self.p.omega_max, w))

    def to_robot(self, vx_w: float, vy_w: float, obs: Observation) -> tuple[float, float]:
        """Apply the world-frame velocity to the robot frame with the configured coupling."""
        c = self.p.coupling
        if c == "robot":
            return vx_w, vy_w
        if c == "world":
            return world_to_robot(vx_w, vy_w, obs.phi)
        self._phis.append(obs.phi)
        n = int(round(self.p.lag / obs.dt))
        old = self._phis[max(0, len(self._phis) - 1 - n)]
        if len(self._phis) > n + 1:
            del self._phis[0]
        return world_to_robot(vx_w, vy_w, old)

    def __call__(self, obs: Observation) -> Command:
        vx_w, vy_w = self.linear(obs)
        w = self.angular(obs)
        vx, vy = self.to_robot(vx_w, vy_w, obs)
        return Command(vx, vy, w, 0)


class BatchFuzzyPI(State):
    """:class:`~fuzzydsl.sim.fuzzy_controllers.FuzzyPI` for n runs."""

    _fields: tuple[str, ...] = ("hold", "hist")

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
        dkp, dki = tune_rows(self.tuner, e / a.e_scale, a.rate(e, dt) / a.ed_scale)
        return -a.output(e, dt, dkp, dki)

    def linear(self, obs: BatchObservation) -> tuple[FloatArray, FloatArray]:
        ex, ey, _ = errors(obs)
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
        w = self._axis(2, errors(obs)[2], obs.dt)
        sat = np.abs(w) > self.p.omega_max
        self.axes[2].commit(~sat & ~self.hold)
        return np.clip(w, -self.p.omega_max, self.p.omega_max)

    def to_robot(self, vx_w: FloatArray, vy_w: FloatArray, obs: BatchObservation) -> tuple[FloatArray, FloatArray]:
        c = self.p.coupling
        if c == "robot":
            return vx_w, vy_w
        if c == "world":
            return to_robot(vx_w, vy_w, obs.phi)
        lag = int(round(self.p.lag / obs.dt))
        if self.hist.shape[1] != lag + 1:
            self.hist = np.zeros((obs.n, lag + 1))
        self.hist[:, obs.k % (lag + 1)] = obs.phi
        old = self.hist[:, max(0, obs.k - lag) % (lag + 1)]
        return to_robot(vx_w, vy_w, old)

    def __call__(self, obs: BatchObservation) -> Out:
        vx_w, vy_w = self.linear(obs)
        w = self.angular(obs)
        vx, vy = self.to_robot(vx_w, vy_w, obs)
        return vx, vy, w, np.zeros(obs.n, dtype=np.int64)


@register_controller("fuzzy_pi")
def _make_fuzzy_pi(params: Mapping[str, Any], robot: RobotParams) -> Controller:
    return FuzzyPI.from_params(params, robot)


@register_batch_controller("fuzzy_pi")
def _batch_fuzzy_pi(params: Mapping[str, Any], robot: RobotParams) -> BatchFuzzyPI:
    return BatchFuzzyPI(FuzzyPIParams.model_validate(dict(params)))
