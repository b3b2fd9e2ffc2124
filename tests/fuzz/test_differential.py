"""The seeded differential corpus of the default test run (the long run: ``python -m tests.fuzz``).

``SYSTEMS`` generated systems (seeds 0, 1, ...; ``tests/fuzz/generate.py``) and the seeds of every
``KNOWN`` case beyond them, each checked at ~35
points (feet, peaks, their neighbouring doubles, range ends, beyond the ends, random):
parser against what was written (spec), engine against the exact reference, generated C
(double and float, every ``C_EVERY``-th seed: compilation dominates), the LUT's recorded bound
(every ``LUT_EVERY``-th seed), ``.fis``/``.fcl``/``.fll`` round trips, and pyfuzzylite (when the
peers venv exists; ``bash peers/setup.sh``, else those tests skip with that reason). Tolerances
are in each check module's docstring. One test per (seed, check), so a failure names its system:
``python -m tests.fuzz --start SEED --systems 1 --out DIR`` writes its minimal reproducer.

``KNOWN`` lists the (seed, check) cases that fail on account of defects other work is fixing
(issue 11's items; marked ``xfail(strict=True)`` so that a fix shows up as an unexpected pass).
It is written by ``python -m tests.fuzz.known``, which scans the first 200 seeds: twice the
default run's, which keeps the test suite's share of CI time down while every known case, at
whatever seed, is still run and still strict.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from tests.fuzz.corpus_params import family_failures, params  # noqa: E402
from tests.fuzz.run import Case, run_parallel  # noqa: E402

SYSTEMS = int(os.environ.get("FUZZDSL_FUZZ_SYSTEMS", "100"))
C_EVERY = 5
LUT_EVERY = 8

# (seed, family) -> why it fails today: the failure, its minimal reproducer and the area that owns
# the fix; written by `python -m tests.fuzz.known` (never edit the checks to make a case pass)
_KNOWN_FILE = Path(__file__).with_name("known.json")
_RAW = json.loads(_KNOWN_FILE.read_text(encoding="utf-8")) if _KNOWN_FILE.exists() else {}
KNOWN: dict[tuple[int, str], str] = {(int(k.rsplit("-", 1)[1]), k.rsplit("-", 1)[0]): v
                                     for k, v in _RAW.items()
                                     if "-" in k and k.rsplit("-", 1)[1].isdigit()}
SEEDS = sorted(set(range(SYSTEMS)) | {seed for seed, _ in KNOWN})


@pytest.fixture(scope="session")
def corpus() -> dict[int, Case]:
    cases = run_parallel(SEEDS, lut_every=LUT_EVERY, c_every=C_EVERY)
    return {c.seed: c for c in cases}


@pytest.mark.parametrize("seed, family", params(SEEDS, C_EVERY, LUT_EVERY, KNOWN))
def test_generated_system(corpus: dict[int, Case], seed: int, family: str) -> None:
    case = corpus[seed]
    mine = family_failures(case, family)
    assert not mine, (f"seed {seed}: {len(mine)} disagreement(s); reproduce and shrink with "
                      f"`python -m tests.fuzz --start {seed} --systems 1 --out fuzz-failures`\n"
                      + "\n".join(f.line() for f in mine[:8]) + "\n--- system:\n" + case.text)


# --- the same engine check, driven by hypothesis (its shrinker, its own choices) ---------------

from hypothesis import HealthCheck, Phase, given, settings  # noqa: E402

from tests.fuzz.generate import systems  # noqa: E402
from tests.fuzz.run import make_case, run_cases  # noqa: E402


# No shrink phase here: hypothesis needs minutes to shrink a rule base through its byte stream;
# the long run's own shrinker (tests/fuzz/shrink.py) works on the spec and takes seconds.
@settings(max_examples=int(os.environ.get("FUZZDSL_FUZZ_HYPOTHESIS", "20")), deadline=None,
          derandomize=True, database=None, phases=(Phase.explicit, Phase.generate),
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
# Not strict: which systems hypothesis draws differs between runs and machines (seen: one run
# drew a system with a known engine defect class, the next none), while the seeded corpus above
# keeps its strict per-case marks. The defect class it draws today has its own strict reproducer
# (tests/test_below_one.py::test_seldom_beside_a_peak_fires_as_the_reference_says); remove this
# mark once that one passes.
@pytest.mark.xfail(strict=False, reason="issue 11: the engine's triangle degree one ulp beside a "
                   "peak is 1.0 where the correctly rounded degree is 1 - 2^-53, and 'not seldom' "
                   "turns that ulp into a strength of 7e-9 (tests/test_below_one.py)")
@given(spec=systems())
def test_engine_matches_the_reference_on_hypothesis_systems(spec) -> None:
    case = make_case(-1, spec.with_(name="h"))
    run_cases([case], ("spec", "engine"))
    assert not case.failures, "\n".join(f.line() for f in case.failures[:5]) + "\n" + case.text
