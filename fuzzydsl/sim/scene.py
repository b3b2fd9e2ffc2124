"""Obstacles of N runs packed side by side, for lockstep simulation.

Each run has its own obstacles; they are padded to common sizes (circles (N, C, 3) as cx, cy, r;
polygon edges (N, E, 4) as x0, y0, x1, y1 with the polygon each edge belongs to) plus validity
masks, so one numpy expression answers a query for every live run. Padding never enters a
result: a padded entry's value is replaced by ``inf`` (or "not inside") before any reduction,
and reductions are minima and integer counts, so a run's numbers do not depend on which other
runs share its batch (the per-element arithmetic is the same for a batch of one).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import numpy.typing as npt

from .world import Circle, Polygon, World

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


@dataclass(slots=True)
class Scene:
    """Packed obstacles of N runs; every array's first axis is the run."""

    circles: FloatArray  # (N, C, 3)
    circle_ok: BoolArray  # (N, C)
    edges: FloatArray  # (N, E, 4)
    edge_ok: BoolArray  # (N, E)
    edge_poly: npt.NDArray[np.intp]  # (N, E) polygon index within the run, -1 on padding
    n_poly: int  # max polygons in a run
    bounds: FloatArray  # (N, B, 3) bounding circles of all obstacles
    bound_ok: BoolArray  # (N, B)

    @classmethod
    def of(cls, worlds: Sequence[World]) -> Scene:
        n = len(worlds)
        full = [i for i, w in enumerate(worlds) if w.obstacles]  # a sweep in free space: none
        circ = [[o for o in worlds[i].obstacles if isinstance(o, Circle)] for i in full]
        polys = [[o for o in worlds[i].obstacles if isinstance(o, Polygon)] for i in full]
        c_max = max((len(c) for c in circ), default=0)
        e_max = max((sum(len(p.vertices) for p in ps) for ps in polys), default=0)
        p_max = max((len(ps) for ps in polys), default=0)
        b_max = max((len(worlds[i].obstacles) for i in full), default=0)
        circles = np.zeros((n, c_max, 3))
        circle_ok = np.zeros((n, c_max), dtype=bool)
        edges = np.zeros((n, e_max, 4))
        edge_ok = np.zeros((n, e_max), dtype=bool)
        edge_poly = np.full((n, e_max), -1, dtype=np.intp)
        bounds = np.zeros((n, b_max, 3))
        bound_ok = np.zeros((n, b_max), dtype=bool)
        for f, i in enumerate(full):
            w = worlds[i]
            for j, c in enumerate(circ[f]):
                circles[i, j] = (c.x, c.y, c.r)
                circle_ok[i, j] = True
            e0 = 0
            for j, p in enumerate(polys[f]):
                pe = p.edges()
                edges[i, e0:e0 + len(pe)] = pe
                edge_ok[i, e0:e0 + len(pe)] = True
                edge_poly[i, e0:e0 + len(pe)] = j
                e0 += len(pe)
            wb = w._bounds  # (obstacles, 3) bounding circles, computed once by World
            bounds[i, :len(wb)] = wb
            bound_ok[i, :len(wb)] = True
        return cls(circles, circle_ok, edges, edge_ok, edge_poly, p_max, bounds, bound_ok)

    @property
    def n(self) -> int:
        return int(self.circles.shape[0])

    def take(self, idx: npt.NDArray[np.intp] | BoolArray) -> Scene:
        """The scene of a subset of runs (an index array or a mask over the runs)."""
        return Scene(self.circles[idx], self.circle_ok[idx], self.edges[idx], self.edge_ok[idx],
                     self.edge_poly[idx], self.n_poly, self.bounds[idx], self.bound_ok[idx])

    @property
    def empty(self) -> bool:
        return not self.bound_ok.any()

    # ---------------------------------------------------------------- broad phase
    def near(self, x: FloatArray, y: FloatArray, reach: float) -> BoolArray:
        """(N,) could any obstacle of run i lie within ``reach`` of (x_i, y_i)?"""
        if not self.bound_ok.shape[1]:
            return np.zeros(x.shape[0], dtype=bool)
        b = self.bounds
        d = np.hypot(b[..., 0] - x[:, None], b[..., 1] - y[:, None]) - b[..., 2]
        return np.asarray((np.where(self.bound_ok, d, np.inf) <= reach).any(axis=1), dtype=np.bool_)

    # ---------------------------------------------------------------- queries
    def inside(self, px: FloatArray, py: FloatArray) -> BoolArray:
        """(N, K) point k of run i lies inside one of run i's polygons (even-odd rule)."""
        out = np.zeros(px.shape, dtype=bool)
        if not self.n_poly:
            return out
        e = self.edges
        x0, y0, x1, y1 = (e[:, None, :, j] for j in range(4))  # (N, 1, E)
        qx, qy = px[..., None], py[..., None]  # (N, K, 1)
        straddle = (y0 > qy) != (y1 > qy)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = x0 + (qy - y0) * (x1 - x0) / (y1 - y0)
        cross = straddle & (qx < xc) & self.edge_ok[:, None, :]
        for j in range(self.n_poly):
            mine = (self.edge_poly == j)[:, None, :]
            out |= ((cross & mine).sum(axis=2) % 2) == 1
        return out

    def raycast(self, ox: FloatArray, oy: FloatArray, dx: FloatArray, dy: FloatArray, max_range: float) -> FloatArray:
        """(N, K) distance along ray k of run i to run i's first obstacle, ``inf`` beyond max_range.

        The same formulas as :meth:`World.raycast` (an origin inside an obstacle reads 0).
        """
        best = np.full(ox.shape, np.inf)
        if self.circles.shape[1]:
            c = self.circles[:, None, :, :]  # (N, 1, C, 3)
            ocx = ox[..., None] - c[..., 0]
            ocy = oy[..., None] - c[..., 1]
            b = ocx * dx[..., None] + ocy * dy[..., None]
            cc = (ocx * ocx + ocy * ocy) - c[..., 2] * c[..., 2]
            disc = b * b - cc
            hit = disc >= 0.0
            sq = np.sqrt(np.where(hit, disc, 0.0))
            t0 = -b - sq
            t = np.where(cc <= 0.0, 0.0, np.where(t0 >= 0.0, t0, np.inf))
            t = np.where(hit & self.circle_ok[:, None, :], t, np.inf)
            best = np.minimum(best, t.min(axis=2))
        if self.edges.shape[1]:
            e = self.edges[:, None, :, :]  # (N, 1, E, 4)
            sx, sy = e[..., 2] - e[..., 0], e[..., 3] - e[..., 1]
            ddx, ddy = dx[..., None], dy[..., None]
            denom = ddx * sy - ddy * sx
            wx, wy = e[..., 0] - ox[..., None], e[..., 1] - oy[..., None]
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (wx * sy - wy * sx) / denom
                u = (wx * ddy - wy * ddx) / denom
            ok = (np.abs(denom) > 1e-15) & (t >= 0.0) & (u >= 0.0) & (u <= 1.0) & self.edge_ok[:, None, :]
            best = np.minimum(best, np.where(ok, t, np.inf).min(axis=2))
            best = np.where(self.inside(ox, oy), 0.0, best)
        return np.where(best <= max_range, best, np.inf)

    def segment_clearance(self, ax: FloatArray, ay: FloatArray, bx: FloatArray, by: FloatArray) -> FloatArray:
        """(N,) smallest signed distance from the segment a→b of run i to run i's obstacles.

        Continuous, not sampled: circles by the point-to-segment distance of the centre, polygons
        by the segment-to-segment distance of every edge while the segment stays outside; a
        segment that enters a polygon gives 0 or, if an end lies inside, that end's (negative)
        depth (the depth between samples is not searched). ``inf`` for a run without obstacles. A segment of zero
        length is a point.
        """
        best = np.full(ax.shape, np.inf)
        if self.circles.shape[1]:
            c = self.circles
            d = _point_segment(c[..., 0], c[..., 1], ax[:, None], ay[:, None], bx[:, None], by[:, None]) - c[..., 2]
            best = np.minimum(best, np.where(self.circle_ok, d, np.inf).min(axis=1))
        if self.edges.shape[1]:
            e = self.edges
            px, py, qx, qy = e[..., 0], e[..., 1], e[..., 2], e[..., 3]
            a_x, a_y, b_x, b_y = ax[:, None], ay[:, None], bx[:, None], by[:, None]
            da = np.where(self.edge_ok, _point_segment(a_x, a_y, px, py, qx, qy), np.inf).min(axis=1)
            db = np.where(self.edge_ok, _point_segment(b_x, b_y, px, py, qx, qy), np.inf).min(axis=1)
            dm = np.where(self.edge_ok, np.minimum(_point_segment(px, py, a_x, a_y, b_x, b_y),
                                                   _point_segment(qx, qy, a_x, a_y, b_x, b_y)), np.inf).min(axis=1)
            crosses = (_segments_cross(a_x, a_y, b_x, b_y, px, py, qx, qy) & self.edge_ok).any(axis=1)
            ins = self.inside(np.stack([ax, bx], axis=1), np.stack([ay, by], axis=1))
            sa, sb = np.where(ins[:, 0], -da, da), np.where(ins[:, 1], -db, db)
            touching = crosses | ins.any(axis=1)
            # outside all polygons: the exact segment distance; touching one: 0 or the deeper end
            best = np.minimum(best, np.where(touching, np.minimum(np.minimum(sa, sb), 0.0),
                                             np.minimum(np.minimum(da, db), dm)))
        return best


def _point_segment(px: FloatArray, py: FloatArray, ax: FloatArray, ay: FloatArray,
                   bx: FloatArray, by: FloatArray) -> FloatArray:
    """Distance from point p to segment a–b (broadcasting)."""
    abx, aby = bx - ax, by - ay
    apx, apy = px - ax, py - ay
    l2 = abx * abx + aby * aby
    u = np.clip((apx * abx + apy * aby) / np.where(l2 > 0.0, l2, 1.0), 0.0, 1.0)
    return np.hypot(apx - u * abx, apy - u * aby)


def _segments_cross(ax: FloatArray, ay: FloatArray, bx: FloatArray, by: FloatArray,
                    px: FloatArray, py: FloatArray, qx: FloatArray, qy: FloatArray) -> BoolArray:
    """Proper crossing of segments a–b and p–q (strict orientation signs)."""
    def orient(ux: FloatArray, uy: FloatArray, vx: FloatArray, vy: FloatArray, wx: FloatArray, wy: FloatArray) -> FloatArray:
        return (vx - ux) * (wy - uy) - (vy - uy) * (wx - ux)

    d1, d2 = orient(px, py, qx, qy, ax, ay), orient(px, py, qx, qy, bx, by)
    d3, d4 = orient(ax, ay, bx, by, px, py), orient(ax, ay, bx, by, qx, qy)
    return (d1 * d2 < 0.0) & (d3 * d4 < 0.0)
