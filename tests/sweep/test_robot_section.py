"""A sweep spec's [robot] table: every run gets it (scenario dict, simulated body), obstacles are
placed clear of the larger body, and a gap narrower than that body is refused, located."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fuzzydsl.sim.scenario import Scenario
from fuzzydsl.sweep.executor import run_chunk
from fuzzydsl.sweep.families import build, total_runs
from fuzzydsl.sweep.loading import parse_spec
from fuzzydsl.sweep.spec import SpecError

SPEC = """
seed = 21
[[controllers]]
name = "pi"
[[families]]
kind = "targets"
runs = 3
[[families]]
kind = "scenes"
runs = 40
distance = [1500.0, 2500.0]
obstacles = [1, 2]
size = [100.0, 200.0]
gap = 460.0
along = [0.0, 1.0]
offset = [-800.0, 800.0]
[robot]
body_radius = {radius}
[simulation]
max_time = 1.0
"""


def test_every_run_gets_the_robot_section() -> None:
    spec = parse_spec(SPEC.format(radius="200.0"), "spec.toml")
    for i in range(total_runs(spec)):
        d, _ = build(spec, i)
        assert Scenario.model_validate(d).robot_params().body_radius == pytest.approx(0.20)


@pytest.mark.parametrize("radius", [180.0, 200.0, 225.0])
def test_obstacles_keep_clear_of_the_body_at_start_and_target(radius: float) -> None:
    spec = parse_spec(SPEC.format(radius=f"{radius}"), "spec.toml")
    for i in range(3, total_runs(spec)):
        d, _ = build(spec, i)
        sc = Scenario.model_validate(d)
        r = sc.robot_params().body_radius
        for p in ((0.0, 0.0), (d["target"]["x"] / 1000.0, d["target"]["y"] / 1000.0)):
            assert float(sc.world().body_clearance(np.array([p]), r).min()) >= 0.05 - 1e-9


FILE = """
seed = 3
[[controllers]]
name = "pi"
[[families]]
kind = "scenarios"
path = "{path}"
[simulation]
"""


@pytest.mark.parametrize("radius", [190.0, 200.0])
def test_the_simulated_body_is_the_spec_s(radius: float) -> None:
    # pi does not read the IR sensors and drives into the obstacle: the same path, but the
    # larger body touches it earlier
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "examples" / "scenarios" / "obstacle_left_2000_1500_phi40.toml"
    plain = parse_spec(FILE.format(path=path), "spec.toml")
    wide = parse_spec(FILE.format(path=path) + f"[robot]\nbody_radius = {radius}\n", "spec.toml")
    a, b = run_chunk(plain, 0, [0])[0], run_chunk(wide, 0, [0])[0]
    assert a["reason"] == b["reason"] == "contact"
    assert b["travelled"] < a["travelled"] - (radius - 180.0) / 1000.0


def test_a_gap_narrower_than_the_body_is_refused() -> None:
    with pytest.raises(SpecError) as ei:
        parse_spec(SPEC.format(radius="240.0"), "spec.toml")
    assert "480 mm across" in str(ei.value) and "spec.toml:" in str(ei.value)
