"""The generated C (exact mode, double) on points whose rule strengths are all below 2^-900.

The engine defuzzifies such points with the levels scaled by a power of two (exact; see
``engine/outputs.py``, ``WEAK_LEVEL``): without it, products of subnormal degrees round onto a
few values and mean/smallest/largest of maximum pick a plateau that is not there (issue 11,
``tests/fuzz/known/c-45.fz``). The C makes the same rescale; this test holds it to the engine on
random sampled systems evaluated at tiny inputs (normal but below 2^-900), where the strengths
are the input's own tiny degrees. Aggregation is max (exact in both), and the implication min or
prod: prod's product is rounded once, the same double in both. It fails if the C skips the
rescale (seen: 35 of the 60 systems), scales after a prod implication, or scales on the wrong
condition. At subnormal inputs the strengths are below the smallest normal double, which the
language defines as not fired (``norms.flush``): the engine and the C both give the default.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import fuzzydsl  # noqa: E402
from fuzzydsl.engine import Engine  # noqa: E402

pytestmark = pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None,
                                reason="no C compiler")

SEEDS = range(60)
DEFUZZ = ("mom", "som", "lom", "centroid")
#: inputs whose strengths (x / peak · weight, peak ≤ 1, weight ≥ 0.3) are normal, below 2^-900
TINY = [1e-306, 1e-300, 2.0 ** -1000, 2.0 ** -950, 1e-280, 2.0 ** -901]
#: inputs whose strengths (x / peak, peak ≥ 0.1) are below the smallest normal double
SUBNORMAL = [5e-324, 1e-323, 3e-323, 2.5e-322, 1e-320, 1e-310, 1e-309]


def _system(seed: int) -> str:
    rng = np.random.default_rng(seed)
    impl = rng.choice(["min", "prod"])
    defuzz = rng.choice(DEFUZZ)
    res = int(rng.choice([11, 21, 51, 101]))
    n_terms = int(rng.integers(1, 4))
    peaks = np.sort(rng.uniform(-0.9, 0.9, n_terms))
    terms = "\n".join(f"    t{i} = triangle({p - rng.uniform(0.25, 0.8):.6g}, {p:.6g}, "
                      f"{p + rng.uniform(0.25, 0.8):.6g})" for i, p in enumerate(peaks))
    # input terms rising from 0 at different slopes: tiny x gives tiny, different degrees
    ins = "\n".join(f"    a{i} = triangle(0, {rng.uniform(0.1, 1.0):.6g}, 1)" for i in range(n_terms))
    rules = "\n".join(f"    if x is a{i} then y is t{int(rng.integers(0, n_terms))}"
                      + (f" weight {rng.uniform(0.3, 1):.3g}" if rng.random() < 0.3 else "")
                      for i in range(n_terms))
    return (f"system w{seed} {{ implication = {impl}  aggregation = max  defuzzifier = {defuzz}"
            f"  resolution = {res} }}\ninput x [0, 1] {{\n{ins}\n}}\n"
            f"output y [-1, 1] default 0.123456789 {{\n{terms}\n}}\nrules {{\n{rules}\n}}\n")


@pytest.mark.parametrize("seed", SEEDS)
def test_c_rescales_weak_levels_as_the_engine_does(seed: int) -> None:
    system = fuzzydsl.loads(_system(seed))
    X = {"x": np.array(TINY + SUBNORMAL)}
    want = Engine(system).evaluate(X)["y"]
    got = Engine(system, backend="c").evaluate(X)["y"]
    weak = slice(0, len(TINY))
    assert np.all(want[weak] != 0.123456789), "the points fire, weakly"
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9 * 2, err_msg=_system(seed))
    assert np.all(want[len(TINY):] == 0.123456789), "a subnormal strength does not fire"
