"""Lint at ruff's level (issue 13, item 9): --fix/--diff, --statistics, --exit-zero,
--extend-select, --exclude, default excludes and .gitignore, no path meaning '.', unknown
configuration keys and noqa codes, one fix implementation for lint and the language server."""

from __future__ import annotations

import io
import json
import os
import re
from collections import Counter
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzydsl.cli import main
from fuzzydsl.lint import lint_text, parse
from fuzzydsl.lint.fixes import fix_text, for_diagnostic

HERE = Path(__file__).parent
FIXTURES = HERE / "fixtures"
PI = HERE.parents[1] / "rules" / "fuzzy_pi.fz"
PI_TEXT = PI.read_text(encoding="utf-8")
ROW_NAMES = ["NB", "NM", "NS", "Z", "PS", "PM", "PB"]


def run(*args: object, cwd: Path | None = None) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    old = os.getcwd()
    try:
        if cwd is not None:
            os.chdir(cwd)
        with redirect_stdout(out), redirect_stderr(err):
            status = main(["lint", *map(str, args)])
    finally:
        os.chdir(old)
    return status, out.getvalue(), err.getvalue()


def mutilate(drop_rows: list[str], drop_cols: list[str], drop_defaults: bool) -> str:
    """fuzzy_pi.fz with table rows and columns removed (and the outputs' defaults)."""
    lines = PI_TEXT.splitlines(keepends=True)
    head = next(i for i, l in enumerate(lines) if l.strip().startswith("NB      NM"))
    header = lines[head].split()
    keep = [k for k, name in enumerate(header) if name not in drop_cols]
    lines[head] = " " * 16 + "      ".join(header[k] for k in keep) + "\n"
    out = []
    for i, line in enumerate(lines):
        words = line.split()
        if head < i <= head + 7:
            if words[0] in drop_rows:
                continue
            line = "        " + words[0] + "      " + "   ".join(words[1 + k] for k in keep) + "\n"
        out.append(line)
    text = "".join(out)
    if drop_defaults:
        text = text.replace("] default 0 {", "] {")
    return text


def grid_points(n: int = 41) -> dict[str, np.ndarray]:
    e, ed = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n))
    return {"e": e.ravel(), "ed": ed.ravel()}


@settings(max_examples=12, deadline=None)  # each example re-lints once per fix
@given(st.lists(st.sampled_from(ROW_NAMES), max_size=3, unique=True),
       st.lists(st.sampled_from(ROW_NAMES), max_size=3, unique=True), st.booleans())
def test_fix_keeps_meaning_and_comments_and_removes_what_it_fixes(rows: list[str],
                                                                  cols: list[str],
                                                                  defaults: bool) -> None:
    text = mutilate(rows, cols, defaults)
    before = parse(text)
    result = fix_text(text)
    after = parse(result.text)  # a fix never breaks a file
    pts = grid_points()
    a, b = before.evaluate(pts), after.evaluate(pts)
    for out in ("dKp", "dKi"):  # '-' cells add no rule; the default written is today's fallback
        np.testing.assert_array_equal(a[out], b[out])
    comments = [l.strip() for l in text.splitlines() if l.strip().startswith("#")]
    assert [l.strip() for l in result.text.splitlines() if l.strip().startswith("#")] == comments
    left = Counter(d.code for d in lint_text(result.text))
    assert left["FZ212"] == 0 and left["FZ505"] == 0
    expected = len(rows) + len(cols) + (2 if defaults else 0)
    assert len(result.applied) == expected
    assert fix_text(result.text).applied == ()  # nothing left: a second --fix is a no-op


def test_lint_fix_writes_atomically_keeps_mode_and_reports(tmp_path: Path) -> None:
    f = tmp_path / "pi.fz"
    f.write_text(mutilate(["NM"], ["PS"], True), encoding="utf-8")
    f.chmod(0o640)
    status, out, _ = run(f)
    assert status == 1 and "FZ212 [*] error" in out and "fixable with `fuzzyc lint --fix`" in out
    original = f.read_text()
    status, out, err = run("--diff", f)
    assert status == 1 and out.startswith(f"--- {f} (original)") and "+        NM" in out
    assert f.read_text() == original and "Would fix 4 findings." in err
    status, out, _ = run("--fix", f)
    assert "Fixed 4 findings." in out and "[*]" not in out
    assert (f.stat().st_mode & 0o777) == 0o640
    assert [p.name for p in tmp_path.iterdir()] == ["pi.fz"]  # no temporary left
    assert run("--diff", f)[0] == 0


def test_lsp_offers_the_same_fixes_as_lint() -> None:
    from fuzzydsl.lsp.analysis import analyse

    text = mutilate(["Z"], ["NB"], True)
    a = analyse(text)
    system = parse(text)
    for d, finding in zip(lint_text(text), a.findings):
        shared = for_diagnostic(text, system, d)
        offered = [f for f in finding.fixes if not f.title.startswith("Mark as deliberate")]
        assert offered == shared
    assert sum(len(f.fixes) for f in a.findings) > 0


def test_statistics_count_what_the_findings_are(tmp_path: Path) -> None:
    status, out, _ = run("--json", FIXTURES)
    counts = Counter(d["code"] for d in json.loads(out))
    status2, stats, _ = run("--statistics", FIXTURES)
    assert status == status2 == 1
    rows = [line.split("\t") for line in stats.splitlines()]
    assert {code: int(n) for n, code, _, _ in rows} == counts
    assert [int(r[0]) for r in rows] == sorted((int(r[0]) for r in rows), reverse=True)
    fixable = {r[1] for r in rows if r[2] == "[*]"}
    assert fixable == {d["code"] for d in json.loads(out) if d["fixable"]}


def test_exit_zero_and_extend_select() -> None:
    hole = FIXTURES / "fz201_hole.fz"
    assert run(hole)[0] == 1
    assert run("--exit-zero", hole)[0] == 0
    assert run("--exit-zero", hole.with_name("nope.fz"))[0] == 2  # unreadable is still 2
    only = run("--select", "FZ3", "--json", hole)[1]
    more = run("--select", "FZ3", "--extend-select", "FZ201", "--json", hole)[1]
    codes = {d["code"] for d in json.loads(more)} - {d["code"] for d in json.loads(only)}
    assert codes == {"FZ201"}


def _tree(root: Path) -> None:
    good = (FIXTURES / "fz402_duplicate.fz").read_text()
    for rel in ("a.fz", "sub/b.fz", ".venv/lib/c.fz", "build/d.fz", "node_modules/x/e.fz",
                "ignored/f.fz", "keep/g.fz", "keep/h.tmp.fz", "legacy/i.fz"):
        p = root / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(good)
    (root / ".git").mkdir()
    (root / ".gitignore").write_text("ignored/\n*.tmp.fz\n")


def test_folders_skip_default_excludes_gitignore_and_exclude(tmp_path: Path) -> None:
    _tree(tmp_path)
    status, out, _ = run("--json", "--exclude", "legacy", cwd=tmp_path)  # no path: '.'
    assert status == 0
    linted = sorted({Path(d["path"]).as_posix() for d in json.loads(out)})
    assert linted == ["a.fz", "keep/g.fz", "sub/b.fz"]
    status, out, _ = run("--json", tmp_path / ".venv" / "lib" / "c.fz")  # named: always linted
    assert {Path(d["path"]).name for d in json.loads(out)} == {"c.fz"}
    (tmp_path / "pyproject.toml").write_text('[tool.fuzzyc]\nexclude = ["sub"]\n')
    status, out, _ = run("--json", tmp_path)
    assert {Path(d["path"]).name for d in json.loads(out)} == {"a.fz", "g.fz", "i.fz"}
    from fuzzydsl.lint.config import _cache

    _cache.clear()


def test_unknown_config_key_is_a_located_error(tmp_path: Path) -> None:
    from fuzzydsl.lint.config import _cache

    _cache.clear()
    (tmp_path / "pyproject.toml").write_text(
        '[project]\nname = "x"\n\n[tool.fuzzyc]\nselect = ["ALL"]\nignroe = ["FZ306"]\n')
    (tmp_path / "a.fz").write_text((FIXTURES / "fz402_duplicate.fz").read_text())
    status, out, err = run(tmp_path / "a.fz")
    assert status == 2 and out == ""
    assert f"{tmp_path / 'pyproject.toml'}:6:1: [tool.fuzzyc]: unknown key 'ignroe'" in err
    assert "did you mean 'ignore'?" in err and "^^^^^^" in err
    _cache.clear()


def test_unknown_noqa_code_is_fz105_at_its_place() -> None:
    text = (FIXTURES / "fz402_duplicate.fz").read_text()
    lines = text.splitlines()
    k = next(i for i, l in enumerate(lines) if l.strip().startswith("if "))
    lines[k] += "  # noqa: FZ402, FZ499 deliberate"
    found = [d for d in lint_text("\n".join(lines) + "\n", "x.fz") if d.code == "FZ105"]
    assert len(found) == 1
    d = found[0]
    assert d.severity == "error" and "FZ499" in d.message
    assert lines[k][d.span.column - 1:d.span.end_column - 1] == "FZ499"
    good = "\n".join(lines).replace("FZ499", "FZ4") + "\n"  # a prefix of real codes is fine
    assert not [d for d in lint_text(good, "x.fz") if d.code == "FZ105"]


def test_fix_of_a_short_row_makes_the_file_parse() -> None:
    text = PI_TEXT.replace("PM/NB   PM/NM   PM/NS   PS/NS   PS/Z    Z/PS    NS/PS",
                           "PM/NB   PM/NM   PM/NS   PS/NS   PS/Z")
    with pytest.raises(Exception):
        parse(text)
    fixed = fix_text(text)
    assert parse(fixed.text) is not None
    assert re.search(r"PS/Z\s+-\s+-", fixed.text)
