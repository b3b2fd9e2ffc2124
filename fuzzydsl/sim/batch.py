"""Lockstep simulation: N runs advance together, one batched controller call per step.

Every step, for all live runs at once:

1. sense at the true pose: IR beam cones (:class:`SensorModel`; rays cast only for runs with an
   obstacle within reach), bumper = the body touched an obstacle during the last step
   (continuous: the swept segment's clearance, not only the sampled pose);
2. stop a run when it has **settled** (true pose within ``pos_tol`` and ``ang_tol`` of the
   target *and* the executed speed below ``settle_speed``/``settle_omega``), on **contact**
   (if ``stop_on_bumper``), when it has **stalled** (at rest outside the tolerance for
   ``stall_time``) or at the **time limit**; its metrics are taken at that pose and it drops
   out of the batch;
3. one controller call for the live runs → robot-frame commands;
4. actuation latency (the command of ``latency`` periods ago is executed), inverse kinematics,
   wheel-speed saturation, the acceleration ramp (body or world frame,
   :attr:`RobotParams.accel_frame`);
5. forward kinematics: the odometry velocity from the nominal wheel radius (what the encoders
   report), the true velocity from the perturbed radii; Euler step of both poses, heading
   first (A2 ``Odometry.cpp``). The controller sees the odometry pose.

A run's numbers depend only on its own inputs: the arithmetic on a run's elements is the same
in a batch of one and of ten thousand (elementwise numpy operations, minima, no sums across
runs), and its noise is a hash of (seed, step, channel). :func:`simulate_runs` on a list gives
the same floats, bit for bit, as on each run alone.
"""

from __future__ import annotations

import math
from typing import Callable, Literal, Sequence

import numpy as np
import numpy.typing as npt

from .batch_api import BatchController, BatchObservation, ScalarBatch
from .metrics import Metrics, measured
from .noise import standard_normal
from .recording import Rec, trajectory
from .robot import RobotParams
from .runs import (DEFAULT_APERTURE, DEFAULT_RAYS, Perturbation, Run, RunConfig, SensorModel, StopReason,
                   wrap)
from .scene import Scene
from .sensors import FLOOR_VOLTAGE, IR_HEADINGS, MAX_RANGE_M, N_IR
from .trajectory import MODE_STOPPED, REASONS, Trajectory
from . import batch_native, step_native
from .voltage import voltage

__all__ = ["BatchController", "BatchObservation", "DEFAULT_APERTURE", "DEFAULT_RAYS", "MODE_STOPPED",
           "Perturbation", "Run", "RunConfig", "ScalarBatch", "SensorModel", "StopReason", "Trajectory",
           "simulate_runs", "wrap"]

FloatArray = npt.NDArray[np.float64]
_STALL_ANGLE = math.radians(0.05)


def simulate_runs(
    controller: BatchController,
    runs: Sequence[Run],
    params: RobotParams | None = None,
    record: bool = False,
    on_finish: Callable[[int, Metrics], None] | None = None,
    kernel: Literal["auto", "c", "numpy"] = "auto",
) -> list[tuple[Metrics, Trajectory | None]]:
    """Simulate ``runs`` in lockstep with one ``controller`` (see module docstring).

    Returns (metrics, trajectory or None) per run, in the order given. ``record`` keeps the full
    trajectories (memory grows with runs × steps: meant for a few runs). ``on_finish(i, m)`` is
    called as each run ends (progress reporting). ``kernel``: the step in C
    (:mod:`~fuzzydsl.sim.step_native`; ``auto`` takes it where a C compiler exists) or in numpy
    (below); the two give the same floats (``tests/sim/test_step_kernel.py``).
    """
    params = params or RobotParams()
    if not runs:
        return []
    if any(r.config.dt != runs[0].config.dt for r in runs):
        raise ValueError("runs of one batch must share dt")
    lib = None
    if kernel != "numpy":
        lib = step_native.load(required=kernel == "c")
    if lib is not None:
        return batch_native.simulate(lib, controller, runs, params, record, on_finish)
    return _simulate_numpy(controller, runs, params, record, on_finish)


def _simulate_numpy(
    controller: BatchController,
    runs: Sequence[Run],
    params: RobotParams,
    record: bool,
    on_finish: Callable[[int, Metrics], None] | None,
) -> list[tuple[Metrics, Trajectory | None]]:
    """The lockstep loop in numpy: every step a few hundred array operations over the batch."""
    params = params or RobotParams()
    n0 = len(runs)
    if not n0:
        return []
    dt = runs[0].config.dt
    if any(r.config.dt != dt for r in runs):
        raise ValueError("runs of one batch must share dt")
    body = params.body_radius
    J = params.inverse_matrix()
    F = params.forward_matrix()
    rpm_max = params.max_motor_rpm
    a_lin, a_ang = params.max_accel, params.max_angular_accel
    world_frame = params.accel_frame == "world"

    # -- per-run constants (arrays over the live runs; compressed as runs finish)
    idx = np.arange(n0)
    start = np.array([(r.start.x, r.start.y, wrap(np.float64(r.start.phi))) for r in runs], dtype=float).reshape(n0, 3)
    tgt = np.array([(r.target.x, r.target.y, r.target.phi) for r in runs], dtype=float).reshape(n0, 3)
    pos_tol = np.array([r.config.pos_tol for r in runs])
    ang_tol = np.array([r.config.ang_tol for r in runs])
    v_tol = np.array([r.config.settle_speed for r in runs])
    w_tol = np.array([r.config.settle_omega for r in runs])
    max_steps = np.array([r.config.max_steps for r in runs], dtype=np.int64)
    stall_steps = np.array([r.config.stall_steps for r in runs], dtype=np.int64)
    stop_bump = np.array([r.config.stop_on_bumper for r in runs])
    wheel_f = 1.0 + np.array([r.perturbation.wheel_radius_error for r in runs], dtype=float).reshape(n0, 3)
    latency = np.array([r.perturbation.latency for r in runs], dtype=np.int64)
    seeds = np.array([r.seed % 2**64 for r in runs], dtype=np.uint64)
    noise = np.array([r.sensors.noise for r in runs])
    scene = Scene.of([r.world for r in runs])
    # ray layout per run: sensor axis (origin on the body circle) and ray direction
    sens = [r.sensors for r in runs]
    n_rays = max(sm.rays for sm in sens)
    ray_off = np.zeros((n0, n_rays))
    for i, sm in enumerate(sens):
        o = sm.offsets()
        ray_off[i, :len(o)] = o
        ray_off[i, len(o):] = o[-1]  # repeat a ray: the minimum over the cone is unchanged
    reach = body + MAX_RANGE_M
    lat_max = int(latency.max())
    q_len = lat_max + 1

    # -- state
    true = start.copy()
    odo = start.copy()
    m_prev = np.zeros((n0, 3))
    v_odo = np.zeros((n0, 3))
    v_true = np.zeros((n0, 3))
    w_prev_true = np.zeros((n0, 2))  # world-frame planar velocity of the last step (true)
    queue = np.zeros((n0, q_len, 3))
    rest_count = np.zeros(n0, dtype=np.int64)
    best_pos = np.full(n0, np.inf)
    finished = np.zeros(n0, dtype=bool)
    best_ang = np.full(n0, np.inf)
    prev_bump = np.zeros(n0, dtype=bool)
    # online metrics
    path = np.zeros(n0)
    min_clear = np.full(n0, np.inf)
    collisions = np.zeros(n0, dtype=np.int64)
    contact_steps = np.zeros(n0, dtype=np.int64)
    peak_rpm = np.zeros(n0)
    peak_acc = np.zeros(n0)
    peak_wacc = np.zeros(n0)
    seg_clear = scene.segment_clearance(true[:, 0], true[:, 1], true[:, 0], true[:, 1])  # step 0: the point

    steps_cap = int(max_steps.max()) + 1
    rec = None
    if record:
        rec = Rec.zeros(steps_cap, n0)
    out: list[tuple[Metrics, Trajectory | None] | None] = [None] * n0
    ends = np.zeros(n0, dtype=np.int64)

    controller.reset(n0)
    ray_dir_base = IR_HEADINGS[None, :, None] + ray_off[:, None, :]  # (n, 9, R)
    axis = IR_HEADINGS[None, :]
    for k in range(steps_cap):
        n = int(idx.shape[0])
        x, y, phi = true[:, 0], true[:, 1], true[:, 2]
        # ---- sense (true pose)
        ir = np.full((n, N_IR), FLOOR_VOLTAGE)
        if not scene.empty:
            near = scene.near(x, y, reach)
            if near.any():
                sub = scene.take(near)
                xs, ys, ps = x[near], y[near], phi[near]
                a_ax = axis + ps[:, None]  # (m, 9)
                ox = np.repeat(xs[:, None] + body * np.cos(a_ax), n_rays, axis=1)  # (m, 9R)
                oy = np.repeat(ys[:, None] + body * np.sin(a_ax), n_rays, axis=1)
                a_r = (ray_dir_base[near] + ps[:, None, None]).reshape(ox.shape)
                d = sub.raycast(ox, oy, np.cos(a_r), np.sin(a_r), MAX_RANGE_M)
                ir[near] = voltage(d.reshape(-1, N_IR, n_rays).min(axis=2))
        noisy = noise > 0.0
        if noisy.any():
            z = standard_normal(seeds[noisy], k, N_IR)
            ir[noisy] = np.maximum(ir[noisy] * (1.0 + noise[noisy, None] * z), 0.0)
        bump = seg_clear - body <= 1e-9  # the body circle touched (1 nm slack for rounding)
        collisions += bump & ~prev_bump
        contact_steps += bump
        prev_bump = bump
        min_clear = np.minimum(min_clear, seg_clear - body)

        # ---- stop checks
        pos_err = np.hypot(x - tgt[:, 0], y - tgt[:, 1])
        ang_err = np.abs(wrap(phi - tgt[:, 2]))
        at_rest = (np.hypot(v_true[:, 0], v_true[:, 1]) <= v_tol) & (np.abs(v_true[:, 2]) <= w_tol)
        inside = (pos_err <= pos_tol) & (ang_err <= ang_tol)
        # progress: 1 mm or 0.05° closer than at the last progress (a creeping approach is not
        # a stall); the reference moves only when there is progress
        better = (pos_err < best_pos - 1e-3) | (ang_err < best_ang - _STALL_ANGLE)
        best_pos, best_ang = np.where(better, pos_err, best_pos), np.where(better, ang_err, best_ang)
        rest_count = np.where(at_rest & ~inside & ~better, rest_count + 1, 0)
        settled = inside & at_rest
        contact = bump & stop_bump & ~settled
        stalled = (rest_count >= stall_steps) & ~settled & ~contact
        timeout = (k >= max_steps) & ~settled & ~contact & ~stalled
        done = settled | contact | stalled | timeout
        if rec is not None:
            rec.pose[k, idx] = true
            rec.ir[k, idx] = ir
            rec.bump[k, idx] = bump
        newly = done & ~finished
        if newly.any():
            reason = np.where(settled, 0, np.where(contact, 1, np.where(stalled, 2, 3)))
            for j in np.flatnonzero(newly):
                i = int(idx[j])
                mi = measured(runs[i], REASONS[int(reason[j])], k, dt,
                              (float(true[j, 0]), float(true[j, 1]), float(true[j, 2])), float(path[j]),
                              float(min_clear[j]), int(collisions[j]), int(contact_steps[j]), float(peak_rpm[j]),
                              float(peak_acc[j]), float(peak_wacc[j]))
                ends[i] = k
                out[i] = (mi, None)
                if on_finish is not None:
                    on_finish(i, mi)
            finished = finished | newly
            if finished.all():
                break
        # Finished runs keep stepping (their results are stored; runs do not interact) until a
        # quarter of the batch has finished: compressing ~40 arrays every step costs more.
        if finished.sum() * 4 > finished.shape[0]:
            live = ~finished
            idx = idx[live]
            true, odo, m_prev, v_odo, v_true = true[live], odo[live], m_prev[live], v_odo[live], v_true[live]
            w_prev_true, queue, rest_count, prev_bump = w_prev_true[live], queue[live], rest_count[live], prev_bump[live]
            best_pos, best_ang = best_pos[live], best_ang[live]
            path, min_clear, collisions, contact_steps = path[live], min_clear[live], collisions[live], contact_steps[live]
            peak_rpm, peak_acc, peak_wacc = peak_rpm[live], peak_acc[live], peak_wacc[live]
            tgt, pos_tol, ang_tol, v_tol, w_tol = tgt[live], pos_tol[live], ang_tol[live], v_tol[live], w_tol[live]
            max_steps, stall_steps, stop_bump, wheel_f = max_steps[live], stall_steps[live], stop_bump[live], wheel_f[live]
            latency, seeds, noise, ray_off = latency[live], seeds[live], noise[live], ray_off[live]
            ray_dir_base = ray_dir_base[live]
            scene = scene.take(live)
            ir, bump = ir[live], bump[live]
            controller.keep(live)
            n = int(idx.shape[0])

            finished = finished[live]

        # ---- control (odometry pose)
        obs = BatchObservation(k, k * dt, dt, odo[:, 0].copy(), odo[:, 1].copy(), odo[:, 2].copy(),
                               tgt[:, 0], tgt[:, 1], tgt[:, 2], ir, bump, v_odo.copy())
        cvx, cvy, cw, mode = controller(obs)
        cmd = np.column_stack([cvx, cvy, cw]).astype(float)
        bad = ~np.isfinite(cmd).all(axis=1) & ~finished
        if bad.any():
            jb = int(np.flatnonzero(bad)[0])
            raise ValueError(f"controller returned a non-finite command {tuple(cmd[jb])!r} at step {k} "
                             f"(t = {k * dt:.3f} s) of run {int(idx[jb])}")
        # ---- actuation: latency queue, kinematics, limits
        if lat_max:
            queue[:, k % q_len] = cmd
            src = (k - latency) % q_len
            exe = np.where((k >= latency)[:, None], queue[np.arange(n), src], 0.0)
        else:
            exe = cmd
        m_cmd = _mat3(J, exe)
        saturated = np.zeros(n, dtype=bool)
        if rpm_max is not None:
            pk = np.abs(m_cmd).max(axis=1)
            saturated = pk > rpm_max
            f = np.where(saturated, rpm_max / np.where(saturated, pk, 1.0), 1.0)
            m_cmd = m_cmd * f[:, None]
        accel_limited = np.zeros(n, dtype=bool)
        m = m_cmd
        if a_lin is not None or a_ang is not None:
            base = m_prev
            if world_frame:
                # the last velocity seen from the current frame: rotated back by the last turn
                vp = _mat3(F, m_prev)
                c, s = np.cos(-vp[:, 2] * dt), np.sin(-vp[:, 2] * dt)
                vr = np.column_stack([c * vp[:, 0] - s * vp[:, 1], s * vp[:, 0] + c * vp[:, 1], vp[:, 2]])
                base = _mat3(J, vr)
            dm = m_cmd - base
            dv = _mat3(F, dm)
            sc = np.ones(n)
            if a_lin is not None:
                nl = np.hypot(dv[:, 0], dv[:, 1])
                sc = np.where(nl > a_lin * dt, a_lin * dt / np.where(nl > 0, nl, 1.0), sc)
            if a_ang is not None:
                na = np.abs(dv[:, 2])
                sc = np.minimum(sc, np.where(na > a_ang * dt, a_ang * dt / np.where(na > 0, na, 1.0), 1.0))
            accel_limited = sc < 1.0
            m = np.where(accel_limited[:, None], base + sc[:, None] * dm, m_cmd)
            if world_frame and rpm_max is not None:
                # the rotated base may lie outside the wheel-limit hexagon: saturate again
                pk = np.abs(m).max(axis=1)
                over = pk > rpm_max
                m = m * np.where(over, rpm_max / np.where(over, pk, 1.0), 1.0)[:, None]
        om_prev = v_true[:, 2]
        v_odo = _mat3(F, m)
        v_true = _mat3(F, m * wheel_f)
        peak_wacc = np.maximum(peak_wacc, np.abs(v_true[:, 2] - om_prev) / dt)
        # ---- metrics of the step and integration (heading first)
        peak_rpm = np.maximum(peak_rpm, np.abs(m).max(axis=1))
        phi_t = wrap(true[:, 2] + v_true[:, 2] * dt)
        ct, st = np.cos(phi_t), np.sin(phi_t)
        wv = np.column_stack([ct * v_true[:, 0] - st * v_true[:, 1], st * v_true[:, 0] + ct * v_true[:, 1]])
        peak_acc = np.maximum(peak_acc, np.hypot(wv[:, 0] - w_prev_true[:, 0], wv[:, 1] - w_prev_true[:, 1]) / dt)
        w_prev_true = wv
        nx, ny = true[:, 0] + wv[:, 0] * dt, true[:, 1] + wv[:, 1] * dt
        path = path + np.hypot(nx - true[:, 0], ny - true[:, 1])
        seg_clear = scene.segment_clearance(true[:, 0], true[:, 1], nx, ny) if not scene.empty else np.full(n, np.inf)
        if rec is not None:
            rec.vel[k, idx] = v_true
            rec.cmd[k, idx] = cmd
            rec.wheel[k, idx] = m
            rec.mode[k, idx] = mode
            rec.sat[k, idx] = saturated
            rec.acc[k, idx] = accel_limited
        true = np.column_stack([nx, ny, phi_t])
        phi_o = wrap(odo[:, 2] + v_odo[:, 2] * dt)
        co, so = np.cos(phi_o), np.sin(phi_o)
        odo = np.column_stack([odo[:, 0] + (co * v_odo[:, 0] - so * v_odo[:, 1]) * dt,
                               odo[:, 1] + (so * v_odo[:, 0] + co * v_odo[:, 1]) * dt, phi_o])
        m_prev = m

    results: list[tuple[Metrics, Trajectory | None]] = []
    for i, item in enumerate(out):
        assert item is not None
        mi = item[0]
        traj = trajectory(rec, i, int(ends[i]), runs[i], params, mi, dt) if rec is not None else None
        results.append((mi, traj))
    return results


def _mat3(A: FloatArray, m: FloatArray) -> FloatArray:
    """(n, 3) rows times a 3×3 matrix, A·mᵢ per row, written out: a BLAS kernel may fuse or
    reorder the three products differently for different batch sizes; this cannot."""
    a, b, c = m[:, 0], m[:, 1], m[:, 2]
    return np.column_stack([a * A[0, 0] + b * A[0, 1] + c * A[0, 2],
                            a * A[1, 0] + b * A[1, 1] + c * A[1, 2],
                            a * A[2, 0] + b * A[2, 1] + c * A[2, 2]])
