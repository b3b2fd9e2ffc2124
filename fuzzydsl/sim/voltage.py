"""IR voltage of a measured beam distance (the Webots Sharp table, floor voltage beyond range)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from .sensors import MAX_RANGE_M, WEBOTS_DISTANCE_M, WEBOTS_VOLTAGE_V

FloatArray = npt.NDArray[np.float64]


def voltage(d: FloatArray) -> FloatArray:
    """Voltages of distances ``d`` (m; ``inf``: nothing within range)."""
    d = np.where(np.isfinite(d), d, MAX_RANGE_M)
    return np.asarray(np.interp(d, WEBOTS_DISTANCE_M, WEBOTS_VOLTAGE_V), dtype=np.float64)
