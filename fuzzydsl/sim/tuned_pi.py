"""A PI axis whose gains a fuzzy tuner schedules (paper eqs. (7)–(9)), one-run and batched,
and the angular PI of section 4 built on it (gains from ``rules/angular_pi.fz``).

The one-run classes are the readable reference and the fast path of one simulation; the
``Batch*`` classes are the same equations in the same order on arrays over the live runs of a
sweep (``tests/sim/test_batch.py`` checks them step by step against each other).
"""

from __future__ import annotations

import math

import numpy as np

from .batch_api import BoolArray, FloatArray, State
from .rulebases import RuleBase, evaluate_rows


def clip1(x: float) -> float:
    return -1.0 if x < -1.0 else 1.0 if x > 1.0 else x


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


def tune(tuner: RuleBase, e: float, ed: float) -> tuple[float, float]:
    """Table 1 tuner (rules/fuzzy_pi.fz): normalised (e, ed) → (dKp, dKi)."""
    out = tuner.evaluate({"e": clip1(e), "ed": clip1(ed)})
    return float(out["dKp"]), float(out["dKi"])


class BatchTunedPI(State):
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


def tune_rows(tuner: RuleBase, e: FloatArray, ed: FloatArray) -> tuple[FloatArray, FloatArray]:
    """:func:`tune` for the rows of a batch."""
    out = evaluate_rows(tuner, {"e": np.clip(e, -1.0, 1.0), "ed": np.clip(ed, -1.0, 1.0)})
    return out["dKp"], out["dKi"]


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
            {"e": clip1(e / math.pi), "de": clip1(pi.rate(e, dt) / self.omega_max), "d": min(max(d_norm, 0.0), 1.0)}
        )
        w = feedforward - pi.output(e, dt, float(out["KpW"]), float(out["KiW"]))
        sat = abs(w) > self.omega_max
        pi.commit(not sat and not self.hold)
        return max(-self.omega_max, min(self.omega_max, w))


class BatchAngularTuner(State):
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
