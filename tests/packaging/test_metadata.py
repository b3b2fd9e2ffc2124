"""Packaging metadata: a license, one version number, the extras, the README's first commands
(which .ci/run follows), and outputs that do not depend on the folder they were made in."""

from __future__ import annotations

import importlib.metadata
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

import fuzzydsl
from fuzzydsl.cli import main

ROOT = Path(__file__).resolve().parents[2]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))


def test_one_version_number() -> None:
    project = PYPROJECT["project"]
    assert "version" not in project and "version" in project["dynamic"]
    assert PYPROJECT["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "fuzzydsl.version.__version__"}
    assert importlib.metadata.version("fuzzydsl") == fuzzydsl.__version__ == fuzzydsl.version.__version__
    out = subprocess.run([sys.executable, "-m", "fuzzydsl.cli", "--version"], capture_output=True,
                         text=True)
    assert out.stdout.strip() == f"fuzzyc {fuzzydsl.__version__}"


def test_license_and_metadata() -> None:
    project = PYPROJECT["project"]
    text = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert text.startswith("MIT License") and project["license"] == "MIT"
    assert project["license-files"] == ["LICENSE"]
    assert project["authors"] and len(project["keywords"]) >= 5
    assert any(c.startswith("Programming Language :: Python :: 3") for c in project["classifiers"])
    for url in project["urls"].values():  # a project's home, never a package registry
        assert url.startswith("https://") and not re.search(r"pypi|pythonhosted", url)


def test_core_dependencies_and_extras() -> None:
    project = PYPROJECT["project"]
    core = {re.split(r"[<>=;\s]", d)[0].lower() for d in project["dependencies"]}
    assert core == {"lark", "pydantic", "numpy", "jinja2", "pathspec", "tomli"}  # pathspec: .gitignore
    extras = project["optional-dependencies"]
    assert [d.split(">")[0] for d in extras["plot"]] == ["matplotlib"]
    assert [d.split(">")[0] for d in extras["lsp"]] == ["pygls"]
    assert [d.split(">")[0].lower() for d in extras["highlight"]] == ["pygments"]
    assert extras["all"] == ["fuzzydsl[plot,lsp,highlight]"] and "fuzzydsl[all]" in extras["dev"]


def test_the_readme_starts_with_install_and_run_then_the_tests_and_ci_runs_the_same() -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    first = re.search(r"```sh\n(.*?)```", readme, re.S)
    assert first is not None
    commands = [c for c in first.group(1).splitlines() if c.strip() and not c.startswith("#")]
    assert commands[0] == "pip install -e '.[dev]' && fuzzyc demo"
    assert commands[1] == "python -m pytest -n auto --dist loadfile"
    assert "pip install fuzzydsl" in readme.split("\n## ")[0]  # for users of the index too
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert "pip install -e '.[dev]'" in ci and commands[1] in ci


def _compile_all(src: Path, out: Path, cwd: Path) -> dict[str, bytes]:
    out.mkdir()
    import os

    here = os.getcwd()
    os.chdir(cwd)
    try:
        assert main(["compile", str(src), "--target", "c", "-o", str(out), "-q"]) == 0
        assert main(["compile", str(src), "--target", "lut", "-o", str(out / "t.npz"),
                     "--grid", "e=21,ed=21"]) == 0
    finally:
        os.chdir(here)
    return {p.name: p.read_bytes() for p in out.iterdir()}


def test_compiling_one_file_from_two_folders_gives_the_same_bytes(tmp_path: Path) -> None:
    a, b = tmp_path / "one" / "deep", tmp_path / "two"
    a.mkdir(parents=True)
    b.mkdir()
    text = (ROOT / "rules" / "fuzzy_pi.fz").read_bytes()
    (a / "fuzzy_pi.fz").write_bytes(text)
    (b / "fuzzy_pi.fz").write_bytes(text)
    # an absolute path from one folder, a relative one from another
    first = _compile_all(a / "fuzzy_pi.fz", tmp_path / "out1", tmp_path)
    second = _compile_all(Path("fuzzy_pi.fz"), tmp_path / "out2", b)
    assert sorted(first) == ["fuzzy_pi.c", "fuzzy_pi.h", "t.npz"]
    assert first == second
    for name, blob in first.items():
        assert str(tmp_path).encode() not in blob, f"{name} records a folder"
    with zipfile.ZipFile(tmp_path / "out1" / "t.npz") as z:  # no clock in the table either
        assert {i.date_time for i in z.infolist()} == {(1980, 1, 1, 0, 0, 0)}
    table = fuzzydsl.load_lut(tmp_path / "out1" / "t.npz")
    assert table.meta["source"] == "fuzzy_pi.fz"
    s = fuzzydsl.load(a / "fuzzy_pi.fz")
    pts = {"e": np.linspace(-1, 1, 7), "ed": np.linspace(1, -1, 7)}
    np.testing.assert_allclose(table.evaluate(pts)["dKp"], s.evaluate(pts)["dKp"],
                               atol=float(table.max_error[0]))
