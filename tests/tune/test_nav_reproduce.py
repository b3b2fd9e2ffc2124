"""examples/tune/navigation.toml, cut down (2 candidates, 1 generation, 3 training runs): the
same seed gives the same candidates' costs and writes the same nav_*.fz byte for byte.

The full run (``fuzzyc tune examples/tune/navigation.toml``) is what produced rules/nav_*.fz;
this is the same spec, parameters and controller at a size a test can afford."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from fuzzydsl.cli import main

ROOT = Path(__file__).resolve().parents[2]
TUNE = ROOT / "examples" / "tune"

TRAIN = """\
seed = 1501
[[families]]
kind = "targets"
runs = 2
distance = [500.0, 1500.0]
[[families]]
kind = "scenes"
runs = 1
distance = [2000.0, 2500.0]
obstacles = [1, 1]
size = [100.0, 150.0]
offset = [-400.0, 400.0]
[robot]
body_radius = 200.0
[perturbation]
ir_noise = 0.005
[simulation]
max_time = 60.0
"""


def tiny_spec(tmp: Path) -> Path:
    text = (TUNE / "navigation.toml").read_text(encoding="utf-8")
    for stem in ("nav_speed", "nav_heading"):
        text = text.replace(f'path = "{stem}.start.fz"', f'path = "{(TUNE / (stem + ".start.fz")).as_posix()}"')
    text = re.sub(r'(?m)^tuned = .*\n', "", text)
    text = re.sub(r"(?m)^popsize = \d+", "popsize = 2", text)
    text = re.sub(r"(?m)^generations = \d+", "generations = 1", text)
    text = text.replace('sweep = "navigation_train.toml"', 'sweep = "train.toml"')
    text = text.replace('sweep = "navigation_validation.toml"', 'sweep = "train.toml"')
    (tmp / "train.toml").write_text(TRAIN, encoding="utf-8")
    (tmp / "nav.toml").write_text(text, encoding="utf-8")
    return tmp / "nav.toml"


@pytest.fixture(scope="module")
def outputs(tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    tmp = tmp_path_factory.mktemp("navtune")
    spec = tiny_spec(tmp)
    outs = []
    for k in range(2):
        out = tmp / f"out{k}"
        out.mkdir()
        assert main(["tune", str(spec), "-o", str(out), "--no-validation", "--checkpoint", str(tmp / f"c{k}.pkl")]) == 0
        outs.append(out)
    return outs


@pytest.mark.parametrize("name", ["nav_speed.fz", "nav_heading.fz"])
def test_same_seed_same_files(outputs: list[Path], name: str) -> None:
    a, b = (o / name for o in outputs)
    assert a.read_bytes() == b.read_bytes()


def test_same_seed_same_costs(outputs: list[Path]) -> None:
    from fuzzydsl.tune.optimise import load

    a, b = (load(o.parent / f"c{k}.pkl").history for k, o in enumerate(outputs))
    assert len(a.best) == 1 and a.median[0] < 1e8  # a generation ran, its candidates were simulated
    assert (a.best, a.median, a.start_cost, a.best_x) == (b.best, b.median, b.start_cost, b.best_x)
