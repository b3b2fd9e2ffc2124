"""Bad tuning specs end in one located message (path:line:col, the line, a caret) before
anything runs, with a non-zero exit and no output written."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from fuzzydsl.tune.spec import TuneSpecError, load_problem

ROOT = Path(__file__).resolve().parents[2]
EX = ROOT / "examples" / "tune"

GOOD = """\
seed = 1

[[rules]]
path = "fit.start.fz"

[objective]
kind = "data"
csv = "fit.csv"

[[params]]
path = "z.NN.c"
"""


@pytest.fixture()
def folder(tmp_path: Path) -> Path:
    for name in ("fit.start.fz", "fit.csv"):
        shutil.copy(EX / name, tmp_path / name)
    return tmp_path


def write(folder: Path, text: str) -> Path:
    p = folder / "spec.toml"
    p.write_text(text, encoding="utf-8")
    return p


def located(err: str, path: Path, text: str, needle: str) -> None:
    """``path:L:C`` in the message, then line L of ``text`` and a caret line under it."""
    m = re.search(re.escape(str(path)) + r":(\d+):(\d+)", err)
    assert m, err
    src = text.splitlines()[int(m.group(1)) - 1]
    assert needle in src, (src, err)
    lines = err.splitlines()
    k = next(i for i, ln in enumerate(lines) if ln.strip() == src.strip())
    assert lines[k + 1].strip().startswith("^"), err


def test_good_spec_loads(folder: Path) -> None:
    prob = load_problem(write(folder, GOOD))
    assert [p.path for _, p in prob.params] == ["z.NN.c"]


@pytest.mark.parametrize("old, new, needle, why", [
    ('path = "z.NN.c"', 'path = "z.NOPE.c"', "z.NOPE.c", "no term 'NOPE'"),
    ('path = "z.NN.c"', 'path = "q.NN.c"', "q.NN.c", "no variable 'q'"),
    ('path = "z.NN.c"', 'path = "z.NN.c"\nhi = 7.5', "hi = 7.5", "outside [-2, 2]"),
    ('path = "z.NN.c"', 'path = "x.Z.b"\nlo = -3', "lo = -3", "outside [-1, 1]"),
    ('path = "z.NN.c"', 'path = "gains.k"\nlo = 0\nhi = 1', "gains.k", "only with a sweep objective"),
    ('path = "z.NN.c"', 'path = "z.NN.c"\nbogus = 1', "bogus", "unknown key"),
    ('kind = "data"', 'kind = "date"', "date", "kind"),
    ('path = "fit.start.fz"', 'path = "missing.fz"', "missing.fz", "No such file"),
])
def test_located_errors(folder: Path, old: str, new: str, needle: str, why: str) -> None:
    text = GOOD.replace(old, new, 1)
    p = write(folder, text)
    with pytest.raises(TuneSpecError) as e:
        load_problem(p)
    msg = str(e.value)
    assert why in msg, msg
    located(msg, p, text, needle)


def test_csv_columns_must_match(folder: Path) -> None:
    (folder / "fit.csv").write_text("x,w,z\n0,0,0\n", encoding="utf-8")
    p = write(folder, GOOD)
    with pytest.raises(TuneSpecError) as e:
        load_problem(p)
    msg = str(e.value)
    assert "column 'w' is neither an input nor an output" in msg
    assert f"{folder / 'fit.csv'}:1:3" in msg
    assert "    x,w,z\n      ^" in msg  # the caret under the bad column


def test_csv_missing_column_and_bad_cell(folder: Path) -> None:
    (folder / "fit.csv").write_text("x,z\n0,0\n", encoding="utf-8")
    with pytest.raises(TuneSpecError, match="missing column"):
        load_problem(write(folder, GOOD))
    (folder / "fit.csv").write_text("x,y,z\n0,0,0\n0,abc,0\n", encoding="utf-8")
    with pytest.raises(TuneSpecError, match=re.escape("fit.csv:3:3: 'abc' is not a finite number")):
        load_problem(write(folder, GOOD))


def test_cli_bad_spec_exits_nonzero_without_output(folder: Path) -> None:
    text = GOOD.replace('path = "z.NN.c"', 'path = "z.NOPE.c"')
    p = write(folder, text)
    out = folder / "tuned.fz"
    r = subprocess.run([sys.executable, "-m", "fuzzydsl.cli", "tune", str(p), "-o", str(out)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 1, r.stderr
    assert "Traceback" not in r.stderr
    assert f"{p}:" in r.stderr and "^" in r.stderr
    assert not out.exists()
    r = subprocess.run([sys.executable, "-m", "fuzzydsl.cli", "tune", str(folder / "absent.toml")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "Traceback" not in r.stderr
