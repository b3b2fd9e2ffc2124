"""The FCL vocabulary: operator, method and shape names of IEC 61131-7, jFuzzyLogic and fuzzylite,
and what they are here."""

from __future__ import annotations

from typing import Any

TNORMS = {"MIN": "min", "PROD": "prod", "BDIF": "bounded_difference", "DPROD": "drastic_product",
          "DMIN": "drastic_product", "EPROD": "einstein_product", "HPROD": "hamacher_product",
          "HAMACHER": "hamacher_product", "NMIN": "nilpotent_minimum",
          "NIPMIN": "nilpotent_minimum"}
SNORMS = {"MAX": "max", "ASUM": "probor", "PROBOR": "probor", "BSUM": "bounded_sum",
          "DSUM": "drastic_sum", "DMAX": "drastic_sum", "ESUM": "einstein_sum",
          "EINSTEIN": "einstein_sum", "HSUM": "hamacher_sum", "NMAX": "nilpotent_maximum",
          "NIPMAX": "nilpotent_maximum"}
ACCUS = {**SNORMS, "SUM": "sum"}
METHODS = {"COG": "centroid", "COGS": "weighted_average", "COA": "bisector", "BIS": "bisector",
           "MM": "mom", "MOM": "mom", "LM": "som", "SOM": "som", "RM": "lom", "LOM": "lom",
           "WTAVG": "weighted_average", "WEIGHTEDAVERAGE": "weighted_average",
           "WTSUM": "weighted_sum", "WEIGHTEDSUM": "weighted_sum"}
TNORM_OUT = {"min": "MIN", "prod": "PROD", "bounded_difference": "BDIF",
             "drastic_product": "DPROD", "einstein_product": "EPROD",
             "hamacher_product": "HPROD", "nilpotent_minimum": "NMIN"}
SNORM_OUT = {"max": "MAX", "probor": "ASUM", "bounded_sum": "BSUM", "drastic_sum": "DSUM",
             "einstein_sum": "ESUM", "hamacher_sum": "HSUM", "nilpotent_maximum": "NMAX",
             "sum": "SUM"}
METHOD_OUT = {"centroid": "COG", "bisector": "COA", "mom": "MM", "som": "LM", "lom": "RM",
              "weighted_average": "COGS", "weighted_sum": "WTSUM"}

# jFuzzyLogic's shaped terms (case-insensitive): name → (our shape, count, parameter mapping)
JFL_SHAPES: dict[str, tuple[str, int, Any]] = {
    "trian": ("triangle", 3, lambda p: p),
    "trape": ("trapezoid", 4, lambda p: p),
    "gauss": ("gaussian", 2, lambda p: p),
    "gbell": ("bell", 3, lambda p: (p[2], p[0], p[1])),  # gbell a b mean
    "sigm": ("sigmoid", 2, lambda p: (p[1], p[0])),  # sigm gain center
}
# fuzzylite's term classes (case-sensitive), parameters 1:1 with ours
FL_SHAPES = {"Triangle": ("triangle", 3), "Trapezoid": ("trapezoid", 4),
             "Rectangle": ("rectangle", 2), "Ramp": ("ramp", 2), "Gaussian": ("gaussian", 2),
             "GaussianProduct": ("gaussian2", 4), "Bell": ("bell", 3), "Sigmoid": ("sigmoid", 2),
             "SigmoidDifference": ("sigmoid_difference", 4),
             "SigmoidProduct": ("sigmoid_product", 4), "SShape": ("s_shape", 2),
             "ZShape": ("z_shape", 2), "PiShape": ("pi_shape", 4), "Cosine": ("cosine", 2),
             "Spike": ("spike", 2), "Constant": ("constant", 1), "Linear": ("linear", -1),
             # fuzzylite's edge terms; Binary's direction is any number beyond its start
             "Arc": ("arc", 2), "Binary": ("binary", 2), "Concave": ("concave", 2),
             "SemiEllipse": ("semi_ellipse", 2)}
HEDGES = ("very", "somewhat", "extremely", "seldom", "any")
