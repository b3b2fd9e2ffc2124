"""Kinematic Robotino 2 simulator: kinematics, IR sensors, world, scenarios, runner.

A controller author needs :class:`Observation`, :class:`Command`, the
:class:`Controller` protocol and :func:`register_controller`; see ``controllers.py``.
"""

from .controllers import CONTROLLERS, Command, Controller, Observation, make_controller, register_controller
from .pi import PIController, PIParams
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
from .batch_api import BatchController, BatchObservation, ScalarBatch
from .runs import Perturbation, Run, SensorModel
from .batch import simulate_runs
from .registry import make_batch_controller, register_batch_controller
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
    "make_batch_controller", "register_batch_controller",
    "MODE_STOPPED", "RunConfig", "Trajectory", "run_scenario", "simulate",
    "Scenario", "ScenarioError", "load_scenario", "parse_scenario",
    "FLOOR_VOLTAGE", "IR_HEADINGS", "N_IR", "IRSensorArray", "bumper", "distance_to_voltage",
    "ir_index", "voltage_to_distance",
    "Circle", "Polygon", "World",
]

from . import builtin as _builtin  # noqa: E402,F401  (registers the built-in controllers)
