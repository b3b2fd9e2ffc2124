"""A chain's one C function and its one table against the chain's own evaluation, on random
chains of generated systems (``random_chains.py``) and on examples/chains/avoid_nav.fz.

C (exact mode, double): every .c file built into one library with the system C compiler, called
through ctypes at random points in the chain inputs' ranges (and their ends); each output within
1e-9 of its range of ``fuzzydsl.chain.evaluate``. Fails if the chain C wires a field to the
wrong member variable, calls members out of order or mangles a name into a clash.

LUT: the recorded max error (where the table says it is an estimate, i.e. no member can jump)
must hold on fresh uniform points the compiler never saw; an output marked "not a bound" must
name the member it comes from.
"""

from __future__ import annotations

import ctypes
import shutil
import subprocess
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl import chain
from fuzzydsl.chain.c import generate_chain_c
from fuzzydsl.chain.lut import compile_chain_lut
from fuzzydsl.compile.c import write_c
from fuzzydsl.compile.names import mangle
from fuzzydsl.errors import FuzzyError

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
from tests.chain.random_chains import random_chain  # noqa: E402

EXAMPLE = ROOT / "examples" / "chains" / "avoid_nav.fz"
CC = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")


def _loads_ok(text: str) -> bool:
    try:
        fuzzydsl.loads(text)
    except FuzzyError:
        return False
    return True


def _box(ch: Any, n: int, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    pts = {}
    for name, v in ch.input_variables.items():
        xs = rng.uniform(v.low, v.high, n)
        xs[:2] = (v.low, v.high)
        pts[name] = xs
    return pts


def _engine(ch: Any, pts: dict[str, np.ndarray]) -> dict[str, np.ndarray] | None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return {k: np.asarray(v) for k, v in chain.evaluate(ch, pts).items()}
        except FuzzyError:  # a value some 'out_of_range error' input refuses
            return None


def _c_eval(ch: Any, folder: Path, pts: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    files = generate_chain_c(ch)
    write_c(files, folder)
    lib = folder / "libchain.so"
    srcs = [str(folder / n) for n in files if n.endswith(".c")]
    subprocess.run([str(CC), "-std=c99", "-O1", "-shared", "-fPIC", "-o", str(lib), *srcs, "-lm"],
                   check=True, capture_output=True)
    so = ctypes.CDLL(str(lib))
    X = np.ascontiguousarray(np.stack([pts[n] for n in ch.input_names], axis=1))
    Y = np.zeros((X.shape[0], len(ch.output_names)))
    fn = getattr(so, f"fz_{mangle(ch.name)}_eval_batch")
    fn.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_long]
    fn(X.ctypes.data, Y.ctypes.data, X.shape[0])
    return {o: Y[:, k] for k, o in enumerate(ch.output_names)}


def _close(ch: Any, got: dict[str, np.ndarray], want: dict[str, np.ndarray]) -> None:
    for o in ch.output_names:
        v = ch.output_variables[o]
        err = np.max(np.abs(got[o] - want[o]))
        assert err <= 1e-9 * (v.high - v.low), (o, err)


@pytest.mark.skipif(CC is None, reason="no C compiler (cc, gcc or clang) on PATH")
@pytest.mark.parametrize("seed", range(12))
def test_chain_c_matches_the_chain(seed: int, tmp_path: Path) -> None:
    rc = random_chain(1000 + seed, max_members=3, load_ok=_loads_ok)
    ch = chain.load(rc.write(tmp_path))
    pts = _box(ch, 300, seed)
    want = _engine(ch, pts)
    if want is None:
        pytest.skip("the engine refuses a handed-over value (out_of_range = error)")
    _close(ch, _c_eval(ch, tmp_path / "c", pts), want)


@pytest.mark.skipif(CC is None, reason="no C compiler (cc, gcc or clang) on PATH")
def test_example_chain_c_matches_the_chain(tmp_path: Path) -> None:
    ch = chain.load(EXAMPLE)
    pts = _box(ch, 2000, 7)
    want = _engine(ch, pts)
    assert want is not None
    _close(ch, _c_eval(ch, tmp_path, pts), want)


def _lut_holds(ch: Any, grid: int) -> int:
    """Checks the table's recorded bound on fresh points; how many outputs it could check."""
    table = compile_chain_lut(ch, grid, seed=0)
    jumpy = table.unbounded_outputs()
    members = set(ch.systems)
    for cause in table.meta["error"]["not_a_bound"]:
        assert cause["cause"].split(":")[0] in members  # says which member can jump
    pts = _box(ch, 4000, 99)
    want = _engine(ch, pts)
    assert want is not None
    got = table.evaluate(pts)
    checked = 0
    for k, o in enumerate(ch.output_names):
        if o in jumpy:
            continue
        err = float(np.max(np.abs(np.asarray(got[o]) - want[o])))
        assert err <= table.max_error[k], (o, err, table.max_error[k])
        checked += 1
    return checked


def test_chain_lut_bound_holds_on_fresh_points(tmp_path: Path) -> None:
    checked = 0
    for seed in range(40):
        rc = random_chain(2000 + seed, max_members=2, load_ok=_loads_ok)
        if len(rc.inputs) > 3:
            continue
        folder = tmp_path / str(seed)
        folder.mkdir()
        ch = chain.load(rc.write(folder))
        if _engine(ch, _box(ch, 50, 1)) is None:
            continue
        checked += _lut_holds(ch, 9)
    print("outputs checked", checked)
    assert checked >= 5  # enough chains without jumps to make the check mean something


def test_example_chain_lut_is_an_estimate_that_holds(tmp_path: Path) -> None:
    ch = chain.load(EXAMPLE)
    assert _lut_holds(ch, 5) == 3
    table = compile_chain_lut(ch, 5)
    table.save(tmp_path / "t.npz")
    back = fuzzydsl.load_lut(tmp_path / "t.npz")
    pts = _box(ch, 100, 3)
    for o in ch.output_names:
        np.testing.assert_array_equal(back.evaluate(pts)[o], table.evaluate(pts)[o])


SMOOTH = """system a {}
input x [0, 1] { lo mid hi = partition(triangle) }
output y [0, 1] default 0.5 { lo hi = partition(triangle) }
rules { if x is lo then y is lo  if x is mid then y is hi  if x is hi then y is lo }

system b {}
input y [0, 1] { lo hi = partition(triangle) }
output z [0, 2] default 1 { lo mid hi = partition(triangle) }
rules { if y is lo then z is lo  if y is hi then z is hi }

chain c {
    input x -> a.x
    a.y -> b.y
    b.z -> output z
}
"""


def test_max_error_refines_the_chain_table_until_it_holds(tmp_path: Path) -> None:
    ch = chain.loads(SMOOTH, str(tmp_path / "c.fz"))
    coarse = compile_chain_lut(ch, 3)
    fine = compile_chain_lut(ch, 3, max_error=0.01)
    assert fine.size[0] > coarse.size[0] and fine.max_error[0] <= 0.01 < coarse.max_error[0]
    xs = np.random.default_rng(4).uniform(0, 1, 5000)
    err = np.max(np.abs(fine.evaluate({"x": xs})["z"] - chain.evaluate(ch, {"x": xs})["z"]))
    assert err <= fine.max_error[0]
