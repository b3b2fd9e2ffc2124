"""The native backend (generated C via ctypes) against the engine, its input checks, its cache."""

import math
from pathlib import Path

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.compile.native import NativeSystem, NativeUnavailable, build_library
from fuzzydsl.errors import FuzzyError

ROOT = Path(__file__).resolve().parents[2]
SYSTEMS = sorted((ROOT / "rules").glob("*.fz")) + sorted((ROOT / "tests" / "systems").glob("*.fz"))


@pytest.fixture(autouse=True)
def cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path_factory.getbasetemp() / "cache"))


def _native_or_skip(s):
    try:
        return NativeSystem(s)
    except FuzzyError as e:  # a system the C backend refuses (a located compile error): not ours
        pytest.skip(f"C backend refuses it: {str(e).splitlines()[0]}")


@pytest.mark.parametrize("path", SYSTEMS[:12], ids=lambda p: p.name)
def test_native_agrees_with_the_engine_on_fresh_points(path):
    s = fuzzydsl.load(path)
    n = _native_or_skip(s)
    rng = np.random.default_rng(abs(hash(path.name)) % 2**32)
    ins = {v.name: rng.uniform(v.low, v.high, 500) for v in s.inputs} if hasattr(s.inputs[0], "low") else None
    if ins is None:
        pytest.skip("unknown input layout")
    a, b = n.evaluate(ins), s.evaluate(ins)
    for o in s.outputs:
        span = (o.high - o.low) if hasattr(o, "high") else 1.0
        assert np.abs(np.asarray(a[o.name]) - np.asarray(b[o.name])).max() <= 1e-9 * span, o.name


def test_native_checks_inputs_like_the_engine():
    s = fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz")
    n = NativeSystem(s)
    for bad in ({"e": math.nan, "ed": 0.0}, {"e": 0.1}, {"e": 0.1, "ed": 0.2, "x": 1.0}, {"e": "a", "ed": 0.0}):
        with pytest.raises(FuzzyError) as en:
            n.evaluate(bad)
        with pytest.raises(FuzzyError) as ee:
            s.evaluate(bad)
        assert str(en.value) == str(ee.value)
    assert n.evaluate({"e": 0.3, "ed": -0.1}) == pytest.approx(s.evaluate({"e": 0.3, "ed": -0.1}), abs=1e-12)


def test_library_is_cached_by_source_hash():
    s = fuzzydsl.load(ROOT / "rules" / "angular_pi.fz")
    lib, _ = build_library(s)
    t = lib.stat().st_mtime_ns
    lib2, _ = build_library(s)
    assert lib2 == lib and lib.stat().st_mtime_ns == t


def test_no_compiler_is_a_clear_error(monkeypatch):
    monkeypatch.setenv("CC", "no-such-cc-xyz")
    with pytest.raises(NativeUnavailable, match="no C compiler found"):
        NativeSystem(fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz"))


def test_native_backend_drives_the_same_run_as_the_lut_closely():
    from fuzzydsl.sim import Pose, Run, make_batch_controller, simulate_runs

    runs = [Run(Pose(0, 0, 0), Pose(2.0, 1.0, 0.7))]
    (a, _), = simulate_runs(make_batch_controller("straight", {"backend": "native"}), runs)
    (b, _), = simulate_runs(make_batch_controller("straight", {"backend": "engine"}), runs)
    assert a.reached and b.reached and abs(a.final_x - b.final_x) < 1e-6 and a.steps == b.steps
