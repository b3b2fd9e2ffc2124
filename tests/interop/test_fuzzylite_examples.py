"""pyfuzzylite's 61 example engines: each imports and matches the outputs fuzzylite recorded
(.fld) to 1e-6 of the output's range, in the reference engine and in the generated C (or
pyfuzzylite on the same points, where the .fll prints its numbers rounded). Runs where the
examples are unpacked (see fuzzylite_examples.py; ``tests/interop/fetch_fuzzylite_examples.sh``
puts them there), else skips.

The expectations are data, not a list of files: an example may be refused only for a term class
the importer does not read (``interop/fll/names.UNSUPPORTED_TERMS``), and the C backend may
refuse only what it says it cannot compile yet (a located "cannot ..." message). When a shape or a C
form lands, the examples that need it must then import and match, with no edit here."""

from __future__ import annotations

import re
import shutil
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

import fuzzylite_examples as fx  # noqa: E402

from fuzzydsl.interop.fll.names import UNSUPPORTED_TERMS  # noqa: E402

BASE = fx.examples_dir()
pytestmark = pytest.mark.skipif(BASE is None, reason="pyfuzzylite examples not unpacked "
                                "(run tests/interop/fetch_fuzzylite_examples.sh)")
HAS_CC = any(shutil.which(c) for c in ("cc", "gcc", "clang"))


def files() -> list[Path]:
    return sorted(BASE.rglob("*.fll")) if BASE else []


def unsupported(fll: Path) -> set[str]:
    """What the importer does not read yet: the file's term classes it lacks. (A Function term
    reading an output declared before its own imports, approximation.fll's diffFx.)"""
    text = fll.read_text()
    classes = set(re.findall(r"^\s*term:\s*\S+\s+(\w+)", text, re.MULTILINE))
    return classes & set(UNSUPPORTED_TERMS)


@pytest.mark.parametrize("fll", files(), ids=lambda p: p.stem)
def test_example(fll: Path) -> None:
    r = fx.check(fll, max_rows=200, with_c=HAS_CC)
    missing = unsupported(fll)
    if missing:
        assert not r.imported and any(c in r.why for c in missing), r.why
        return
    assert r.imported, r.why
    assert not r.why, r.why
    if not r.matches and not fx.PEER_PYTHON.exists():
        pytest.skip("differs from its .fld, and pyfuzzylite (bash peers/setup.sh) is not here to "
                    "evaluate the .fll on the same points")
    assert r.nan_mismatch == 0  # where fuzzylite found no rule, we fall back too (and only there)
    assert r.error <= fx.TOLERANCE, r.error
    if HAS_CC:
        if r.c_why:
            # only what the C backend declares it cannot compile yet
            assert "cannot" in r.c_why, r.c_why
        else:
            assert r.c_error <= fx.TOLERANCE, r.c_error


def test_counts() -> None:
    """All 61 are there; every one the importer's vocabulary covers imports."""
    results = [(f, fx.check(f, max_rows=20, with_c=False)) for f in files()]
    assert len(results) == 61
    coverable = [r for f, r in results if not unsupported(f)]
    assert all(r.imported for r in coverable), [r.why for r in coverable if not r.imported]
    assert len(coverable) == 61  # every term class and formula the examples use is read
