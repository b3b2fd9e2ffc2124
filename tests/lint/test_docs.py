"""Every rule carries its documentation; docs/lint-rules.md is generated from it."""

from __future__ import annotations

import re

import pytest

from fuzzydsl.lint import all_checks
from fuzzydsl.lint.docs import DOC, markdown

CHECKS = list(all_checks())


def test_generated_doc_is_current():
    assert DOC.read_text(encoding="utf-8") == markdown(), (
        "docs/lint-rules.md is stale: run python -m fuzzydsl.lint.docs --write")


@pytest.mark.parametrize("check", CHECKS, ids=lambda c: c.code)
def test_rule_has_code_name_and_doc_sections(check):
    assert re.fullmatch(r"FZ[1-6]\d\d", check.code)
    assert re.fullmatch(r"[a-z]+(-[a-z]+)*", check.name)
    assert check.severity in ("error", "warning", "info")
    for section in ("## What it does", "## Why it matters", "## Example", "## How to fix"):
        assert section in check.doc, f"{check.code} lacks '{section}'"
    family = {"1": "syntax", "2": "coverage", "3": "partition", "4": "consistency", "5": "usage",
              "6": "chain"}
    assert check.family == family[check.code[2]]


def test_codes_and_names_are_unique():
    assert len({c.code for c in CHECKS}) == len(CHECKS)
    assert len({c.name for c in CHECKS}) == len(CHECKS)
