"""The firing table (``--form firing``): rule strengths on mirrored simplices, the engine's output
stage on them. Checked against the engine on points the table was not built on (uniform, on the
strengths' creases, beside every breakpoint), through its file, in C, from the CLI, and on random
systems against its recorded bound."""

from __future__ import annotations

import ctypes
import json
import os
import random
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.compile.c import generate_c, write_c
from fuzzydsl.compile.errors import CompileError
from fuzzydsl.compile.lut import load_lut
from fuzzydsl.compile.lut_firing import FiringTable, compile_firing, crease_points
from fuzzydsl.compile.lut_grid import breakpoints
from fuzzydsl.errors import FuzzyFileError

ROOT = Path(__file__).resolve().parents[2]
CC = shutil.which("cc") or shutil.which("gcc")
CFLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2", "-shared", "-fPIC"]
SHIPPED = sorted((ROOT / "rules").glob("*.fz")) + sorted((ROOT / "tests" / "systems").glob("*.fz"))


def fresh(system, n: int, seed: int) -> np.ndarray:
    """(d, N): uniform points (10 % beyond each end: clamping), crease points, and points on
    and 1e-9 beside every breakpoint of every input."""
    rng = np.random.default_rng(seed)
    lo = np.array([v.low for v in system.inputs])
    hi = np.array([v.high for v in system.inputs])
    span = hi - lo
    U = rng.uniform((lo - 0.1 * span)[:, None], (hi + 0.1 * span)[:, None], (len(lo), n))
    C = crease_points(system, [np.array([a, b]) for a, b in zip(lo, hi)], seed + 5, n // 2)
    parts = [U, C]
    for i, v in enumerate(system.inputs):
        pts = breakpoints(v)[0]
        if len(pts):
            B = rng.uniform(lo[:, None], hi[:, None], (len(lo), 300))
            B[i] = rng.choice(pts, 300) + rng.choice([-1e-9, 0.0, 1e-9], 300) * span[i]
            parts.append(B)
    return np.concatenate(parts, axis=1)


def errors(system, table, X: np.ndarray) -> np.ndarray:
    """max |table − engine| per output over X, as a fraction of each output's range."""
    import warnings

    pts = {v.name: X[i] for i, v in enumerate(system.inputs)}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # clamped points: the same warning from both
        want, got = system.evaluate(pts), table.evaluate(pts)
    return np.array([float(np.max(np.abs(got[o.name] - want[o.name]))) / (o.high - o.low)
                     for o in system.outputs])


@pytest.fixture(scope="module")
def avoidance() -> tuple[fuzzydsl.System, FiringTable]:
    system = fuzzydsl.load(ROOT / "rules" / "avoidance.fz")
    return system, compile_firing(system)


def test_avoidance_fits_4_mib_and_matches_the_engine_to_rounding(avoidance) -> None:
    """The issue's goal: ≤ 1 % of the range in ≤ 4 MiB; the strengths of this system are
    exactly piecewise linear on the mirrored simplices, so what is left is rounding."""
    system, table = avoidance
    assert table.nbytes <= 4 * 2**20
    err = errors(system, table, fresh(system, 40_000, seed=11))
    assert np.all(err <= 1e-12), err
    assert np.all(err * (table.out_high - table.out_low) <= table.max_error)
    assert table.meta["error"]["kind"] == "estimate"  # a measurement, and labelled so


def test_the_mirroring_is_what_makes_it_exact(avoidance) -> None:
    """Plain (unmirrored) Kuhn simplices on the same nodes miss the creases t_i = 1 − t_j:
    the test of the exactness above could not fail if the flips did nothing."""
    system, table = avoidance
    plain = FiringTable(values=table.values, axes=table.axes,
                        flip=[np.zeros_like(f) for f in table.flip], engine=table.engine,
                        meta=dict(table.meta))
    assert errors(system, plain, fresh(system, 20_000, seed=12)).max() > 1e-3


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_the_recorded_bound_holds_on_fresh_points(path: Path) -> None:
    system = fuzzydsl.load(path)
    try:
        table = compile_firing(system, max_bytes=8 * 2**20, measure_scale=0.2)
    except CompileError as exc:
        assert "more than --max-bytes" in str(exc)  # too many rules x nodes: said so
        return
    except fuzzydsl.FuzzyValueError as exc:  # what the type-1 engine cannot run, refused so
        assert "type-2" in str(exc)
        return
    err = errors(system, table, fresh(system, 8_000, seed=21))
    width = table.out_high - table.out_low
    if table.meta["error"]["kind"] == "estimate":
        assert np.all(err * width <= table.max_error), (err * width, table.max_error)
    else:  # the output can jump: the table says its number is no bound, and names why
        assert table.jumps and table.unbounded_outputs()


def test_the_file_round_trips_and_bad_files_are_refused(avoidance, tmp_path) -> None:
    system, table = avoidance
    path = tmp_path / "a.npz"
    table.save(path)
    back = load_lut(path)
    assert isinstance(back, FiringTable) and back.meta["form"] == "firing"
    X = fresh(system, 3000, seed=31)
    pts = {v.name: X[i] for i, v in enumerate(system.inputs)}
    a, b = table.evaluate(pts), back.evaluate(pts)
    for o in system.outputs:
        np.testing.assert_array_equal(a[o.name], b[o.name])
    one = {v.name: 1.0 for v in system.inputs}
    assert back.evaluate(one) == pytest.approx(system.evaluate(one), abs=1e-15)
    with pytest.raises(fuzzydsl.FuzzyValueError, match="IR1"):
        back.evaluate({"IR1": 1.0})  # the engine's own input errors
    data = dict(np.load(path, allow_pickle=False))
    meta = json.loads(str(data["meta"]))

    def rewrite(name: str, **change: object) -> Path:
        m = dict(meta, **change)
        for k in [k for k, v in change.items() if v is None]:
            del m[k]
        arrays = dict(data, meta=np.array(json.dumps(m)))
        p = tmp_path / name
        with zipfile.ZipFile(p, "w") as z:
            for key, arr in arrays.items():
                with z.open(f"{key}.npy", "w") as f:
                    np.lib.format.write_array(f, np.asanyarray(arr), allow_pickle=False)
        return p

    for name, change, message in (
            ("v4.npz", {"format_version": 4}, "newer than this fuzzydsl"),
            ("form.npz", {"form": "cubic"}, "'form'"),
            ("rules.npz", {"n_rules": 24}, "24 rules"),
            ("text.npz", {"source_text": None}, "source_text"),
            ("bad.npz", {"source_text": "system {"}, "does not load")):
        with pytest.raises(FuzzyFileError, match=message):
            load_lut(rewrite(name, **change))


@pytest.mark.skipif(CC is None, reason="no C compiler")
@pytest.mark.parametrize("name", ["rules/avoidance.fz", "rules/fuzzy_pi.fz",
                                  "tests/systems/s10_hedges.fz",
                                  "tests/systems/s12_sugeno_linear.fz", "tests/systems/s13_sampled.fz"])
def test_the_c_of_a_firing_table_agrees_with_numpy(name: str, tmp_path) -> None:
    path = ROOT / name
    if not path.exists():
        pytest.skip(f"{name} not in this tree")
    system = fuzzydsl.load(path)
    table = compile_firing(system, measure_scale=0.1)
    X = fresh(system, 5000, seed=41)
    lo = np.array([v.low for v in system.inputs])[:, None]
    hi = np.array([v.high for v in system.inputs])[:, None]
    X = np.clip(X, lo, hi)
    pts = {v.name: X[i] for i, v in enumerate(system.inputs)}
    py = table.evaluate(pts)
    for real, tol in (("double", 1e-12), ("float", 2e-5)):
        files = generate_c(system, float_type=real, mode="lut", table=table)
        c = next(n for n in files if n.endswith(".c"))
        assert "fz_fire[" in files[c] and "firing table" in files[c]
        d = tmp_path / real
        write_c(files, d)
        so = d / "lib.so"
        r = subprocess.run([CC, *CFLAGS, str(d / c), "-o", str(so), "-lm"], capture_output=True,
                           text=True)
        assert r.returncode == 0, r.stderr
        dtype = np.float32 if real == "float" else np.float64
        Xc = np.ascontiguousarray(X.T, dtype=dtype)
        Y = np.full((Xc.shape[0], len(system.outputs)), -1234.0, dtype=dtype)
        ctypes.CDLL(str(so))[f"fz_{c[:-2]}_eval_batch"](
            Xc.ctypes.data_as(ctypes.c_void_p), Y.ctypes.data_as(ctypes.c_void_p),
            ctypes.c_long(Xc.shape[0]))
        for k, o in enumerate(system.outputs):
            np.testing.assert_allclose(Y[:, k].astype(np.float64), py[o.name], rtol=0,
                                       atol=tol * (o.high - o.low), err_msg=f"{name} {real}")


def test_the_cli_writes_a_firing_table_and_refuses_what_does_not_apply(tmp_path) -> None:
    def fuzzyc(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run([sys.executable, "-m", "fuzzydsl.cli", *args], capture_output=True,
                              text=True, cwd=ROOT)

    out = tmp_path / "t.npz"
    r = fuzzyc("compile", "rules/fuzzy_pi.fz", "--target", "lut", "-o", str(out), "--form",
               "firing", "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["form"] == "firing" and doc["grid"] == {"e": 13, "ed": 13}
    assert isinstance(load_lut(out), FiringTable)
    r = fuzzyc("compile", "rules/fuzzy_pi.fz", "--target", "c", "-o", str(tmp_path / "c"),
               "--form", "firing")
    assert r.returncode == 2 and "--form" in r.stderr and "Traceback" not in r.stderr
    r = fuzzyc("compile", "rules/fuzzy_pi.fz", "--target", "c", "-o", str(tmp_path / "f"),
               "--mode", "lut", "--form", "firing", "--float", "fixed")
    assert r.returncode == 2 and "fixed" in r.stderr and "Traceback" not in r.stderr
    r = fuzzyc("compile", "rules/avoidance.fz", "--target", "lut", "-o", str(out), "--form",
               "firing", "--max-bytes", "1MiB")
    assert r.returncode == 1 and "more than --max-bytes" in r.stderr
    assert isinstance(load_lut(out), FiringTable)  # the earlier file is untouched


def test_random_systems_keep_to_their_recorded_bound() -> None:
    """Random systems over the language (tests/fuzz's generator), each on a grid that knows
    nothing of it: the recorded bound must hold on fresh points, or the table must say it is
    no bound (an output that can jump) or be refused."""
    sys.path.insert(0, str(ROOT))
    from fuzzydsl.loading import loads
    from tests.fuzz import check_lut
    from tests.fuzz.generate import seeded
    from tests.fuzz.points import points
    from tests.fuzz.spec import render

    # seeds the test did not choose, but the same in every run, so that CI is reproducible;
    # FUZZDSL_FIRING_SEED=random draws new ones (a failure prints its seed)
    chosen = os.environ.get("FUZZDSL_FIRING_SEED", "271828")
    seed0 = random.Random().randrange(10**6) if chosen == "random" else int(chosen)
    checked = 0
    for seed in range(seed0, seed0 + 12):
        system = loads(render(seeded(seed)), validate=False)
        fails, said = check_lut.check(system, points(system, seed), seed, form="firing")
        assert not fails, (seed, [f.detail for f in fails])
        checked += said is None
    assert checked >= 1
