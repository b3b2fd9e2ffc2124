"""fuzzydsl.load, fuzzyc check and fuzzyc eval read .fis, .fcl and .fll by their extension, and
the parser only parses: validation is fuzzydsl.loading's, so the parser never imports the linter."""

from __future__ import annotations

import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.cli import main
from fuzzydsl.interop.formats import FORMATS
from fuzzydsl.parser import parse, read_text

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = ROOT / "tests" / "interop" / "fixtures"
FOREIGN = [FIXTURES / "heater.fis", FIXTURES / "heater.fcl", FIXTURES / "heater.fll"]


@pytest.mark.parametrize("path", FOREIGN, ids=lambda p: p.suffix)
def test_load_reads_a_foreign_file_by_its_extension_as_convert_imports_it(path: Path) -> None:
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        system = fuzzydsl.load(path)
    imported = FORMATS[path.suffix].load(read_text(path), str(path)).system
    assert system == imported and system.name == "heater"
    X = np.column_stack([np.linspace(v.low, v.high, 50) for v in system.inputs])
    np.testing.assert_array_equal(system.evaluate(X), imported.evaluate(X))


def test_the_three_heaters_agree_and_the_cli_reads_them(capsys: pytest.CaptureFixture[str]) -> None:
    for path in FOREIGN:
        assert main(["check", str(path)]) == 0
        assert "system heater" in capsys.readouterr().out
        assert main(["eval", str(path), "temp=12", "rate=0.5"]) == 0
        out = capsys.readouterr().out
        assert out.startswith("power = ")


def test_a_lossy_import_warns_what_changes() -> None:
    fis = (FIXTURES / "heater.fis").read_text(encoding="utf-8").replace(
        "DefuzzMethod='centroid'", "DefuzzMethod='centroid'\nSpeed=fast")  # unknown: dropped
    with pytest.warns(fuzzydsl.FuzzyImportWarning) as caught:
        fuzzydsl.loads(fis, "heater.fis")
    assert [str(w.message) for w in caught if "Speed" in str(w.message)]
    assert all("lost:" in str(w.message) for w in caught)


def test_a_bad_foreign_file_is_a_located_error(tmp_path: Path) -> None:
    bad = tmp_path / "x.fis"
    bad.write_text("[System]\nName='x'\nNumInputs=banana\n", encoding="utf-8")
    with pytest.raises(fuzzydsl.FuzzyError) as err:
        fuzzydsl.load(bad)
    assert err.value.path == str(bad) and err.value.line >= 1


def test_validation_still_runs_on_fz_and_parse_skips_it() -> None:
    text = ("system s {}\ninput x [0, 1] { a = triangle(0, 0.5, 1) }\n"
            "output y [0, 1] default 0 { lo = triangle(0, 0.2, 0.4) hi = triangle(0.6, 0.8, 1) }\n"
            "rules {\n if x is a then y is lo\n if x is a then y is hi\n}\n")
    with pytest.raises(fuzzydsl.FuzzyValueError, match="FZ401"):
        fuzzydsl.loads(text, "c.fz")
    assert len(parse(text, "c.fz").rules) == 2  # structurally fine: the parser alone accepts it
    assert len(fuzzydsl.loads(text, "c.fz", validate=False).rules) == 2


def test_the_parser_does_not_import_the_linter() -> None:
    code = ("import sys, fuzzydsl.parser as p; p.parse(open(sys.argv[1]).read()); "
            "print(sorted(m for m in sys.modules if m.startswith('fuzzydsl.lint')))")
    done = subprocess.run([sys.executable, "-c", code, str(ROOT / "rules" / "fuzzy_pi.fz")],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"
    source = (ROOT / "fuzzydsl" / "parser.py").read_text(encoding="utf-8")
    assert "from .lint" not in source and "import lint" not in source
