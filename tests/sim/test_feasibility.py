"""fuzzydsl.sim.feasibility on hand-built scenes whose answer is known by construction: the target
inside a walled room whose only door is a little narrower or a little wider than 2(r + m), placed,
sized and turned at random (seeded), and free scenes with a narrow gap one can walk around."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fuzzydsl.sim.feasibility import path_exists
from fuzzydsl.sim.world import Circle, Polygon, World


def _box(x0: float, y0: float, x1: float, y1: float, c: float, s: float) -> Polygon:
    return Polygon(tuple((c * x - s * y, s * x + c * y) for x, y in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))))


def room(door: float, door_y: float, turn: float) -> World:
    """Walls 0.1 m thick around [1.2, 2.4] × [−0.7, 0.7], the door (its width) in the left wall at
    door_y, everything turned by ``turn`` about the origin (the start)."""
    c, s = math.cos(turn), math.sin(turn)
    lo, hi = door_y - door / 2, door_y + door / 2
    return World((_box(1.1, -0.8, 2.5, -0.7, c, s), _box(1.1, 0.7, 2.5, 0.8, c, s), _box(2.4, -0.7, 2.5, 0.7, c, s),
                  _box(1.1, -0.7, 1.2, lo, c, s), _box(1.1, hi, 1.2, 0.7, c, s)))


@pytest.mark.parametrize("case", range(6))
def test_a_door_just_wider_than_the_grown_body_lets_through_and_just_narrower_does_not(case: int) -> None:
    rng = np.random.default_rng([15, case])
    r, m = rng.uniform(0.15, 0.25), rng.uniform(0.0, 0.08)
    turn, door_y = rng.uniform(-math.pi, math.pi), rng.uniform(-0.15, 0.15)
    c, s = math.cos(turn), math.sin(turn)
    tx, ty = rng.uniform(1.7, 1.9), rng.uniform(-0.15, 0.15)
    target = (c * tx - s * ty, s * tx + c * ty)
    delta = rng.uniform(0.004, 0.012)  # m: how far the door is from the limit 2(r + m)
    wide = path_exists(room(2 * (r + m) + delta, door_y, turn), (0.0, 0.0), target, r, m)
    narrow = path_exists(room(2 * (r + m) - delta, door_y, turn), (0.0, 0.0), target, r, m)
    assert (wide.verdict, narrow.verdict) == ("feasible", "infeasible")
    # a narrower door that is still wider than the body: contact-free yes, the margin no
    if 2 * (r + m) - delta > 2 * r + 0.01:
        assert path_exists(room(2 * (r + m) - delta, door_y, turn), (0.0, 0.0), target, r, 0.0).verdict == "feasible"


def test_a_closed_room_is_infeasible_and_an_end_point_within_the_margin_is_reported() -> None:
    shut = room(0.0, 0.0, 0.3)
    assert path_exists(shut, (0.0, 0.0), (1.8 * math.cos(0.3), 1.8 * math.sin(0.3)), 0.2, 0.0).verdict == "infeasible"
    w = World((Circle(1.0, 0.0, 0.2),))
    f = path_exists(w, (0.0, 0.0), (1.0, 0.43), 0.2, 0.05)  # the target 30 mm off the circle's grown edge
    assert f.verdict == "infeasible" and f.target_clearance == pytest.approx(0.03)
    assert path_exists(w, (0.0, 0.0), (1.0, 0.43), 0.2, 0.02).verdict == "feasible"


@pytest.mark.parametrize("case", range(4))
def test_a_narrow_gap_in_open_space_is_walked_around(case: int) -> None:
    rng = np.random.default_rng([16, case])
    g = rng.uniform(0.3, 0.45)  # narrower than 2(0.2 + 0.05)
    w = World((Circle(2.0, g / 2 + 0.2, 0.2), Circle(2.0, -g / 2 - 0.2, 0.2)))
    assert path_exists(w, (0.0, 0.0), (4.0, 0.0), 0.2, 0.05).verdict == "feasible"
