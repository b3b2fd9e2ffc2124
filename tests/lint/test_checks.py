"""One small .fz per check: the code, where it points (line:column), the witness, and that the
witness really has the property the message claims (evaluated independently of the linter: the
shape registry for memberships, the reference engine for firing strengths)."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
import pytest

from fuzzydsl.lint import CHECKS

sys.path.insert(0, str(Path(__file__).parent))
from lint_helpers import lint_fixture, memberships, only, strongest  # noqa: E402

# fixture, code, line, column, witness (None: the check gives none)
CASES = [
    ("fz201_hole.fz", "FZ201", 4, 7, {"e": pytest.approx(0.1, abs=0.01)}),
    ("fz202_weak.fz", "FZ202", 4, 7, {"e": 0.0}),
    ("fz210_missing.fz", "FZ210", 2, 8, {"e": 1.0, "ed": 1.0}),
    ("fz211_dash.fz", "FZ211", 20, 22, {"e": 0.0, "ed": 0.0}),  # the '-' cell
    ("fz211_dash.fz", "FZ211", 21, 24, {"e": 1.0, "ed": 0.0}),  # the '-' slot of N/-
    ("fz212_missing_row.fz", "FZ212", 14, 11, {"e": 0.0, "ed": -1.0}),  # 'e' in the head
    ("fz212_missing_row.fz", "FZ212", 14, 15, {"e": -1.0, "ed": 1.0}),  # 'ed' in the head
    ("fz220_prod.fz", "FZ220", 15, 5, {"e": 0.0, "ed": 0.0}),
    ("fz301_outside.fz", "FZ301", 7, 11, {"e": 2.0}),
    ("fz302_cut.fz", "FZ302", 5, 10, {"e": -1.0}),
    ("fz303_swallowed.fz", "FZ303", 7, 10, {"e": 0.0}),  # ZZ inside Z
    ("fz303_swallowed.fz", "FZ303", 8, 10, {"e": 0.0}),  # Z2 identical to Z
    ("fz304_apart.fz", "FZ304", 6, 9, {"e": 0.0}),
    ("fz305_crowded.fz", "FZ305", 4, 7, {"e": pytest.approx(-0.25, abs=0.01)}),
    ("fz306_ruspini.fz", "FZ306", 4, 7, {"e": pytest.approx(-0.5, abs=0.01)}),
    ("fz307_spike.fz", "FZ307", 6, 9, {"e": 0.0}),  # gaussian(0, 0.0001)
    ("fz307_spike.fz", "FZ307", 8, 12, None),  # sigmoid(0, 0): flat
    ("fz320_lower_above.fz", "FZ320", 6, 28, {"e": pytest.approx(0.2, abs=1e-12)}),  # type-2
    ("fz401_contradiction.fz", "FZ401", 17, 5, None),
    ("fz402_duplicate.fz", "FZ402", 13, 5, None),
    ("fz403_subsumed.fz", "FZ403", 15, 5, None),
    ("fz404_dead.fz", "FZ404", 15, 5, None),  # e is N and e is P
    ("fz404_dead.fz", "FZ404", 16, 5, None),  # e is not All
    ("fz404_dead.fz", "FZ404", 17, 5, None),  # weight 0
    ("fz5xx_usage.fz", "FZ501", 8, 7, None),
    ("fz5xx_usage.fz", "FZ502", 6, 7, None),
    ("fz5xx_usage.fz", "FZ503", 17, 8, None),
    ("fz5xx_usage.fz", "FZ504", 12, 7, None),
    ("fz5xx_usage.fz", "FZ505", 14, 8, None),
]


@pytest.mark.parametrize("fixture, code, line, column, witness", CASES,
                         ids=[f"{c[1]}@{c[2]}:{c[3]}" for c in CASES])
def test_check_reports_code_place_and_witness(fixture, code, line, column, witness):
    _, found = lint_fixture(fixture)
    at = [d for d in only(found, code) if (d.line, d.column) == (line, column)]
    assert at, f"no {code} at {line}:{column}; got {[(d.code, d.line, d.column) for d in found]}"
    d = at[0]
    assert d.severity == CHECKS[code].severity
    assert d.path and d.path.endswith(fixture)
    if witness is None:
        return
    assert d.witness is not None
    assert set(d.witness) == set(witness)
    for k, v in witness.items():
        assert d.witness[k] == v


def test_every_check_has_a_fixture():
    tested = {c[1] for c in CASES}
    assert tested == {c.code for c in CHECKS.values() if c.func is not None}


# --- the witnesses have the property they claim ---------------------------------------------


def test_hole_witness_has_no_membership():
    system, found = lint_fixture("fz201_hole.fz")
    (d,) = only(found, "FZ201")
    assert memberships(system, "e", d.witness["e"]).max() == 0.0


def test_weak_coverage_witness_is_below_epsilon():
    system, found = lint_fixture("fz202_weak.fz")
    (d,) = only(found, "FZ202")
    assert 0.0 < memberships(system, "e", d.witness["e"]).max() < 0.5
    # and with a lower epsilon the partition is complete
    _, relaxed = lint_fixture("fz202_weak.fz", epsilon=0.15)
    assert not only(relaxed, "FZ202")


@pytest.mark.parametrize("fixture, code", [("fz210_missing.fz", "FZ210"),
                                           ("fz211_dash.fz", "FZ211"),
                                           ("fz212_missing_row.fz", "FZ212")])
def test_completeness_witness_fires_no_rule(fixture, code):
    system, found = lint_fixture(fixture)
    ds = only(found, code)
    assert ds
    for d in ds:
        missing = [o.name for o in system.outputs if re.search(rf"\b{o.name}\b", d.message)]
        assert missing
        for out in missing:
            assert strongest(system, d.witness, out) < 0.5, (d.message, d.witness)


def test_weak_firing_witness_fires_below_epsilon():
    system, found = lint_fixture("fz220_prod.fz")
    ds = only(found, "FZ220")
    assert ds
    for d in ds:
        assert strongest(system, d.witness, "u") < 0.5
    assert strongest(system, {"e": 0.0, "ed": 0.0}, "u") == pytest.approx(0.25)


def test_outside_witness_lies_beyond_the_range_where_the_term_holds():
    system, found = lint_fixture("fz301_outside.fz")
    (d,) = only(found, "FZ301")
    x = d.witness["e"]
    var = system.input("e")
    assert not var.low <= x <= var.high
    far = var.term_names.index("Far")
    assert memberships(system, "e", x)[far] >= 0.5
    inside = np.linspace(var.low, var.high, 4001)
    assert max(memberships(system, "e", v)[far] for v in inside) < 0.5


def test_cut_off_witness_is_a_range_end_between_shoulder_and_tail():
    system, found = lint_fixture("fz302_cut.fz")
    (d,) = only(found, "FZ302")
    assert d.witness["e"] == system.input("e").low
    nb = memberships(system, "e", d.witness["e"])[0]
    assert 0.1 < nb < 1.0
    assert memberships(system, "e", d.witness["e"] - 0.01)[0] > 0  # it goes on past the end


def test_swallowed_term_is_below_the_other_everywhere():
    system, found = lint_fixture("fz303_swallowed.fz")
    names = system.input("e").term_names
    for d in only(found, "FZ303"):
        small = d.message.split("'")[1]
        big = d.message.split("'")[5]
        xs = np.linspace(-1, 1, 4001)
        mu = np.array([memberships(system, "e", x) for x in xs])
        assert np.all(mu[:, names.index(small)] <= mu[:, names.index(big)] + 1e-12)


def test_no_overlap_witness_has_neither_term_above_zero_together():
    system, found = lint_fixture("fz304_apart.fz")
    (d,) = only(found, "FZ304")
    xs = np.linspace(-1, 1, 4001)
    mu = np.array([memberships(system, "e", x) for x in xs])
    assert np.max(np.minimum(mu[:, 0], mu[:, 1])) == 0.0
    assert memberships(system, "e", d.witness["e"]).sum() == 0.0


def test_crowded_witness_has_three_terms_above_epsilon():
    system, found = lint_fixture("fz305_crowded.fz")
    (d,) = only(found, "FZ305")
    assert (memberships(system, "e", d.witness["e"]) > 0.5).sum() == 3


def test_ruspini_witness_is_far_from_one():
    system, found = lint_fixture("fz306_ruspini.fz")
    (d,) = only(found, "FZ306")
    assert abs(memberships(system, "e", d.witness["e"]).sum() - 1.0) > 0.05


def test_spike_is_half_high_only_over_a_tiny_width():
    system, found = lint_fixture("fz307_spike.fz")
    spike = [d for d in only(found, "FZ307") if "spike" in d.message]
    (d,) = spike
    xs = np.linspace(-0.01, 0.01, 20001)
    z = np.array([memberships(system, "e", x)[1] for x in xs])
    assert (z >= 0.5).sum() * (xs[1] - xs[0]) < 1e-3 * 2.0
    assert memberships(system, "e", d.witness["e"])[1] == 1.0


def test_dead_rules_never_fire_anywhere():
    system, found = lint_fixture("fz404_dead.fz")
    dead_lines = {d.line for d in only(found, "FZ404")}
    xs = np.linspace(-1, 1, 2001)
    w = np.asarray(system.engine.firing({"e": xs}))
    for i, r in enumerate(system.rules):
        if r.span.line in dead_lines:
            assert np.all(w[:, i] == 0.0)
        else:
            assert w[:, i].max() > 0.0


def test_contradiction_names_the_first_rule():
    _, found = lint_fixture("fz401_contradiction.fz")
    (d,) = only(found, "FZ401")
    assert "line 14" in d.message
    assert d.related and d.related[0].span.line == 14


def test_clean_partition_table_has_no_findings():
    # a 3x3 table over partition(triangle) inputs is complete, consistent and ε-complete
    _, found = lint_fixture("fz211_dash.fz")
    assert {d.code for d in found} == {"FZ211"}
