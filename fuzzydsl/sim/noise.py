"""Counter-based Gaussian noise: the value for (seed, step, channel) is a pure function of them.

A run's IR noise must not depend on which runs share its batch or in what order they were
drawn, and one numpy call must serve every live run of a step. A stateful generator per run
gives the first but costs a Python call per run and step; hashing the triple does both. The
hash is SplitMix64 (Steele, Lea, Flood 2014, the seeding mixer of ``java.util.SplittableRandom``),
two 53-bit uniforms per channel, Box–Muller to a standard normal.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31, _S11 = (np.uint64(s) for s in (30, 27, 31, 11))


def _mix(z: npt.NDArray[np.uint64]) -> npt.NDArray[np.uint64]:
    z = z + _GOLDEN
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    out: npt.NDArray[np.uint64] = z ^ (z >> _S31)
    return out


def standard_normal(seeds: npt.NDArray[np.uint64], step: int, channels: int) -> npt.NDArray[np.float64]:
    """(N, channels) standard normals for runs with ``seeds`` (N,) at ``step``."""
    with np.errstate(over="ignore"):
        base = _mix(_mix(seeds.astype(np.uint64)) + np.uint64(step) * np.uint64(2 * channels + 1))
        j = np.arange(2 * channels, dtype=np.uint64)
        h = _mix(base[:, None] + j[None, :])
    u = ((h >> _S11).astype(np.float64) + 1.0) * (1.0 / 9007199254740992.0)  # (0, 1]
    u1, u2 = u[:, :channels], u[:, channels:]
    out: npt.NDArray[np.float64] = np.sqrt(-2.0 * np.log(u1)) * np.cos(2.0 * np.pi * u2)
    return out
