"""A data fit: a Sugeno system fitted to rows of a known function recovers the function; the
same seed gives the same file byte for byte; a resumed tune equals an uninterrupted one."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import fuzzydsl

ROOT = Path(__file__).resolve().parents[2]

START = """\
# z = x^2 on [-1, 1] from three rules with linear consequents, all starting flat at 0.
system one "1-D Sugeno fit" {
    defuzzifier = weighted_average  # the consequents' weighted average
}

input x [-1, 1] {
    N = trapezoid(-1, -1, -1, 0)
    Z = triangle(-1, 0, 1)  # kept: with these terms the best fit is exact (z = x^2)
    P = trapezoid(0, 1, 1, 1)
}

output z [-1, 2] default 0 {
    ZN = linear(0, 0)
    ZZ = linear(0, 0)
    ZP = linear(0, 0)
}

rules {
    if x is N then z is ZN
    if x is Z then z is ZZ
    if x is P then z is ZP
}
"""

SPEC = """\
seed = 3

[[rules]]
path = "one.fz"

[optimiser]
popsize = 8
generations = GENS
sigma = 0.2

[objective]
kind = "data"
csv = "rows.csv"

[validation]
csv = "held_out.csv"
""" + "".join(f'\n[[params]]\npath = "z.{t}.{p}"\nlo = -3.0\nhi = 3.0\n' for t in ("ZN", "ZZ", "ZP") for p in "a") \
    + "".join(f'\n[[params]]\npath = "z.{t}.b"\n' for t in ("ZN", "ZZ", "ZP"))


def known(x: np.ndarray) -> np.ndarray:
    return x * x


def rows(path: Path, n: int, seed: int) -> None:
    x = np.random.default_rng(seed).uniform(-1, 1, n)
    path.write_text("x,z\n" + "".join(f"{a!r},{b!r}\n" for a, b in zip(x.tolist(), known(x).tolist())))


def tune(folder: Path, out: str, gens: int, *extra: str) -> subprocess.CompletedProcess[str]:
    (folder / "spec.toml").write_text(SPEC.replace("GENS", str(gens)))
    return subprocess.run([sys.executable, "-m", "fuzzydsl.cli", "tune", str(folder / "spec.toml"),
                           "-o", str(folder / out), *extra], capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("fit")
    (d / "one.fz").write_text(START)
    rows(d / "rows.csv", 80, 1)
    rows(d / "held_out.csv", 80, 2)
    r = tune(d, "full.fz", 40)
    assert r.returncode == 0, r.stderr
    (d / "full.report").write_text(r.stdout)
    r = tune(d, "half.fz", 20, "--checkpoint", str(d / "ckpt"))
    assert r.returncode == 0, r.stderr
    r = tune(d, "resumed.fz", 40, "--resume", str(d / "ckpt"))
    assert r.returncode == 0, r.stderr
    return d


def test_fit_recovers_the_function(runs: Path) -> None:
    """Checked against the function itself on points neither file saw (not the tuner's report)."""
    tuned = fuzzydsl.load(runs / "full.fz")
    x = np.linspace(-1, 1, 501)
    z = np.asarray(tuned.evaluate({"x": x})["z"], dtype=float)
    rms = float(np.sqrt(np.mean((z - known(x)) ** 2)))
    start = float(np.sqrt(np.mean(known(x) ** 2)))
    # with Ruspini triangles the blend of linear pieces is piecewise quadratic: x^2 exactly at
    # (ZN, ZZ, ZP) = (-x, 0, x). 40 generations of 8 (seed 3) measured 0.019 against 0.45 at the
    # start; the stated bound is 0.03
    assert rms < 0.03 and start > 0.4
    assert "RMS error on held_out.csv" in (runs / "full.report").read_text()


def test_seeded_tune_and_resume_reproduce(runs: Path) -> None:
    assert (runs / "resumed.fz").read_bytes() == (runs / "full.fz").read_bytes()
    assert (runs / "full.fz").read_text() != START  # something moved


def test_tuned_file_keeps_comments_and_is_lint_clean(runs: Path) -> None:
    text = (runs / "full.fz").read_text()
    assert [ln for ln in text.splitlines() if "#" in ln] == [ln for ln in START.splitlines() if "#" in ln]
    from fuzzydsl.lint import lint

    assert not [d for d in lint(fuzzydsl.load(runs / "full.fz")) if d.is_error]
    from fuzzydsl.fmt import format_text

    assert format_text(START) == START
    assert format_text(text) == text  # a formatted start gives a formatted result


def test_ctrl_c_keeps_the_best_so_far(runs: Path) -> None:
    import signal

    (runs / "spec.toml").write_text(SPEC.replace("GENS", "100000"))
    out = runs / "interrupted.fz"
    p = subprocess.Popen([sys.executable, "-m", "fuzzydsl.cli", "tune", str(runs / "spec.toml"), "-o", str(out)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stderr is not None
    for line in p.stderr:
        if "generation 3/" in line:
            break
    p.send_signal(signal.SIGINT)
    stdout, stderr = p.communicate(timeout=300)
    assert p.returncode == 130, stderr
    assert "Traceback" not in stderr
    tuned = fuzzydsl.load(out)  # the best so far, written whole
    assert "cost: start" in stdout
    assert tuned.outputs[0].term("ZP").params != (0.0, 0.0)
