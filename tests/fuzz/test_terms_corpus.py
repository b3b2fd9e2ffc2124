"""The differential corpus of issue 16's terms: random systems of the 'terms' profile
(``generate.seeded_terms``: the default generator with arc, binary, concave, semi_ellipse and
function terms in every shape list, on seeds of its own, with Lipschitz operators only, see
``generate.benign``), each through every check of the default corpus (``test_differential``):
parser against what was written, engine against the exact reference, generated C (double and
float), the lookup table's recorded bound, the .fis/.fcl/.fll round trips and pyfuzzylite.

The default corpus and tests/fuzz/known.json are untouched by this profile (its seeds draw from
another stream). ``FUZZDSL_TERMS_SYSTEMS`` sets the corpus size; ``KNOWN`` lists the cases that
fail for reasons outside the terms, each with its reason (``xfail(strict=True)``).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from tests.fuzz.corpus_params import family_failures, params  # noqa: E402
from tests.fuzz.generate import seeded_terms  # noqa: E402
from tests.fuzz.run import Case, make_case, run_cases  # noqa: E402

SYSTEMS = int(os.environ.get("FUZZDSL_TERMS_SYSTEMS", "16"))
C_EVERY = 2
LUT_EVERY = 4

# (seed, family) -> why it fails for a reason that is not the new terms (see the report of the
# h-terms branch for how each was traced)
KNOWN: dict[tuple[int, str], str] = {
    (10, "peer"): "pyfuzzylite's Arc computes r² − (x − c)², which cancels to 0 at x1 = 5e-324 "
                  "next to arc(0, 1.000001)'s start; the exact degree is √(2x/r) ≈ 3e-162 > 0, "
                  "as the engine computes and the reference confirms, so the rule fires here "
                  "and not in fuzzylite",
    (14, "c"): "float C: 'not x2 is t1' is 1 − μ with μ (a cosine partition term) within 1e-13 of "
               "1, which float rounds to 1, so the rule that dominates the output loses its "
               "strength; no new term is involved (issue 11's float class)",
}


@pytest.fixture(scope="module")
def corpus() -> dict[int, Case]:
    cases = [make_case(s, seeded_terms(s).with_(name=f"t{s}")) for s in range(SYSTEMS)]
    done = run_cases(cases, lut_every=LUT_EVERY, c_every=C_EVERY)
    return {c.seed: c for c in done}


@pytest.mark.parametrize("seed, family", params(SYSTEMS, C_EVERY, LUT_EVERY, KNOWN,
                                                 prefix="terms-"))
def test_terms_system(corpus: dict[int, Case], seed: int, family: str) -> None:
    case = corpus[seed]
    mine = family_failures(case, family)
    assert not mine, "\n".join(str(f)[:400] for f in mine[:5]) + "\n" + case.text


def test_the_profile_draws_every_new_term() -> None:
    from tests.fuzz.spec import render

    text = "".join(render(seeded_terms(s)) for s in range(SYSTEMS))
    for word in ("arc(", "binary(", "concave(", "semi_ellipse(", "function("):
        assert word in text, word
