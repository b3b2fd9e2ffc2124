"""A user's own ``mypy --strict`` sees fuzzydsl's real types, not ``Any`` (issue #12).

A small user script is written to a temporary folder (outside the repository, so none of its
mypy settings apply) and checked with ``reveal_type`` against the fuzzydsl that this Python
imports. Installed from a wheel, mypy finds it in site-packages through the ``py.typed`` marker;
installed in editable mode (an import hook mypy cannot follow), the folder holding the package is
given to mypy as ``MYPYPATH``, as a user of such an install would.
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("mypy", reason="mypy is in the dev extras; without it there is nothing to run")

SCRIPT = '''\
from pathlib import Path

import fuzzydsl

system = fuzzydsl.load(Path("heater.fz"))
reveal_type(system)
reveal_type(fuzzydsl.loads("system s {}", validate=False))
result = system.evaluate({"temp": 18.0, "rate": [0.0, 0.5]})
reveal_type(result)
reveal_type(fuzzydsl.load)
'''


def _package_path() -> str | None:
    """The folder to give mypy as MYPYPATH, or None when mypy finds fuzzydsl on its own."""
    spec = importlib.util.find_spec("fuzzydsl")
    assert spec is not None and spec.origin is not None
    folder = Path(spec.origin).resolve().parent.parent
    if "site-packages" in folder.parts or "dist-packages" in folder.parts:
        return None
    return str(folder)


@pytest.fixture(scope="module")
def revealed(tmp_path_factory: pytest.TempPathFactory) -> list[str]:
    """The revealed types, in the script's order (one mypy run for every test here)."""
    work = tmp_path_factory.mktemp("downstream")
    (work / "user.py").write_text(SCRIPT, encoding="utf-8")
    env = dict(os.environ)
    env.pop("MYPYPATH", None)
    extra = _package_path()
    if extra is not None:
        env["MYPYPATH"] = extra
    done = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--cache-dir", str(work / ".mypy_cache"),
         "--follow-imports=silent", "--no-error-summary", "user.py"],
        cwd=work, env=env, capture_output=True, text=True, timeout=600)
    notes = re.findall(r'^user\.py:\d+: note: Revealed type is "(.*)"$', done.stdout, re.M)
    errors = [l for l in done.stdout.splitlines() if ": error:" in l]
    assert not errors, done.stdout  # the user's script itself type-checks under --strict
    assert len(notes) == SCRIPT.count("reveal_type("), done.stdout + done.stderr
    return notes


# mypy names a class by the module that defines it (fuzzydsl.model.system), whatever re-exports it
SYSTEM = r"fuzzydsl\.model(\.system)?\.System"


def test_load_and_loads_return_the_system_class(revealed: list[str]) -> None:
    assert re.fullmatch(SYSTEM, revealed[0]), revealed[0]
    assert re.fullmatch(SYSTEM, revealed[1]), revealed[1]


def test_load_has_a_precise_signature(revealed: list[str]) -> None:
    signature = revealed[3]
    assert "Any" not in signature, signature
    assert re.search(r"path: (builtins\.)?str \| pathlib\.Path", signature), signature
    assert re.search(f"-> {SYSTEM}$", signature), signature


def test_evaluate_returns_an_evaluation(revealed: list[str]) -> None:
    assert revealed[2] == "fuzzydsl.evaluation.Evaluation", revealed[2]
