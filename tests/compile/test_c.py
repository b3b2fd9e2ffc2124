"""Generated C against the engine: every rules/ file and every tests/systems cross-check system,
built once per session with the machine's C compiler (-std=c99 -Wall -Wextra -Werror -pedantic
-O2 -shared -fPIC) and called through ctypes on 12,000 random points per system, a tenth of the
coordinates exactly on a range end and a fifth outside the range (some of them ±inf).

Tolerances (fractions of each output's range):
* exact, double: 1e-9.
* exact, float: 1e-4, except where float rounding moves a tie the double engine sits on:
  maxima-based and bisector outputs (mom, som, lom, bisector) may differ by one sample step
  (a sample whose μ equals a plateau level in exact arithmetic lands on either side of it), and
  with the drastic/nilpotent norms (which jump where a = 1 or a + b = 1) 99.9% of the points must
  agree to 1e-4.
* lut: the max error the compiler recorded for the table.
"""

from __future__ import annotations

import ctypes
import shutil
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.compile.c import generate_c, write_c
from fuzzydsl.compile.errors import CompileError
from fuzzydsl.compile.lut import compile_lut

ROOT = Path(__file__).resolve().parents[2]
def _type2(path: Path) -> bool:
    """Interval type-2 rule bases (rules/avoidance_type2.fz) are refused by this backend,
    located; tests/type2/ checks them through the type-2 engine, C exact mode and .fis."""
    from fuzzydsl.parser import parse
    from fuzzydsl.type2.fou import is_type2

    return is_type2(parse(path.read_text(encoding="utf-8")))


RULES = sorted(p for p in (ROOT / "rules").glob("*.fz") if not _type2(p))
SYSTEMS = sorted((ROOT / "tests" / "systems").glob("*.fz"))
ALL = RULES + SYSTEMS
CC = shutil.which("cc") or shutil.which("gcc")
CFLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2", "-shared", "-fPIC"]
N_POINTS = 12_000
TIE_DEFUZZIFIERS = {"bisector", "mom", "som", "lom"}
JUMPY_NORMS = {"drastic_product", "drastic_sum", "nilpotent_minimum", "nilpotent_maximum"}

pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler")

# The exact centroids the shipped files do not reach (max-prod, sum-min) and a few more
# combinations, made from shipped files by changing one setting.
VARIANTS = {
    "fuzzy_pi-prod": ("rules/fuzzy_pi.fz", "implication = min", "implication = prod"),
    "avoidance-sum": ("rules/avoidance.fz", "aggregation = max", "aggregation = sum"),
    "s01-prod": ("tests/systems/s01_mamdani_min.fz", "implication = min", "implication = prod"),
    "s09-min": ("tests/systems/s09_sum.fz", "implication = prod", "implication = min"),
    "s09-max": ("tests/systems/s09_sum.fz", "aggregation = sum", "aggregation = max"),
    "s10-prod-sum": ("tests/systems/s10_hedges.fz", "implication = min  aggregation = max",
                     "implication = prod  aggregation = sum"),
}

HOSTILE = r'''
system auto "doc */ #include <stdio.h> /* ??/ ??= trigraphs, \"quotes\", back\\slash, a newline:\nand a backslash at the very end \\" {
    and = min  or = max  implication = min  aggregation = max  defuzzifier = centroid
}
input int [0, 1] unit "*/ ??/ \"V\" \\" {
    for = triangle(0, 0, 0.6)
    while = triangle(0.4, 1, 1)
}
input int_ [0, 1] unit m*/s { lo = ramp(1, 0)  hi = ramp(0, 1) }
input _Reserved [-1, 1] { n = ramp(0.5, -1)  p = ramp(-0.5, 1) }
input NAN [0, 2] unit "°/s" { a = triangle(0, 0, 2)  b = triangle(0, 2, 2) }
output linux [0, 10] unit "*/" default 5 {
    return = triangle(0, 0, 5)
    goto = triangle(0, 5, 10)
    sizeof = triangle(5, 10, 10)
}
output errno [-1, 1] default 0 { neg = triangle(-1, -1, 0)  pos = triangle(0, 1, 1) }
rules {
    if int is for and int_ is lo then linux is return, errno is neg
    if int is while or _Reserved is p then linux is sizeof, errno is pos
    if NAN is b and int is not for then linux is goto weight 0.5
    if not (int_ is hi and NAN is a) then errno is neg weight 0.25
}
'''

ERROR_MODE = """
system strict { out_of_range = error }
input x [0, 10] { lo = triangle(0, 0, 6)  hi = triangle(4, 10, 10) }
input y [-1, 1] out_of_range clamp { n = ramp(0.5, -1)  p = ramp(-0.5, 1) }
output u [0, 1] default 0.25 { a = triangle(0, 0, 0.6)  b = triangle(0.4, 1, 1) }
rules {
    if x is lo and y is n then u is a
    if x is hi or y is p then u is b
}
"""


class Built:
    """One compiled system: the model, the shared library, the C names and the numpy dtype."""

    def __init__(self, system: Any, so: Path, cname: str, real: str, table: Any = None) -> None:
        self.system, self.cname, self.table = system, cname, table
        self.lib = ctypes.CDLL(str(so))
        self.dtype = np.float32 if real == "float" else np.float64
        self.n_in, self.n_out = len(system.inputs), len(system.outputs)

    def __call__(self, X: np.ndarray) -> np.ndarray:
        """(N, n_outputs) at the points X (N, n_inputs), through fz_<sys>_eval_batch."""
        Xc = np.ascontiguousarray(X, dtype=self.dtype)
        Y = np.full((Xc.shape[0], self.n_out), -12345.0, dtype=self.dtype)
        self.lib[f"fz_{self.cname}_eval_batch"](Xc.ctypes.data_as(ctypes.c_void_p),
                                                Y.ctypes.data_as(ctypes.c_void_p),
                                                ctypes.c_long(Xc.shape[0]))
        return Y.astype(np.float64)

    def one(self, x: list[float]) -> np.ndarray:
        Xc = np.ascontiguousarray([x], dtype=self.dtype)
        Y = np.zeros((1, self.n_out), dtype=self.dtype)
        self.lib[f"fz_{self.cname}_eval"](Xc.ctypes.data_as(ctypes.c_void_p),
                                          Y.ctypes.data_as(ctypes.c_void_p))
        return Y[0].astype(np.float64)

    def check(self, x: list[float]) -> int:
        Xc = np.ascontiguousarray([x], dtype=self.dtype)
        f = self.lib[f"fz_{self.cname}_check"]
        f.restype = ctypes.c_int
        return int(f(Xc.ctypes.data_as(ctypes.c_void_p)))

    def names(self, which: str) -> list[str]:
        n = self.n_in if which.startswith("input") else self.n_out
        arr = (ctypes.c_char_p * n).in_dll(self.lib, f"fz_{self.cname}_{which}")
        return [s.decode("utf-8") for s in arr]


def build(files: dict[str, str], directory: Path) -> tuple[Path, str]:
    write_c(files, directory)
    c = next(n for n in files if n.endswith(".c"))
    so = directory / f"lib{c[:-2]}.so"
    r = subprocess.run([CC, *CFLAGS, str(directory / c), "-o", str(so), "-lm"],
                       capture_output=True, text=True)
    assert r.returncode == 0, f"{c} does not build cleanly:\n{r.stderr}"
    return so, c[:-2]


@pytest.fixture(scope="session")
def builds(tmp_path_factory, lut_of) -> dict[tuple[str, str, str], Built]:
    """Every system in ALL as exact/double, exact/float and lut/double, built in parallel."""
    root = tmp_path_factory.mktemp("c")
    jobs = []
    for path in ALL:
        for real, mode in (("double", "exact"), ("float", "exact"), ("double", "lut")):
            system, table = lut_of(path) if mode == "lut" else (fuzzydsl.load(path), None)
            files = generate_c(system, float_type=real, mode=mode, table=table)
            jobs.append(((path.stem, real, mode), system, table, files,
                         root / f"{path.stem}-{real}-{mode}"))
    for key, (src, old, new) in VARIANTS.items():
        text = (ROOT / src).read_text()
        assert old in text, (src, old)
        path = root / f"{key}.fz"
        path.write_text(text.replace(old, new))
        system = fuzzydsl.load(path)
        assert all(o.exact or o.defuzzifier != "centroid" for o in system.engine.ir.outputs)
        for real in ("double", "float"):
            jobs.append(((key, real, "exact"), system, None,
                         generate_c(system, float_type=real), root / f"{key}-{real}"))
    with ThreadPoolExecutor(max_workers=4) as pool:
        done = list(pool.map(lambda j: build(j[3], j[4]), jobs))
    return {key: Built(system, so, cname, key[1], table)
            for (key, system, table, _, _), (so, cname) in zip(jobs, done)}


def points(system: Any, n: int = N_POINTS, seed: int = 7) -> np.ndarray:
    rng = np.random.default_rng(seed)
    X = np.empty((n, len(system.inputs)))
    for i, v in enumerate(system.inputs):
        span = v.high - v.low
        x = rng.uniform(v.low - 0.1 * span, v.high + 0.1 * span, n)
        at = rng.random(n)
        x[at < 0.05] = v.low
        x[(at >= 0.05) & (at < 0.1)] = v.high
        x[(at >= 0.1) & (at < 0.11)] = -np.inf
        x[(at >= 0.11) & (at < 0.12)] = np.inf
        x[(at >= 0.12) & (at < 0.13)] = v.low - 1e6 * span
        X[:, i] = x
    return X


def engine_at(system: Any, X: np.ndarray) -> dict[str, np.ndarray]:
    return system.evaluate({v.name: X[:, i] for i, v in enumerate(system.inputs)})


EXACT_IDS = [p.stem for p in ALL] + list(VARIANTS)


@pytest.mark.parametrize("key", EXACT_IDS)
def test_exact_double_agrees_with_the_engine(builds, key) -> None:
    b = builds[(key, "double", "exact")]
    X = points(b.system)
    got, want = b(X), engine_at(b.system, X)
    for k, v in enumerate(b.system.outputs):
        err = np.abs(got[:, k] - want[v.name]) / (v.high - v.low)
        assert err.max() <= 1e-9, (v.name, err.max(), X[np.argmax(err)])


@pytest.mark.parametrize("key", EXACT_IDS)
def test_exact_float_agrees_with_the_engine(builds, key) -> None:
    b = builds[(key, "float", "exact")]
    X = points(b.system).astype(np.float32).astype(np.float64)  # the points float can hold
    got, want = b(X), engine_at(b.system, X)
    s = b.system.settings
    jumpy = bool(JUMPY_NORMS & {s.and_, s.or_, s.implication, s.aggregation})
    for k, v in enumerate(b.system.outputs):
        span = v.high - v.low
        err = np.abs(got[:, k] - want[v.name]) / span
        out = b.system.engine.ir.outputs[k]
        if out.defuzzifier in TIE_DEFUZZIFIERS:
            step = 1.0 / (out.resolution - 1)
            assert err.max() <= step + 1e-4, (v.name, err.max())
        elif jumpy:
            assert np.mean(err <= 1e-4) >= 0.999, (v.name, np.mean(err <= 1e-4))
        else:
            assert err.max() <= 1e-4, (v.name, err.max(), X[np.argmax(err)])


@pytest.mark.parametrize("path", ALL, ids=lambda p: p.stem)
def test_lut_mode_agrees_with_the_engine_to_the_recorded_error(builds, path) -> None:
    b = builds[(path.stem, "double", "lut")]
    X = points(b.system, seed=11)
    got, want = b(X), engine_at(b.system, X)
    py = b.table.evaluate({v.name: X[:, i] for i, v in enumerate(b.system.inputs)})
    for k, v in enumerate(b.system.outputs):
        span = v.high - v.low
        err = np.abs(got[:, k] - want[v.name])
        assert err.max() <= b.table.max_error[k] + 1e-12 * span, (v.name, err.max(),
                                                                  b.table.max_error[k])
        np.testing.assert_allclose(got[:, k], py[v.name], rtol=0, atol=1e-12 * span)


@pytest.mark.parametrize("variant", [("double", "exact"), ("float", "exact"), ("double", "lut")])
def test_nan_input_gives_the_no_rule_values_and_check_names_it(builds, variant) -> None:
    b = builds[("s01_mamdani_min", *variant)]
    fallback = [o.fallback for o in b.system.engine.ir.outputs]
    np.testing.assert_array_equal(b.one([np.nan, 0.0]), fallback)
    np.testing.assert_array_equal(b.one([5.0, np.nan]), fallback)
    assert b.check([5.0, np.nan]) == 2 and b.check([np.nan, 0.0]) == 1
    assert b.check([50.0, -3.0]) == 0  # clamped inputs are fine
    # where no rule fires, the declared default (u 0.5, v 0), exactly as the engine
    want = b.system.evaluate({"x": 3.5, "y": 0.0}, firing=True)
    assert not want.firing.any()
    np.testing.assert_allclose(b.one([3.5, 0.0]), [0.5, 0.0], atol=1e-6)


def test_out_of_range_error_inputs_give_the_no_rule_values(tmp_path) -> None:
    system = fuzzydsl.loads(ERROR_MODE, str(tmp_path / "strict.fz"))
    b = Built(system, *build(generate_c(system), tmp_path), "double")
    assert b.check([11.0, 0.0]) == 1 and b.check([3.0, 7.0]) == 0  # y clamps
    np.testing.assert_array_equal(b.one([11.0, 0.0]), [0.25])
    np.testing.assert_array_equal(b.one([-0.5, 0.0]), [0.25])
    X = np.array([[3.0, 7.0], [10.0, -1.0], [0.0, 0.3]])
    np.testing.assert_allclose(b(X)[:, 0], engine_at(system, X)["u"], atol=1e-12)


def test_hostile_names_and_doc_strings_compile_cleanly(tmp_path) -> None:
    system = fuzzydsl.loads(HOSTILE, str(tmp_path / "hostile.fz"))
    assert "*/" in system.doc and "\n" in system.doc and system.doc.endswith("\\")
    for real, mode in (("double", "exact"), ("float", "exact"), ("double", "lut")):
        table = compile_lut(system, 9) if mode == "lut" else None
        files = generate_c(system, float_type=real, mode=mode, table=table)
        assert set(files) == {"auto_.h", "auto_.c"}
        for text in files.values():
            assert "#include <stdio.h>" not in text.replace("doc *\\/ #include <stdio.h>", "")
            assert "??" not in text
            for line in text.splitlines():
                assert not line.endswith("\\")
                # every comment closes on its line or continues a block; no stray */ or /*
                if "/*" in line:
                    assert line.count("/*") == 1 and line.count("*/") <= 1
        header = files["auto_.h"]
        for field in ("double int__2;", "double int_;", "double v_Reserved;", "double NAN_;",
                      "double linux_;", "double errno_;"):
            assert field.replace("double", "float" if real == "float" else "double") in header
        assert "void fz_auto__eval(const fz_auto__in *in, fz_auto__out *out);" in header
        d = tmp_path / f"{real}-{mode}"
        b = Built(system, *build(files, d), real)
        assert b.names("input_names") == ["int", "int_", "_Reserved", "NAN"]
        assert b.names("input_units") == ['*/ ??/ "V" \\', "m*/s", "", "°/s"]
        assert b.names("output_names") == ["linux", "errno"]
        X = points(system, 2000)
        want = engine_at(system, X)
        got = b(X)
        tol = {"double": 1e-9, "float": 1e-4}[real] if mode == "exact" else None
        for k, v in enumerate(system.outputs):
            err = np.abs(got[:, k] - want[v.name])
            bound = tol * (v.high - v.low) if tol is not None else table.max_error[k] + 1e-12
            assert err.max() <= bound, (real, mode, v.name, err.max())


def test_header_names_the_source_hash_and_compiler() -> None:
    import hashlib

    system = fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz")
    files = generate_c(system)
    digest = hashlib.sha256((ROOT / "rules" / "fuzzy_pi.fz").read_bytes()).hexdigest()
    for text in files.values():
        assert f"sha256:   {digest}" in text
        assert f"generated by fuzzyc {fuzzydsl.__version__}" in text
        assert 'source:   "fuzzy_pi.fz"' in text  # the file name only: reproducible outputs
    assert "#include" not in files["fuzzy_pi.c"].replace('#include "fuzzy_pi.h"', "").replace(
        "#include <math.h>", "")
    lut = generate_c(system, mode="lut", table=compile_lut(system, 9))
    assert "#include <math.h>" not in lut["fuzzy_pi.c"] and "#include" not in lut["fuzzy_pi.h"]
    assert "static const double fz_table[162]" in lut["fuzzy_pi.c"]


def test_what_cannot_be_generated_is_refused_by_name(tmp_path) -> None:
    text = (ROOT / "tests" / "systems" / "s13_sampled.fz").read_text().replace(
        "resolution = 200", "resolution = 100000")
    system = fuzzydsl.loads(text, "big.fz")
    with pytest.raises(CompileError, match="output 'c' is sampled at 100000 points"):
        generate_c(system)


def test_a_failed_compile_leaves_the_earlier_output_untouched(tmp_path, fuzzyc, monkeypatch) -> None:
    out = tmp_path / "gen"
    r = fuzzyc("compile", "rules/fuzzy_pi.fz", "--target", "c", "-o", str(out))
    assert r.returncode == 0, r.stderr
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert set(before) == {"fuzzy_pi.h", "fuzzy_pi.c"}
    # a lut-mode compile that cannot fit its table
    r = fuzzyc("compile", "rules/fuzzy_pi.fz", "--target", "c", "-o", str(out), "--mode", "lut",
               "--grid", "3000", "--max-bytes", "1MiB")
    assert r.returncode == 1 and "more than --max-bytes" in r.stderr
    # a generator that fails half-way through the second output
    from fuzzydsl.compile import c as cmod

    real_block = cmod._Gen.output_block

    def failing(self, o):
        if o == 1:
            raise CompileError("simulated failure in the generator", path="rules/fuzzy_pi.fz")
        return real_block(self, o)

    monkeypatch.setattr(cmod._Gen, "output_block", failing)
    from fuzzydsl.cli import main

    monkeypatch.chdir(ROOT)
    assert main(["compile", "rules/fuzzy_pi.fz", "--target", "c", "-o", str(out),
                 "--float", "float"]) == 1
    after = {p.name: p.read_bytes() for p in out.iterdir()}
    assert after == before  # same files, same bytes, no temporaries left behind


ONE_INPUT = """
system one { }
input x [0, 4] { lo = trapezoid(0, 0, 1, 2.5)  hi = triangle(1, 2.5, 4) }
output u [0, 1] { a = triangle(0, 0, 0.6)  b = triangle(0.4, 1, 1) }
rules {
    if x is lo then u is a
    if x is hi then u is b
}
"""


def test_rectilinear_lut_c_and_numpy_agree_to_1e_12(tmp_path) -> None:
    """Non-uniform axes (binary search on the node arrays) beside uniform ones (arithmetic), for
    1, 2 (the bilinear path of numpy), 3 and 5 inputs: C double and LookupTable.evaluate on the
    same table agree to 1e-12 of the range, on random points, on every node and the range ends;
    float builds warning-free and agrees to 1e-5."""
    cases = [
        (fuzzydsl.loads(ONE_INPUT, str(tmp_path / "one.fz")), 12),
        (fuzzydsl.load(ROOT / "rules" / "fuzzy_pi.fz"), {"e": 97, "ed": 41}),
        (fuzzydsl.load(ROOT / "rules" / "angular_pi.fz"), {"e": 25, "de": 20, "d": 8}),
        (fuzzydsl.load(ROOT / "rules" / "avoidance.fz"), 8),
    ]
    for system, grid in cases:
        table = compile_lut(system, grid)
        assert not all(table.uniform), system.name
        X = points(system, 4000, seed=3)
        for i, a in enumerate(table.axes):  # every node exactly, in a few points each
            X[:len(a), i] = a
            X[len(a):2 * len(a), i] = a[::-1]
        py = table.evaluate({v.name: X[:, i] for i, v in enumerate(system.inputs)})
        for real, tol in (("double", 1e-12), ("float", 1e-5)):
            files = generate_c(system, float_type=real, mode="lut", table=table)
            assert ("fz_node" in files[f"{system.name}.c"]) and "#include <math.h>" not in \
                files[f"{system.name}.c"]
            b = Built(system, *build(files, tmp_path / f"{system.name}-{real}"), real)
            Xr = X.astype(np.float32).astype(np.float64) if real == "float" else X
            got = b(Xr)
            for k, v in enumerate(system.outputs):
                span = v.high - v.low
                np.testing.assert_allclose(got[:, k], py[v.name], rtol=0, atol=tol * span,
                                           err_msg=f"{system.name} {real} {v.name}")
