""":class:`~fuzzydsl.sim.straight.BatchStraight` on lookup tables in C (``fz_straight`` of
``step_kernel.c``): the same equations in the same order, the tables interpolated by
:mod:`~fuzzydsl.sim.lut_native`, so the same floats (``tests/sim/test_step_kernel.py``).
:func:`straight_kernel` gives None where it does not apply (no C compiler, a rule base on the
engine or the generated C, a table that warns or rejects out-of-range inputs), and the numpy
path runs."""

from __future__ import annotations

import ctypes
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ..compile.lut import LookupTable
from .batch_api import BatchObservation, Out
from .lut_native import TableKernel, f64, i64, table_kernel
from . import step_native

if TYPE_CHECKING:
    from .straight import BatchStraight


def ptr(a: npt.NDArray[Any]) -> int:
    return int(a.ctypes.data)


def _plain(table: Any, ins: tuple[str, ...], outs: tuple[str, ...]) -> TableKernel | None:
    """The C form of a table that ``evaluate_rows`` would interpolate silently (all inputs
    clamped without a warning), with these input and output names."""
    if not isinstance(table, LookupTable) or set(table.input_names) != set(ins) or not set(outs) <= set(table.output_names):
        return None
    if not all(table.clamp) or any(table.warns):
        return None
    return table_kernel(table)


class StraightKernel:
    def __init__(self, lib: ctypes.CDLL, tuner: TableKernel, ang: TableKernel, t_names: tuple[tuple[str, ...], ...],
                 a_names: tuple[tuple[str, ...], ...]) -> None:
        self.fn = lib.fz_straight
        self.tuner, self.ang = tuner, ang
        (ti, to), (ai, ao) = t_names, a_names
        self.maps = [i64(ti), i64(to), i64(ai), i64(ao)]
        self.state: list[npt.NDArray[Any]] = []

    def arrays(self, c: BatchStraight, n: int) -> list[int]:
        """Pointers to P, hold and the controller's state arrays, in fz_straight's order; the
        state arrays made contiguous and of the dtype the C writes in place (on the controller,
        so that its numpy form sees what the C wrote)."""
        p = c.p
        self._P = f64([p.kp0, p.ki0, p.e_scale, p.v_max, p.kp0_omega, p.ki0_omega, p.omega_max, p.turn_from,
                       max(p.finish, p.turn_from + 1e-3)])
        lin, pi = c.lin, c.ang.pi
        for obj, name, dt in ((lin, "integral", np.float64), (lin, "prev", np.float64), (lin, "has_prev", np.bool_),
                              (lin, "tent", np.float64), (pi, "integral", np.float64), (pi, "prev", np.float64),
                              (pi, "has_prev", np.bool_), (pi, "tent", np.float64), (c, "h0", np.float64),
                              (c, "d0", np.float64), (c, "started", np.bool_), (c, "progress", np.float64)):
            a = getattr(obj, name)
            if a.dtype != dt or not a.flags.c_contiguous or not a.flags.writeable or a.shape != (n,):
                setattr(obj, name, np.array(np.broadcast_to(a, (n,)), dtype=dt))
        self._hold = np.ascontiguousarray(np.broadcast_to(c.hold, (n,)), dtype=np.bool_)
        #: the arrays the C writes (a caller that may have to undo a block keeps copies)
        self.state = [lin.integral, lin.prev, lin.has_prev, lin.tent, pi.integral, pi.prev, pi.has_prev, pi.tent,
                      c.h0, c.d0, c.started, c.progress]
        return [ptr(self._P), ptr(self._hold), ptr(lin.integral), ptr(lin.prev), ptr(lin.has_prev), ptr(lin.tent),
                ptr(pi.integral), ptr(pi.prev), ptr(pi.has_prev), ptr(pi.tent),
                ptr(c.h0), ptr(c.d0), ptr(c.started), ptr(c.progress)]

    def tables(self) -> list[Any]:
        """The two tables and their input / output maps, in fz_straight's order."""
        return [self.tuner.ref, ptr(self.maps[0]), ptr(self.maps[1]), self.ang.ref, ptr(self.maps[2]),
                ptr(self.maps[3])]

    def __call__(self, c: BatchStraight, obs: BatchObservation) -> Out | None:
        n = obs.n
        state = self.arrays(c, n)
        obs_arrays = [np.ascontiguousarray(a, dtype=np.float64)
                      for a in (obs.x, obs.y, obs.phi, obs.target_x, obs.target_y, obs.target_phi)]
        vx, vy, w = np.empty(n), np.empty(n), np.empty(n)
        rc = self.fn(n, obs.dt, state[0], *(ptr(a) for a in obs_arrays), *state[1:], *self.tables(),
                     ptr(vx), ptr(vy), ptr(w))
        if rc != 0:
            return None
        return vx, vy, w, np.zeros(n, dtype=np.int64)


def straight_kernel(tuner: Any, angular: Any) -> StraightKernel | None:
    lib = step_native.load()
    if lib is None:
        return None
    t = _plain(tuner, ("e", "ed"), ("dKp", "dKi"))
    a = _plain(angular, ("e", "de", "d"), ("KpW", "KiW"))
    if t is None or a is None:
        return None
    tn, an = tuner.input_names, angular.input_names
    t_names = (tuple(tn.index(x) for x in ("e", "ed")), tuple(tuner.output_names.index(x) for x in ("dKp", "dKi")))
    a_names = (tuple(an.index(x) for x in ("e", "de", "d")),
               tuple(angular.output_names.index(x) for x in ("KpW", "KiW")))
    return StraightKernel(lib, t, a, t_names, a_names)
