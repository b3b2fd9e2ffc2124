"""What the seeded corpus tests share (``test_differential.py``, ``test_terms_corpus.py``): one
pytest case per (seed, check family), known failures as strict xfails, and the failures of one
family in a checked case, skipping where the family's tool is missing."""

from __future__ import annotations

from typing import Any, Iterable

import pytest

from tests.fuzz import check_c, check_peers
from tests.fuzz.run import Case

FAMILIES = ("spec", "engine", "c", "lut", "interop", "peer")
OF_FAMILY = {"spec": ("spec", "load"), "engine": ("engine", "reference"),
             "c": ("c-double", "c-float"), "lut": ("lut",), "interop": ("fis", "fcl", "fll"),
             "peer": ("peer",)}


def params(seeds: int | Iterable[int], c_every: int, lut_every: int,
           known: dict[tuple[int, str], str], prefix: str = "") -> list[Any]:
    """The (seed, family) cases of the seeds (a count: 0, 1, ...): C every ``c_every``-th seed
    and the LUT every ``lut_every``-th (compilation dominates); a ``known`` case is
    xfail(strict=True)."""
    out = []
    for seed in range(seeds) if isinstance(seeds, int) else seeds:
        for fam in FAMILIES:
            if fam == "c" and seed % c_every:
                continue
            if fam == "lut" and seed % lut_every:
                continue
            marks = []
            if (seed, fam) in known:
                marks.append(pytest.mark.xfail(strict=True, reason=known[(seed, fam)]))
            out.append(pytest.param(seed, fam, id=f"{prefix}{fam}-{seed}", marks=marks))
    return out


def family_failures(case: Case, family: str) -> list[Any]:
    """The case's failures of one family; skips without pyfuzzylite or a C compiler, and fails
    at once where the system did not load (the spec test says why)."""
    if family == "peer":
        why = check_peers.available()
        if why:
            pytest.skip(why)
    if family == "c" and check_c.CC is None:
        pytest.skip("no C compiler (gcc or cc) on this machine")
    if family != "spec" and any(f.check == "load" for f in case.failures):
        pytest.fail("the generated system does not load: see the spec test")
    return [f for f in case.failures if f.check in OF_FAMILY[family]]
