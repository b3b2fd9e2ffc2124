"""Former home of the fuzzy controllers, now one module each (see :mod:`~fuzzydsl.sim.builtin`).

Kept so that imports written against it keep working (``tests/packaging`` and other areas'
code import ``load_rule_base`` and ``resolve_rules`` from here).
"""

from __future__ import annotations

from .avoidance import AVOID_SENSORS, BEST_DEFAULTS, Avoidance, AvoidanceParams
from .fuzzy_pi import FuzzyPI, FuzzyPIParams
from .rulebases import ANGULAR_POINTS, RULES_DIR, Backend, RuleBase, load_rule_base, resolve_rules
from .straight import StraightLine, StraightParams
from .tuned_pi import AngularTuner, TunedPI
from .two_fuzzy_pi import TwoFuzzyPI, TwoFuzzyPIParams

__all__ = ["ANGULAR_POINTS", "AVOID_SENSORS", "AngularTuner", "Avoidance", "AvoidanceParams", "BEST_DEFAULTS",
           "Backend", "FuzzyPI", "FuzzyPIParams", "RULES_DIR", "RuleBase", "StraightLine", "StraightParams",
           "TunedPI", "TwoFuzzyPI", "TwoFuzzyPIParams", "load_rule_base", "resolve_rules"]
