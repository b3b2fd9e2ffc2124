"""Every system that loads builds warning-free with gcc and clang under -std=c99 -Wall -Wextra
-Werror -pedantic, in exact and lut mode, double and float, or the compiler refuses it with a
located message (issue 11 item 8): each known defect's reproducer, and a seeded sweep of random
systems over the whole language (``random_systems.py``; the long run is its command line)."""

from __future__ import annotations

import ctypes
import random
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import fuzzydsl
from fuzzydsl.compile.c import generate_c
from fuzzydsl.compile.lut import compile_lut
from fuzzydsl.errors import FuzzyError

sys.path.insert(0, str(Path(__file__).parent))
import random_systems  # noqa: E402

COMPILERS = [c for c in ("gcc", "clang") if shutil.which(c)]
COMBOS = random_systems.COMBOS

pytestmark = pytest.mark.skipif(not COMPILERS, reason="neither gcc nor clang")


def _pairs(tmp_path: Path, text: str) -> tuple[object, dict]:
    path = tmp_path / "system.fz"
    path.write_text(text, encoding="utf-8")
    system = fuzzydsl.load(path)
    table = compile_lut(system, 5, measure_scale=0.01)
    return system, {(m, r): generate_c(system, float_type=r, mode=m, table=table)
                    for m, r in COMBOS}


def _assert_clean(tmp_path: Path, pairs: dict) -> None:
    for (mode, real), files in pairs.items():
        for cc in COMPILERS:
            diag = random_systems.build(files, cc, tmp_path / f"{mode}-{real}-{cc}")
            assert diag is None, f"{mode}/{real} {cc}:\n{diag}"


def test_any_hedge_leaves_no_unused_row_or_hedge_function(tmp_path) -> None:
    system, pairs = _pairs(tmp_path, """system s { }
input x [0, 1] { A = triangle(0, 0.5, 1)  B = ramp(0, 1) }
output y [0, 1] { lo = triangle(0, 0, 0.5)  hi = triangle(0.5, 1, 1) }
rules {
    if x is any very A then y is lo
    if x is not any somewhat B then y is hi
}
""")
    c = pairs[("exact", "double")]["s.c"]
    assert "fz_h_very" not in c and "fz_h_somewhat" not in c and "m0_0 " not in c
    _assert_clean(tmp_path, pairs)


@pytest.mark.parametrize("out", [
    "output y [0, 1] { lo = constant(0.2)  hi = constant(0.9) }",
    "output y [0, 1] { lo = triangle(0, 0, 1)  hi = triangle(0, 1, 1) }",
    "output y [0, 1] defuzzifier mom resolution 11 { lo = triangle(0, 0, 1) }",
    "output y [0, 1] { lo = gaussian(0.5, 0.1) }"])
def test_a_system_without_rules_gives_the_no_rule_value(tmp_path, out) -> None:
    _, pairs = _pairs(tmp_path, f"system s {{ aggregation = sum }}\ninput x [0, 1] "
                                f"{{ A = triangle(0, 0.5, 1) }}\n{out}\nrules {{ }}\n")
    _assert_clean(tmp_path, pairs)


def test_a_range_beyond_float_is_refused_in_float_mode_at_the_range(tmp_path, fuzzyc) -> None:
    text = ("system s { }\ninput e [1, 1e308] { A = triangle(1, 2, 1e308) }\n"
            "output y [0, 1] { lo = triangle(0, 0, 0.5) }\nrules { if e is A then y is lo }\n")
    path = tmp_path / "s.fz"
    path.write_text(text, encoding="utf-8")
    system = fuzzydsl.load(path)
    for real in ("double",):
        _assert_clean(tmp_path, {("exact", real): generate_c(system, float_type=real)})
    for mode in ("exact", "lut"):
        grid = ["--grid", "3"] if mode == "lut" else []
        r = fuzzyc("compile", str(path), "--target", "c", "-o", str(tmp_path / mode),
                   "--float", "float", "--mode", mode, *grid)
        assert r.returncode == 1, r.stderr
        # (the loader's numpy overflow warnings on such a range are issue 11 item 12's)
        first = next(ln for ln in r.stderr.splitlines() if ln.startswith(str(path)))
        assert first.startswith(f"{path}:2:10: 'e': range end 1e+308 does not fit in a float")
        assert "^" in r.stderr and "Traceback" not in r.stderr
        assert not (tmp_path / mode).exists()  # nothing half-written


def test_a_derived_constant_beyond_float_is_refused_at_its_term(tmp_path) -> None:
    # every number fits a float, but s_shape's width (high - low) does not
    path = tmp_path / "s.fz"
    path.write_text("system s { }\ninput x [-3e38, 3e38] {\n    S = s_shape(-3e38, 3e38)\n}\n"
                    "output y [0, 1] { lo = triangle(0, 0, 0.5) }\nrules { if x is S then y is lo }\n",
                    encoding="utf-8")
    system = fuzzydsl.load(path)
    with pytest.raises(FuzzyError) as err:
        generate_c(system, float_type="float")
    assert re.match(rf"{re.escape(str(path))}:3:9: term 'x'.S: the C code needs the constant "
                    r"6e\+38, beyond float's range", err.value.render())


def test_very_long_names_keep_their_text_and_build(tmp_path) -> None:
    long_in, long_out, long_unit = "x" * 5000, "Y" * 4500, "é" * 3000  # 6000 UTF-8 bytes
    system, pairs = _pairs(tmp_path, f"""system {"S" * 300} {{ }}
input {long_in} [0, 1] unit "{"m" * 4200}" {{ A = triangle(0, 0.5, 1) }}
input {long_in}2 [0, 1] {{ A = triangle(0, 0.5, 1) }}
output {long_out} [0, 1] unit "{long_unit}" {{ lo = triangle(0, 0, 0.5) }}
rules {{ if {long_in} is A and {long_in}2 is A then {long_out} is lo }}
""")
    _assert_clean(tmp_path, pairs)
    files = pairs[("exact", "double")]
    (cname,) = [n for n in files if n.endswith(".c")]
    assert len(cname) <= 50  # the mangled, hashed system name: file names have limits
    d = tmp_path / "so"
    d.mkdir()
    for n, text in files.items():
        (d / n).write_text(text, encoding="utf-8")
    so = d / "lib.so"
    subprocess.run([COMPILERS[0], "-std=c99", "-shared", "-fPIC", "-o", str(so), str(d / cname)],
                   check=True)
    lib = ctypes.CDLL(str(so))
    sym = cname[:-2]
    names = (ctypes.c_char_p * 2).in_dll(lib, f"fz_{sym}_input_names")
    units = (ctypes.c_char_p * 2).in_dll(lib, f"fz_{sym}_input_units")
    outs = (ctypes.c_char_p * 1).in_dll(lib, f"fz_{sym}_output_names")
    out_units = (ctypes.c_char_p * 1).in_dll(lib, f"fz_{sym}_output_units")
    assert names[0].decode() == long_in and names[1].decode() == long_in + "2"
    assert units[0].decode() == "m" * 4200 and outs[0].decode() == long_out
    assert out_units[0].decode("utf-8") == long_unit


def test_a_seeded_sweep_of_random_systems_builds_cleanly(tmp_path) -> None:
    """Eight random systems (seed 11), every combination and compiler; the long run:
    ``python tests/compile/random_systems.py -n 300 --seed 1``."""
    counts = random_systems.sweep(8, 11, COMPILERS, tmp_path / "failures", jobs=2)
    assert counts["systems"] >= 5, counts
    assert counts["failures"] == 0 and counts["crash"] == 0, counts


def test_the_generator_covers_the_language() -> None:
    """What the sweep is worth depends on what it draws: every shape, norm, hedge and form."""
    rng = random.Random(0)
    text = "\n".join(random_systems.random_system(rng, k) for k in range(300))
    for word in ("triangle", "trapezoid", "rectangle", "ramp", "gaussian(", "gaussian2",
                 "bell", "sigmoid(", "sigmoid_difference", "sigmoid_product", "s_shape",
                 "z_shape", "pi_shape", "cosine", "spike", "singleton", "points", "constant",
                 "linear", "partition(", "shoulders=false", " table ", " when ", " not ",
                 " weight ", "out_of_range = error", "resolution = ", *random_systems.TNORMS,
                 *random_systems.SNORMS, *random_systems.HEDGES, *random_systems.MAMDANI_DEFUZZ,
                 "weighted_average", "weighted_sum", "1e+308", "L" + "o" * 4000):
        assert word in text, word


def test_max_prod_with_one_line_per_piece_has_no_unreachable_envelope(tmp_path) -> None:
    """-Warray-bounds (gcc -O2): with at most one line per piece the envelope branch indexed
    past its one-element arrays; it is not generated any more, and the value is the engine's."""
    system, pairs = _pairs(tmp_path, """system mp { implication = prod }
input x [0, 1] { A = triangle(0, 0.5, 1)  B = ramp(0, 1) }
output y [0, 1] { lo = triangle(0, 0.2, 0.4)  hi = triangle(0.6, 0.8, 1) }
rules {
    if x is A then y is lo
    if x is B then y is hi
}
""")
    _assert_clean(tmp_path, pairs)
    for opt in ("-O2", "-O3", "-Os"):
        for cc in COMPILERS:
            assert random_systems.build(pairs[("exact", "double")], cc, tmp_path / opt, opt) is None
    d = tmp_path / "so"
    d.mkdir()
    for n, text in pairs[("exact", "double")].items():
        (d / n).write_text(text, encoding="utf-8")
    subprocess.run([COMPILERS[0], "-std=c99", "-O2", "-shared", "-fPIC", "-o", str(d / "lib.so"),
                    str(d / "mp.c"), "-lm"], check=True)
    lib = ctypes.CDLL(str(d / "lib.so"))
    x = [i / 50 for i in range(51)]
    want = system.evaluate({"x": x})["y"]
    for xi, wi in zip(x, want):
        a, b = ctypes.c_double(xi), ctypes.c_double()
        lib.fz_mp_eval(ctypes.byref(a), ctypes.byref(b))
        assert abs(b.value - wi) <= 1e-9, (xi, b.value, wi)
