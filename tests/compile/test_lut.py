"""Lookup tables: the engine's interface and semantics, and an error bound that holds."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.compile.lut import compile_lut, load_lut, measure
from fuzzydsl.errors import FuzzyFileError, FuzzyValueError

ROOT = Path(__file__).resolve().parents[2]
def _type2(path: Path) -> bool:
    """Interval type-2 rule bases (rules/avoidance_type2.fz) are refused by this backend,
    located; tests/type2/ checks them through the type-2 engine, C exact mode and .fis."""
    from fuzzydsl.parser import parse
    from fuzzydsl.type2.fou import is_type2

    return is_type2(parse(path.read_text(encoding="utf-8")))


ALL = sorted(p for p in (ROOT / "rules").glob("*.fz") if not _type2(p)) + sorted((ROOT / "tests" / "systems").glob("*.fz"))

ERROR_MODE = """
system strict { out_of_range = error }
input x [0, 10] unit mm { lo = triangle(0, 0, 6)  hi = triangle(4, 10, 10) }
input y [-1, 1] { n = ramp(0.5, -1)  p = ramp(-0.5, 1) }
output u [0, 1] default 0.25 { a = triangle(0, 0, 0.6)  b = triangle(0.4, 1, 1) }
rules {
    if x is lo and y is n then u is a
    if x is hi or y is p then u is b
}
"""


@pytest.fixture(scope="module")
def fuzzy_pi():
    system = fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz")
    return system, compile_lut(system)


def test_nodes_are_the_engine_and_scalars_come_back_as_floats(fuzzy_pi) -> None:
    system, lut = fuzzy_pi
    e, ed = lut.axis("e"), lut.axis("ed")
    E, ED = np.meshgrid(e, ed, indexing="ij")
    want = system.evaluate({"e": E, "ed": ED})
    got = lut.evaluate({"e": E, "ed": ED})
    for k in ("dKp", "dKi"):
        assert got[k].shape == E.shape
        np.testing.assert_allclose(got[k], want[k], rtol=0, atol=1e-15)
    one = lut.evaluate({"e": 0.3, "ed": -0.1})
    assert set(one) == {"dKp", "dKi"} and all(type(v) is float for v in one.values())


def test_inputs_are_clamped_like_the_engine(fuzzy_pi) -> None:
    system, lut = fuzzy_pi
    pts = {"e": np.array([-7.0, -1.0, 1.0, 3.0, np.inf, 0.2]),
           "ed": np.array([1 / 3, 5, -5, 1, -np.inf, 9])}
    clamped = {k: np.clip(v, -1, 1) for k, v in pts.items()}
    got = lut.evaluate(pts)
    for k, v in lut.evaluate(clamped).items():
        np.testing.assert_array_equal(got[k], v)
    want = system.evaluate(pts)  # on nodes (all but the last point) the table is the engine
    for k in got:
        np.testing.assert_allclose(got[k][:-1], want[k][:-1], atol=1e-15)


def test_broadcasting_and_shapes(fuzzy_pi) -> None:
    _, lut = fuzzy_pi
    r = lut.evaluate({"e": np.zeros((3, 1)), "ed": np.linspace(-1, 1, 4)})
    assert r["dKp"].shape == (3, 4)


def test_input_errors_match_the_engine(fuzzy_pi) -> None:
    system, lut = fuzzy_pi
    for bad in ({"e": 0.1}, {"e": 0.1, "ed": 0, "x": 1}, {"e": np.nan, "ed": 0},
                {"e": "abc", "ed": 0}):
        with pytest.raises(FuzzyValueError) as want:
            system.evaluate(bad)
        with pytest.raises(FuzzyValueError) as got:
            lut.evaluate(bad)
        assert got.value.message == want.value.message


def test_out_of_range_error_mode_is_honoured(tmp_path) -> None:
    system = fuzzydsl.loads(ERROR_MODE, str(tmp_path / "strict.fz"))
    lut = compile_lut(system, 21)
    lut.save(tmp_path / "strict.npz")
    lut = load_lut(tmp_path / "strict.npz")
    assert lut.evaluate({"x": 10.0, "y": -1.0})["u"] == pytest.approx(
        system.evaluate({"x": 10.0, "y": -1.0})["u"], abs=1e-15)
    with pytest.raises(FuzzyValueError) as want:
        system.evaluate({"x": [1.0, 11.0], "y": 0.0})
    with pytest.raises(FuzzyValueError) as got:
        lut.evaluate({"x": [1.0, 11.0], "y": 0.0})
    assert got.value.message == want.value.message
    assert "outside its range [0, 10]" in got.value.message


def test_file_round_trip_keeps_axes_names_units_hash_and_version(tmp_path, fuzzy_pi) -> None:
    _, lut = fuzzy_pi
    lut.save(tmp_path / "t.npz")
    back = load_lut(tmp_path / "t.npz")
    assert back.input_names == ("e", "ed") and back.output_names == ("dKp", "dKi")
    assert back.size == lut.size == (97, 97)  # 101 snapped so nodes hit the breakpoints k/3
    np.testing.assert_array_equal(back.values, lut.values)
    np.testing.assert_array_equal(back.max_error, lut.max_error)
    import hashlib

    assert back.meta["source_sha256"] == hashlib.sha256(
        (ROOT / "rules" / "fuzzy_pi.fz").read_bytes()).hexdigest()
    assert back.meta["compiler"] == f"fuzzyc {fuzzydsl.__version__}"
    av = compile_lut(fuzzydsl.load(ROOT / "rules" / "avoidance.fz"), 3)
    assert av.units["IR1"] == "V" and av.units["Omegaob"] == "rad/s"


def test_load_lut_is_exported_and_rejects_other_files(tmp_path) -> None:
    assert fuzzydsl.load_lut is load_lut
    with pytest.raises(FuzzyFileError):
        load_lut(tmp_path / "missing.npz")
    np.savez(tmp_path / "other.npz", a=np.zeros(3))
    with pytest.raises(FuzzyFileError, match="not a fuzzydsl lookup table"):
        load_lut(tmp_path / "other.npz")


@pytest.mark.parametrize("path", ALL, ids=lambda p: p.stem)
def test_recorded_error_bounds_fresh_random_points(path, lut_of) -> None:
    """The recorded max error (1.25 x the measured max) holds on a new seed with
    points (as many again); the RMS is below it."""
    system, lut = lut_of(path)
    mx, rms, *_ = measure(lut, system.engine, seed=987654, scale=1.0)
    assert np.all(mx <= lut.max_error), (mx, lut.max_error)
    assert np.all(lut.rms_error <= lut.max_error)


def test_max_error_refines_until_the_bound_holds() -> None:
    system = fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz")
    lut = compile_lut(system, 25, max_error={"dKp": 0.006, "dKi": 0.0012})
    assert lut.size[0] > 25
    assert lut.max_error[0] <= 0.006 and lut.max_error[1] <= 0.0012


def test_cli_writes_a_loadable_table(tmp_path, fuzzyc) -> None:
    out = tmp_path / "fp.npz"
    r = fuzzyc("compile", "rules/fuzzy_pi.fz", "--target", "lut", "-o", str(out),
               "--grid", "e=41,ed=21")
    assert r.returncode == 0, r.stderr
    assert "grid e=41 x ed=21" in r.stdout and "max error" in r.stdout
    assert load_lut(out).size == (41, 21)


@pytest.mark.parametrize("args, message", [
    (["--grid", "e=abc"], "fuzzyc compile: --grid e: expected a whole number of nodes; got 'abc'"),
    (["--grid", "q=5"], "fuzzyc compile: --grid: unknown input 'q'; system 'fuzzy_pi' has e, ed"),
    (["--grid", "1"], "fuzzyc compile: --grid: a grid needs at least 2 nodes per input; got 1"),
    (["--max-error", "abc"], "fuzzyc compile: --max-error: expected a number"),
    (["--max-error", "dKx=1"], "fuzzyc compile: --max-error: unknown output 'dKx'"),
    (["--max-bytes", "lots"], "fuzzyc compile: --max-bytes: expected a size"),
    (["--grid", "2000", "--max-bytes", "1MiB"], "rules/fuzzy_pi.fz: the lookup table on grid "
     "e=2000,ed=2000 would take 61.0 MiB, more than --max-bytes 1.0 MiB"),
    (["--max-error", "1e-9", "--max-bytes", "2MiB"],
     "rules/fuzzy_pi.fz: cannot meet --max-error within --max-bytes 2.0 MiB: 'dKp' error"),
])
def test_user_errors_are_one_line_and_leave_the_old_output(tmp_path, capsys, monkeypatch, args,
                                                          message) -> None:
    from fuzzydsl.cli import main

    monkeypatch.chdir(ROOT)
    out = tmp_path / "fp.npz"
    out.write_bytes(b"earlier output")
    status = main(["compile", "rules/fuzzy_pi.fz", "--target", "lut", "-o", str(out), *args])
    # the one exit-code rule: a malformed flag is a usage error (2); a table that cannot be made
    # as asked is a finding about the file (1)
    assert status == (1 if message.startswith("rules/") else 2)
    err = capsys.readouterr().err
    assert err.startswith(message), err
    assert len(err.strip().splitlines()) == 1
    assert out.read_bytes() == b"earlier output"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fp.npz"]  # no temporaries left


def test_missing_file_is_exit_2_and_no_traceback(tmp_path, fuzzyc) -> None:
    r = fuzzyc("compile", str(tmp_path / "nope.fz"), "--target", "lut", "-o", str(tmp_path / "x"))
    assert r.returncode == 2 and r.stderr.strip() == f"{tmp_path / 'nope.fz'}: no such file"
    r = fuzzyc("compile", "rules/fuzzy_pi.fz", "--target", "lut", "-o", str(tmp_path / "x"),
               "--grid", "e=abc")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


# --- rectilinear grids -----------------------------------------------------------------------


def test_axes_hold_every_breakpoint_and_stay_uniform_where_that_loses_nothing() -> None:
    from fuzzydsl.compile.lut import axis_nodes

    fp = fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz")
    e = fp.inputs[0]
    # Table 1: 97 uniform nodes hit the breakpoints k/3; a given 97 stays uniform too
    np.testing.assert_array_equal(axis_nodes(e, 101, snap=True), np.linspace(-1, 1, 97))
    np.testing.assert_array_equal(axis_nodes(e, 97), np.linspace(-1, 1, 97))
    # 41 uniform nodes miss 1/3: 41 nodes with the breakpoints among them
    a = axis_nodes(e, 41)
    assert len(a) == 41 and a[0] == -1 and a[-1] == 1 and np.all(np.diff(a) > 0)
    for p in (-2 / 3, -1 / 3, 0, 1 / 3, 2 / 3):
        assert np.abs(a - p).min() < 1e-15
    assert np.diff(a).max() < 1.2 * np.diff(a).min()  # 6 or 7 cells per third of the range
    # avoidance: 0.5, 0.9, 1.3 are nodes; the flat ends (Far = 1 below 0.5, Close = 1 above
    # 1.3) get no fillers, all of them go to [0.5, 1.3] where the memberships change
    av = fuzzydsl.load(ROOT / "rules" / "avoidance.fz").inputs[0]
    a = axis_nodes(av, 14)
    assert len(a) == 14 and {0.0, 0.5, 0.9, 1.3, 3.1} <= set(a.tolist())
    assert a[1] == 0.5 and a[-2] == 1.3 and np.diff(a[1:-1]).max() <= 0.081
    # fewer nodes than breakpoints: a plain uniform axis
    np.testing.assert_array_equal(axis_nodes(av, 4), np.linspace(0, 3.1, 4))


def test_avoidance_default_table_error_is_a_fraction_of_the_uniform_grids() -> None:
    """Default grid 14^5 x 3 outputs (12.3 MiB). Recorded max error, % of each output's range
    (Vxob, Vyob, Omegaob), seed 0:
      uniform axes (before):                       22.3, 31.6, 35.0  (RMS 2.3, 2.4, 3.3)
      breakpoints + uniform fillers over [0, 3.1]: 25.9, 28.9, 27.3  (RMS 2.7, 2.3, 3.2)
      breakpoints + fillers in [0.5, 1.3] (now):   11.1, 13.8, 15.2  (RMS 0.37, 0.45, 0.49)
    What is left sits where the min of the rules switches between two inputs: creases across
    the cells that no axis-aligned node placement removes (halving it needs twice the nodes
    in [0.5, 1.3], a table 2^5 times larger)."""
    system = fuzzydsl.load(ROOT / "rules" / "avoidance.fz")
    lut = compile_lut(system)
    assert lut.size == (14,) * 5 and not any(lut.uniform)
    span = lut.out_high - lut.out_low
    assert np.all(lut.max_error <= 0.16 * span), 100 * lut.max_error / span
    assert np.all(lut.rms_error <= 0.006 * span), 100 * lut.rms_error / span
    mx, *_ = measure(lut, system.engine, seed=424242, scale=0.5)
    assert np.all(mx <= lut.max_error), (mx, lut.max_error)


def test_scalar_calls_agree_with_the_batch_path(lut_of) -> None:
    rng = np.random.default_rng(3)
    for name in ("fuzzy_pi", "angular_pi", "avoidance"):
        system, lut = lut_of(ROOT / "rules" / f"{name}.fz")
        pts = {v.name: rng.uniform(v.low - 0.2 * (v.high - v.low), v.high + 0.2 * (v.high - v.low), 300)
               for v in system.inputs}
        for v in system.inputs:  # nodes and range ends exactly
            a = lut.axis(v.name)
            pts[v.name][:len(a)] = a[:300]
        batch = lut.evaluate(pts)
        for i in range(300):
            one = lut.evaluate({k: float(x[i]) for k, x in pts.items()})
            for o in lut.output_names:
                assert type(one[o]) is float
                assert abs(one[o] - batch[o][i]) <= 1e-12 * (lut.out_high - lut.out_low).max()
        # numpy scalars and ints take the scalar path too; errors are the array path's
        k0 = system.inputs[0].name
        mixed = {v.name: np.float64(v.low) for v in system.inputs}
        mixed[k0] = int(system.inputs[0].high)
        assert set(lut.evaluate(mixed)) == set(lut.output_names)
        with pytest.raises(FuzzyValueError, match="is NaN"):
            lut.evaluate({**mixed, k0: float("nan")})


def test_rectilinear_round_trip_keeps_the_nodes(tmp_path) -> None:
    system = fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz")
    lut = compile_lut(system, {"e": 97, "ed": 41})
    assert lut.uniform == (True, False)
    lut.save(tmp_path / "r.npz")
    back = load_lut(tmp_path / "r.npz")
    assert back.meta["format_version"] == 2 and back.uniform == (True, False)
    for a, b in zip(lut.axes, back.axes):
        np.testing.assert_array_equal(a, b)
    x = {"e": np.linspace(-1, 1, 333), "ed": np.linspace(1, -1, 333)}
    np.testing.assert_array_equal(back.evaluate(x)["dKi"], lut.evaluate(x)["dKi"])


def test_format_version_1_files_still_load(tmp_path) -> None:
    """A file in the version-1 layout (no ``nodes``: uniform axes implied by low, high, size),
    written field by field as fuzzyc 1 wrote it."""
    import json

    system = fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz")
    new = compile_lut(system, 25)  # 25 nodes hit k/3: uniform, as every version-1 table
    assert all(new.uniform)
    meta = dict(new.meta, format_version=1)
    np.savez(tmp_path / "v1.npz", values=new.values, low=new.low, high=new.high,
             size=np.asarray(new.size, dtype=np.int64), clamp=new.clamp, out_low=new.out_low,
             out_high=new.out_high, fallback=new.fallback, max_error=new.max_error,
             measured_max=new.measured_max, rms_error=new.rms_error,
             meta=np.array(json.dumps(meta, sort_keys=True)))
    old = load_lut(tmp_path / "v1.npz")
    assert old.size == (25, 25) and old.uniform == (True, True)
    np.testing.assert_array_equal(old.axis("e"), np.linspace(-1, 1, 25))
    rng = np.random.default_rng(5)
    x = {"e": rng.uniform(-1, 1, 1000), "ed": rng.uniform(-1, 1, 1000)}
    for k in ("dKp", "dKi"):
        np.testing.assert_array_equal(old.evaluate(x)[k], new.evaluate(x)[k])
    np.testing.assert_array_equal(old.max_error, new.max_error)
    # and a newer version than this fuzzydsl knows is refused by name
    meta["format_version"] = 99
    np.savez(tmp_path / "v99.npz", values=new.values, size=np.asarray(new.size), meta=np.array(
        json.dumps(meta)))
    with pytest.raises(FuzzyFileError, match="format_version 99 is newer"):
        load_lut(tmp_path / "v99.npz")
