"""Tuning: CMA-ES moves chosen numbers of ``.fz`` files against a sweep or a CSV of data.

Layers (DESIGN.md "a tune is a loop of sweeps"): :mod:`spec` reads and checks the TOML spec,
:mod:`params` addresses numbers in a file and writes them back, :mod:`objective` turns a
population into costs (one batched sweep per generation), :mod:`optimise` runs CMA-ES with
checkpoints, :mod:`report` says what happened. The sweep knows nothing of this.
"""

from .spec import Problem, TuneSpecError, load_problem, parse_problem

__all__ = ["Problem", "TuneSpecError", "load_problem", "parse_problem"]
