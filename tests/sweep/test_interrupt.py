"""Ctrl-C during a sweep: exit 130, the finished rows are written, nothing half-written.

The signal is sent once the sweep has reported finished runs (its progress line, which it
prints when stderr is a terminal: a pty here), not after a fixed sleep, so that a loaded
machine (CI's test workers share its cores) cannot make the interrupt come before any run."""

import csv
import os
import pty
import re
import select
import signal
import subprocess
import sys
import time

SPEC = ('[[controllers]]\nname = "pi"\n[[families]]\nkind = "targets"\nruns = 100000\n'
        'distance = [300.0, 500.0]\n')
PROGRESS = re.compile(r"\r\s*([1-9]\d*)/\d+ runs")


def _read(fd: int, timeout: float) -> str:
    """What the pty gives within ``timeout`` s ('' at its end: the child closed it)."""
    ready, _, _ = select.select([fd], [], [], timeout)
    if not ready:
        return ""
    try:
        return os.read(fd, 65536).decode("utf-8", "replace")
    except OSError:  # EIO: every writer has closed the pty
        return ""


def _sweep_until_rows(cmd: list[str], **kw) -> tuple[subprocess.Popen, int, str]:
    """Start the sweep with stderr on a pty; return once it reports a finished run."""
    master, slave = pty.openpty()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=slave, text=True, **kw)
    os.close(slave)
    err, deadline = "", time.monotonic() + 300
    while not PROGRESS.search(err):
        assert p.poll() is None, f"the sweep ended before any run finished:\n{err}"
        assert time.monotonic() < deadline, f"no run finished in 300 s:\n{err}"
        err += _read(master, 1.0)
    return p, master, err


def _finish(p: subprocess.Popen, master: int, err: str) -> str:
    deadline = time.monotonic() + 120
    try:
        while p.poll() is None and time.monotonic() < deadline:
            err += _read(master, 0.5)
        p.wait(timeout=max(1.0, deadline - time.monotonic()))
        while chunk := _read(master, 0.2):
            err += chunk
    finally:
        p.kill()
        os.close(master)
    return err


def test_ctrl_c_keeps_the_finished_rows(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text(SPEC)
    out = tmp_path / "rows.csv"
    p, master, err = _sweep_until_rows(
        [sys.executable, "-m", "fuzzydsl.cli", "sweep", str(spec), "-o", str(out), "--chunk", "1"])
    p.send_signal(signal.SIGINT)
    err = _finish(p, master, err)
    assert p.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    rows = list(csv.DictReader(out.open()))
    assert 0 < len(rows) < 100000
    assert [int(r["run"]) for r in rows] == sorted(int(r["run"]) for r in rows)
    assert sorted(x.name for x in tmp_path.iterdir()) == ["rows.csv", "s.toml"]


def test_ctrl_c_with_worker_processes_stops_at_once(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text(SPEC)
    out = tmp_path / "rows.csv"
    p, master, err = _sweep_until_rows(
        [sys.executable, "-m", "fuzzydsl.cli", "sweep", str(spec), "-o", str(out), "--chunk", "1",
         "--workers", "2"], start_new_session=True)
    os.killpg(p.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: the whole process group
    err = _finish(p, master, err)
    assert p.returncode == 130, err
    assert "Traceback" not in err and len(list(csv.DictReader(out.open()))) > 0
