"""Does a path with a given clearance exist at all? Free configuration space on a grid, decided both ways.

A body of radius r keeps clearance ≥ m along a path exactly when the path's centre stays where
``World.clearance`` (the simulator's own signed distance) is ≥ R = r + m. That set is tested for
a connection from start to target on a grid of step h, twice, so that a grid answer is a proof:

* **surely free** cells: clearance at the centre ≥ R + h/√2. The clearance is 1-Lipschitz, so the
  whole (convex) cell is free, and so is the union of two 4-neighbouring cells: a 4-connected chain
  of surely free cells from the start's cell to the target's is a real path. → ``feasible``.
* **possibly free** cells: clearance at the centre ≥ R − h/√2; every other cell lies wholly inside
  the forbidden set, so any real path runs through an 8-connected chain of possibly free cells.
  No such chain → ``infeasible``.

Neither (a gap within about h of 2R): the step is halved, down to ``min_step``; still neither gives
``undecided``. The grid is the obstacles' and end points' bounding box padded by R + 3h: outside
the obstacles' box grown by R everything is free, so a path never needs to leave it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from .scene import Scene
from .world import World

BoolArray = npt.NDArray[np.bool_]
Verdict = Literal["feasible", "infeasible", "undecided"]


@dataclass(frozen=True, slots=True)
class Feasibility:
    verdict: Verdict
    step: float  # m, the grid step that decided it (the finest tried if undecided)
    start_clearance: float  # m, body clearance at the start pose (centre distance − r)
    target_clearance: float  # m, the same at the target


def _spread_runs(seen: BoolArray, free: BoolArray) -> BoolArray:
    """Every straight run of free cells along axis 1 that holds a seen cell becomes seen."""
    f = free.ravel()
    starts = free.copy()
    starts[:, 1:] &= ~free[:, :-1]
    ids = np.cumsum(starts.ravel()) - 1
    hit = np.bincount(ids[f], weights=seen.ravel()[f].astype(float), minlength=int(ids[-1]) + 1 if ids.size else 0) > 0
    out = np.zeros(f.shape, dtype=bool)
    out[f] = hit[ids[f]]
    return out.reshape(free.shape)


def _reach(free: BoolArray, seed: BoolArray, goal: BoolArray, diagonal: bool) -> bool:
    """Does the component of the ``seed`` cells within ``free`` (4- or 8-connected) meet ``goal``?

    Grown a whole straight run of free cells at a time, rows then columns (then one diagonal step
    for 8-connectivity), so the passes needed are the path's turns, not its length in cells."""
    seen = seed & free
    goal = goal & free
    if not (seen.any() and goal.any()):
        return False
    while True:
        grown = _spread_runs(seen, free)
        grown = _spread_runs(grown.T, free.T).T
        if diagonal:
            d = grown.copy()
            d[1:, 1:] |= grown[:-1, :-1]
            d[:-1, :-1] |= grown[1:, 1:]
            d[1:, :-1] |= grown[:-1, 1:]
            d[:-1, 1:] |= grown[1:, :-1]
            grown = d & free
        if (grown & goal).any():
            return True
        if np.array_equal(grown, seen):
            return False
        seen = grown


def _grid_clearance(world: World, x0: float, y0: float, nx: int, ny: int, h: float) -> npt.NDArray[np.float64]:
    xs = x0 + h * np.arange(nx)
    ys = y0 + h * np.arange(ny)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
    out = np.empty(pts.shape[0])
    for i in range(0, pts.shape[0], 20000):  # bounded memory: (points × edges) per chunk
        out[i:i + 20000] = world.clearance(pts[i:i + 20000])
    return out.reshape(nx, ny)


def _own_cell(shape: tuple[int, ...], p: npt.NDArray[np.float64], x0: float, y0: float, h: float) -> BoolArray:
    """The cell holding point p: every path from p starts in it."""
    m = np.zeros(shape, dtype=bool)
    m[int(round((p[0] - x0) / h)), int(round((p[1] - y0) / h))] = True
    return m


def _joined_cells(scene: Scene, sure: BoolArray, p: npt.NDArray[np.float64], x0: float, y0: float, h: float,
                  r_need: float) -> BoolArray:
    """Surely free cells near p whose centre p reaches by a straight segment of clearance ≥ r_need
    (checked exactly by :meth:`Scene.segment_clearance`): the path's first (or last) piece."""
    i0, j0 = int(round((p[0] - x0) / h)), int(round((p[1] - y0) / h))
    m = np.zeros_like(sure)
    gi, gj = np.meshgrid(np.arange(max(i0 - 3, 0), min(i0 + 4, sure.shape[0])),
                         np.arange(max(j0 - 3, 0), min(j0 + 4, sure.shape[1])), indexing="ij")
    ii, jj = gi.ravel(), gj.ravel()
    ok = sure[ii, jj]
    ii, jj = ii[ok], jj[ok]
    if ii.size:
        n = ii.size
        sc = scene.take(np.zeros(n, dtype=np.intp))
        seg = sc.segment_clearance(np.full(n, float(p[0])), np.full(n, float(p[1])), x0 + h * ii, y0 + h * jj)
        m[ii[seg >= r_need], jj[seg >= r_need]] = True
    return m


def path_exists(world: World, start: tuple[float, float], target: tuple[float, float], body_radius: float,
                margin: float, step: float = 0.01, min_step: float = 0.0025) -> Feasibility:
    """Is there a path from ``start`` to ``target`` (m) keeping body clearance ≥ ``margin``?"""
    r_need = body_radius + margin
    ends = np.array([start, target], dtype=float)
    c_ends = world.clearance(ends)
    sc, tc = float(c_ends[0]) - body_radius, float(c_ends[1]) - body_radius
    if world.empty:
        return Feasibility("feasible", step, sc, tc)
    if min(sc, tc) < margin:  # an end point itself is too close: no path can start or end there
        return Feasibility("infeasible", 0.0, sc, tc)
    scene = Scene.of([world])
    b = world._bounds
    lo = np.minimum(ends.min(axis=0), (b[:, :2] - b[:, 2:3]).min(axis=0))
    hi = np.maximum(ends.max(axis=0), (b[:, :2] + b[:, 2:3]).max(axis=0))
    h = step
    while True:
        pad = r_need + 3.0 * h
        x0, y0 = lo[0] - pad, lo[1] - pad
        nx = int(math.ceil((hi[0] + pad - x0) / h)) + 1
        ny = int(math.ceil((hi[1] + pad - y0) / h)) + 1
        c = _grid_clearance(world, x0, y0, nx, ny, h)
        slack = h / math.sqrt(2.0)
        own = [_own_cell(c.shape, p, x0, y0, h) for p in ends]
        joined = [_joined_cells(scene, c >= r_need + slack, p, x0, y0, h, r_need) for p in ends]
        if _reach(c >= r_need + slack, joined[0], joined[1], diagonal=False):
            return Feasibility("feasible", h, sc, tc)
        if not _reach(c >= r_need - slack, own[0], own[1], diagonal=True):
            return Feasibility("infeasible", h, sc, tc)
        if h / 2.0 < min_step:
            return Feasibility("undecided", h, sc, tc)
        h /= 2.0
