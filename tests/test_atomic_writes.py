"""Writes that survive being killed (issue 11, item 13): a real ``fuzzyc compile`` SIGKILLed
between writing its temporaries and renaming them, or between the two renames of a .h/.c pair;
stale temporaries cleaned by the next write; the plot writer's bytes fsync'ed before the rename;
and ``fuzzyc eval --csv`` reading Excel's UTF-8 files (which start with a byte-order mark)."""

from __future__ import annotations

import contextlib
import csv
import io
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fuzzydsl import atomic
from fuzzydsl.cli import main
from fuzzydsl.compile.pair import matches
from fuzzydsl.engine import Engine
from fuzzydsl.loading import load

ROOT = Path(__file__).resolve().parents[1]
PI = ROOT / "rules" / "fuzzy_pi.fz"


def compile_c(src: Path, out: Path, pause: str | None = None) -> subprocess.Popen:
    env = dict(os.environ)
    env.pop(atomic.PAUSE_ENV, None)
    if pause:
        env[atomic.PAUSE_ENV] = pause
    return subprocess.Popen([sys.executable, "-m", "fuzzydsl.cli", "compile", str(src),
                             "--target", "c", "-o", str(out), "-q"], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def kill_when_paused(proc: subprocess.Popen) -> None:
    assert proc.stderr is not None
    line = proc.stderr.readline()  # blocks until the write announces its pause
    assert line.startswith("fuzzydsl: paused at"), line
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL


def temps(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


@pytest.fixture
def old_pair(tmp_path: Path) -> tuple[Path, Path, dict[str, bytes]]:
    """A folder holding the pair of an earlier version of the system, and the new source."""
    old_src = tmp_path / "old.fz"
    old_src.write_text(PI.read_text(encoding="utf-8").replace("[-0.3, 0.3]", "[-0.4, 0.4]"),
                       encoding="utf-8")
    out = tmp_path / "c"
    assert compile_c(old_src, out).wait(timeout=120) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert set(before) == {"fuzzy_pi.h", "fuzzy_pi.c"}
    return out, old_src, before


def gcc(folder: Path) -> subprocess.CompletedProcess:
    return subprocess.run(["gcc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic",
                           "-c", str(folder / "fuzzy_pi.c"), "-o", os.devnull],
                          capture_output=True, text=True)


def test_killed_before_any_rename_leaves_the_old_pair(old_pair) -> None:
    out, _, before = old_pair
    kill_when_paused(compile_c(PI, out, pause="written:60"))
    assert {p.name: p.read_bytes() for p in out.iterdir() if not p.name.startswith(".")} == before
    left = temps(out)
    assert len(left) == 2 and all(n.endswith(".tmp") for n in left), left
    # the next write of the same targets removes what the killed run left (its pid is gone)
    assert compile_c(PI, out).wait(timeout=120) == 0
    assert temps(out) == []


def test_killed_between_the_renames_the_mixed_pair_does_not_compile(old_pair) -> None:
    out, _, before = old_pair
    kill_when_paused(compile_c(PI, out, pause="renamed:60"))
    now = {p.name: p.read_bytes() for p in out.iterdir() if not p.name.startswith(".")}
    changed = {n for n in now if now[n] != before[n]}
    assert len(changed) == 1, changed  # exactly one half is new: a mixed pair
    h, c = now["fuzzy_pi.h"].decode(), now["fuzzy_pi.c"].decode()
    assert not matches(h, c)
    assert len(temps(out)) == 1
    if shutil.which("gcc"):
        result = gcc(out)
        assert result.returncode != 0 and "does not belong to fuzzy_pi.c" in result.stderr
    assert compile_c(PI, out).wait(timeout=120) == 0
    fresh = {p.name: p.read_text() for p in out.iterdir() if not p.name.startswith(".")}
    assert matches(fresh["fuzzy_pi.h"], fresh["fuzzy_pi.c"]) and temps(out) == []
    if shutil.which("gcc"):
        assert gcc(out).returncode == 0, gcc(out).stderr


def test_a_live_writers_temporary_is_left_alone(tmp_path: Path) -> None:
    target = tmp_path / "t.fz"
    live = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        dead = subprocess.Popen([sys.executable, "-c", "pass"])
        dead.wait()
        host = atomic._HOST
        mine = tmp_path / f".t.fz.{host}-{live.pid}.abcd1234.tmp"
        stale = tmp_path / f".t.fz.{host}-{dead.pid}.abcd1234.tmp"
        other_host = tmp_path / f".t.fz.elsewhere{host}-{dead.pid}.abcd1234.tmp"
        for p in (mine, stale, other_host):
            p.write_text("partial")
        atomic.write_text(target, "system t {}\n")
        assert mine.exists() and other_host.exists() and not stale.exists()
        assert target.read_text() == "system t {}\n"
    finally:
        live.kill()
        live.wait()


def test_the_plot_writer_fsyncs_before_it_renames(tmp_path: Path, monkeypatch) -> None:
    from fuzzydsl import plot

    events: list[tuple[str, str]] = []
    real_fsync, real_replace = os.fsync, os.replace

    def fsync(fd: int) -> None:
        events.append(("fsync", os.readlink(f"/proc/self/fd/{fd}")))
        real_fsync(fd)

    def replace(a, b) -> None:
        events.append(("replace", str(a)))
        real_replace(a, b)

    if not Path("/proc/self/fd").is_dir():
        pytest.skip("needs /proc to name an fsync'ed descriptor")
    monkeypatch.setattr(os, "fsync", fsync)
    monkeypatch.setattr(os, "replace", replace)
    target = tmp_path / "pi.svg"
    plot.plot_system(load(PI), target)
    renamed = [p for e, p in events if e == "replace"]
    assert len(renamed) == 1 and target.read_bytes().startswith(b"<?xml")
    synced_before = [p for e, p in events[:events.index(("replace", renamed[0]))] if e == "fsync"]
    assert renamed[0] in synced_before, events


def test_eval_csv_reads_a_utf8_bom_header(tmp_path: Path) -> None:
    rng = np.random.default_rng(11)
    rows = rng.uniform(-1, 1, (20, 2))
    results = {}
    for name, encoding in (("plain.csv", "utf-8"), ("excel.csv", "utf-8-sig")):
        src = tmp_path / name
        with open(src, "w", newline="", encoding=encoding) as f:  # how Excel writes "CSV UTF-8"
            w = csv.writer(f)
            w.writerow(["e", "ed"])
            w.writerows(rows.tolist())
        out = tmp_path / f"out-{name}"
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            rc = main(["eval", str(PI), "--csv", str(src), "-o", str(out)])
        assert rc == 0, err.getvalue()
        results[name] = out.read_text(encoding="utf-8")
    assert (tmp_path / "excel.csv").read_bytes().startswith(b"\xef\xbb\xbf")
    assert results["plain.csv"] == results["excel.csv"]
    table = list(csv.reader(io.StringIO(results["excel.csv"])))
    expected = Engine(load(PI)).evaluate({"e": rows[:, 0], "ed": rows[:, 1]})
    column = table[0].index("dKp")
    np.testing.assert_allclose([float(r[column]) for r in table[1:]], expected["dKp"],
                               rtol=1e-12, atol=1e-12)
