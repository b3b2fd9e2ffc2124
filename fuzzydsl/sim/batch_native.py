"""The lockstep loop of :mod:`~fuzzydsl.sim.batch` with its step in C (``step_kernel.c``).

Per step, three calls: the kernel senses and checks the stop conditions for every live robot,
the controller evaluates the whole batch (numpy, LUT, engine or generated C, as before), the
kernel actuates and integrates. The robots' state lives in a few row-major arrays (one row per
live run) that the kernel updates in place; finished runs are skipped by the kernel and dropped
from the arrays once an eighth of the batch has finished (the controller still evaluates them
until then). The per-robot arithmetic is the numpy step's, so the results are the same floats.

A controller that has a C step of its own (``straight`` on lookup tables:
``BatchStraight.lockstep_kernel``) runs whole steps in C instead, ``BLOCK`` steps per call
(``fz_sim_run_straight``: per robot the same sensing, controller and actuation functions), when
no trajectory is recorded; finished runs are reported between calls in the order the step by
step loop reports them. A non-finite observation hands the rest of the run back to the three
calls, which treat it as before; a non-finite command raises the same error.
"""

from __future__ import annotations

import ctypes
import math
from typing import Any, Callable, Sequence

import numpy as np
import numpy.typing as npt

from .batch_api import BatchController, BatchObservation
from .metrics import Metrics, measured
from .recording import Rec, trajectory
from .robot import RobotParams
from .runs import Run, wrap
from .scene import Scene
from .sensors import FLOOR_VOLTAGE, IR_HEADINGS, MAX_RANGE_M, N_IR, WEBOTS_DISTANCE_M, WEBOTS_VOLTAGE_V
from .trajectory import REASONS, Trajectory
from . import step_native

FloatArray = npt.NDArray[np.float64]
_STALL_ANGLE = math.radians(0.05)
# column indices of the kernel's arrays (the enums of step_kernel.c)
NC, NIC, NS, NIS = 11, 5, 25, 5
S_X, S_OX, S_M, S_VO, S_VT, S_BEST_POS, S_BEST_ANG, S_PATH, S_MIN_CLEAR = 0, 3, 6, 9, 12, 17, 18, 19, 20
S_PEAK_RPM, S_PEAK_ACC, S_PEAK_WACC = 21, 22, 23
T_COLL, T_CONTACT, T_FINISHED = 1, 2, 4
#: Steps per call of the whole-step C loop (between two calls: finished runs reported and dropped)
BLOCK = 64


def _ptr(a: npt.NDArray[Any]) -> int:
    assert a.flags.c_contiguous
    return int(a.ctypes.data)


def simulate(lib: ctypes.CDLL, controller: BatchController, runs: Sequence[Run], params: RobotParams,
             record: bool, on_finish: Callable[[int, Metrics], None] | None) -> list[tuple[Metrics, Trajectory | None]]:
    n0 = len(runs)
    dt = runs[0].config.dt
    body = params.body_radius
    rpm_max, a_lin, a_ang = params.max_motor_rpm, params.max_accel, params.max_angular_accel
    # per-run settings: runs of a sweep share a few configs and sensor models, so each distinct
    # one is read once (attribute access and stall_steps cost microseconds per run)
    configs: dict[Any, tuple[float, ...]] = {}
    cfg_of = []
    for r in runs:
        c = configs.get(r.config)
        if c is None:
            rc = r.config
            c = configs[rc] = (rc.pos_tol, rc.ang_tol, rc.settle_speed, rc.settle_omega, rc.max_steps,
                               rc.stall_steps, rc.stop_on_bumper)
        cfg_of.append(c)
    models: dict[Any, FloatArray] = {}
    offs = []
    for r in runs:
        o = models.get(r.sensors)
        if o is None:
            o = models[r.sensors] = r.sensors.offsets()
        offs.append(o)
    n_rays = max(len(o) for o in models.values())
    ray_off = np.zeros((n0, n_rays))
    for i, o in enumerate(offs):
        ray_off[i, :len(o)] = o
        ray_off[i, len(o):] = o[-1]  # repeat a ray: the minimum over the cone is unchanged
    ray_dir = np.ascontiguousarray(IR_HEADINGS[None, :, None] + ray_off[:, None, :])  # (n, 9, R)
    latency = np.array([r.perturbation.latency for r in runs], dtype=np.int64)
    lat_max = int(latency.max())
    q_len = lat_max + 1
    scene = Scene.of([r.world for r in runs])
    n_c, n_e, n_b = scene.circles.shape[1], scene.edges.shape[1], scene.bounds.shape[1]

    G = np.concatenate([
        [body, dt, body + MAX_RANGE_M, MAX_RANGE_M, rpm_max or 0.0, a_lin or 0.0, a_ang or 0.0, _STALL_ANGLE,
         FLOOR_VOLTAGE], params.inverse_matrix().reshape(-1), params.forward_matrix().reshape(-1), IR_HEADINGS,
        WEBOTS_DISTANCE_M, WEBOTS_VOLTAGE_V]).astype(np.float64)
    GI = np.array([rpm_max is not None, a_lin is not None, a_ang is not None, params.accel_frame == "world",
                   q_len, n_rays, n_c, n_e, n_b, WEBOTS_DISTANCE_M.shape[0], lat_max > 0], dtype=np.int64)

    cfg = np.array(cfg_of, dtype=float).reshape(n0, 7)
    cst = np.empty((n0, NC))
    cst[:, 0:3] = np.array([(r.target.x, r.target.y, r.target.phi) for r in runs], dtype=float).reshape(n0, 3)
    cst[:, 3:7] = cfg[:, 0:4]
    cst[:, 7:10] = 1.0 + np.array([r.perturbation.wheel_radius_error for r in runs], dtype=float).reshape(n0, 3)
    cst[:, 10] = [r.sensors.noise for r in runs]
    icst = np.empty((n0, NIC), dtype=np.int64)
    icst[:, 0:3] = np.array([c[4:7] for c in cfg_of], dtype=np.int64).reshape(n0, 3)
    icst[:, 3] = latency
    icst[:, 4] = np.array([r.seed % 2**64 for r in runs], dtype=np.uint64).view(np.int64)
    st = np.zeros((n0, NS))
    start = np.array([(r.start.x, r.start.y, wrap(np.float64(r.start.phi))) for r in runs], dtype=float).reshape(n0, 3)
    st[:, 0:3] = start
    st[:, 3:6] = start
    st[:, S_BEST_POS] = st[:, S_BEST_ANG] = st[:, S_MIN_CLEAR] = np.inf
    ist = np.zeros((n0, NIS), dtype=np.int64)
    queue = np.zeros((n0, q_len, 3))
    tgt = [np.ascontiguousarray(cst[:, j]) for j in range(3)]
    # the scene's arrays as the kernel reads them (bool is one byte 0/1: uint8_t)
    sc = [np.ascontiguousarray(a) for a in (scene.circles, scene.circle_ok, scene.edges, scene.edge_ok,
                                            scene.edge_poly.astype(np.int64), scene.bounds, scene.bound_ok)]
    idx = np.arange(n0)
    g, gi = _ptr(G), _ptr(GI)
    lib.fz_sim_start(n0, g, gi, _ptr(st), *(_ptr(a) for a in sc[:5]))

    steps_cap = int(icst[:, 0].max()) + 1
    rec = Rec.zeros(steps_cap, n0) if record else None
    out: list[tuple[Metrics, Trajectory | None] | None] = [None] * n0
    ends = np.zeros(n0, dtype=np.int64)
    controller.reset(n0)
    left = n0
    dropped = 0  # finished runs still in the arrays

    def finish(j: int, why: int, k: int) -> None:
        i = int(idx[j])
        s, t = st[j], ist[j]
        mi = measured(runs[i], REASONS[why], k, dt, (float(s[0]), float(s[1]), float(s[2])),
                      float(s[S_PATH]), float(s[S_MIN_CLEAR]), int(t[T_COLL]), int(t[T_CONTACT]),
                      float(s[S_PEAK_RPM]), float(s[S_PEAK_ACC]), float(s[S_PEAK_WACC]))
        ends[i] = k
        out[i] = (mi, None)
        if on_finish is not None:
            on_finish(i, mi)

    # whole steps in C for a controller that has a C step of its own (straight on lookup tables)
    fused = None
    get = getattr(controller, "lockstep_kernel", None)
    if rec is None and get is not None:
        fused = get()
    k = 0
    while k < steps_cap:
        n = int(idx.shape[0])
        if fused is not None:
            reason = np.full(n, -1, dtype=np.int64)
            kend = np.zeros(n, dtype=np.int64)
            status, bad_row, bad_cmd = np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.int64), np.zeros(3)
            ctrl_arrays = fused.arrays(controller, n)
            tables = fused.tables()
            written = [st, ist, queue, *fused.state]
            threaded = step_native.set_threads(lib) > 1
            start_state = [a.copy() for a in written] if threaded else []  # to undo a threaded block

            def block() -> int:
                return int(lib.fz_sim_run_straight(
                    n, k, min(steps_cap, k + BLOCK), g, gi, _ptr(cst), _ptr(icst), _ptr(st), _ptr(ist),
                    _ptr(ray_dir), *(_ptr(a) for a in sc), _ptr(queue), *ctrl_arrays, *tables,
                    _ptr(reason), _ptr(kend), _ptr(status), _ptr(bad_row), _ptr(bad_cmd)))

            k_next = block()
            if status[0] == 3:
                # something unusual in a share of the threaded block: undo it, run it on one thread
                for a, b in zip(written, start_state):
                    np.copyto(a, b)
                reason.fill(-1)
                lib.fz_sim_set_threads(1, 0)
                k_next = block()
                step_native.set_threads(lib)
            newly = np.flatnonzero(reason >= 0)
            for j in newly[np.argsort(kend[newly], kind="stable")]:  # in step order, as step by step
                finish(int(j), int(reason[j]), int(kend[j]))
            left -= len(newly)
            dropped += len(newly)
            if status[0] == 2:
                jb = int(bad_row[0])
                raise ValueError(f"controller returned a non-finite command {tuple(bad_cmd)!r} at step {k_next} "
                                 f"(t = {k_next * dt:.3f} s) of run {int(idx[jb])}")
            if not left:
                break
            if status[0] == 1:
                fused = None  # a non-finite observation: the rest step by step, which handles it
            if dropped * 8 > n:
                live = ist[:, T_FINISHED] == 0
                idx, cst, icst, st, ist, queue = idx[live], cst[live], icst[live], st[live], ist[live], queue[live]
                ray_dir, tgt, sc = ray_dir[live], [a[live] for a in tgt], [a[live] for a in sc]
                controller.keep(live)
                dropped = 0
            k = k_next
            continue
        ir = np.empty((n, N_IR))
        bump = np.empty(n, dtype=bool)
        reason = np.empty(n, dtype=np.int64)
        step_native.set_threads(lib)  # per step: another simulation in this process may have changed it
        lib.fz_sim_sense(n, k, g, gi, _ptr(cst), _ptr(icst), _ptr(st), _ptr(ist), _ptr(ray_dir),
                         *(_ptr(a) for a in sc), _ptr(ir), _ptr(bump), _ptr(reason))
        if rec is not None:
            rec.pose[k, idx] = st[:, 0:3]
            rec.ir[k, idx] = ir
            rec.bump[k, idx] = bump
        newly = np.flatnonzero(reason >= 0)
        for j in newly:
            finish(int(j), int(reason[j]), k)
        left -= len(newly)
        dropped += len(newly)
        if not left:
            break
        if dropped * 8 > n:
            # drop the finished runs: the controller would otherwise keep evaluating them
            live = ist[:, T_FINISHED] == 0
            idx, cst, icst, st, ist, queue = idx[live], cst[live], icst[live], st[live], ist[live], queue[live]
            ray_dir, tgt, sc = ray_dir[live], [a[live] for a in tgt], [a[live] for a in sc]
            ir, bump = ir[live], bump[live]
            controller.keep(live)
            n, dropped = int(idx.shape[0]), 0

        obs = BatchObservation(k, k * dt, dt, st[:, 3].copy(), st[:, 4].copy(), st[:, 5].copy(),
                               tgt[0], tgt[1], tgt[2], ir, bump, st[:, S_VO:S_VO + 3].copy())
        cvx, cvy, cw, mode = controller(obs)
        cmd = np.ascontiguousarray(np.column_stack([cvx, cvy, cw]).astype(float))
        bad = ~np.isfinite(cmd).all(axis=1) & (ist[:, T_FINISHED] == 0)
        if bad.any():
            jb = int(np.flatnonzero(bad)[0])
            raise ValueError(f"controller returned a non-finite command {tuple(cmd[jb])!r} at step {k} "
                             f"(t = {k * dt:.3f} s) of run {int(idx[jb])}")
        sat = np.empty(n, dtype=bool)
        acc = np.empty(n, dtype=bool)
        lib.fz_sim_actuate(n, k, g, gi, _ptr(cst), _ptr(icst), _ptr(st), _ptr(ist), _ptr(queue), _ptr(cmd),
                           *(_ptr(a) for a in sc[:5]), _ptr(sat), _ptr(acc))
        if rec is not None:
            rec.vel[k, idx] = st[:, S_VT:S_VT + 3]
            rec.cmd[k, idx] = cmd
            rec.wheel[k, idx] = st[:, S_M:S_M + 3]
            rec.mode[k, idx] = mode
            rec.sat[k, idx] = sat
            rec.acc[k, idx] = acc
        k += 1

    results: list[tuple[Metrics, Trajectory | None]] = []
    for i, item in enumerate(out):
        assert item is not None
        mi = item[0]
        traj = trajectory(rec, i, int(ends[i]), runs[i], params, mi, dt) if rec is not None else None
        results.append((mi, traj))
    return results
