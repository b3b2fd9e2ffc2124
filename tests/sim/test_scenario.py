"""Scenario loading and its error messages (fuzzydsl.sim.scenario)."""

import math
from pathlib import Path

import pytest

from fuzzydsl.sim.scenario import ScenarioError, load_scenario, parse_scenario
from fuzzydsl.sim.world import Circle, Polygon

SCENARIOS = Path(__file__).resolve().parents[2] / "examples" / "scenarios"

GOOD = """\
name = "demo"
[start]
x = 100.0
phi = 90.0
[target]
x = 2000
y = 1500
phi = 40.0
[[obstacles]]
type = "circle"
x = 810
y = 920
radius = 150
[[obstacles]]
type = "polygon"
vertices = [[1000, 0], [1300, 0], [1300, 300]]
[simulation]
dt = 0.1
max_time = 20.0
[simulation.tolerance]
position = 10.0
angle = 1.0
[robot]
limit_acceleration = false
[controller]
name = "pi"
[controller.params]
kp = 0.8
"""


def write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "s.toml"
    p.write_text(text)
    return p


def test_good_file_converts_units(tmp_path):
    sc = load_scenario(write(tmp_path, GOOD))
    assert sc.start_pose().x == pytest.approx(0.1) and sc.start_pose().phi == pytest.approx(math.pi / 2)
    t = sc.target_pose()
    assert (t.x, t.y, t.phi) == pytest.approx((2.0, 1.5, math.radians(40)))
    w = sc.world()
    assert w.obstacles[0] == Circle(0.81, 0.92, 0.15)
    assert isinstance(w.obstacles[1], Polygon) and w.obstacles[1].vertices[1] == pytest.approx((1.3, 0.0))
    cfg = sc.run_config()
    assert cfg.dt == 0.1 and cfg.max_steps == 200 and cfg.pos_tol == pytest.approx(0.01)
    assert cfg.ang_tol == pytest.approx(math.radians(1.0))
    rp = sc.robot_params()
    assert rp.max_accel is None and rp.max_angular_accel is None and rp.max_motor_rpm == 3000.0
    assert sc.make_controller().p.kp == (0.8, 0.8, 0.8)


def test_unknown_key_names_file_line_and_key(tmp_path):
    p = write(tmp_path, GOOD.replace("dt = 0.1", "dtt = 0.1"))
    with pytest.raises(ScenarioError) as ei:
        load_scenario(p)
    msg = str(ei.value)
    # line 18 is "dtt = 0.1"
    assert f"{p}:18:1: simulation.dtt: unknown key (allowed: dt," in msg


def test_unknown_key_inside_obstacle(tmp_path):
    p = write(tmp_path, GOOD.replace("radius = 150", "radius = 150\ncolour = 'red'"))
    with pytest.raises(ScenarioError) as ei:
        load_scenario(p)
    assert f"{p}:14:1: obstacles[0].colour: unknown key" in str(ei.value)


def test_missing_target(tmp_path):
    text = GOOD.replace("[target]\nx = 2000\ny = 1500\nphi = 40.0\n", "")
    p = write(tmp_path, text)
    with pytest.raises(ScenarioError) as ei:
        load_scenario(p)
    assert f"{p}: target: required key is missing" in str(ei.value)


def test_missing_target_angle_points_at_table(tmp_path):
    p = write(tmp_path, GOOD.replace("phi = 40.0\n", ""))
    with pytest.raises(ScenarioError) as ei:
        load_scenario(p)
    assert f"{p}:5:1: target.phi: required key is missing" in str(ei.value)


def test_bad_type(tmp_path):
    p = write(tmp_path, GOOD.replace("y = 1500", 'y = "1500"'))
    with pytest.raises(ScenarioError) as ei:
        load_scenario(p)
    msg = str(ei.value)
    assert f"{p}:7:1: target.y: Input should be a valid number" in msg and "'1500'" in msg


def test_bad_value_and_bad_obstacle_type(tmp_path):
    p = write(tmp_path, GOOD.replace("radius = 150", "radius = -5").replace('type = "polygon"', 'type = "star"'))
    with pytest.raises(ScenarioError) as ei:
        load_scenario(p)
    msg = str(ei.value)
    assert f"{p}:13:1: obstacles[0].radius: Input should be greater than 0" in msg
    assert f"{p}:15:1: obstacles[1].type:" in msg


def test_toml_syntax_error_has_line(tmp_path):
    p = write(tmp_path, GOOD.replace("x = 2000", "x = = 2000"))
    with pytest.raises(ScenarioError) as ei:
        load_scenario(p)
    assert f"{p}:6:5: <toml>:" in str(ei.value)


def test_start_inside_obstacle_rejected(tmp_path):
    p = write(tmp_path, GOOD.replace("x = 100.0", "x = 800.0\ny = 900.0"))
    with pytest.raises(ScenarioError) as ei:
        load_scenario(p)
    assert f"{p}:2:2: start: pose (800, 900) mm" in str(ei.value)


def test_bad_controller_name_and_param(tmp_path):
    sc = load_scenario(write(tmp_path, GOOD.replace('name = "pi"', 'name = "nope"')))
    with pytest.raises(ScenarioError, match=r"s.toml:26:1: controller.name: unknown controller 'nope'"):
        sc.make_controller()
    sc = load_scenario(write(tmp_path, GOOD.replace("kp = 0.8", "kpp = 0.8")))
    with pytest.raises(ScenarioError, match=r"s.toml:28:1: controller.params.kpp: unknown key"):
        sc.make_controller()


def test_missing_file():
    with pytest.raises(ScenarioError, match="no_such.toml"):
        load_scenario("no_such.toml")


def test_shipped_scenarios_load():
    files = sorted(SCENARIOS.glob("*.toml"))
    assert len(files) == 12
    for f in files:
        sc = load_scenario(f)
        sc.make_controller()
        assert sc.name == f.stem


def test_parse_from_text_names_the_given_source():
    with pytest.raises(ScenarioError, match=r"^invalid scenario\n  inline.toml: target: required key is missing"):
        parse_scenario("", source="inline.toml")
