"""docs/language.md's type-2 section: its example parses, lints clean of errors, evaluates, and
prints back to the same system; every form the section names is in the example."""

from __future__ import annotations

import re
from pathlib import Path

import fuzzydsl
from fuzzydsl.lint import lint
from fuzzydsl.printer import to_fz

DOC = Path(__file__).parents[2] / "docs" / "language.md"


def _section() -> str:
    text = DOC.read_text(encoding="utf-8")
    start = text.index("### Interval type-2 terms")
    return text[start:text.index("\n### ", start + 10)]


def test_the_example_parses_evaluates_and_round_trips() -> None:
    blocks = re.findall(r"```\n(.*?)```", _section(), re.S)
    assert blocks
    for block in blocks:
        system = fuzzydsl.loads(block)
        assert not [d for d in lint(system) if d.is_error]
        assert 0 <= system.evaluate({"d": 0.3})["v"] <= 1
        assert fuzzydsl.loads(to_fz(system)) == system


def test_every_form_is_in_the_example() -> None:
    section = _section()
    example = re.findall(r"```\n(.*?)```", section, re.S)[0]
    for form in ("lower_scale=", "lower_lag=(", "lower_lag=0", "lower=", "type_reduction ="):
        assert form in example, form
