"""`fuzzyc check`: summaries and exit 0 when clean, located errors and exit 1, file errors exit 2."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def fuzzyc(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "fuzzydsl.cli", *args], capture_output=True,
                          text=True, cwd=cwd)


def test_check_reports_the_papers_rule_counts() -> None:
    r = fuzzyc("check", "rules/fuzzy_pi.fz", "rules/angular_pi.fz", "rules/avoidance.fz")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert len(lines) == 3
    assert "system fuzzy_pi" in lines[0] and "49 rules" in lines[0]
    assert "system angular_pi" in lines[1] and "147 rules" in lines[1]
    assert "system avoidance" in lines[2] and "25 rules" in lines[2]
    assert "2 inputs (e, ed), 2 outputs (dKp, dKi)" in lines[0]


def test_check_prints_path_line_col_source_and_caret(tmp_path: Path) -> None:
    bad = tmp_path / "bad.fz"
    bad.write_text("system s {}\ninput x [0, 1] { lo = ramp(1, 0) }\noutput y [0, 1] { a = ramp(0, 1) }\n"
                   "rules {\n  if x is low then y is a\n}\n")
    r = fuzzyc("check", str(bad))
    assert r.returncode == 1
    head, source, caret = r.stderr.splitlines()
    assert head == f"{bad}:5:11: 'x' has no term 'low' (did you mean 'lo'?)"
    assert source.strip() == "if x is low then y is a"
    assert caret.strip() == "^^^"
    assert "Traceback" not in r.stderr and r.stdout == ""


def test_check_goes_on_after_a_bad_file_and_fails(tmp_path: Path) -> None:
    bad = tmp_path / "bad.fz"
    bad.write_text("")
    r = fuzzyc("check", str(bad), "rules/fuzzy_pi.fz")
    assert r.returncode == 1
    assert "fuzzy_pi" in r.stdout and "empty file" in r.stderr


def test_missing_and_unreadable_files_are_one_line_and_exit_2(tmp_path: Path) -> None:
    r = fuzzyc("check", str(tmp_path / "nope.fz"))
    assert r.returncode == 2
    assert r.stderr.strip() == f"{tmp_path / 'nope.fz'}: no such file"
    r = fuzzyc("check", str(tmp_path))  # a folder without .fz files: a warning, as ruff
    assert r.returncode == 0 and "no .fz files" in r.stderr


def test_binary_file_is_a_located_error_not_a_crash(tmp_path: Path) -> None:
    junk = tmp_path / "junk.fz"
    junk.write_bytes(b"system s {}\n\xff\xfe\x00garbage")
    r = fuzzyc("check", str(junk))
    assert r.returncode == 1
    assert r.stderr.startswith(f"{junk}:2:1: ") and "Traceback" not in r.stderr


def test_bad_flag_is_a_usage_error() -> None:
    r = fuzzyc("check", "--no-such-flag", "rules/fuzzy_pi.fz")
    assert r.returncode == 2 and "usage" in r.stderr and "Traceback" not in r.stderr


def test_options_may_come_before_or_after_positionals() -> None:
    """`fuzzyc eval FILE --json e=… ed=…` reads like `fuzzyc eval FILE e=… ed=… --json`."""
    import json

    a = fuzzyc("eval", "rules/fuzzy_pi.fz", "--json", "e=0.3", "ed=-0.1")
    b = fuzzyc("eval", "rules/fuzzy_pi.fz", "e=0.3", "ed=-0.1", "--json")
    assert a.returncode == b.returncode == 0, a.stderr + b.stderr
    assert json.loads(a.stdout) == json.loads(b.stdout)
    bad = fuzzyc("check", "--bogus", "rules/fuzzy_pi.fz")
    assert bad.returncode == 2 and "unrecognized arguments: --bogus" in bad.stderr
