"""Static obstacles: circles and polygons, vectorised ray casting and clearance.

All geometry is in metres in the world frame. Obstacles are packed once into arrays
(circles as (N, 3) rows cx, cy, r; polygon edges as (M, 4) rows x0, y0, x1, y1) so
one call casts every IR ray against every obstacle without Python loops.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class Circle:
    """Disc obstacle: centre (x, y) and radius r, in m."""

    x: float
    y: float
    r: float

    def __post_init__(self) -> None:
        if not self.r > 0.0:
            raise ValueError(f"circle radius must be > 0, got {self.r!r}")


@dataclass(frozen=True, slots=True)
class Polygon:
    """Simple polygon obstacle, vertices in m (either winding, closed implicitly)."""

    vertices: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        if len(self.vertices) < 3:
            raise ValueError(f"polygon needs at least 3 vertices, got {len(self.vertices)}")

    def edges(self) -> FloatArray:
        """(n, 4) array of edges x0, y0, x1, y1, closing the last vertex to the first."""
        v = np.asarray(self.vertices, dtype=float)
        w = np.roll(v, -1, axis=0)
        return np.hstack([v, w])


Obstacle = Circle | Polygon


@dataclass(slots=True)
class World:
    """A set of static obstacles with vectorised queries."""

    obstacles: tuple[Obstacle, ...] = ()
    _circles: FloatArray = field(init=False, repr=False)
    _edges: FloatArray = field(init=False, repr=False)
    _edge_start: npt.NDArray[np.intp] = field(init=False, repr=False)
    _bounds: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.obstacles = tuple(self.obstacles)
        circles = [(o.x, o.y, o.r) for o in self.obstacles if isinstance(o, Circle)]
        self._circles = np.asarray(circles, dtype=float).reshape(-1, 3)
        polys = [o for o in self.obstacles if isinstance(o, Polygon)]
        edges = [p.edges() for p in polys]
        self._edges = np.vstack(edges) if edges else np.zeros((0, 4))
        # Edges of one polygon are contiguous; their start indices feed np.add.reduceat.
        self._edge_start = np.cumsum([0] + [len(e) for e in edges[:-1]]).astype(np.intp)
        # Bounding circle (cx, cy, r) of every obstacle, for a cheap "anything near?" test.
        b = [(o.x, o.y, o.r) for o in self.obstacles if isinstance(o, Circle)]
        for p in polys:
            v = np.asarray(p.vertices, dtype=float)
            c = v.mean(axis=0)
            b.append((c[0], c[1], float(np.hypot(*(v - c).T).max())))
        self._bounds = np.asarray(b, dtype=float).reshape(-1, 3)

    @classmethod
    def of(cls, obstacles: Sequence[Obstacle]) -> World:
        return cls(tuple(obstacles))

    @property
    def empty(self) -> bool:
        return not self.obstacles

    def anything_within(self, x: float, y: float, reach: float) -> bool:
        """Broad phase: could any obstacle lie within ``reach`` of (x, y)? (bounding circles)"""
        if self.empty:
            return False
        b = self._bounds
        d = np.hypot(b[:, 0] - x, b[:, 1] - y) - b[:, 2]
        return bool(d.min() <= reach)

    # ------------------------------------------------------------------ rays
    def raycast(self, origins: FloatArray, directions: FloatArray, max_range: float = np.inf) -> FloatArray:
        """Distance along each ray to the first obstacle boundary, ``inf`` if none ≤ max_range.

        ``origins`` and ``directions`` are (K, 2); directions must be unit vectors.
        Circle: smallest t ≥ 0 of |o + t·d − c|² = r²; an origin inside a circle gives 0.
        Segment: solve o + t·d = p + u·(q − p) with 0 ≤ u ≤ 1, t ≥ 0 (2-D cross products).
        An origin inside a polygon also gives 0, so a sensor buried in an obstacle reads
        "touching" rather than the far wall.
        """
        o = np.asarray(origins, dtype=float)
        d = np.asarray(directions, dtype=float)
        best = np.full(o.shape[0], np.inf)
        if self._circles.shape[0]:
            c = self._circles
            oc = o[:, None, :] - c[None, :, :2]  # (K, N, 2)
            b = np.einsum("kni,ki->kn", oc, d)
            cc = np.einsum("kni,kni->kn", oc, oc) - c[None, :, 2] ** 2
            disc = b * b - cc
            hit = disc >= 0.0
            sq = np.sqrt(np.where(hit, disc, 0.0))
            t0 = -b - sq
            # inside (cc < 0): the near root t0 < 0 → distance 0; ahead: t0 ≥ 0; else no hit
            t = np.where(cc <= 0.0, 0.0, np.where(t0 >= 0.0, t0, np.inf))
            t = np.where(hit, t, np.inf)
            best = np.minimum(best, t.min(axis=1))
        if self._edges.shape[0]:
            e = self._edges
            p = e[None, :, :2]
            s = (e[:, 2:] - e[:, :2])[None, :, :]  # (1, M, 2)
            dd = d[:, None, :]
            denom = dd[..., 0] * s[..., 1] - dd[..., 1] * s[..., 0]  # d × s
            w = p - o[:, None, :]  # (K, M, 2)
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (w[..., 0] * s[..., 1] - w[..., 1] * s[..., 0]) / denom  # (w × s)/(d × s)
                u = (w[..., 0] * dd[..., 1] - w[..., 1] * dd[..., 0]) / denom  # (w × d)/(d × s)
            ok = (np.abs(denom) > 1e-15) & (t >= 0.0) & (u >= 0.0) & (u <= 1.0)
            t = np.where(ok, t, np.inf)
            best = np.minimum(best, t.min(axis=1))
            inside = self.inside_polygon(o)
            best = np.where(inside, 0.0, best)
        return np.where(best <= max_range, best, np.inf)

    # ------------------------------------------------------------ distances
    def inside_polygon(self, points: FloatArray) -> npt.NDArray[np.bool_]:
        """True where a point lies inside any polygon (even-odd crossing rule per polygon)."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        if not self._edges.shape[0]:
            return np.zeros(pts.shape[0], dtype=bool)
        e = self._edges
        px, py = pts[:, 0:1], pts[:, 1:2]
        x0, y0, x1, y1 = e[:, 0], e[:, 1], e[:, 2], e[:, 3]
        straddle = (y0 > py) != (y1 > py)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = x0 + (py - y0) * (x1 - x0) / (y1 - y0)
        cross = straddle & (px < xc)  # (P, M)
        counts = np.add.reduceat(cross.astype(np.intp), self._edge_start, axis=1)  # (P, n_poly)
        return np.asarray((counts % 2 == 1).any(axis=1), dtype=np.bool_)

    def clearance(self, points: FloatArray) -> FloatArray:
        """Signed distance from each point to the nearest obstacle surface (m; < 0 inside).

        ``inf`` when the world is empty. Circles: |p − c| − r. Polygons: distance to the
        nearest edge, negated inside.
        """
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        best = np.full(pts.shape[0], np.inf)
        if self._circles.shape[0]:
            c = self._circles
            dc = np.hypot(pts[:, None, 0] - c[None, :, 0], pts[:, None, 1] - c[None, :, 1]) - c[None, :, 2]
            best = np.minimum(best, dc.min(axis=1))
        if self._edges.shape[0]:
            e = self._edges
            a = e[None, :, :2]
            ab = (e[:, 2:] - e[:, :2])[None, :, :]
            ap = pts[:, None, :] - a
            L2 = np.einsum("pmi,pmi->pm", ab, ab)
            u = np.clip(np.einsum("pmi,pmi->pm", ap, ab) / np.where(L2 > 0, L2, 1.0), 0.0, 1.0)
            diff = ap - u[..., None] * ab
            dp = np.sqrt(np.einsum("pmi,pmi->pm", diff, diff)).min(axis=1)
            dp = np.where(self.inside_polygon(pts), -dp, dp)
            best = np.minimum(best, dp)
        return best

    def body_clearance(self, points: FloatArray, body_radius: float) -> FloatArray:
        """Gap between a body circle centred at each point and the nearest obstacle (m)."""
        return self.clearance(points) - body_radius

    def in_contact(self, x: float, y: float, body_radius: float) -> bool:
        """Bumper model: the body circle touches or overlaps an obstacle.

        "Touches" allows 1 nm, so a contact placed exactly at the body radius is not
        lost to floating-point rounding.
        """
        r = body_radius + 1e-9
        if not self.anything_within(x, y, r):
            return False
        return bool(self.clearance(np.array([[x, y]]))[0] <= r)
