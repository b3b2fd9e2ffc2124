"""Former home of the batched controllers, now beside their one-run forms (one module per
controller, :mod:`~fuzzydsl.sim.builtin`); the registry is :mod:`~fuzzydsl.sim.registry`.
Kept so that imports written against it keep working."""

from __future__ import annotations

from .avoidance import BatchAvoidance
from .fuzzy_pi import BatchFuzzyPI
from .pi import BatchPI
from .registry import BATCH_CONTROLLERS, make_batch_controller
from .rulebases import evaluate_rows
from .straight import BatchStraight
from .tuned_pi import BatchAngularTuner, BatchTunedPI
from .two_fuzzy_pi import BatchTwoFuzzyPI

__all__ = ["BATCH_CONTROLLERS", "BatchAngularTuner", "BatchAvoidance", "BatchFuzzyPI", "BatchPI", "BatchStraight",
           "BatchTunedPI", "BatchTwoFuzzyPI", "evaluate_rows", "make_batch_controller"]
