"""The lookup table's recorded max error is a bound, or the compiler says it is not and why
(issue 11 item 7): every discontinuity source is named with its place in the source, the error
measurement finds the jumps, ``--max-error`` refuses an output that can jump, and ``fuzzyc
compile`` warns about each cause and about errors above 1 % of an output's range.

The error at a point is computed here independently of the measurement code: the table's
``evaluate`` against the engine's, at points this file chooses (on and beside the jumps)."""

from __future__ import annotations

import random
import sys
from pathlib import Path

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.compile.lut import compile_lut, load_lut, measure
from fuzzydsl.errors import FuzzyError

sys.path.insert(0, str(Path(__file__).parent))
import random_systems  # noqa: E402

SINGLETON = """system sing { }
input x [0, 1] { s = singleton(0.123456)  g = gaussian(0.5, 0.3) }
output y [0, 1] { lo = constant(0.2)  hi = constant(0.9) }
rules {
    if x is s then y is lo
    if x is g then y is hi
}
"""
# issue 11 item 1's system: one rule, so y falls back to its default 5 beyond the foot of 'a'
FOOT = """system foot { }
input x [-0.56, 3.14] { a b c = partition(triangle) }
output y [0, 10] default 5 { low = triangle(0, 1, 2)  high = triangle(8, 9, 10) }
rules { if x is a then y is low }
"""


def _write(tmp_path: Path, text: str, name: str = "s.fz") -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def _error_at(system, table, points: dict[str, np.ndarray]) -> np.ndarray:
    want = system.evaluate(points)
    got = table.evaluate(points)
    return np.array([np.max(np.abs(np.asarray(got[o]) - np.asarray(want[o])))
                     for o in table.output_names])


def test_the_singleton_reproducer_is_flagged_and_its_error_recorded(tmp_path) -> None:
    system = fuzzydsl.load(_write(tmp_path, SINGLETON))
    table = compile_lut(system)
    err = _error_at(system, table, {"x": np.array([0.123456])})
    assert err[0] > 0.4  # the engine says 0.2-ish there (the singleton rule fires), the table 0.9
    assert table.max_error[0] >= err[0]  # recorded: 6.9e-17 before
    assert table.meta["error"]["kind"] == "not a bound"
    (cause,) = table.meta["error"]["not_a_bound"]
    assert "singleton input term 'x'.s" in cause["cause"]
    assert (cause["line"], cause["column"]) == (2, 22)  # the term's call
    assert "not a bound" in table.summary()


def test_the_record_survives_the_file(tmp_path) -> None:
    system = fuzzydsl.load(_write(tmp_path, SINGLETON))
    compile_lut(system, 11).save(tmp_path / "t.npz")
    back = load_lut(tmp_path / "t.npz")
    assert back.unbounded_outputs() == {"y"} and "not a bound" in back.summary()


def test_cli_warns_with_the_cause_and_the_advice(tmp_path, fuzzyc) -> None:
    src = _write(tmp_path, SINGLETON)
    r = fuzzyc("compile", str(src), "--target", "lut", "-o", str(tmp_path / "t.npz"))
    assert r.returncode == 0, r.stderr
    lines = r.stderr.splitlines()
    assert lines[0] == (f"{src}:2:22: warning: the table's max error for 'y' is not a bound: "
                        "singleton input term 'x'.s is 1 at one point only: a table cannot "
                        "represent it (use --target c --mode exact)")
    assert lines[2].strip().startswith("^")
    above = [ln for ln in lines if "% of its range (above 1%)" in ln]
    assert above and above[0].startswith(f"{src}:3:8: warning: output 'y'")


def test_max_error_refuses_an_output_that_can_jump_at_the_cause(tmp_path, fuzzyc) -> None:
    src = _write(tmp_path, SINGLETON)
    out = tmp_path / "t.npz"
    out.write_bytes(b"old")
    r = fuzzyc("compile", str(src), "--target", "lut", "-o", str(out), "--max-error", "1%")
    assert r.returncode == 1 and "Traceback" not in r.stderr
    assert r.stderr.startswith(f"{src}:2:22: --max-error cannot be guaranteed for output 'y': "
                               "singleton input term 'x'.s")
    assert "use --target c --mode exact" in r.stderr and "^" in r.stderr
    assert out.read_bytes() == b"old"
    for mode in (["--target", "c", "--mode", "lut"],):
        r = fuzzyc("compile", str(src), *mode, "-o", str(tmp_path / "c"), "--max-error", "1%")
        assert r.returncode == 1 and not (tmp_path / "c").exists()


def test_a_foot_jump_is_found_and_its_error_recorded(tmp_path) -> None:
    system = fuzzydsl.load(_write(tmp_path, FOOT))
    table = compile_lut(system)
    causes = [j.cause for j in table.jumps]
    assert any(c.startswith("no rule fires for output 'y'") for c in causes), causes
    # just inside the foot of 'a' (at 1.29) the engine's centroid is ~1, the default 5 beyond it
    x = 1.29 - np.array([1e-12, 1e-9, 1e-7, 1e-5]) * 3.7
    err = _error_at(system, table, {"x": x})
    assert err[0] > 3 and table.max_error[0] >= err[0]


@pytest.mark.parametrize("term, steps", [
    ("rectangle(0.3, 0.6)", [0.3, 0.6]),
    ("trapezoid(0.2, 0.2, 0.4, 0.7)", [0.2]),
    ("triangle(0.1, 0.5, 0.5)", [0.5]),
    ("points(0.1, 0, 0.45, 0, 0.45, 1, 0.8, 1)", [0.45]),
])
def test_input_steps_are_named_and_measured_on_both_sides(tmp_path, term, steps) -> None:
    text = f"""system st {{ }}
input x [0, 1] {{ S = {term}  R = ramp(0, 1) }}
input z [0, 1] {{ Z = ramp(1, 0) }}
output y [0, 1] {{ a = triangle(0, 0, 0.6)  b = triangle(0.4, 1, 1) }}
rules {{
    if x is S and z is Z then y is a
    if x is R or z is not Z then y is b
}}
"""
    system = fuzzydsl.load(_write(tmp_path, text))
    table = compile_lut(system, 9)
    (step,) = [j for j in table.jumps if j.input is not None]
    assert step.at == tuple(steps) and "input term 'x'.S" in step.cause
    rng = np.random.default_rng(5)
    for x0 in steps:
        xs = x0 + np.array([-1e-9, 0.0, 1e-9])
        zs = rng.uniform(0, 1, 50)
        err = _error_at(system, table, {"x": xs[:, None], "z": zs[None, :]})
        assert err[0] <= table.max_error[0] * (1 + 1e-12)


@pytest.mark.parametrize("setting, cause", [
    ("and = drastic_product", "and = drastic_product"),
    ("and = nilpotent_minimum", "and = nilpotent_minimum"),
    ("or = drastic_sum", "or = drastic_sum"),
    ("or = nilpotent_maximum", "or = nilpotent_maximum"),
    ("implication = drastic_product", "implication = drastic_product"),
    ("aggregation = nilpotent_maximum", "aggregation = nilpotent_maximum"),
    ("defuzzifier = mom", "the mom of output 'y'"),
    ("defuzzifier = bisector", "the bisector of output 'y'"),
])
def test_jumpy_operators_are_named_at_their_setting(tmp_path, setting, cause) -> None:
    text = f"""system op {{ {setting} }}
input x [0, 1] {{ A = triangle(0, 0, 1)  B = triangle(0, 1, 1) }}
input z [0, 1] {{ A = triangle(0, 0, 1)  B = triangle(0, 1, 1) }}
output y [0, 1] {{ a = triangle(0, 0, 0.6)  b = triangle(0.4, 1, 1) }}
rules {{
    if x is A and z is B then y is a
    if x is B or z is A then y is b
}}
"""
    system = fuzzydsl.load(_write(tmp_path, text))
    table = compile_lut(system, 5, measure_scale=0.05)
    (jump,) = [j for j in table.jumps if j.cause.startswith(cause)]
    assert (jump.span.line, jump.span.column) == (1, 13 + setting.index("=") + 2)


def test_a_smooth_covered_system_is_an_estimate_without_warnings(tmp_path, fuzzyc) -> None:
    src = Path(__file__).resolve().parents[2] / "rules" / "fuzzy_pi.fz"
    r = fuzzyc("compile", str(src), "--target", "lut", "-o", str(tmp_path / "t.npz"))
    assert r.returncode == 0 and r.stderr == "", r.stderr
    t = load_lut(tmp_path / "t.npz")
    assert t.meta["error"]["kind"] == "estimate" and t.unbounded_outputs() == set()


def test_the_estimate_holds_on_fresh_points_of_random_continuous_systems(tmp_path) -> None:
    """Random systems (seeded) of one or two inputs: where the compiler records an estimate (no
    jump found), a new seed with twice the points finds no larger error."""
    rng = random.Random(7)
    checked = 0
    for k in range(60):
        text = random_systems.random_system(rng, k)
        try:
            system = fuzzydsl.load(_write(tmp_path, text, f"r{k}.fz"))
        except FuzzyError:
            continue
        except Exception:  # noqa: BLE001 - loader crashes are issue 11 items 9/12's
            continue
        if len(system.inputs) > 2:
            continue
        with np.errstate(all="ignore"):
            table = compile_lut(system, 17, measure_scale=0.2)
            if table.jumps:
                continue
            checked += 1
            mx, *_ = measure(table, system.engine, seed=99, scale=0.4)
        assert np.all(mx <= table.max_error), (k, mx, table.max_error, text)
    assert checked >= 5


def test_a_default_taken_on_nodes_only_is_found(tmp_path) -> None:
    """Two triangles whose feet meet at a node (0.5): no rule fires there and at the range ends
    only, so the engine jumps to 5 at isolated points; the table, exact at the node, is pulled
    towards 5 beside it."""
    system = fuzzydsl.load(_write(tmp_path, """system touch { }
input x [0, 1] { a = triangle(0, 0.25, 0.5)  b = triangle(0.5, 0.75, 1) }
output y [0, 10] default 5 { low = triangle(0, 1, 2)  high = triangle(8, 9, 10) }
rules {
    if x is a then y is low
    if x is b then y is high
}
"""))
    table = compile_lut(system)
    assert any(j.cause.startswith("no rule fires for output 'y'") for j in table.jumps)
    err = _error_at(system, table, {"x": 0.5 + np.array([-1e-10, 1e-10])})
    assert err[0] > 3 and table.max_error[0] >= err[0]


def test_a_range_near_dbl_max_measures_without_overflow(tmp_path) -> None:
    """Cell centres (a + b)/2 overflowed to inf near 1e308, which an out_of_range = error input
    then rejected: the compile ended in an internal error."""
    system = fuzzydsl.load(_write(tmp_path, """system big { out_of_range = error }
input e [1, 1e308] { A = triangle(1, 2, 1e308) }
output y [0, 1] { lo = triangle(0, 0, 0.5) }
rules { if e is A then y is lo }
"""))
    with np.errstate(all="ignore"):
        table = compile_lut(system, 33)
    assert np.all(np.isfinite(table.max_error))
    x = np.array([1.0, 2.0, 1e300, 5e307, 1e308])
    assert np.all(np.abs(table.evaluate({"e": x})["y"] - system.evaluate({"e": x})["y"])
                  <= table.max_error[0] + 1e-12)
