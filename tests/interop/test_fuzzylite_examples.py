"""pyfuzzylite's example engines: import every one our feature set covers and match the outputs
fuzzylite recorded (.fld). Runs where the examples are unpacked (see fuzzylite_examples.py for
where it looks; ``tests/interop/fetch_fuzzylite_examples.sh`` puts them there), else skips."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

import fuzzylite_examples as fx  # noqa: E402

BASE = fx.examples_dir()
pytestmark = pytest.mark.skipif(BASE is None, reason="pyfuzzylite examples not unpacked "
                                "(run tests/interop/fetch_fuzzylite_examples.sh)")

# What we refuse, by file, and a word of why: each is a construct the model cannot express.
REFUSED = {
    "approximation.fll": "reads output", "laundry.fll": "chained",
    "simple_dimmer_chained.fll": "chained", "simple_dimmer_inverse.fll": "chained",
    "juggler.fll": "empty", "slcp1.fll": "no terms", "slcpp1.fll": "no terms",
    "sltbu_fl.fll": "no terms", "sugeno_tip_calculator.fll": "hedge on a consequent",
    "tsukamoto.fll": "Tsukamoto",
}


def files() -> list[Path]:
    return sorted(BASE.rglob("*.fll")) if BASE else []


@pytest.mark.parametrize("fll", files(), ids=lambda p: p.stem)
def test_example(fll: Path) -> None:
    r = fx.check(fll, max_rows=200)
    if fll.name in REFUSED:
        assert not r.imported and REFUSED[fll.name] in r.why, r.why
        return
    assert r.imported, r.why
    assert r.nan_mismatch == 0  # where fuzzylite found no rule, we fall back too (and only there)
    if fll.name in fx.KNOWN:
        return  # the example's own rounding, see fuzzylite_examples.KNOWN
    # on fuzzylite's own grid we reproduce its numbers to the .fld's printed precision
    assert r.error_midpoint <= fx.TOLERANCE_MIDPOINT, r.error_midpoint
    # as imported (exact centroid, or MATLAB's grid at fuzzylite's resolution) within O(1/N)
    assert r.error <= 1e-3, r.error


def test_counts() -> None:
    results = [fx.check(f, max_rows=50) for f in files()]
    assert len(results) == 61
    assert sum(r.imported for r in results) == 51
