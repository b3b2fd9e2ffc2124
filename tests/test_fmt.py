"""fuzzyc fmt: one canonical layout, the same meaning, every comment kept in order."""

from __future__ import annotations

import functools
import glob
import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from fuzzydsl import FuzzyError, load
from fuzzydsl import loads as _loads
from fuzzydsl.cli import main
from fuzzydsl.fmt import comments_of, format_text
from fuzzydsl.parser import read_text
from fuzzydsl.printer import to_fz

def loads(text: str, path: str | None = None):
    """Structural validation only: generated rule bases may contradict themselves (FZ401), which
    is the linter's business, not the printer's or the formatter's."""
    return _loads(text, path, validate=False)


ROOT = Path(__file__).resolve().parent.parent
FILES = sorted(glob.glob(str(ROOT / "rules" / "*.fz")) + glob.glob(str(ROOT / "tests" / "systems" / "*.fz")))


def _generator():
    spec = importlib.util.spec_from_file_location("_fz_printer_tests", Path(__file__).with_name("test_printer.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)  # type: ignore[union-attr]
    return mod


GENERATED = _generator().random_systems(200, seed=7)


def assert_formats_well(text: str) -> str:
    out = format_text(text)
    assert format_text(out) == out, "not idempotent"
    assert loads(out) == loads(text), "meaning changed"
    # every comment the lexer saw in the input is in the output, in the same order
    assert comments_of(out) == scan_comments(text), "a comment was lost or moved out of order"
    return out


_SEEN: list[str] = []


@functools.lru_cache(maxsize=1)
def _comment_lexer():
    from lark import Lark

    from fuzzydsl.text.lexer import GRAMMAR, TablePostLexer

    return Lark(GRAMMAR.read_text(encoding="utf-8"), parser="lalr", lexer="contextual",
                postlex=TablePostLexer(),
                lexer_callbacks={"COMMENT": lambda t: _SEEN.append(str(t).rstrip())})


def scan_comments(text: str) -> list[str]:
    """Every comment of a .fz text, as the lexer sees them (a parser of our own with a callback)."""
    _SEEN.clear()
    _comment_lexer().parse(text)
    return list(_SEEN)


# --- the properties -----------------------------------------------------------------------------


@pytest.mark.parametrize("path", FILES, ids=lambda p: Path(p).name)
def test_shipped_files_format_idempotently_keeping_meaning_and_comments(path: str) -> None:
    assert_formats_well(read_text(path))


def test_paper_rule_files_are_already_in_canonical_layout_except_comment_spacing() -> None:
    for name in ("fuzzy_pi.fz", "angular_pi.fz"):
        text = read_text(ROOT / "rules" / name)
        assert format_text(text) == text


def test_hundreds_of_generated_messy_files() -> None:
    for text in GENERATED:
        out = assert_formats_well(text)
        assert "\t\n" not in out and " \n" not in out  # no trailing blanks
        assert "\n\n\n" not in out  # at most one blank line in a row
        # the generator numbers its comments c1, c2, ... in file order: all there, in order
        numbers = [int(n) for n in re.findall(r"# c(\d+)", out)]
        assert numbers == list(range(1, len(re.findall(r"# c\d+", text)) + 1))


def test_formatting_keeps_engine_outputs_at_random_points() -> None:
    np = pytest.importorskip("numpy")
    pytest.importorskip("fuzzydsl.engine")
    rng = np.random.default_rng(3)
    texts = [read_text(p) for p in FILES] + GENERATED[:40]
    for text in texts:
        a, b = loads(text), loads(format_text(text))
        points = {v.name: rng.uniform(v.low, v.high, 25) for v in a.inputs}
        try:
            ra = a.evaluate(points)
        except FuzzyError:  # a system the engine refuses (e.g. resolution = exact with som)
            with pytest.raises(FuzzyError):
                b.evaluate(points)
            continue
        rb = b.evaluate(points)
        for k in ra:
            np.testing.assert_array_equal(np.asarray(ra[k]), np.asarray(rb[k]))


def test_printer_output_is_a_fixed_point_of_fmt() -> None:
    for path in FILES:
        text = to_fz(load(path))
        assert format_text(text) == text
    for text in GENERATED[:50]:
        printed = to_fz(loads(text))
        assert format_text(printed) == printed


# --- the layout, on small examples --------------------------------------------------------------


def test_one_liners_expand_and_terms_align() -> None:
    out = format_text("system s { and = min  or = max }\n"
                      "input x [0, 1] { lo = triangle(0, 0, .5) highest = triangle(0.5, 1.0, 1) }\n"
                      "output y [0, 1] default 0 { a b = partition(triangle) }\n"
                      "rules { if x is lo then y is a  IF x IS highest THEN (y is b) WITH .5 }\n")
    assert out == ("system s {\n    and = min\n    or = max\n}\n"
                   "input x [0, 1] {\n    lo      = triangle(0, 0, 0.5)\n"
                   "    highest = triangle(0.5, 1, 1)\n}\n"
                   "output y [0, 1] default 0 {\n    a b = partition(triangle)\n}\n"
                   "rules {\n    if x is lo then y is a\n    if x is highest then y is b weight 0.5\n}\n")


def test_settings_take_the_canonical_order() -> None:
    out = format_text("system s { defuzzifier = lom\n resolution = 51\n and = product }\n"
                      "output y [0, 1] { a = ramp(0, 1) }\n")
    assert out.startswith("system s {\n    and = prod\n    defuzzifier = lom\n    resolution = 51\n}\n")


def test_comments_stay_where_their_author_put_them() -> None:
    src = ("# file header\n"
           "\n"
           "system s {  # about the system\n"
           "    and = min   # the t-norm\n"
           "}\n"
           "input x [0, 1] {\n"
           "    # the low end\n"
           "    lo = ramp(1, 0)\n"
           "    hi=ramp(0,1)# the high end\n"
           "    # last words of x\n"
           "}\n"
           "output y [0, 1] { a = ramp(0, 1) }\n"
           "rules {\n"
           "    if x is lo   # mid-rule\n"
           "       then y is a   # end of rule\n"
           "\n"
           "    # a group\n"
           "    if x is hi then y is a\n"
           "}\n"
           "# the end\n")
    out = format_text(src)
    assert out == ("# file header\n"
                   "\n"
                   "system s {  # about the system\n"
                   "    and = min  # the t-norm\n"
                   "}\n"
                   "input x [0, 1] {\n"
                   "    # the low end\n"
                   "    lo = ramp(1, 0)\n"
                   "    hi = ramp(0, 1)  # the high end\n"
                   "    # last words of x\n"
                   "}\n"
                   "output y [0, 1] {\n    a = ramp(0, 1)\n}\n"
                   "rules {\n"
                   "    # mid-rule\n"
                   "    if x is lo then y is a  # end of rule\n"
                   "\n"
                   "    # a group\n"
                   "    if x is hi then y is a\n"
                   "}\n"
                   "# the end\n")


def test_table_columns_align_and_row_comments_stay_on_their_rows() -> None:
    src = ("system s {}\ninput e [-1, 1] { N Z P = partition(triangle) }\n"
           "input d [-1, 1] { N Z P = partition(triangle) }\n"
           "output u [0, 1] { lo hi = partition(triangle) }\n"
           "output v [0, 1] { lo hi = partition(triangle) }\n"
           "rules {\n"
           "  table e \\ d -> u / v {   # the grid\n"
           "   N Z  P      # header: d's terms\n"
           "    N lo/hi lo/lo -  # '-' = no rule here, on purpose\n"
           "    # a comment line inside the table\n"
           "  Z hi/- lo/hi hi/hi\n"
           "\n"
           "    P hi/hi hi/hi hi/lo\n"
           "  }\n}\n")
    out = assert_formats_well(src)
    assert ("    table e \\ d -> u / v {  # the grid\n"
            "                N       Z       P  # header: d's terms\n"
            "        N       lo/hi   lo/lo   -  # '-' = no rule here, on purpose\n"
            "        # a comment line inside the table\n"
            "        Z       hi/-    lo/hi   hi/hi\n"
            "\n"
            "        P       hi/hi   hi/hi   hi/lo\n"
            "    }\n") in out


def test_blank_lines_are_kept_but_collapsed_and_never_just_inside_braces() -> None:
    out = format_text("system s {\n\n and = min\n\n}\n\n\n\noutput y [0, 1] {\n\n a = ramp(0, 1)\n\n}\n")
    assert out == "system s {\n    and = min\n}\n\noutput y [0, 1] {\n    a = ramp(0, 1)\n}\n"


def test_empty_blocks_print_as_braces() -> None:
    out = format_text("system s {\n}\noutput y [0, 1] { a = ramp(0, 1) }\nrules { }\n")
    assert out == "system s {}\noutput y [0, 1] {\n    a = ramp(0, 1)\n}\nrules {}\n"
    assert format_text("system s { # why\n}\noutput y [0, 1] { a = ramp(0, 1) }\n").startswith(
        "system s {  # why\n}\n")


def test_named_and_repeated_rules_blocks_are_kept() -> None:
    out = format_text("system s {}\ninput x [0, 1] { a = ramp(1, 0) }\noutput y [0, 1] { a = ramp(0, 1) }\n"
                      "rules first { if x is a then y is a }\nrules second { if x is a then y is a }\n")
    assert "rules first {\n" in out and "rules second {\n" in out


def test_a_file_that_does_not_parse_is_refused_with_its_error() -> None:
    with pytest.raises(FuzzyError) as info:
        format_text("system s {\n and = min\n", "bad.fz")
    assert info.value.line == 2 and "bad.fz:2:" in info.value.render()


# --- the command line ---------------------------------------------------------------------------


MESSY = "system s {and=min}\ninput x [0,1] {lo=ramp(1,0) # keep me\n}\noutput y [0,1] {a=ramp(0,1)}\n"


def test_fmt_writes_in_place(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "a.fz"
    f.write_text(MESSY)
    os.chmod(f, 0o640)
    assert main(["fmt", str(f)]) == 0
    assert f.read_text() == format_text(MESSY)
    assert "# keep me" in f.read_text()
    assert (f.stat().st_mode & 0o777) == 0o640
    assert [p.name for p in tmp_path.iterdir()] == ["a.fz"]  # no temporary file left behind
    assert main(["fmt", "--check", str(f)]) == 0


def test_fmt_check_lists_files_and_changes_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a, b = tmp_path / "a.fz", tmp_path / "b.fz"
    a.write_text(MESSY)
    b.write_text(format_text(MESSY))
    assert main(["fmt", "--check", str(tmp_path)]) == 1
    out = capsys.readouterr().out
    assert f"would reformat {a}" in out and str(b) not in out
    assert a.read_text() == MESSY


def test_fmt_diff_prints_a_unified_diff(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a = tmp_path / "a.fz"
    a.write_text(MESSY)
    assert main(["fmt", "--diff", str(a)]) == 0  # as black: --diff alone is not a failure
    out = capsys.readouterr().out
    assert out.startswith(f"--- {a} (original)\n+++ {a} (formatted)\n")
    assert "-system s {and=min}\n" in out and "+    and = min\n" in out
    assert a.read_text() == MESSY


def test_fmt_refuses_a_broken_file_and_leaves_it_alone(tmp_path: Path) -> None:
    bad, good = tmp_path / "bad.fz", tmp_path / "good.fz"
    bad.write_text("system s {\n and = \n}\n")
    good.write_text(MESSY)
    proc = subprocess.run([sys.executable, "-m", "fuzzydsl.cli", "fmt", str(bad), str(good)],
                          capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 1
    assert f"{bad}:3:1: unexpected '}}'" in proc.stderr and "^" in proc.stderr
    assert bad.read_text() == "system s {\n and = \n}\n"
    assert good.read_text() == format_text(MESSY)  # the other files are still formatted


def test_fmt_missing_file_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["fmt", str(tmp_path / "nope.fz")]) == 2
    assert "no such file" in capsys.readouterr().err
