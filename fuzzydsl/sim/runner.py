"""One run: :func:`simulate` (a controller object) and :func:`run_scenario` (a scenario file).

Both take the one-run loop (:mod:`~fuzzydsl.sim.single`), which is what ``fuzzyc simulate``
needs to be fast; ``batched=True`` takes the lockstep loop with a batch of one instead, which
gives the same floats, bit for bit, as the same run inside a ``fuzzyc sweep`` batch (the
replay of a sweep's failure file).
"""

from __future__ import annotations

from .batch import simulate_runs
from .batch_api import ScalarBatch
from .controllers import Controller
from .registry import make_batch_controller
from .robot import Pose, RobotParams
from .runs import Perturbation, Run, RunConfig, SensorModel, StopReason
from .scenario import Scenario
from .sensors import IRSensorArray
from .single import simulate_one
from .trajectory import MODE_STOPPED, Trajectory
from .world import World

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
    _, traj = simulate_one(controller, run, params or RobotParams())
    assert traj is not None
    return traj


def run_scenario(scenario: Scenario, controller: Controller | None = None, batched: bool = False) -> Trajectory:
    """Run a loaded scenario; ``controller`` (a one-run object) overrides the file's.
    ``batched`` (or ``[simulation] loop = "batched"`` in the file): through the lockstep loop, bit
    for bit a sweep's row (slower for one run)."""
    params = scenario.robot_params()
    run = scenario.to_run()
    if batched or scenario.simulation.loop == "batched":
        batch = ScalarBatch(lambda: controller) if controller is not None else \
            scenario.located(lambda: make_batch_controller(scenario.controller.name, scenario.controller.params, params))
        (_, btraj), = simulate_runs(batch, [run], params, record=True)
        assert btraj is not None
        return btraj
    ctrl = controller if controller is not None else scenario.make_controller(params)
    ctrl.reset()
    _, traj = simulate_one(ctrl, run, params)
    assert traj is not None
    return traj
