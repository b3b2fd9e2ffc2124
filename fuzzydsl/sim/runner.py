"""One run: the lockstep simulator (:mod:`~fuzzydsl.sim.batch`) with a batch of one.

There is one simulation loop. :func:`simulate` runs any one-run :class:`Controller` object
through it (wrapped in :class:`~fuzzydsl.sim.batch.ScalarBatch`); :func:`run_scenario` builds
the scenario's controller in its batched form when it has one, so a run of ``fuzzyc simulate``
gives the same floats as the same run inside a ``fuzzyc sweep`` batch.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .batch import (
    MODE_STOPPED,
    Perturbation,
    Run,
    RunConfig,
    SensorModel,
    StopReason,
    Trajectory,
    ScalarBatch,
    simulate_runs,
)
from .controllers import Controller
from .robot import Pose, RobotParams
from .sensors import IRSensorArray
from .world import World

if TYPE_CHECKING:
    from .scenario import Scenario

__all__ = ["MODE_STOPPED", "RunConfig", "StopReason", "Trajectory", "simulate", "run_scenario"]


def simulate(
    controller: Controller,
    start: Pose,
    target: Pose,
    world: World | None = None,
    params: RobotParams | None = None,
    sensors: IRSensorArray | SensorModel | None = None,
    config: RunConfig | None = None,
    perturbation: Perturbation | None = None,
    seed: int = 0,
) -> Trajectory:
    """Run ``controller`` from ``start`` until it settles at ``target``, touches an obstacle,
    stalls or reaches the time limit (see :mod:`~fuzzydsl.sim.batch`).

    ``sensors``: a :class:`SensorModel`, or a legacy :class:`IRSensorArray` whose noise flag
    (σ = its ``noise_rel_sigma``) and seed are taken over (single-ray headings as it has them).
    """
    if isinstance(sensors, IRSensorArray):
        model = SensorModel(rays=1, aperture=0.0, noise=sensors.noise_rel_sigma if sensors.noise else 0.0)
        seed = seed if sensors.seed is None else int(sensors.seed)
    else:
        model = sensors if sensors is not None else SensorModel()
    run = Run(start, target, world if world is not None else World(), config or RunConfig(), model,
              perturbation or Perturbation(), seed)
    controller.reset()
    (_, traj), = simulate_runs(ScalarBatch(lambda: controller), [run], params or RobotParams(), record=True)
    assert traj is not None
    return traj


def run_scenario(scenario: Scenario, controller: Controller | None = None) -> Trajectory:
    """Run a loaded scenario; ``controller`` (a one-run object) overrides the file's."""
    params = scenario.robot_params()
    run = scenario.to_run()
    if controller is not None:
        batch = ScalarBatch(lambda: controller)
    else:
        batch = scenario.make_batch_controller(params)
    (_, traj), = simulate_runs(batch, [run], params, record=True)
    assert traj is not None
    return traj
