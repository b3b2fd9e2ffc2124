"""A short memory of where the IR beams hit, read back as voltages: the blind wedges filled in.

The nine Sharp sensors look 40° apart through 10° cones, so a 10-20 cm obstacle can sit between
two beams, unseen, while it closes in on the body (the contacts of issue 15's scenes). The
obstacles are static and the controller knows its pose (odometry), so every hit a beam reports
is a world point that stays valid: :class:`BatchIRMemory` keeps the last ``points`` of them per
run and, each period, gives sensor i the larger of its own reading and the voltage of the
nearest remembered point inside its 40° sector (distance from the body circle, through the same
distance → voltage table). The avoidance rule base then sees an obstacle for as long as it is
near, whichever beam saw it last. Nothing is decided here: this is sensing; the decisions stay
in the rule base that reads these voltages.

Both steps run in C where the step kernel is built (``fz_ir_remember`` / ``fz_ir_recall`` of
``step_kernel.c``, the same operations in the same order: the same floats, checked against the
numpy form below by ``tests/sim/test_step_kernel.py``); the numpy form is the fallback.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from .batch_api import BatchController, BatchObservation, BoolArray, FloatArray, Out
from .sensors import (API_DISTANCE_M, API_VOLTAGE_V, MAX_RANGE_M, N_IR, WEBOTS_DISTANCE_M, WEBOTS_VOLTAGE_V,
                      distance_to_voltage, voltage_to_distance)
from . import step_native

#: A reading above this (V; ≈ 0.35 m on the API table) is a hit worth remembering; the floor
#: with noise (0.31 V ± 0.5 %) never reaches it.
SEEN_VOLTAGE = 0.39
_SECTOR = 2.0 * math.pi / N_IR


class BatchIRMemory:
    """``inner`` (a batched controller reading ``obs.ir``) fed with remembered hits as well."""

    def __init__(self, inner: BatchController, body_radius: float, points: int = 48) -> None:
        self.inner, self.r, self.m = inner, float(body_radius), int(points)
        self.native = step_native.load()  # None: the numpy form (no C compiler, or switched off)
        self.reset(0)

    def reset(self, n: int) -> None:
        self.inner.reset(n)
        self.px = np.zeros((n, self.m))
        self.py = np.zeros((n, self.m))
        self.valid = np.zeros((n, self.m), dtype=bool)
        self.slot = np.zeros(n, dtype=np.int64)

    def keep(self, mask: BoolArray) -> None:
        self.inner.keep(mask)
        self.px, self.py, self.valid, self.slot = self.px[mask], self.py[mask], self.valid[mask], self.slot[mask]

    def remember(self, obs: BatchObservation) -> None:
        """Store this period's hits (world points: the sensor's origin plus its reading along its beam)."""
        if self.native is not None:
            x, y, phi, ir = _c_args(obs)
            self.native.fz_ir_remember(obs.n, self.m, self.r, _SECTOR, SEEN_VOLTAGE, _p(x), _p(y), _p(phi), _p(ir),
                                       _p(self.px), _p(self.py), _p(self.valid), _p(self.slot), _p(API_VOLTAGE_V),
                                       _p(API_DISTANCE_M), API_VOLTAGE_V.shape[0])
            return
        rows = np.arange(obs.n)
        for i in range(N_IR):
            v = obs.ir[:, i]
            hit = v > SEEN_VOLTAGE
            if not hit.any():
                continue
            j = rows[hit]
            a = obs.phi[j] + i * _SECTOR
            reach = self.r + voltage_to_distance(v[j])
            s = self.slot[j]
            self.px[j, s] = obs.x[j] + reach * np.cos(a)
            self.py[j, s] = obs.y[j] + reach * np.sin(a)
            self.valid[j, s] = True
            self.slot[j] = (s + 1) % self.m

    def recalled(self, obs: BatchObservation) -> FloatArray:
        """(n, 9) voltages of the nearest remembered point in each sensor's sector."""
        if self.native is not None:
            return self._recall_c(obs, np.full((obs.n, N_IR), -np.inf))
        dx, dy = self.px - obs.x[:, None], self.py - obs.y[:, None]
        gap = np.where(self.valid, np.hypot(dx, dy) - self.r, np.inf)
        sector = np.round((np.arctan2(dy, dx) - obs.phi[:, None]) / _SECTOR).astype(np.int64) % N_IR
        near = np.stack([np.where(sector == i, gap, np.inf).min(axis=1) for i in range(N_IR)], axis=1)
        return distance_to_voltage(np.maximum(near, 0.0))

    def _recall_c(self, obs: BatchObservation, ir: FloatArray) -> FloatArray:
        """max(ir, :meth:`recalled`) in one pass, by the C."""
        assert self.native is not None
        x, y, phi, _ = _c_args(obs)
        ir = np.ascontiguousarray(ir, dtype=np.float64)
        out = np.empty((obs.n, N_IR))
        self.native.fz_ir_recall(obs.n, self.m, self.r, _SECTOR, MAX_RANGE_M, _p(x), _p(y), _p(phi), _p(self.px),
                                 _p(self.py), _p(self.valid), _p(ir), _p(WEBOTS_DISTANCE_M), _p(WEBOTS_VOLTAGE_V),
                                 WEBOTS_DISTANCE_M.shape[0], _p(out))
        return out

    def __call__(self, obs: BatchObservation) -> Out:
        self.remember(obs)
        has: BoolArray = np.any(self.valid, axis=1)
        if has.any():
            ir = self._recall_c(obs, obs.ir) if self.native is not None else np.maximum(obs.ir, self.recalled(obs))
            # only the runs that remember something: a run without hits keeps its raw readings
            # whatever the rest of the batch holds (max with the floor would lift its noise)
            obs = _with_ir(obs, np.where(has[:, None], ir, obs.ir))
        return self.inner(obs)


def _p(a: npt.NDArray[Any]) -> int:
    assert a.flags.c_contiguous and a.flags.aligned
    return int(a.ctypes.data)


def _c_args(obs: BatchObservation) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The observation's pose and IR arrays as the C reads them (contiguous float64)."""
    return (np.ascontiguousarray(obs.x, dtype=np.float64), np.ascontiguousarray(obs.y, dtype=np.float64),
            np.ascontiguousarray(obs.phi, dtype=np.float64), np.ascontiguousarray(obs.ir, dtype=np.float64))


def _with_ir(obs: BatchObservation, ir: FloatArray) -> BatchObservation:
    return BatchObservation(obs.k, obs.t, obs.dt, obs.x, obs.y, obs.phi, obs.target_x, obs.target_y,
                            obs.target_phi, ir, obs.bumper, obs.velocity)
