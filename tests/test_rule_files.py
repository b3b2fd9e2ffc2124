"""The paper's three rule bases parse, and rules/fuzzy_pi.fz is Table 1 cell for cell."""

from __future__ import annotations

from pathlib import Path

import pytest

import fuzzydsl
from fuzzydsl.model import And, Is, propositions

ROOT = Path(__file__).resolve().parents[1]
RULES = ROOT / "rules"
PAPER = ROOT.parent / "shared" / "paper" / "000_81aceaa8dfb6b0a0.txt"

# Table 1 of the paper, as printed: one row per e term (NB1 ... PB1), fourteen entries per row,
# the (ΔKp, ΔKi) pairs for ed = NB2 ... PB2. Copied from the paper's text, not from our file.
TABLE_1 = """
NB1 PB NB PB NB PM NM PM NM PS NS Z Z Z Z
NM1 PB NB PB NB PM NM PS NS PS NS Z Z NS Z
NS1 PM NB PM NM PM NS PS NS PS Z Z PS NS PS
Z1  PM NM PM NM PS NS Z Z NS PS NM PM NM PM
PS1 PS NM PS NS Z Z NS PS NS PS NM PM NM PB
PM1 PS Z Z Z NS PS NM PS NM PM NM PB NB PB
PB1 Z Z Z Z NM PS NM PM NM PM NB PB NB PB
"""
TERMS = ["NB", "NM", "NS", "Z", "PS", "PM", "PB"]


def paper_table() -> dict[tuple[str, str], tuple[str, str]]:
    cells = {}
    for line in TABLE_1.strip().splitlines():
        label, *values = line.split()
        e = label[:-1]
        assert len(values) == 14
        for j, ed in enumerate(TERMS):
            cells[(e, ed)] = (values[2 * j], values[2 * j + 1])
    return cells


def test_table_1_as_copied_matches_the_paper_text_when_available() -> None:
    if not PAPER.exists():
        pytest.skip("the paper is not beside this checkout")
    text = PAPER.read_text(encoding="utf-8")
    for line in TABLE_1.strip().splitlines():
        label, *values = line.split()
        row = " ".join(values)
        flat = " ".join(text.replace("Z 1", "Z1").split())
        assert f"{label} {row}" in flat or f"{label.replace('1', ' 1')} {row}" in flat, label


def test_every_rule_file_parses() -> None:
    files = sorted(RULES.glob("*.fz"))
    assert {f.name for f in files} >= {"fuzzy_pi.fz", "angular_pi.fz", "avoidance.fz"}
    for f in files:
        fuzzydsl.load(f)


def test_fuzzy_pi_is_table_1_cell_for_cell() -> None:
    system = fuzzydsl.load(RULES / "fuzzy_pi.fz")
    assert [v.name for v in system.inputs] == ["e", "ed"]
    assert [v.name for v in system.outputs] == ["dKp", "dKi"]
    expected = paper_table()
    got = {}
    for rule in system.rules:
        assert isinstance(rule.antecedent, And)
        conds = {p.variable: p.term for p in propositions(rule.antecedent)}
        cons = {c.variable: c.term for c in rule.consequents}
        got[(conds["e"], conds["ed"])] = (cons["dKp"], cons["dKi"])
    assert len(system.rules) == 49
    assert got == expected
    # 49 cells, two conclusions each: the paper's 98 linguistic rules
    assert sum(len(r.consequents) for r in system.rules) == 98


def test_fuzzy_pi_terms_are_seven_evenly_spaced_with_shoulders() -> None:
    system = fuzzydsl.load(RULES / "fuzzy_pi.fz")
    for var in system.inputs + system.outputs:
        assert var.term_names == tuple(TERMS)
        step = (var.high - var.low) / 6
        first, last = var.terms[0], var.terms[-1]
        assert first.shape == last.shape == "trapezoid"
        assert first.params == pytest.approx((var.low, var.low, var.low, var.low + step))
        assert last.params == pytest.approx((var.high - step, var.high, var.high, var.high))
        for i, t in enumerate(var.terms[1:-1], start=1):
            peak = var.low + i * step
            assert t.shape == "triangle"
            assert t.params == pytest.approx((peak - step, peak, peak + step))


def test_angular_pi_has_147_cells_over_three_tables() -> None:
    system = fuzzydsl.load(RULES / "angular_pi.fz")
    assert [v.name for v in system.inputs] == ["e", "de", "d"]
    assert system.input("d").term_names == ("VS", "M", "VB")
    assert len(system.tables) == 3 and len(system.rules) == 147
    seen = set()
    for rule in system.rules:
        conds = tuple(p.term for p in propositions(rule.antecedent))
        seen.add(conds)
        assert {c.variable for c in rule.consequents} == {"KpW", "KiW"}
    assert len(seen) == 147  # every (e, de, d) combination exactly once


def test_avoidance_has_25_rules_including_the_papers_ten() -> None:
    system = fuzzydsl.load(RULES / "avoidance.fz")
    assert [v.name for v in system.inputs] == ["IR1", "IR2", "IR3", "IR8", "IR9"]
    assert len(system.rules) == 25
    assert system.output("Vxob").term_names == ("Zero", "Forward", "ForwardBig")
    assert system.output("Vyob").term_names == ("BackwardBig", "Backward", "Zero", "Forward",
                                                "ForwardBig")
    assert system.output("Omegaob").term_names == ("NegativeBig", "Negative", "Zero", "Positive",
                                                   "PositiveBig")
    # The paper's first printed rule, verbatim in meaning.
    first = system.rules[0]
    assert [(p.variable, p.term) for p in propositions(first.antecedent)] == [
        ("IR1", "Close"), ("IR2", "Far"), ("IR9", "Far")]
    assert [(c.variable, c.term) for c in first.consequents] == [
        ("Vxob", "Zero"), ("Vyob", "ForwardBig"), ("Omegaob", "PositiveBig")]


def test_avoidance_far_and_middle_cross_at_the_papers_threshold() -> None:
    """The paper switches to avoidance above 0.7 V; Far and Middle cross at μ = 0.5 there."""
    import numpy as np

    from fuzzydsl.membership import evaluate

    ir1 = fuzzydsl.load(RULES / "avoidance.fz").input("IR1")
    at = np.array([0.7])
    far = evaluate(ir1.term("Far").shape, ir1.term("Far").params, at)
    mid = evaluate(ir1.term("Middle").shape, ir1.term("Middle").params, at)
    assert far[0] == pytest.approx(0.5) and mid[0] == pytest.approx(0.5)


def test_model_is_immutable_and_prints_readably() -> None:
    system = fuzzydsl.load(RULES / "fuzzy_pi.fz")
    with pytest.raises(Exception):
        system.name = "other"  # type: ignore[misc]
    text = str(system)
    assert "fuzzy_pi" in text and "input e [-1, 1]" in text and "49 rules" in text
    assert isinstance(system.rules[0].antecedent.operands[0], Is)
