"""The paper's fuzzy controllers on the simulator's :class:`Controller` interface.

Registered names (``[controller] name = ...`` in a scenario, ``--controller`` on the CLI):

``fuzzy_pi``      section 3: one Table-1 gain tuner per axis x, y, φ (eqs. (7)–(9)); the
                  world-frame PI output is applied in the robot frame (see :class:`FuzzyPI`),
                  the coupling that reproduces Table 2's long paths.
``two_fuzzy_pi``  section 4: the same linear part, plus the angular tuner
                  ``rules/angular_pi.fz`` (inputs e, de/dt, d) for Ω (Table 3).
``avoidance``     section 5: a goal controller (``two_fuzzy_pi`` by default) that hands over
                  to ``rules/avoidance.fz`` while any of IR1, IR2, IR3, IR8, IR9 reads above
                  0.7 V; optionally blended in and out smoothly.
``straight``      ours: drives the straight start–target line in the world frame (speed from
                  the Table-1 tuner on the distance) while ``angular_pi.fz`` tracks a heading
                  reference scheduled on the path progress, so the rotation ends just before
                  the position does.
``best``          ``straight`` wrapped in blended avoidance: the controller of ``fuzzyc
                  reproduce best``.

Rule bases are anything with ``evaluate(dict) -> dict`` (a :class:`fuzzydsl.System`, a
compiled lookup table, ...). ``backend`` picks how the ``.fz`` files are run: ``engine``
(the reference engine, one call per step), ``native`` (the generated C through its batch entry
point, ``fuzzydsl.compile.native``), or ``grid`` (default) / ``lut``, which are the same
thing: the official lookup table (``fuzzydsl.compile.lut.compile_lut``) compiled in memory once
per process (or a ``.npz`` from ``fuzzyc compile --target lut`` read with ``load_lut``), its
nodes on every breakpoint of the terms, because a per-step engine call is far slower than a
lookup (the table's scalar path costs a few microseconds). The avoidance base (5 inputs) runs
on the engine by default (or on its default-grid LUT), and only on steps where an obstacle is
near, which is a few hundred per run.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Literal, Mapping, Protocol

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator

from .. import data
from .controllers import Command, Controller, Observation, _triple, make_controller, register_controller
from .robot import RobotParams, world_to_robot, wrap_angle

#: The built-in rule bases (paper Table 1, the angular tuner, the avoidance base): package data.
RULES_DIR = data.rules_dir()
Backend = Literal["grid", "engine", "lut", "native"]
Triple = tuple[float, float, float]


class RuleBase(Protocol):
    """What a controller needs from a rule base."""

    def evaluate(self, inputs: Mapping[str, Any]) -> Mapping[str, Any]: ...


# ------------------------------------------------------------------ rule-base loading
_CACHE: dict[tuple[str, int, str, str], RuleBase] = {}
#: Grid of the angular tuner: e and de like Table 1's, d (three wide terms) coarser.
ANGULAR_POINTS = {"e": 41, "de": 41, "d": 21}


def resolve_rules(path: str | Path) -> Path:
    """A bare built-in name (``fuzzy_pi.fz``, ``fuzzy_pi``) is the shipped rule base, found as
    package data and never in the working directory; anything else is a path to a file of the
    user's own (``./fuzzy_pi.fz`` for one of the same name in the current folder)."""
    if data.is_builtin_name(path):
        return data.rule_base(str(path))
    return Path(path)


def load_rule_base(path: str | Path, backend: Backend = "grid",
                   points: int | Mapping[str, int] | None = 41) -> RuleBase:
    """Load a ``.fz`` rule base for a controller, cached per (file, mtime, backend, points).

    ``engine``: the parsed :class:`fuzzydsl.System` (its ``evaluate`` runs the reference
    engine); ``grid`` or ``lut``: its lookup table, ``compile_lut(system, grid=points)``
    (``points`` nodes per input, breakpoints included; None: the compiler's default grid), or
    ``fuzzydsl.load_lut(path)`` for a ``.npz``. Raises ``fuzzydsl.FuzzyError`` for a bad file
    and ValueError for an unknown backend.
    """
    import fuzzydsl

    p = resolve_rules(path)
    try:
        mtime = p.stat().st_mtime_ns
    except OSError:
        mtime = 0
    if backend == "grid":
        backend = "lut"  # the same compiled table: share the cache entry
    key = (str(p.resolve()), mtime, backend, repr(sorted(points.items()) if isinstance(points, Mapping) else points))
    if key in _CACHE:
        return _CACHE[key]
    if backend == "lut":
        # A compiled table (.npz from `fuzzyc compile --target lut`) is read as it is; a .fz
        # file is compiled in memory by the same compiler, on the same grid sizes.
        from ..compile.lut import compile_lut

        if p.suffix == ".npz":
            rb: RuleBase = fuzzydsl.load_lut(p)
        else:
            rb = compile_lut(fuzzydsl.load(p), grid=points)
    elif backend == "engine":
        rb = fuzzydsl.load(p)
    elif backend == "native":
        # the generated C, compiled once per rule base (fuzzydsl.compile.native)
        from ..compile.native import NativeSystem

        rb = NativeSystem(fuzzydsl.load(p))
    else:
        raise ValueError(f"unknown backend {backend!r}; expected grid, engine, lut or native")
    _CACHE[key] = rb
    return rb


def _clip1(x: float) -> float:
    return -1.0 if x < -1.0 else 1.0 if x > 1.0 else x


# ------------------------------------------------------------------ one tuned PI axis
class TunedPI:
    """One PI axis whose gains a fuzzy tuner schedules, paper eqs. (7)–(9).

    Per step, with e the axis error (pose − target, eq. (3)) and ė ≈ (e(k) − e(k−1))/T::

        dKp, dKi = tuner(e/e_scale, ė/ed_scale)     (inputs saturated to [−1, 1])
        Kp = max(Kp0 + dKp, 0),  Ki = max(Ki0 + dKi, 0)        (eqs. (7), (8))
        u(k) = Kp(k)·e(k) + T·Σ_{j≤k} Ki(j)·e(j)               (eq. (9))

    With constant gains the last term is eq. (9)'s Ki·T·Σe; with scheduled gains we sum
    Ki(j)·e(j) instead of multiplying the whole past sum by today's Ki, so a tuner that
    raises Ki near the goal does not release an integral that built up while Ki was small
    (the "integral kick" of gain scheduling). The speed on the axis is −u. Anti-windup by
    conditional integration: :meth:`commit` keeps the new sum only when the caller did not
    saturate that output (and not while ``hold`` is set, e.g. during obstacle avoidance).
    """

    __slots__ = ("kp0", "ki0", "e_scale", "ed_scale", "integral", "prev", "kp", "ki", "_tent")

    def __init__(self, kp0: float, ki0: float, e_scale: float, ed_scale: float) -> None:
        self.kp0, self.ki0, self.e_scale, self.ed_scale = kp0, ki0, e_scale, ed_scale
        self.reset()

    def reset(self) -> None:
        self.integral = 0.0
        self.prev: float | None = None
        self.kp, self.ki, self._tent = self.kp0, self.ki0, 0.0

    def rate(self, e: float, dt: float) -> float:
        """ė by a backward difference (0 at the first step)."""
        return 0.0 if self.prev is None else (e - self.prev) / dt

    def output(self, e: float, dt: float, dkp: float, dki: float) -> float:
        """u(k) of eq. (9) with the tuned gains; call :meth:`commit` afterwards."""
        self.kp = max(self.kp0 + dkp, 0.0)
        self.ki = max(self.ki0 + dki, 0.0)
        self._tent = self.integral + self.ki * dt * e
        self.prev = e
        return self.kp * e + self._tent

    def commit(self, integrate: bool) -> None:
        if integrate:
            self.integral = self._tent


def _tune(tuner: RuleBase, e: float, ed: float) -> tuple[float, float]:
    """Table 1 tuner (rules/fuzzy_pi.fz): normalised (e, ed) → (dKp, dKi)."""
    out = tuner.evaluate({"e": _clip1(e), "ed": _clip1(ed)})
    return float(out["dKp"]), float(out["dKi"])


# ------------------------------------------------------------------ parameters
class _Params(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class FuzzyPIParams(_Params):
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
        return _triple(v)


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


# ------------------------------------------------------------------ section 3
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
        dkp, dki = _tune(self.tuner, e / a.e_scale, a.rate(e, dt) / a.ed_scale)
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


# ------------------------------------------------------------------ section 4
class AngularTuner:
    """The angular PI of section 4: gains from ``rules/angular_pi.fz``.

    Inputs e = angle error/π, de = its rate/omega_max, d = goal distance/start distance (1 at
    the start, 0 at the goal); outputs KpW, KiW: Kp_Ω = Kp_Ω0 + KpW, Ki_Ω = Ki_Ω0 + KiW.
    ``step`` returns Ω = −(Kp_Ω·e + Ki_Ω·T·Σe), clipped.
    """

    def __init__(self, rb: RuleBase, kp0: float, ki0: float, omega_max: float) -> None:
        self.rb, self.omega_max = rb, omega_max
        self.pi = TunedPI(kp0, ki0, math.pi, omega_max)
        self.hold = False

    def reset(self) -> None:
        self.pi.reset()

    def step(self, e: float, d_norm: float, dt: float, feedforward: float = 0.0) -> float:
        pi = self.pi
        out = self.rb.evaluate(
            {"e": _clip1(e / math.pi), "de": _clip1(pi.rate(e, dt) / self.omega_max), "d": min(max(d_norm, 0.0), 1.0)}
        )
        w = feedforward - pi.output(e, dt, float(out["KpW"]), float(out["KiW"]))
        sat = abs(w) > self.omega_max
        pi.commit(not sat and not self.hold)
        return max(-self.omega_max, min(self.omega_max, w))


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


# ------------------------------------------------------------------ ours: straight line
class StraightParams(_Params):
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
        dkp, dki = _tune(self.tuner, e / self.p.e_scale, self.lin.rate(e, obs.dt) / self.p.v_max)
        s = -self.lin.output(e, obs.dt, dkp, dki)
        sat = s > self.p.v_max or s < 0.0
        s = min(max(s, 0.0), self.p.v_max)
        self.lin.commit(not sat and not self.hold)

        phi_ref, slope = self.reference(obs)
        self.ang.hold = self.hold
        w = self.ang.step(wrap_angle(obs.phi - phi_ref), d / self._start[1] if self._start[1] > 0 else 0.0,
                          obs.dt, feedforward=slope * s)
        if d > 1e-9:
            ux, uy = (obs.target_x - obs.x) / d, (obs.target_y - obs.y) / d
        else:
            ux = uy = 0.0
        vx, vy = world_to_robot(s * ux, s * uy, obs.phi + w * obs.dt)
        return Command(vx, vy, w, 0)


# ------------------------------------------------------------------ section 5
#: IR sensors the paper uses (RobotinoView numbering) and their array indices.
AVOID_SENSORS = ("IR1", "IR2", "IR3", "IR8", "IR9")
_AVOID_INDEX = (0, 1, 2, 7, 8)


class AvoidanceParams(_Params):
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
        if p.goal in ("avoidance", "best"):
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
            self.goal.hold = w > 0.0  # type: ignore[attr-defined]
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
        return Command(*((1.0 - w) * gi + w * ai for gi, ai in zip(g[:3], a)), 1)


# ------------------------------------------------------------------ registry
@register_controller("fuzzy_pi")
def _make_fuzzy_pi(params: Mapping[str, Any], robot: RobotParams) -> Controller:
    return FuzzyPI.from_params(params, robot)


@register_controller("two_fuzzy_pi")
def _make_two_fuzzy_pi(params: Mapping[str, Any], robot: RobotParams) -> Controller:
    return TwoFuzzyPI.from_params(params, robot)


@register_controller("straight")
def _make_straight(params: Mapping[str, Any], robot: RobotParams) -> Controller:
    return StraightLine.from_params(params, robot)


@register_controller("avoidance")
def _make_avoidance(params: Mapping[str, Any], robot: RobotParams) -> Controller:
    return Avoidance.from_params(params, robot)


#: Defaults of ``best``: the straight-line controller inside blended avoidance.
BEST_DEFAULTS: dict[str, Any] = {
    "goal": "straight",
    "goal_params": {"turn_from": 0.5},
    "blend": True,
    "blend_from": 0.45,
    "release": 3.0,
    "travel_frame": True,
}


@register_controller("best")
def _make_best(params: Mapping[str, Any], robot: RobotParams) -> Controller:
    merged = {**BEST_DEFAULTS, **dict(params)}
    merged["goal_params"] = {**BEST_DEFAULTS["goal_params"], **dict(params).get("goal_params", {})}
    return Avoidance.from_params(merged, robot)
