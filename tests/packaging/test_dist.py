"""The distributions, as a user gets them: an sdist that holds what the tests need, and a wheel
that runs everything from a fresh virtual environment outside the checkout.

One build (``python -m build``: the sdist, then the wheel built *from that sdist*, which proves
the sdist is complete), one fresh venv with only the core dependencies (pip's cache is reused;
nothing but the package index is reached), then the commands a new user runs first. About a
minute on two cores; it runs in CI with the rest of the suite.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import tarfile
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CONTROLLERS = ("pi", "fuzzy_pi", "two_fuzzy_pi", "avoidance", "straight", "best")
#: tracked files that are not in the sdist on purpose (none of them is needed to build or test)
NOT_IN_SDIST = {".gitignore"}

pytest.importorskip("build", reason="the 'build' package comes with pip install -e '.[dev]'")


def _git_files() -> list[str]:
    out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True)
    if out.returncode != 0:
        pytest.skip("not a git checkout (an unpacked sdist): nothing to compare the sdist with")
    return [f for f in out.stdout.splitlines() if (ROOT / f).is_file()]


@pytest.fixture(scope="module")
def dist(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    out = tmp_path_factory.mktemp("dist")
    # --no-isolation: this environment's setuptools (the [dev] extra pins it), no index lookups
    done = subprocess.run([sys.executable, "-m", "build", "--no-isolation", "--outdir", str(out),
                           str(ROOT)], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    (sdist,) = out.glob("*.tar.gz")
    (wheel,) = out.glob("*.whl")
    return {"sdist": sdist, "wheel": wheel}


@pytest.fixture(scope="module")
def venv(dist: dict[str, Path], tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A fresh venv outside the checkout with the wheel and only its core dependencies."""
    where = tmp_path_factory.mktemp("venv")
    # no pip inside: this environment's pip installs into it (--python), with its cache
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(where / "v")], check=True)
    py = where / "v" / "bin" / "python"
    done = subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install", "-q",
                           str(dist["wheel"])], capture_output=True, text=True, env=_env())
    assert done.returncode == 0, done.stderr[-3000:]
    return where / "v" / "bin"


def _env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "VIRTUAL_ENV"))}
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    return env


def _run(bindir: Path, cwd: Path, *args: str, code: int = 0) -> str:
    done = subprocess.run([str(bindir / "fuzzyc"), *args], cwd=cwd, capture_output=True,
                          text=True, env={**_env(), "PATH": f"{bindir}:{os.environ['PATH']}"},
                          timeout=300)
    assert done.returncode == code, (args, done.returncode, done.stdout[-2000:],
                                     done.stderr[-2000:])
    return done.stdout + done.stderr


def test_sdist_holds_every_tracked_file(dist: dict[str, Path]) -> None:
    with tarfile.open(dist["sdist"]) as tar:
        names = {n.split("/", 1)[1] for n in tar.getnames() if "/" in n}
    tracked = set(_git_files()) - NOT_IN_SDIST
    missing = sorted(f for f in tracked if f not in names and Path(f).name not in NOT_IN_SDIST)
    assert not missing, f"tracked files missing from the sdist (MANIFEST.in): {missing[:20]}"
    assert not [n for n in names if "__pycache__" in n or n.endswith(".pyc")]


def test_wheel_ships_the_rule_bases_and_scenarios_once(dist: dict[str, Path]) -> None:
    names = zipfile.ZipFile(dist["wheel"]).namelist()
    rules = sorted(Path(n).name for n in names if n.startswith("fuzzydsl/data/rules/")
                   and n.endswith(".fz"))
    scenarios = sorted(Path(n).name for n in names if n.startswith("fuzzydsl/data/scenarios/")
                       and n.endswith(".toml"))
    assert rules == sorted(p.name for p in (ROOT / "rules").glob("*.fz"))
    assert scenarios == sorted(p.name for p in (ROOT / "examples" / "scenarios").glob("*.toml"))
    assert not [n for n in names if n.startswith(("rules/", "examples/", "tests/"))]
    meta = zipfile.ZipFile(dist["wheel"]).read(
        next(n for n in names if n.endswith(".dist-info/METADATA"))).decode()
    assert "License-Expression: MIT" in meta and "Provides-Extra: plot" in meta
    # the core requirements only: the extras are extras
    core = [line for line in meta.splitlines() if line.startswith("Requires-Dist:")
            and "extra ==" not in line]
    assert sorted(line.split()[1].split(">")[0].split(";")[0] for line in core) == \
        ["jinja2", "lark", "numpy", "pathspec", "pydantic", "tomli"]


def test_the_installed_wheel_runs_everything_outside_the_checkout(venv: Path,
                                                                  tmp_path: Path) -> None:
    # a fuzzy_pi.fz in the working folder that would break every controller if it were read
    (tmp_path / "fuzzy_pi.fz").write_text("this is not a rule base\n", encoding="utf-8")
    where = subprocess.run([str(venv / "python"), "-c",
                            "from fuzzydsl import data; print(data.rule_base('avoidance'))"],
                           cwd=tmp_path, capture_output=True, text=True, env=_env())
    shipped = Path(where.stdout.strip())
    assert "site-packages" in shipped.parts and shipped.is_file(), where.stderr
    # the slow ones side by side (two cores): the demo, the paper's Table 3, each controller
    jobs = {"demo": ("demo", "-o", "out"), "table3": ("reproduce", "table3", "--no-progress")}
    jobs.update({c: ("simulate", "target_3500_2000_phi40", "--controller", c, "--json")
                 for c in CONTROLLERS})
    running = {k: _start(venv, tmp_path, *a) for k, a in jobs.items()}
    assert "25 rules" in _run(venv, tmp_path, "check", str(shipped))
    # the core install has no matplotlib and no pygls: one line that names the extra
    assert "pip install 'fuzzydsl[plot]'" in _run(venv, tmp_path, "plot", str(shipped), "-o",
                                                  "x.png", code=2)
    assert "pip install 'fuzzydsl[lsp]'" in _run(venv, tmp_path, "lsp", code=2)
    assert not (tmp_path / "x.png").exists()
    out = {k: _finish(p, jobs[k]) for k, p in running.items()}
    # every run ends at rest near the target: settled within 5 mm / 0.5°, or (the paper's
    # controllers at some angles) stalled a few mm to cm off; none collides or times out
    stop = next(line for line in out["table3"].splitlines() if line.startswith("stop "))
    assert stop.split()[2:] and all(w in ("settled", "stalled") for w in stop.split()[2:]), stop
    for name in CONTROLLERS:
        d = json.loads(out[name])
        assert d["reason"] in ("settled", "stalled") and d["collisions"] == 0, (name, out[name][-500:])
    assert "all steps worked" in out["demo"]
    assert (tmp_path / "out" / "lut" / "fuzzy_pi.npz").is_file()
    assert len(list((tmp_path / "out" / "runs").glob("*.csv"))) == 8


def _start(bindir: Path, cwd: Path, *args: str) -> subprocess.Popen[str]:
    return subprocess.Popen([str(bindir / "fuzzyc"), *args], cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True,
                            env={**_env(), "PATH": f"{bindir}:{os.environ['PATH']}"})


def _finish(proc: subprocess.Popen[str], args: tuple[str, ...], code: int = 0) -> str:
    try:
        out, err = proc.communicate(timeout=300)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise
    assert proc.returncode == code, (args, proc.returncode, out[-2000:], err[-2000:])
    return out + err


def test_a_users_mypy_sees_the_installed_wheels_types(venv: Path, tmp_path: Path) -> None:
    """py.typed ships in the wheel: mypy, pointed at the fresh venv's interpreter (PEP 561: it
    finds the installed package there, not this checkout), reads real types, not Any."""
    pytest.importorskip("mypy", reason="mypy is in the dev extras")
    (tmp_path / "user.py").write_text(
        "import fuzzydsl\n"
        "system = fuzzydsl.load('x.fz')\n"
        "reveal_type(system)\n"
        "reveal_type(system.evaluate({'e': 0.1, 'ed': [0.0, 0.5]}))\n", encoding="utf-8")
    done = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--no-error-summary", "--follow-imports=silent",
         "--python-executable", str(venv / "python"), "--cache-dir", str(tmp_path / ".cache"),
         "user.py"], cwd=tmp_path, capture_output=True, text=True, timeout=600,
        env={k: v for k, v in _env().items() if k != "MYPYPATH"})
    revealed = re.findall(r'note: Revealed type is "(.*)"', done.stdout)
    assert "error" not in done.stdout, done.stdout  # e.g. "missing library stubs or py.typed marker"
    assert len(revealed) == 2, done.stdout + done.stderr
    assert re.fullmatch(r"fuzzydsl\.model(\.system)?\.System", revealed[0]), revealed
    assert revealed[1] == "fuzzydsl.evaluation.Evaluation", revealed
