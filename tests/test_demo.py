"""fuzzyc demo's edges (the whole run is in tests/packaging/test_dist.py, from the wheel): it never
replaces a folder it did not make, and without a C compiler it says so and goes on."""

from __future__ import annotations

from pathlib import Path

import pytest

from fuzzydsl.cli import main
from fuzzydsl.commands import demo


def test_a_folder_the_demo_did_not_make_is_left_alone(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    mine = tmp_path / "work"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep me", encoding="utf-8")
    assert main(["demo", "-o", str(mine)]) == 2
    err = capsys.readouterr().err
    assert "was not made by fuzzyc demo" in err and err.count("\n") == 1
    assert [p.name for p in mine.iterdir()] == ["notes.txt"]
    (tmp_path / "file").write_text("x", encoding="utf-8")
    assert main(["demo", "-o", str(tmp_path / "file")]) == 2
    assert main(["demo", "-o", str(tmp_path / "no" / "such" / "folder")]) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file", "work"]  # nothing half-made


def test_without_a_compiler_the_build_step_says_so(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.delenv("CC", raising=False)
    assert demo.find_compiler(None) is None and demo.find_compiler("no-such-cc") is None
    steps = demo._Steps()
    demo._build(steps, {}, tmp_path, None)
    assert "no C compiler found" in capsys.readouterr().out and not steps.failed


def test_the_generated_main_reads_every_system_the_demo_builds() -> None:
    text = demo._main_c("fuzzy_pi")
    assert '#include "fuzzy_pi.h"' in text and "fz_fuzzy_pi_eval(&in, &out)" in text
    assert "FZ_FUZZY_PI_N_INPUTS * sizeof(double)" in text  # refuses to build on a padded struct
