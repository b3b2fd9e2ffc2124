"""One run in plain Python floats: the fast path of ``fuzzyc simulate``.

The same step as the lockstep loop (:mod:`~fuzzydsl.sim.batch`; sensing, stop checks, control,
latency, kinematics, limits, integration, in that order and with the same formulas), for one
robot and a one-run :class:`~fuzzydsl.sim.controllers.Controller`. numpy is only called where
there are obstacles (ray casting and the swept-segment clearance) or IR noise; a step in free
space is a few dozen float operations and one controller call, where the batch machinery costs
~100 small-array numpy calls per step whatever the batch size (a batch of one runs ~50x slower).

The numbers agree with the batched path to rounding (the one-run controllers follow their
batched forms step by step, and ``math.hypot``/``atan2`` may differ from numpy's in the last
bit), not bit for bit; ``fuzzyc simulate --batched`` replays a sweep's row exactly.
"""

from __future__ import annotations

import math

import numpy as np

from .controllers import Controller, Observation
from .metrics import Metrics, measured
from .noise import standard_normal
from .robot import RobotParams, Velocity, wrap_angle
from .runs import Run, StopReason
from .scene import Scene
from .sensors import FLOOR_VOLTAGE, IR_HEADINGS, MAX_RANGE_M, N_IR
from .trajectory import MODE_STOPPED, Trajectory
from .voltage import voltage

_STALL_ANGLE = math.radians(0.05)
Mat = tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]


def _mat(A: Mat, a: float, b: float, c: float) -> tuple[float, float, float]:
    # the same three products and two sums, left to right, as batch._mat3
    return (a * A[0][0] + b * A[0][1] + c * A[0][2],
            a * A[1][0] + b * A[1][1] + c * A[1][2],
            a * A[2][0] + b * A[2][1] + c * A[2][2])


def _tuple3(M: np.ndarray) -> Mat:
    r = [tuple(float(v) for v in row) for row in M]
    return (r[0], r[1], r[2])  # type: ignore[return-value]


def simulate_one(controller: Controller, run: Run, params: RobotParams, record: bool = True) -> tuple[Metrics, Trajectory | None]:
    """Simulate ``run`` with a one-run ``controller`` (already reset)."""
    cfg, dt = run.config, run.config.dt
    body = params.body_radius
    J, F = _tuple3(params.inverse_matrix()), _tuple3(params.forward_matrix())
    rpm_max, a_lin, a_ang = params.max_motor_rpm, params.max_accel, params.max_angular_accel
    world_frame = params.accel_frame == "world"
    tx, ty, tphi = run.target.x, run.target.y, run.target.phi
    wf = tuple(1.0 + e for e in run.perturbation.wheel_radius_error)
    latency = run.perturbation.latency
    q_len = latency + 1
    queue = [(0.0, 0.0, 0.0)] * q_len
    stall_steps = cfg.stall_steps
    sigma = run.sensors.noise
    seeds = np.array([run.seed % 2**64], dtype=np.uint64)
    scene = Scene.of([run.world])
    obstacles = not scene.empty
    offsets = run.sensors.offsets()
    n_rays = offsets.shape[0]
    ray_dir = (IR_HEADINGS[:, None] + offsets[None, :]).reshape(1, -1)  # (1, 9R)
    reach = body + MAX_RANGE_M

    x, y, phi = run.start.x, run.start.y, wrap_angle(run.start.phi)
    ox_, oy_, ophi = x, y, phi
    m_prev = (0.0, 0.0, 0.0)
    v_odo = (0.0, 0.0, 0.0)
    v_true = (0.0, 0.0, 0.0)
    wpx = wpy = 0.0
    rest_count, best_pos, best_ang, prev_bump = 0, math.inf, math.inf, False
    path, min_clear, collisions, contact_steps = 0.0, math.inf, 0, 0
    peak_rpm = peak_acc = peak_wacc = 0.0
    seg_clear = _seg(scene, x, y, x, y) if obstacles else math.inf
    floor = np.full(N_IR, FLOOR_VOLTAGE)
    rows: list[tuple[float, ...]] = []
    irs: list[np.ndarray] = []
    reason: StopReason = "time_limit"
    k = 0
    for k in range(cfg.max_steps + 1):
        # ---- sense (true pose)
        ir = floor
        if obstacles and scene.near(np.array([x]), np.array([y]), reach)[0]:
            a_ax = IR_HEADINGS + phi
            ox = np.repeat(x + body * np.cos(a_ax), n_rays)[None, :]
            oy = np.repeat(y + body * np.sin(a_ax), n_rays)[None, :]
            a_r = ray_dir + phi
            d = scene.raycast(ox, oy, np.cos(a_r), np.sin(a_r), MAX_RANGE_M)
            ir = voltage(d.reshape(N_IR, n_rays).min(axis=1))
        if sigma > 0.0:
            z = standard_normal(seeds, k, N_IR)[0]
            ir = np.maximum(ir * (1.0 + sigma * z), 0.0)
        bump = seg_clear - body <= 1e-9
        collisions += bump and not prev_bump
        contact_steps += bump
        prev_bump = bump
        min_clear = min(min_clear, seg_clear - body)

        # ---- stop checks
        pos_err = math.hypot(x - tx, y - ty)
        ang_err = abs(wrap_angle(phi - tphi))
        at_rest = math.hypot(v_true[0], v_true[1]) <= cfg.settle_speed and abs(v_true[2]) <= cfg.settle_omega
        inside = pos_err <= cfg.pos_tol and ang_err <= cfg.ang_tol
        better = pos_err < best_pos - 1e-3 or ang_err < best_ang - _STALL_ANGLE
        if better:
            best_pos, best_ang = pos_err, ang_err
        rest_count = rest_count + 1 if at_rest and not inside and not better else 0
        if record:
            irs.append(ir)
        if inside and at_rest:
            reason = "settled"
            break
        if bump and cfg.stop_on_bumper:
            reason = "contact"
            break
        if rest_count >= stall_steps:
            reason = "stalled"
            break
        if k >= cfg.max_steps:
            break

        # ---- control (odometry pose)
        obs = Observation(k, k * dt, dt, ox_, oy_, ophi, tx, ty, tphi, ir.copy(), bool(bump), Velocity(*v_odo))
        c = controller(obs)
        cmd = (float(c[0]), float(c[1]), float(c[2]))
        mode = int(c[3]) if len(c) > 3 else 0
        if not all(math.isfinite(v) for v in cmd):
            raise ValueError(f"controller returned a non-finite command {cmd!r} at step {k} (t = {k * dt:.3f} s) of run 0")
        # ---- actuation: latency queue, kinematics, limits
        if latency:
            queue[k % q_len] = cmd
            exe = queue[(k - latency) % q_len] if k >= latency else (0.0, 0.0, 0.0)
        else:
            exe = cmd
        m = _mat(J, *exe)
        saturated = False
        if rpm_max is not None:
            pk = max(abs(m[0]), abs(m[1]), abs(m[2]))
            if pk > rpm_max:
                saturated = True
                f = rpm_max / pk
                m = (m[0] * f, m[1] * f, m[2] * f)
        accel_limited = False
        if a_lin is not None or a_ang is not None:
            base = m_prev
            if world_frame:
                vp = _mat(F, *m_prev)
                cr, sr = math.cos(-vp[2] * dt), math.sin(-vp[2] * dt)
                base = _mat(J, cr * vp[0] - sr * vp[1], sr * vp[0] + cr * vp[1], vp[2])
            dm = (m[0] - base[0], m[1] - base[1], m[2] - base[2])
            dv = _mat(F, *dm)
            sc = 1.0
            if a_lin is not None:
                nl = math.hypot(dv[0], dv[1])
                if nl > a_lin * dt:
                    sc = a_lin * dt / (nl if nl > 0 else 1.0)
            if a_ang is not None:
                na = abs(dv[2])
                sc = min(sc, a_ang * dt / (na if na > 0 else 1.0) if na > a_ang * dt else 1.0)
            if sc < 1.0:
                accel_limited = True
                m = (base[0] + sc * dm[0], base[1] + sc * dm[1], base[2] + sc * dm[2])
            if world_frame and rpm_max is not None:
                pk = max(abs(m[0]), abs(m[1]), abs(m[2]))
                if pk > rpm_max:
                    f = rpm_max / pk
                    m = (m[0] * f, m[1] * f, m[2] * f)
        om_prev = v_true[2]
        v_odo = _mat(F, *m)
        v_true = _mat(F, m[0] * wf[0], m[1] * wf[1], m[2] * wf[2])
        peak_wacc = max(peak_wacc, abs(v_true[2] - om_prev) / dt)
        peak_rpm = max(peak_rpm, abs(m[0]), abs(m[1]), abs(m[2]))
        # ---- integration, heading first
        phi_t = wrap_angle(phi + v_true[2] * dt)
        ct, st = math.cos(phi_t), math.sin(phi_t)
        wvx, wvy = ct * v_true[0] - st * v_true[1], st * v_true[0] + ct * v_true[1]
        peak_acc = max(peak_acc, math.hypot(wvx - wpx, wvy - wpy) / dt)
        wpx, wpy = wvx, wvy
        nx, ny = x + wvx * dt, y + wvy * dt
        path += math.hypot(nx - x, ny - y)
        seg_clear = _seg(scene, x, y, nx, ny) if obstacles else math.inf
        if record:
            rows.append((x, y, phi, *v_true, *cmd, *m, float(bump), float(mode), float(saturated), float(accel_limited)))
        x, y, phi = nx, ny, phi_t
        phi_o = wrap_angle(ophi + v_odo[2] * dt)
        co, so = math.cos(phi_o), math.sin(phi_o)
        ox_, oy_, ophi = ox_ + (co * v_odo[0] - so * v_odo[1]) * dt, oy_ + (so * v_odo[0] + co * v_odo[1]) * dt, phi_o
        m_prev = m

    metrics = measured(run, reason, k, dt, (x, y, phi), path, min_clear, collisions, contact_steps,
                       peak_rpm, peak_acc, peak_wacc)
    if not record:
        return metrics, None
    rows.append((x, y, phi, *(0.0,) * 9, float(prev_bump), float(MODE_STOPPED), 0.0, 0.0))
    a = np.array(rows, dtype=float).reshape(-1, 16)
    return metrics, Trajectory(
        t=np.arange(a.shape[0], dtype=np.float64) * dt, x=a[:, 0], y=a[:, 1], phi=a[:, 2], vx=a[:, 3], vy=a[:, 4], omega=a[:, 5],
        cmd_vx=a[:, 6], cmd_vy=a[:, 7], cmd_omega=a[:, 8], wheel_rpm=a[:, 9:12].copy(), ir=np.array(irs),
        bumper=a[:, 12] > 0, mode=a[:, 13].astype(np.int64), saturated=a[:, 14] > 0, accel_limited=a[:, 15] > 0,
        reason=reason, start=run.start, target=run.target, config=cfg, params=params, world=run.world,
        metrics=metrics)


def _seg(scene: Scene, ax: float, ay: float, bx: float, by: float) -> float:
    return float(scene.segment_clearance(np.array([ax]), np.array([ay]), np.array([bx]), np.array([by]))[0])
