"""Ctrl-C during a sweep: exit 130, the finished rows are written, nothing half-written."""

import csv
import os
import signal
import subprocess
import sys
import time


def test_ctrl_c_keeps_the_finished_rows(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text('[[controllers]]\nname = "pi"\n[[families]]\nkind = "targets"\nruns = 100000\n'
                    'distance = [300.0, 500.0]\n')
    out = tmp_path / "rows.csv"
    p = subprocess.Popen([sys.executable, "-m", "fuzzydsl.cli", "sweep", str(spec), "-o", str(out), "--chunk", "1"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    time.sleep(15)
    p.send_signal(signal.SIGINT)
    try:
        _, err = p.communicate(timeout=max(1.0, deadline - time.monotonic()))
    finally:
        p.kill()
    assert p.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    rows = list(csv.DictReader(out.open()))
    assert 0 < len(rows) < 100000
    assert [int(r["run"]) for r in rows] == sorted(int(r["run"]) for r in rows)
    assert sorted(x.name for x in tmp_path.iterdir()) == ["rows.csv", "s.toml"]


def test_ctrl_c_with_worker_processes_stops_at_once(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text('[[controllers]]\nname = "pi"\n[[families]]\nkind = "targets"\nruns = 100000\n'
                    'distance = [300.0, 500.0]\n')
    out = tmp_path / "rows.csv"
    p = subprocess.Popen([sys.executable, "-m", "fuzzydsl.cli", "sweep", str(spec), "-o", str(out), "--chunk", "1",
                          "--workers", "2"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         start_new_session=True)
    time.sleep(25)
    os.killpg(p.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: the whole process group
    try:
        _, err = p.communicate(timeout=60)
    finally:
        p.kill()
    assert p.returncode == 130, err
    assert "Traceback" not in err and len(list(csv.DictReader(out.open()))) > 0
