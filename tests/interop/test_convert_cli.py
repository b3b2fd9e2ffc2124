"""`fuzzyc convert IN OUT`: formats by extension, refusals and losses reported, atomic writes, and
a converted file that checks and lints like a hand-written one."""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from fuzzydsl.cli import main

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = Path(__file__).with_name("fixtures")


@dataclass
class Run:
    returncode: int
    stdout: str
    stderr: str


def fuzzyc(*args: str) -> Run:
    """fuzzyc in this process (a subprocess per call would cost a second each)."""
    out, err = io.StringIO(), io.StringIO()
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(list(args))
    finally:
        os.chdir(cwd)
    return Run(code, out.getvalue(), err.getvalue())


def test_console_entry_point_runs_convert(tmp_path: Path) -> None:
    out = tmp_path / "heater.fz"
    r = subprocess.run([sys.executable, "-m", "fuzzydsl.cli", "convert",
                        str(FIXTURES / "heater.fll"), str(out), "--allow-lossy"],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert out.read_text().startswith("system heater")


@pytest.mark.parametrize("fixture", ["heater.fis", "heater.fcl", "heater.fll",
                                     "generated_style.fcl"])
def test_imported_file_checks_and_lints(fixture: str, tmp_path: Path) -> None:
    out = tmp_path / "imported.fz"
    r = fuzzyc("convert", str(FIXTURES / fixture), str(out), "--allow-lossy")
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stderr
    text = out.read_text()
    assert text.startswith("system ")
    r = fuzzyc("check", str(out))
    assert r.returncode == 0, r.stderr
    r = fuzzyc("lint", str(out))
    assert "Traceback" not in r.stderr and r.returncode in (0, 1), r.stderr


def test_fis_to_fz_regroups_a_full_grid_into_a_table(tmp_path: Path) -> None:
    fis = tmp_path / "pi.fis"
    r = fuzzyc("convert", "rules/fuzzy_pi.fz", str(fis), "--allow-lossy")
    assert r.returncode == 0, r.stderr
    out = tmp_path / "pi.fz"
    r = fuzzyc("convert", str(fis), str(out))
    assert r.returncode == 0, r.stderr
    assert "table e \\ ed -> dKp / dKi" in out.read_text()
    assert "1 table, 49 cells" in r.stdout
    assert "resolution = 101" in out.read_text()  # MATLAB's grid travels into the .fz


def test_lossy_conversion_is_refused_without_the_flag(tmp_path: Path) -> None:
    out = tmp_path / "pi.fis"
    r = fuzzyc("convert", "rules/fuzzy_pi.fz", str(out))
    assert r.returncode == 1
    assert not out.exists()
    assert "lost: output 'dKp'" in r.stderr and "--allow-lossy" in r.stderr
    assert "rules/fuzzy_pi.fz:" in r.stderr  # each loss points at the .fz line
    r = fuzzyc("convert", "rules/fuzzy_pi.fz", str(out), "--allow-lossy")
    assert r.returncode == 0 and out.exists()
    assert "2 lossy" in r.stdout


def test_inexpressible_construct_is_refused_with_a_caret(tmp_path: Path) -> None:
    out = tmp_path / "h.fis"
    r = fuzzyc("convert", "tests/systems/s10_hedges.fz", str(out), "--allow-lossy")
    assert r.returncode == 1 and not out.exists()
    first = r.stderr.splitlines()[0]
    assert first.startswith("tests/systems/s10_hedges.fz:21:8:") and "hedge 'very'" in first
    assert "^" in r.stderr and "Traceback" not in r.stderr


def test_foreign_syntax_error_is_located_in_the_foreign_file(tmp_path: Path) -> None:
    bad = tmp_path / "bad.fis"
    bad.write_text((FIXTURES / "heater.fis").read_text().replace("Range=[0 40]", "Range=[0 x]"))
    r = fuzzyc("convert", str(bad), str(tmp_path / "out.fz"))
    assert r.returncode == 1
    assert r.stderr.startswith(f"{bad}:18:10:") and "'x'" in r.stderr  # at the x itself
    assert not (tmp_path / "out.fz").exists()


def test_unknown_extension_and_missing_file(tmp_path: Path) -> None:
    r = fuzzyc("convert", "rules/fuzzy_pi.fz", str(tmp_path / "out.xyz"))
    assert r.returncode == 2 and "unknown format" in r.stderr
    r = fuzzyc("convert", str(tmp_path / "missing.fis"), str(tmp_path / "out.fz"))
    assert r.returncode == 2 and "no such file" in r.stderr


def test_existing_target_is_kept_when_the_conversion_fails(tmp_path: Path) -> None:
    out = tmp_path / "keep.fis"
    out.write_text("precious\n")
    r = fuzzyc("convert", "tests/systems/s04_bounded.fz", str(out), "--allow-lossy")
    assert r.returncode == 1
    assert out.read_text() == "precious\n"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".keep")]  # no temp left


@pytest.mark.parametrize("target", ["fcl", "fll"])
def test_every_rule_base_converts_and_back(target: str, tmp_path: Path) -> None:
    for src in sorted((ROOT / "rules").glob("*.fz")):
        mid = tmp_path / f"{src.stem}.{target}"
        r = fuzzyc("convert", str(src), str(mid), "--allow-lossy")
        from fuzzydsl.parser import parse
        from fuzzydsl.type2.fou import is_type2

        if is_type2(parse(src.read_text(encoding="utf-8"))):  # interval type-2: .fis only
            assert r.returncode == 1 and "type-2" in r.stderr and not mid.exists(), r.stderr
            continue
        assert r.returncode == 0, r.stderr
        back = tmp_path / f"{src.stem}.fz"
        r = fuzzyc("convert", str(mid), str(back), "--allow-lossy")
        assert r.returncode == 0, r.stderr
        assert fuzzyc("check", str(back)).returncode == 0
