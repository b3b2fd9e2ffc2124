"""The built-in controllers: one module each, imported here so that they register their names.

A new controller is a new module in this folder that registers its factories
(``register_controller`` and, for a batched form, ``register_batch_controller``) plus one
import line below.
"""

from . import avoidance, fuzzy_pi, pi, rule_nav, straight, two_fuzzy_pi  # noqa: F401
from . import type2  # noqa: F401  (interval type-2 avoidance, issue 16)

__all__ = ["avoidance", "fuzzy_pi", "pi", "rule_nav", "straight", "two_fuzzy_pi", "type2"]
