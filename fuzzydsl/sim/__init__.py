"""Kinematic Robotino 2 simulator: kinematics, IR sensors, world, scenarios, runner.

A controller author needs :class:`Observation`, :class:`Command`, the
:class:`Controller` protocol and :func:`register_controller`; see ``controllers.py``.
"""

from .controllers import (
    CONTROLLERS,
    Command,
    Controller,
    Observation,
    PIController,
    PIParams,
    make_controller,
    register_controller,
)
from .metrics import Metrics, compute_metrics, travelled_distance
from .robot import (
    Pose,
    RobotParams,
    Velocity,
    apply_limits,
    forward_kinematics,
    inverse_kinematics,
    odometry_step,
    paper_matrix,
    robot_to_world,
    saturate_wheels,
    world_to_robot,
    wrap_angle,
)
from .batch import (
    BatchController,
    BatchObservation,
    Perturbation,
    Run,
    ScalarBatch,
    SensorModel,
    simulate_runs,
)
from .runner import MODE_STOPPED, RunConfig, Trajectory, run_scenario, simulate
from .scenario import Scenario, ScenarioError, load_scenario, parse_scenario
from .sensors import (
    FLOOR_VOLTAGE,
    IR_HEADINGS,
    N_IR,
    IRSensorArray,
    bumper,
    distance_to_voltage,
    ir_index,
    voltage_to_distance,
)
from .world import Circle, Polygon, World

__all__ = [
    "CONTROLLERS", "Command", "Controller", "Observation", "PIController", "PIParams",
    "make_controller", "register_controller",
    "Metrics", "compute_metrics", "travelled_distance",
    "Pose", "RobotParams", "Velocity", "apply_limits", "forward_kinematics", "inverse_kinematics",
    "odometry_step", "paper_matrix", "robot_to_world", "saturate_wheels", "world_to_robot", "wrap_angle",
    "BatchController", "BatchObservation", "Perturbation", "Run", "ScalarBatch", "SensorModel", "simulate_runs",
    "make_batch_controller",
    "MODE_STOPPED", "RunConfig", "Trajectory", "run_scenario", "simulate",
    "Scenario", "ScenarioError", "load_scenario", "parse_scenario",
    "FLOOR_VOLTAGE", "IR_HEADINGS", "N_IR", "IRSensorArray", "bumper", "distance_to_voltage",
    "ir_index", "voltage_to_distance",
    "Circle", "Polygon", "World",
]

# Registers the fuzzy controllers (fuzzy_pi, two_fuzzy_pi, straight, avoidance, best).
from . import fuzzy_controllers as _fuzzy_controllers  # noqa: E402,F401
from .batch_controllers import make_batch_controller  # noqa: E402
from . import rule_nav as _rule_nav  # noqa: E402,F401  (registers rules_best)
