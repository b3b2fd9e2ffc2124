"""The ``.fis`` vocabulary: MATLAB's method and membership-function names and what they are here."""

from __future__ import annotations

import re
from typing import Any

MATLAB_RESOLUTION = 101  # evalfis' default numPts
WHOLE = re.compile(r"\d+(?:\.0*)?", re.ASCII)  # a count: 2, or 2.0 as some writers put it
INDEX = re.compile(r"-?\d+(?:\.0*)?", re.ASCII)  # an MF index in a rule; negative = NOT

AND_METHODS = {"min": "min", "prod": "prod"}
OR_METHODS = {"max": "max", "probor": "probor"}
IMP_METHODS = {"min": "min", "prod": "prod"}
AGG_METHODS = {"max": "max", "sum": "sum", "probor": "probor"}
MAMDANI_DEFUZZ = {"centroid": "centroid", "bisector": "bisector", "mom": "mom", "som": "som",
                  "lom": "lom"}
SUGENO_DEFUZZ = {"wtaver": "weighted_average", "wtsum": "weighted_sum"}
DUALS = {"min": "max", "prod": "probor"}

# MATLAB type → (our shape, how MATLAB's parameter vector maps to ours)
MF_IMPORT: dict[str, tuple[str, int, Any]] = {
    "trimf": ("triangle", 3, lambda p: p),
    "trapmf": ("trapezoid", 4, lambda p: p),
    "gaussmf": ("gaussian", 2, lambda p: (p[1], p[0])),
    "gauss2mf": ("gaussian2", 4, lambda p: (p[1], p[0], p[3], p[2])),
    "gbellmf": ("bell", 3, lambda p: (p[2], p[0], p[1])),
    "sigmf": ("sigmoid", 2, lambda p: (p[1], p[0])),
    "dsigmf": ("sigmoid_difference", 4, lambda p: (p[1], p[0], p[2], p[3])),
    "psigmf": ("sigmoid_product", 4, lambda p: (p[1], p[0], p[2], p[3])),
    "smf": ("s_shape", 2, lambda p: p),
    "zmf": ("z_shape", 2, lambda p: p),
    "pimf": ("pi_shape", 4, lambda p: p),
    "linsmf": ("ramp", 2, lambda p: p),
    "linzmf": ("ramp", 2, lambda p: (p[1], p[0])),
    "constant": ("constant", 1, lambda p: p),
}
