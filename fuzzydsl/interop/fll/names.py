"""The FLL vocabulary both directions share: fuzzylite's class names for our norms,
defuzzifiers and shapes, and the way back."""

from __future__ import annotations

FUZZYLITE_DEFAULT_RESOLUTION = 1000  # IntegralDefuzzifier.default_resolution in fuzzylite 8


TNORM_NAMES: dict[str, str] = {
    "min": "Minimum", "prod": "AlgebraicProduct", "bounded_difference": "BoundedDifference",
    "drastic_product": "DrasticProduct", "einstein_product": "EinsteinProduct",
    "hamacher_product": "HamacherProduct", "nilpotent_minimum": "NilpotentMinimum",
}
SNORM_NAMES: dict[str, str] = {
    "max": "Maximum", "probor": "AlgebraicSum", "bounded_sum": "BoundedSum",
    "drastic_sum": "DrasticSum", "einstein_sum": "EinsteinSum", "hamacher_sum": "HamacherSum",
    "nilpotent_maximum": "NilpotentMaximum", "normalized_sum": "NormalizedSum",
    "sum": "UnboundedSum",
}
DEFUZZIFIER_NAMES: dict[str, str] = {
    "centroid": "Centroid", "bisector": "Bisector", "mom": "MeanOfMaximum",
    "som": "SmallestOfMaximum", "lom": "LargestOfMaximum",
    "weighted_average": "WeightedAverage", "weighted_sum": "WeightedSum",
}
# Our shape name → fuzzylite term class; parameters map 1:1 in the same order (membership.py
# follows fuzzylite's formulas for exactly this reason).
SHAPE_NAMES: dict[str, str] = {
    "triangle": "Triangle", "trapezoid": "Trapezoid", "rectangle": "Rectangle", "ramp": "Ramp",
    "gaussian": "Gaussian", "gaussian2": "GaussianProduct", "bell": "Bell", "sigmoid": "Sigmoid",
    "sigmoid_difference": "SigmoidDifference", "sigmoid_product": "SigmoidProduct",
    "s_shape": "SShape", "z_shape": "ZShape", "pi_shape": "PiShape", "cosine": "Cosine",
    "spike": "Spike", "points": "Discrete", "constant": "Constant", "linear": "Linear",
    "singleton": "Rectangle",  # Rectangle v v: 1 on [v, v], 0 elsewhere
    "arc": "Arc", "binary": "Binary", "concave": "Concave", "semi_ellipse": "SemiEllipse",
    "function": "Function",  # its formula is the rest of the line (read.py, write.py)
}
HEDGE_NAMES = ("very", "somewhat", "extremely", "seldom", "any", "not")
# De Morgan pairs under the standard negation 1 − x: not(a T b) = (not a) S (not b) exactly.
DUALS: dict[str, str] = {
    "min": "max", "prod": "probor", "bounded_difference": "bounded_sum",
    "drastic_product": "drastic_sum", "einstein_product": "einstein_sum",
    "hamacher_product": "hamacher_sum", "nilpotent_minimum": "nilpotent_maximum",
}
# Words FLL's rule parser gives a meaning; a variable or term with one of these names would be
# read as that meaning instead.
RESERVED = frozenset(HEDGE_NAMES + ("if", "is", "and", "or", "then", "with"))
INTEGRAL = ("centroid", "bisector", "mom", "som", "lom")

# --- the way back (FLL → model) ---

TNORMS_BACK = {v: k for k, v in TNORM_NAMES.items()}
SNORMS_BACK = {v: k for k, v in SNORM_NAMES.items()}
DEFUZZ_BACK = {v: k for k, v in DEFUZZIFIER_NAMES.items()}
SHAPES_BACK = {v: k for k, v in SHAPE_NAMES.items() if k != "singleton"}
PARAM_COUNT = {"triangle": 3, "trapezoid": 4, "rectangle": 2, "ramp": 2, "gaussian": 2,
               "gaussian2": 4, "bell": 3, "sigmoid": 2, "sigmoid_difference": 4,
               "sigmoid_product": 4, "s_shape": 2, "z_shape": 2, "pi_shape": 4, "cosine": 2,
               "spike": 2, "constant": 1, "arc": 2, "binary": 2, "concave": 2, "semi_ellipse": 2}
UNSUPPORTED_TERMS: tuple[str, ...] = ()
# the hedges a rule may put before a term (HEDGE_NAMES less the leading "not")
HEDGES = ("very", "somewhat", "extremely", "seldom", "any")

# fuzzylite's activation classes → the .fz activation names (General is the default)
ACTIVATION_NAMES: dict[str, str] = {
    "general": "General", "first": "First", "last": "Last", "highest": "Highest",
    "lowest": "Lowest", "proportional": "Proportional", "threshold": "Threshold",
}
ACTIVATIONS_BACK = {v: k for k, v in ACTIVATION_NAMES.items()}

# the comment the writer puts after an exact centroid's 'Centroid 1000': the reader restores exact
EXACT_MARK = "# fuzzydsl: exact centroid"
