"""The paper's rule bases and scenarios are package data, found by resource and never by the
working directory; in a checkout they are the files of rules/ and examples/scenarios/ themselves."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

import fuzzydsl
from fuzzydsl import data
from fuzzydsl.cli import main
from fuzzydsl.sim import make_controller
from fuzzydsl.sim.fuzzy_controllers import load_rule_base, resolve_rules

ROOT = Path(__file__).resolve().parents[2]


def test_the_package_data_is_the_repository_folders_not_a_copy() -> None:
    assert data.rule_base_names() == sorted(p.name for p in (ROOT / "rules").glob("*.fz"))
    assert data.scenario_names() == sorted(p.name for p in
                                           (ROOT / "examples" / "scenarios").glob("*.toml"))
    for name in data.rule_base_names():  # the same file on disk: one source
        assert os.path.samefile(data.rule_base(name), ROOT / "rules" / name)
    for name in data.scenario_names():
        assert os.path.samefile(data.scenario(name), ROOT / "examples" / "scenarios" / name)


def test_a_bare_built_in_name_ignores_a_file_of_that_name_in_the_working_folder(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "fuzzy_pi.fz").write_text("not a rule base\n", encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    for name in ("fuzzy_pi.fz", "fuzzy_pi"):
        assert os.path.samefile(resolve_rules(name), ROOT / "rules" / "fuzzy_pi.fz")
    # the user's own file is given by a path, and then it is what is read
    assert resolve_rules("./fuzzy_pi.fz") == Path("./fuzzy_pi.fz")
    with pytest.raises(fuzzydsl.FuzzyError):
        load_rule_base("./fuzzy_pi.fz", "engine")
    ctrl = make_controller("fuzzy_pi")  # would fail on the bad file if the folder were searched
    assert ctrl is not None


def test_an_unknown_built_in_name_lists_the_built_in_ones() -> None:
    with pytest.raises(fuzzydsl.FuzzyFileError) as err:
        data.rule_base("fuzzy_p")
    assert "fuzzy_pi.fz" in err.value.message and "./fuzzy_p.fz" in err.value.message


def test_simulate_takes_a_built_in_scenario_by_name_from_any_folder(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", "target_3500_2000_phi0", "--controller", "pi"]) == 0
    assert "target_3500_2000_phi0" in capsys.readouterr().out
    assert main(["simulate", "no_such_scenario"]) == 2
    assert "no_such_scenario" in capsys.readouterr().err
