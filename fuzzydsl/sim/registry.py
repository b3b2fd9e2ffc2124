"""Batched forms of the registered controllers, by the same names.

A controller module registers its one-run factory with
:func:`~fuzzydsl.sim.controllers.register_controller` and, if it has one, its batched factory
with :func:`register_batch_controller`; :func:`make_batch_controller` falls back to one
one-run object per run (:class:`~fuzzydsl.sim.batch_api.ScalarBatch`) for a controller without
a batched form.
"""

from __future__ import annotations

from typing import Any, Callable, Mapping

from .batch_api import BatchController, ScalarBatch
from .controllers import make_controller
from .robot import RobotParams

BatchFactory = Callable[[Mapping[str, Any], RobotParams], BatchController]
BATCH_CONTROLLERS: dict[str, BatchFactory] = {}


def register_batch_controller(name: str) -> Callable[[BatchFactory], BatchFactory]:
    """Decorator: ``factory(params, robot)`` builds the batched form of controller ``name``."""

    def deco(factory: BatchFactory) -> BatchFactory:
        if name in BATCH_CONTROLLERS and BATCH_CONTROLLERS[name] is not factory:
            raise ValueError(f"batched controller {name!r} is already registered")
        BATCH_CONTROLLERS[name] = factory
        return factory

    return deco


def make_batch_controller(name: str, params: Mapping[str, Any] | None = None,
                          robot: RobotParams | None = None) -> BatchController:
    """The batched form of a registered controller (a one-run controller wrapped in
    :class:`ScalarBatch` if it has none). Raises like :func:`make_controller` (KeyError,
    ValidationError, ValueError)."""
    robot = robot or RobotParams()
    p = dict(params or {})
    if name in BATCH_CONTROLLERS:
        return BATCH_CONTROLLERS[name](p, robot)
    make_controller(name, p, robot)  # validates now, raising the user's error here
    return ScalarBatch(lambda: make_controller(name, p, robot))
