"""rules/nav_avoid.fz, best's copy of the paper's avoidance base: where it was changed to keep its
margin it does what its header says, on random voltages of the sensors the case leaves free, and
the paper's base (rules/avoidance.fz, unchanged) does not."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzydsl.sim.rulebases import evaluate_rows, load_rule_base

SENSORS = ("IR1", "IR2", "IR3", "IR8", "IR9")
far = st.floats(0.0, 0.5)  # fully Far (below 0.5 V, ~26 cm)
close = st.floats(1.3, 3.1)  # fully Close (above 1.3 V, ~10 cm)


def test_it_loads_lint_clean() -> None:
    from pathlib import Path

    import fuzzydsl

    assert fuzzydsl.load(Path(__file__).resolve().parents[2] / "rules" / "nav_avoid.fz").diagnostics == ()


def outputs(name: str, v: dict[str, float]) -> dict[str, float]:
    rb = load_rule_base(name, "engine", None)
    return {k: float(x[0]) for k, x in evaluate_rows(rb, {s: np.array([v[s]]) for s in SENSORS}).items()}


@settings(max_examples=30, deadline=None)
@given(far, far, close, far, far)
def test_an_obstacle_seen_only_on_the_left_side_pushes_right(ir1: float, ir2: float, ir3: float, ir8: float,
                                                             ir9: float) -> None:
    v = dict(IR1=ir1, IR2=ir2, IR3=ir3, IR8=ir8, IR9=ir9)
    assert outputs("nav_avoid.fz", v)["Vyob"] < -0.05
    assert abs(outputs("avoidance.fz", v)["Vyob"]) < 1e-9  # the paper's base drives straight on


@settings(max_examples=30, deadline=None)
@given(close, far, far, far, far)
def test_a_close_obstacle_ahead_makes_it_back_off(ir1: float, ir2: float, ir3: float, ir8: float, ir9: float) -> None:
    v = dict(IR1=ir1, IR2=ir2, IR3=ir3, IR8=ir8, IR9=ir9)
    assert outputs("nav_avoid.fz", v)["Vxob"] < -0.05
    assert outputs("avoidance.fz", v)["Vxob"] >= 0.0


@settings(max_examples=30, deadline=None)
@given(far, far, far, far, far)
def test_nothing_near_drives_straight_on_like_the_papers_base(ir1: float, ir2: float, ir3: float, ir8: float,
                                                             ir9: float) -> None:
    v = dict(IR1=ir1, IR2=ir2, IR3=ir3, IR8=ir8, IR9=ir9)
    a, b = outputs("nav_avoid.fz", v), outputs("avoidance.fz", v)
    assert abs(a["Vyob"]) < 1e-9 and abs(a["Omegaob"]) < 1e-9
    assert abs(a["Vxob"] - b["Vxob"]) < 0.02
