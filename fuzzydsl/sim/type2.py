"""The paper's avoider with uncertain sensors: ``rules/avoidance_type2.fz`` (interval type-2)
in place of ``rules/avoidance.fz``, as ``avoidance_type2`` (the paper's controller) and
``best_type2`` (``best``'s blended, travel-frame form). One-run and batched.

Type-2 systems run on the reference engine only (no lookup table or C yet), so ``backend`` is
``engine`` unless the parameters say otherwise."""

from __future__ import annotations

from typing import Any, Mapping

from .avoidance import _batch_avoidance, _make_avoidance, best_params
from .batch_api import BatchController
from .controllers import Controller, register_controller
from .registry import register_batch_controller
from .robot import RobotParams

#: what the type-2 controllers change in the type-1 ones' parameters
TYPE2 = {"rules": "avoidance_type2.fz", "backend": "engine"}


def type2_params(params: Mapping[str, Any]) -> dict[str, Any]:
    return {**TYPE2, **dict(params)}


@register_controller("avoidance_type2")
def _make(params: Mapping[str, Any], robot: RobotParams) -> Controller:
    return _make_avoidance(type2_params(params), robot)


@register_batch_controller("avoidance_type2")
def _batch(params: Mapping[str, Any], robot: RobotParams) -> BatchController:
    return _batch_avoidance(type2_params(params), robot)


@register_controller("best_type2")
def _make_best(params: Mapping[str, Any], robot: RobotParams) -> Controller:
    return _make_avoidance(best_params(type2_params(params)), robot)


@register_batch_controller("best_type2")
def _batch_best(params: Mapping[str, Any], robot: RobotParams) -> BatchController:
    return _batch_avoidance(best_params(type2_params(params)), robot)
