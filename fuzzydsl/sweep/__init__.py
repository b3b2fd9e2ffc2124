"""Sweeps: many runs of the simulator, drawn from scenario families, for several controllers.

Layers (DESIGN.md "Growing past one run"): :mod:`spec` reads the TOML spec, :mod:`families`
turns (spec, run index) into a scenario, :mod:`executor` runs chunks of runs in process, in a
process pool or on a dask cluster, :mod:`results` holds the rows and the summary,
:mod:`report` draws the figures and writes the failures. The simulator knows nothing of this.
"""

from .loading import load_spec
from .spec import SpecError, SweepSpec, spec_for_folder

__all__ = ["SpecError", "SweepSpec", "load_spec", "spec_for_folder"]
