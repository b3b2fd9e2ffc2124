"""Shared fixtures of the fuzzyc serve tests: a small hand-checkable system in a temp folder."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

# Two inputs, one output, two rules: strengths and the aggregate are computable by hand
# (lo(x) = 1 - x/10, hi(x) = x/10 on [0, 10]).
SMALL = """\
system t {
    and = min
    or = max
    implication = min
    aggregation = max
    defuzzifier = centroid
}

input a [0, 10] {
    lo = triangle(0, 0, 10)
    hi = triangle(0, 10, 10)
}
input b [0, 10] {
    lo = triangle(0, 0, 10)
    hi = triangle(0, 10, 10)
}
output y [0, 10] default 5 {
    small = triangle(0, 0, 10)
    big = triangle(0, 10, 10)
}

rules {
    if a is lo and b is lo then y is small
    if a is hi or b is hi then y is big
}
"""


@pytest.fixture
def served(tmp_path: Path) -> Path:
    """A folder with the small system and the paper's avoidance rule base."""
    folder = tmp_path / "served"
    folder.mkdir()
    (folder / "small.fz").write_text(SMALL)
    shutil.copy(ROOT / "rules" / "avoidance.fz", folder / "avoidance.fz")
    return folder
