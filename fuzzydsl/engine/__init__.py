"""The reference engine: exact, batched evaluation of a lowered system (``fuzzydsl.ir``).

``Engine(system).evaluate({"e": e, "ed": ed})`` evaluates any number of points at once: inputs
are scalars or arrays (broadcast together), outputs come back with the broadcast shape (floats
for all-scalar input), as an ``Evaluation`` (a dict). The hot path is numpy over (rows × points) blocks: one pass per term,
input and output, never a Python loop over points or (for and/or-of-literals rules) over rules.

Semantics, in evaluation order:

1. Inputs: every declared input is required (a missing or unknown name is an error listing the
   expected ones). NaN is an error. Out of [low, high]: clamped, or an error naming the input and
   the value when ``out_of_range = error`` (system-wide or on the input).
2. Literals: μ of the term, then the hedges innermost first (``very somewhat T`` = (√μ)²), then
   ``not`` (1 − μ). Hedge formulas are fuzzylite's (``fuzzydsl.norms``).
3. Antecedents: ``and`` = the system's t-norm, ``or`` its s-norm, folded over the operands.
   Firing strength of rule r: w_r = weight_r · antecedent_r.
4. Mamdani outputs: rule r shapes its term as I(w_r, μ_t(x)) (I = implication t-norm); the
   aggregation s-norm (or MATLAB's unbounded ``sum``) combines the rules; the defuzzifier turns
   the aggregate into a number — exactly (closed-form centroid) when possible, else on samples
   (``fuzzydsl.defuzz`` documents the sampling rule, MATLAB's).
5. Takagi-Sugeno outputs (constant/linear terms): z_t = Σ cᵢ·inputᵢ + c₀ on the (clamped)
   inputs, then Σ w_r z_r / Σ w_r (weighted_average) or Σ w_r z_r (weighted_sum), one term per
   rule as MATLAB does (implication and aggregation do not apply).
6. No rule fires for an output (every w_r = 0, or the aggregate has zero area): the output's
   ``default``; without one, the middle of its range (MATLAB's choice). Never NaN. With
   ``firing=True`` the result's ``fallback`` flags where that happened.

Every degree, firing strength and norm result lies in [0, 1] by construction (``fuzzydsl.norms``);
a non-finite firing strength or output value is a bug, never turned into the default:
``NumericalError`` (the CLI reports it as an internal error).

    firing.py   inputs → membership rows → every rule's firing strength
    sparse.py   the same for a rule grid over partitions: only the rules that can fire
    outputs.py  firing strengths → one output's value (levels, exact / sampled / Sugeno)
    core.py     ``Engine``: input checks, blocks of points, the ``Evaluation``; backends
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field

from ..evaluation import Evaluation
from .core import (BACKENDS, Engine, Kernel, NumericalError, engine_of, evaluate,
                   register_backend)
from .outputs import CHUNK

from .sequential import State  # noqa: E402

__all__ = ["State", "BACKENDS", "CHUNK", "Engine", "Evaluation", "Kernel", "NumericalError", "engine_of",
           "evaluate", "register_backend"]
