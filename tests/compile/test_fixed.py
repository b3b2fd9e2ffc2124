"""The fixed-point C (``fuzzyc compile --float fixed``) on the host: its recorded error bound
holds against the engine on seeded random input codes, for rules/ and for random systems
(Mamdani and Takagi-Sugeno);
what it cannot carry is refused with a located message; the .c has no floating point.

The long version of the bound check (1e5 points per system) is the documented command
``python -m fuzzydsl.compile.fixed.check rules/*.fz -n 100000``.
"""

from __future__ import annotations

import random
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzydsl.compile.errors import SourceCompileError
from fuzzydsl.compile.fixed import generate_fixed
from fuzzydsl.compile.fixed import formats as F
from fuzzydsl.compile.fixed.check import build, check, engine_codes, random_codes, run_codes
from fuzzydsl.compile.lut import compile_lut, parse_grid
from fuzzydsl.errors import FuzzyError
from fuzzydsl.loading import load

sys.path.insert(0, str(Path(__file__).parent))
from fixed_systems import random_fixed_system  # noqa: E402
from random_systems import random_system  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
def _type2(path: Path) -> bool:
    """Interval type-2 rule bases (rules/avoidance_type2.fz) are refused by this backend,
    located; tests/type2/ checks them through the type-2 engine, C exact mode and .fis."""
    from fuzzydsl.parser import parse
    from fuzzydsl.type2.fou import is_type2

    return is_type2(parse(path.read_text(encoding="utf-8")))


RULES = sorted(p for p in (ROOT / "rules").glob("*.fz") if not _type2(p))
SYSTEMS = sorted((ROOT / "tests" / "systems").glob("*.fz"))
POINTS = 3000
_TABLE1 = generate_fixed(load(str(ROOT / "rules" / "fuzzy_pi.fz")))

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="gcc not found")


def _code_only(c: str) -> str:
    return re.sub(r"/\*.*?\*/|//[^\n]*", "", c, flags=re.S)


@pytest.mark.parametrize("path", RULES, ids=lambda p: p.stem)
def test_rules_exact_within_bound_and_targets(path: Path, tmp_path: Path) -> None:
    system = load(str(path))
    fixed = generate_fixed(system)
    reports = check(system, build(system, fixed, tmp_path), random_codes(system, POINTS, 7))
    for rep in reports:
        assert rep.violations == 0, rep.line()
        assert rep.no_area == 0, rep.line()  # these rule bases cover every input
        # the targets: 1e-3 of the range, for the error and for the bound itself
        assert rep.max_error <= 1e-3 and rep.max_bound <= 1e-3, rep.line()


@pytest.mark.parametrize("path", RULES, ids=lambda p: p.stem)
def test_no_floating_point_in_the_source(path: Path) -> None:
    files = generate_fixed(load(str(path))).files
    src = _code_only(next(t for n, t in files.items() if n.endswith(".c")))
    for word in ("float", "double", "math.h", "/"):
        if word == "/":
            # no division operator: the centroid's quotient is a shift-and-subtract loop
            divisions = re.findall(r"[\w)\]]\s*/\s*[\w(]", re.sub(r"#include <[^>]*>", "", src))
            assert divisions == [], divisions
        else:
            assert word not in src
    header = _code_only(next(t for n, t in files.items() if n.endswith(".h")))
    # floating point in the header only inside the conversion macros, for a host
    for line in header.splitlines():
        if re.search(r"\d\.\d|double|float", line):
            assert line.startswith("#define"), line


def test_bound_is_not_vacuous(tmp_path: Path) -> None:
    """The check can fail: a deliberately wrong table value is caught by the bound."""
    system = load(str(ROOT / "rules" / "fuzzy_pi.fz"))
    fixed = generate_fixed(system)
    name = next(n for n in fixed.files if n.endswith(".c"))
    src = fixed.files[name]
    # move one output vertex of the aggregate's pieces: shift the first interval's end
    m = re.search(r"(static const int32_t iv_v\[\d+\] FZ_ROM = \{ )(\d+)", src)
    assert m is not None
    fixed.files[name] = src[:m.start(2)] + str(int(m.group(2)) + 4000) + src[m.end(2):]
    reports = check(system, build(system, fixed, tmp_path), random_codes(system, POINTS, 3))
    assert any(r.violations for r in reports)


def test_rules_lut_proven_part(tmp_path: Path) -> None:
    for path, grid in ((RULES[-1], "17"), (ROOT / "rules" / "avoidance.fz", "5")):
        system = load(str(path))
        table = compile_lut(system, parse_grid(grid, system))
        fixed = generate_fixed(system, mode="lut", table=table)
        d = tmp_path / path.stem
        d.mkdir()
        for rep in check(system, build(system, fixed, d), random_codes(system, POINTS, 5)):
            assert rep.violations == 0, rep.line()
        src = _code_only(fixed.files[f"{path.stem}.c"])
        assert "float" not in src and "double" not in src
        assert not re.findall(r"[\w)\]]\s*/\s*[\w(]", re.sub(r"#include <[^>]*>", "", src))


def _random_fixed(seed: int, tmp_path: Path) -> list[str]:
    text = random_fixed_system(random.Random(seed))
    d = tmp_path / f"s{seed}"
    d.mkdir()
    p = d / "fx.fz"
    p.write_text(text)
    try:
        system = load(str(p))
    except FuzzyError:
        return []  # the linter refuses e.g. two rules with one antecedent and two consequents
    fixed = generate_fixed(system)
    return [r.line() for r in check(system, build(system, fixed, d),
                                    random_codes(system, 1500, seed)) if r.violations]


@pytest.mark.parametrize("seed", range(12))
def test_random_systems_within_bound(seed: int, tmp_path: Path) -> None:
    assert _random_fixed(1000 + seed, tmp_path) == []


@pytest.mark.parametrize("seed", range(10))
def test_general_random_systems_refused_or_within_bound(seed: int, tmp_path: Path) -> None:
    """Systems drawn over the whole language: a located refusal or the bound holds."""
    text = random_system(random.Random(seed))
    p = tmp_path / "r.fz"
    p.write_text(text)
    try:
        system = load(str(p))
    except FuzzyError:
        return
    try:
        fixed = generate_fixed(system)
    except SourceCompileError as err:
        rendered = err.render()
        assert re.match(rf"{re.escape(str(p))}:\d+:\d+: fixed point: ", rendered), rendered
        assert "^" in rendered and "--mode lut" in rendered
        return
    for rep in check(system, build(system, fixed, tmp_path), random_codes(system, 1000, seed)):
        assert rep.violations == 0, rep.line()


@pytest.mark.parametrize("seed", range(8))
def test_general_random_systems_lut_refused_or_within_proven_part(seed: int,
                                                                  tmp_path: Path) -> None:
    """--mode lut takes any shape and norm: a located refusal only for values the codes cannot
    hold (outputs beyond their range), else the proven part holds against the float table."""
    text = random_system(random.Random(100 + seed))
    p = tmp_path / "r.fz"
    p.write_text(text)
    try:
        system = load(str(p))
        table = compile_lut(system, parse_grid("5", system), max_bytes=1 << 26)
    except FuzzyError:
        return
    try:
        fixed = generate_fixed(system, mode="lut", table=table)
    except SourceCompileError as err:
        assert re.match(rf"{re.escape(str(p))}:\d+:\d+: fixed point: ", err.render())
        return
    for rep in check(system, build(system, fixed, tmp_path), random_codes(system, 300, seed)):
        assert rep.violations == 0, rep.line()


def test_engine_codes_independent_of_the_c() -> None:
    """The comparison's reference is the engine at the codes' values: hand-computed point."""
    system = load(str(ROOT / "rules" / "fuzzy_pi.fz"))
    mid = F.CODE_MAX // 2  # e, ed at (almost) 0: Table 1's Z/Z cell, so dKp = dKi = 0
    ref = engine_codes(system, np.array([[mid, mid], [32768, 32768]]))
    assert np.allclose(ref, F.CODE_MAX / 2, atol=2.0)


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "fuzzydsl.cli", "compile", *args],
                          capture_output=True, text=True, cwd=ROOT)


def test_cli_fixed_writes_pair_with_bound(tmp_path: Path) -> None:
    res = _cli("rules/fuzzy_pi.fz", "--target", "c", "--float", "fixed", "-o", str(tmp_path))
    assert res.returncode == 0, res.stderr
    header = (tmp_path / "fuzzy_pi.h").read_text()
    fixed = generate_fixed(load(str(ROOT / "rules" / "fuzzy_pi.fz")))
    k = int(re.search(r"FZ_fuzzy_pi_dKp_ERR_PER_AREA (\d+)", header).group(1))  # type: ignore
    assert k == int(np.ceil(fixed.exact_bounds[0].per_area))
    assert "dKp: |code - engine code| <=" in res.stdout


@pytest.mark.parametrize("path", [p for p in SYSTEMS if p.stem in ("s03_product", "s05_drastic",
                                                                   "s10_hedges", "s09_sum")],
                         ids=lambda p: p.stem)
def test_cli_refusal_is_located_and_writes_nothing(path: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    res = _cli(str(path), "--target", "c", "--float", "fixed", "-o", str(out))
    assert res.returncode == 1
    first = res.stderr.splitlines()[0]
    assert re.match(rf"{re.escape(str(path))}:\d+:\d+: fixed point: ", first), res.stderr
    assert "^" in res.stderr and "Traceback" not in res.stderr
    assert not out.exists()
    lut = _cli(str(path), "--target", "c", "--float", "fixed", "--mode", "lut", "--grid", "9",
               "-o", str(out))
    assert lut.returncode == 0, lut.stderr  # the offered way out works


def test_cli_arduino_folder_is_whole_or_absent(tmp_path: Path) -> None:
    lib = tmp_path / "FuzzyPi"
    res = _cli("rules/fuzzy_pi.fz", "--target", "arduino", "-o", str(lib))
    assert res.returncode == 0, res.stderr
    files = sorted(str(p.relative_to(lib)) for p in lib.rglob("*") if p.is_file())
    assert files == ["examples/Fuzzy_pi/Fuzzy_pi.ino", "library.properties",
                     "src/fuzzy_pi.c", "src/fuzzy_pi.h"]
    sketch = (lib / "examples/Fuzzy_pi/Fuzzy_pi.ino").read_text()
    assert "analogRead(A0)" in sketch and "analogRead(A1)" in sketch
    # a failed compile leaves the existing folder as it was and no temporary beside it
    before = {p: p.read_bytes() for p in lib.rglob("*") if p.is_file()}
    bad = _cli(str(ROOT / "tests/systems/s03_product.fz"), "--target", "arduino", "-o", str(lib))
    assert bad.returncode == 1
    assert {p: p.read_bytes() for p in lib.rglob("*") if p.is_file()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["FuzzyPi"]
    # a folder fuzzyc did not write is never replaced
    other = tmp_path / "Mine"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    res = _cli("rules/fuzzy_pi.fz", "--target", "arduino", "-o", str(other))
    assert res.returncode != 0 and "Traceback" not in res.stderr
    assert [p.name for p in other.iterdir()] == ["notes.txt"]
    other.joinpath("notes.txt").unlink()
    other.rmdir()
    fresh = tmp_path / "New"
    assert _cli(str(ROOT / "tests/systems/s03_product.fz"), "--target", "arduino",
                "-o", str(fresh)).returncode == 1
    assert not fresh.exists()


@settings(max_examples=8, deadline=None)
@given(st.lists(st.tuples(st.integers(0, F.CODE_MAX), st.integers(0, F.CODE_MAX)),
                min_size=1, max_size=60))
def test_table1_bound_on_drawn_codes(codes: list[tuple[int, int]]) -> None:
    """Hypothesis picks the input codes (it shrinks a failure to the fewest points)."""
    import tempfile

    system = load(str(ROOT / "rules" / "fuzzy_pi.fz"))
    with tempfile.TemporaryDirectory() as d:
        built = build(system, _TABLE1, Path(d))
        for rep in check(system, built, np.array(codes)):
            assert rep.violations == 0, rep.line()


def test_harness_reads_what_it_is_given(tmp_path: Path) -> None:
    """The harness is a faithful pipe: the corners give the engine's values at the corners."""
    system = load(str(ROOT / "rules" / "avoidance.fz"))
    built = build(system, generate_fixed(system), tmp_path)
    codes = np.array([[0] * 5, [F.CODE_MAX] * 5])
    rows = run_codes(built, codes)
    ref = engine_codes(system, codes)
    assert np.all(np.abs(rows[:, :3] - ref) < 50)


def test_cli_bad_combinations_are_usage_errors(tmp_path: Path) -> None:
    for args in (["--target", "arduino", "--float", "double"],
                 ["--target", "lut", "--float", "fixed"]):
        res = _cli("rules/fuzzy_pi.fz", *args, "-o", str(tmp_path / "x"))
        assert res.returncode == 2, res.stderr
        assert "Traceback" not in res.stderr and "fuzzyc compile" in res.stderr
        assert not (tmp_path / "x").exists()


# --- Takagi-Sugeno outputs ---------------------------------------------------------------------


def _sugeno_random(seed: int, tmp_path: Path) -> tuple[list[str], int]:
    """(bound violations, how many Sugeno outputs were checked) of a random Sugeno system."""
    text = random_fixed_system(random.Random(seed), sugeno=True)
    d = tmp_path / f"s{seed}"
    d.mkdir()
    p = d / "fx.fz"
    p.write_text(text)
    try:
        system = load(str(p))
    except FuzzyError:
        return [], 0  # the linter refuses e.g. contradicting rules
    fixed = generate_fixed(system)
    reports = check(system, build(system, fixed, d), random_codes(system, 1500, seed))
    checked = sum(1 for v in system.outputs if v.is_sugeno)
    return [r.line() for r in reports if r.violations], checked


@pytest.mark.parametrize("block", range(4))
def test_random_sugeno_systems_within_bound(block: int, tmp_path: Path) -> None:
    """Constant and linear terms (also leaving the output range), weighted_average and
    weighted_sum, weights, every supported norm and hedge, beside Mamdani outputs."""
    checked = 0
    for seed in range(2000 + 6 * block, 2006 + 6 * block):
        bad, n = _sugeno_random(seed, tmp_path)
        assert bad == [], (seed, bad)
        checked += n
    assert checked >= 3  # most draws load: the test is not vacuous


def _mutated_term(path: Path, term: int, codes: int) -> dict[str, str]:
    """The pair of ``path`` with Sugeno term ``term``'s constant moved by ``codes`` codes."""
    fixed = generate_fixed(load(str(path)))
    name = next(n for n in fixed.files if n.endswith(".c"))
    src = fixed.files[name]
    m = re.search(r"sg0_b\[\d+\] FZ_ROM = \{ (.*?) \};", src)
    q = re.search(r"\(A, B in Q(\d+)", src)
    assert m is not None and q is not None
    vals = re.findall(r"INT64_C\((-?\d+)\)", m.group(1))
    vals[term] = str(int(vals[term]) + codes * 2 ** int(q.group(1)))
    fixed.files[name] = (src[:m.start(1)] + ", ".join(f"INT64_C({v})" for v in vals)
                         + src[m.end(1):])
    return fixed.files


def test_sugeno_bound_catches_a_moved_term(tmp_path: Path) -> None:
    """nav_speed's Cruise term 40 codes off (the bound is at most 23 codes there): caught."""
    system = load(str(ROOT / "rules" / "nav_speed.fz"))
    fixed = generate_fixed(system)
    fixed.files = _mutated_term(ROOT / "rules" / "nav_speed.fz", 2, 40)
    reports = check(system, build(system, fixed, tmp_path), random_codes(system, POINTS, 3))
    assert any(r.violations for r in reports)


def test_sugeno_corners_hand_computed(tmp_path: Path) -> None:
    """Where one rule fires alone, the C gives that term's value: read off the .fz by hand."""
    speed = load(str(ROOT / "rules" / "nav_speed.fz"))  # v in [0, 0.3]
    rows = run_codes(build(speed, generate_fixed(speed), tmp_path),
                     np.array([[F.CODE_MAX, 0], [F.CODE_MAX, F.CODE_MAX], [0, 0]]))
    # d = 3, e = 0: Far/Small, Fast = 0.3; e = 3.2: FastTurn = 0.2; d = 0: Creep = a·0 = 0
    assert rows[:, 0].tolist() == [65535, round(0.2 / 0.3 * 65535), 0]
    heading = load(str(ROOT / "rules" / "nav_heading.fz"))  # w in [-1, 1]
    (tmp_path / "h").mkdir()
    rows = run_codes(build(heading, generate_fixed(heading), tmp_path / "h"),
                     np.array([[0, 0], [F.CODE_MAX, F.CODE_MAX]]))
    # e = -3.2: TurnLeft = 0.8; e = 3.2: TurnRight = -0.8
    assert np.all(np.abs(rows[:, 0] - np.array([0.9, 0.1]) * 65535) <= 0.5)


def test_weighted_sum_hand_computed(tmp_path: Path) -> None:
    """Σ w z unnormalised (the engine does not clamp it): two rules firing together."""
    p = tmp_path / "ws.fz"
    p.write_text("system ws { defuzzifier = weighted_sum }\n"
                 "input x [0, 1] { lo = triangle(0, 0, 1)  hi = triangle(0, 1, 1) }\n"
                 "output y [-1, 2] default 0 { a = constant(1)  b = linear(2, -1) }\n"
                 "rules {\n  if x is lo then y is a\n  if x is hi then y is b weight 0.5\n}\n")
    system = load(str(p))
    built = build(system, generate_fixed(system), tmp_path)
    codes = np.array([[16384], [49152], [0], [65535]])
    rows = run_codes(built, codes)
    for (c,), got in zip(codes, rows[:, 0]):
        x = c / 65535
        y = (1 - x) * 1 + 0.5 * x * (2 * x - 1)
        assert abs(got - (y + 1) / 3 * 65535) <= 1.0, (c, got)


def test_sugeno_beyond_int32_codes_is_refused_located(tmp_path: Path) -> None:
    p = tmp_path / "big.fz"
    p.write_text("system big { defuzzifier = weighted_average }\n"
                 "input x [0, 1] { lo = triangle(0, 0, 1)  hi = triangle(0, 1, 1) }\n"
                 "output y [0, 1] default 0 { a = constant(1)  b = linear(100000, 0) }\n"
                 "rules {\n  if x is lo then y is a\n  if x is hi then y is b\n}\n")
    out = tmp_path / "out"
    res = _cli(str(p), "--target", "c", "--float", "fixed", "-o", str(out))
    assert res.returncode == 1 and "Traceback" not in res.stderr
    assert re.match(rf"{re.escape(str(p))}:3:8: fixed point: output 'y': ", res.stderr), res.stderr
    assert "^" in res.stderr and not out.exists()
