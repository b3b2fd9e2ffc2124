"""convert never overwrites its input, and separates what changes numbers (a loss: refused
without --allow-lossy) from what changes none (units, descriptions: a note)."""

from __future__ import annotations

import contextlib
import io
import os
from pathlib import Path

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.cli import main
from fuzzydsl.engine import Engine

ROOT = Path(__file__).resolve().parents[2]
RULES = ROOT / "rules"


def fuzzyc(*args: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(args))
    return code, out.getvalue(), err.getvalue()


@pytest.mark.parametrize("how", ["same", "dot", "symlink", "hardlink", "upper-folder"])
def test_an_output_that_is_the_input_is_refused(tmp_path: Path, how: str,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    src = tmp_path / "sub" / "x.fz"
    src.parent.mkdir()
    text = (RULES / "fuzzy_pi.fz").read_text(encoding="utf-8") + "# a comment fmt would keep\n"
    src.write_text(text, encoding="utf-8")
    monkeypatch.chdir(tmp_path / "sub")
    out = {"same": str(src), "dot": "./x.fz", "upper-folder": "../sub/x.fz",
           "symlink": str(tmp_path / "link.fz"), "hardlink": str(tmp_path / "hard.fz")}[how]
    if how == "symlink":
        os.symlink(src, out)
    if how == "hardlink":
        os.link(src, out)
    before = sorted(p.name for p in tmp_path.rglob("*"))
    code, _, err = fuzzyc("convert", str(src), out)
    assert code == 2 and "is the input file itself" in err and err.count("\n") == 1
    assert src.read_text(encoding="utf-8") == text  # comments and all
    assert sorted(p.name for p in tmp_path.rglob("*")) == before  # no temporary file left


@pytest.mark.parametrize("name", ["fuzzy_pi", "angular_pi", "avoidance"])
def test_units_are_notes_so_the_shipped_rule_bases_convert_to_fll_and_fcl(tmp_path: Path,
                                                                         name: str) -> None:
    for ext in ("fll", "fcl"):
        code, out, err = fuzzyc("convert", str(RULES / f"{name}.fz"), str(tmp_path / f"x.{ext}"))
        assert code == 0, err
        assert " lost: " not in err
        if name == "avoidance" and ext == "fll":
            assert "note: the unit of 'IR1' (V) is dropped" in err


def test_fis_export_of_the_exact_centroid_is_a_loss_that_says_how_large(tmp_path: Path) -> None:
    code, _, err = fuzzyc("convert", str(RULES / "fuzzy_pi.fz"), str(tmp_path / "x.fis"))
    assert code == 1 and not (tmp_path / "x.fis").exists()
    assert "evalfis samples 101 points" in err and "resolution 101" in err
    # the figure in the message is measured: recompute it independently (same seeded points)
    s = fuzzydsl.load(RULES / "fuzzy_pi.fz")
    rng = np.random.default_rng(0)
    X = {v.name: v.low + (v.high - v.low) * rng.random(2000) for v in s.inputs}
    exact, sampled = Engine(s).evaluate(X), Engine(s, resolution=101).evaluate(X)
    diff = np.max(np.abs(exact["dKp"] - sampled["dKp"])) / 0.6
    assert diff > 0 and f"up to {diff:.2g} of the range" in err


def test_with_resolution_101_the_fis_export_is_exact(tmp_path: Path) -> None:
    text = (RULES / "fuzzy_pi.fz").read_text(encoding="utf-8")
    text = text.replace("default 0 {", "default 0 resolution 101 {")
    assert text.count("resolution 101") == 2
    src = tmp_path / "pi101.fz"
    src.write_text(text, encoding="utf-8")
    code, _, err = fuzzyc("convert", str(src), str(tmp_path / "pi101.fis"))
    assert code == 0 and " lost: " not in err, err
    back = fuzzydsl.load(tmp_path / "pi101.fis")
    orig = fuzzydsl.load(src)
    X = np.random.default_rng(1).uniform(-1, 1, (500, 2))
    np.testing.assert_allclose(back.evaluate(X), orig.evaluate(X), atol=1e-12)


def test_an_imported_description_is_kept_as_the_variables_doc_string(tmp_path: Path) -> None:
    fll = (ROOT / "tests" / "interop" / "fixtures" / "heater.fll").read_text(encoding="utf-8")
    first_var = fll.index("InputVariable:")
    line_end = fll.index("\n", first_var)
    fll = fll[:line_end + 1] + '  description: the room "temperature"\n' + fll[line_end + 1:]
    (tmp_path / "h.fll").write_text(fll, encoding="utf-8")
    code, _, err = fuzzyc("convert", str(tmp_path / "h.fll"), str(tmp_path / "h.fz"))
    assert code == 0 and "description of 'temp'" not in err, err
    fz = (tmp_path / "h.fz").read_text(encoding="utf-8")
    assert 'input temp "the room \\"temperature\\"" [' in fz
    system = fuzzydsl.load(tmp_path / "h.fz")
    assert system.inputs[0].doc == 'the room "temperature"' and system.outputs[0].doc is None


@pytest.mark.parametrize("ext", ["fll", "fis"])
def test_variable_doc_strings_survive_fll_and_fis(tmp_path: Path, ext: str) -> None:
    src = tmp_path / "d.fz"
    src.write_text('system s "the system" {}\n'
                   'input e "normalised position error" [-1, 1] { a b = partition(triangle) }\n'
                   'output y "the gain" [0, 1] default 0.5 { lo hi = partition(triangle) }\n'
                   "rules { if e is a then y is lo }\n", encoding="utf-8")
    code, _, err = fuzzyc("convert", str(src), str(tmp_path / f"d.{ext}"), "--allow-lossy")
    assert code == 0, err
    back = fuzzydsl.load(tmp_path / f"d.{ext}")
    assert [v.doc for v in back.inputs + back.outputs] == ["normalised position error",
                                                           "the gain"]


def test_fcl_drops_a_doc_string_with_a_note(tmp_path: Path) -> None:
    src = tmp_path / "d.fz"
    src.write_text('system s {}\ninput e "why" [-1, 1] { a b = partition(triangle) }\n'
                   "output y [0, 1] default 0.5 { lo hi = partition(triangle) }\n"
                   "rules { if e is a then y is lo }\n", encoding="utf-8")
    code, _, err = fuzzyc("convert", str(src), str(tmp_path / "d.fcl"), "--allow-lossy")
    assert code == 0 and "note: the description of 'e' is dropped" in err
