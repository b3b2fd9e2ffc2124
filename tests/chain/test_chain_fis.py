"""MATLAB FIS trees: a chain exported as a folder (one .fis per system, the fistree code, a .fz
chain over the .fis files) reads back as the same connections over the same .fis systems, on
random portable chains and on the example; a chain is refused as one .fis file."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import fuzzydsl
from fuzzydsl import chain
from fuzzydsl.chain.fis import export_fistree
from fuzzydsl.errors import FuzzyError

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
from tests.chain.random_chains import random_chain  # noqa: E402

EXAMPLE = ROOT / "examples" / "chains" / "avoid_nav.fz"


def _wiring(ch: chain.Chain) -> tuple[object, ...]:
    return (tuple((i.name, tuple(map(str, i.targets))) for i in ch.inputs),
            sorted((str(k.source), tuple(map(str, k.targets))) for k in ch.links),
            tuple((o.name, str(o.source)) for o in ch.outputs))


def _round_trip(ch: chain.Chain, folder: Path) -> None:
    files, _ = export_fistree(ch)
    folder.mkdir()
    for name, text in files.items():
        (folder / name).write_text(text, encoding="utf-8")
    back = chain.load(folder / f"{ch.name}.fz")
    assert _wiring(back) == _wiring(ch)
    for m in back.members:
        assert m.system == fuzzydsl.load(folder / f"{m.name}.fis")
    code = files[f"{ch.name}.m"]
    for link in ch.links:
        for t in link.targets:
            assert f'"{link.source.system}/{link.source.variable}" "{t.system}/{t.variable}"' \
                in code
    assert all(f'readfis("{m.name}.fis")' in code for m in ch.members)


def test_example_round_trips_through_a_fistree_folder(tmp_path: Path) -> None:
    _round_trip(chain.load(EXAMPLE), tmp_path / "tree")


@pytest.mark.parametrize("seed", range(6))
def test_random_chains_round_trip(seed: int, tmp_path: Path) -> None:
    def portable(text: str) -> bool:  # systems a .fis can hold
        from fuzzydsl.interop.fis.write import dumps

        try:
            dumps(fuzzydsl.loads(text))
        except FuzzyError:
            return False
        return True

    rc = random_chain(5000 + seed, max_members=3, load_ok=portable)
    _round_trip(chain.load(rc.write(tmp_path)), tmp_path / "tree")


def test_convert_refuses_one_file_and_writes_nothing_when_lossy(tmp_path: Path) -> None:
    cmd = [sys.executable, "-m", "fuzzydsl.cli", "convert", str(EXAMPLE)]
    r = subprocess.run(cmd + [str(tmp_path / "x.fis")], capture_output=True, text=True)
    assert r.returncode == 2 and "Give a folder" in r.stderr and "Traceback" not in r.stderr
    r = subprocess.run(cmd + [str(tmp_path / "tree")], capture_output=True, text=True)
    assert r.returncode == 1 and not (tmp_path / "tree").exists()  # avoidance's centroid: lossy
    r = subprocess.run(cmd + [str(tmp_path / "tree"), "--allow-lossy"], capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    assert chain.load(tmp_path / "tree" / "avoid_nav.fz").summary() == \
        chain.load(EXAMPLE).summary()
