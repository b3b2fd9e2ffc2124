"""What cannot take an interval type-2 system says so, located at the first type-2 term, exits 1
and writes nothing; what can (check, lint, fmt, eval, C exact mode, .fis) runs."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

RULES = Path(__file__).parents[2] / "rules" / "avoidance_type2.fz"
INPUTS = ["IR1=1.0", "IR2=0.3", "IR3=0.2", "IR8=0.2", "IR9=0.6"]


def fuzzyc(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "fuzzydsl.cli", *args], capture_output=True,
                          text=True)


@pytest.mark.parametrize("args,out", [
    (("compile", str(RULES), "--target", "lut"), "t.npz"),
    (("compile", str(RULES), "--target", "c", "--mode", "lut"), "c"),
    (("compile", str(RULES), "--target", "c", "--float", "fixed"), "c"),
    (("plot", str(RULES)), "p.png"),
    (("convert", str(RULES)), "a.fll"),
    (("convert", str(RULES)), "a.fcl"),
])
def test_refused_located_and_nothing_written(args: tuple[str, ...], out: str,
                                             tmp_path: Path) -> None:
    target = tmp_path / out
    r = fuzzyc(*args, *((str(target),) if args[0] == "convert" else ("-o", str(target))))
    assert r.returncode == 1, r.stderr
    assert "Traceback" not in r.stderr and "internal error" not in r.stderr
    assert re.search(rf"{re.escape(str(RULES))}:30:\d+: .*type-2", r.stderr), r.stderr
    assert not target.exists()


def test_what_takes_it_runs(tmp_path: Path) -> None:
    for args in (("check", str(RULES)), ("lint", str(RULES)), ("fmt", "--check", str(RULES)),
                 ("eval", str(RULES), *INPUTS),
                 ("compile", str(RULES), "--target", "c", "-o", str(tmp_path / "c")),
                 ("convert", str(RULES), str(tmp_path / "a.fis"), "--allow-lossy")):
        r = fuzzyc(*args)
        assert r.returncode == 0, (args, r.stderr)
    assert "mamdanitype2" in (tmp_path / "a.fis").read_text()
