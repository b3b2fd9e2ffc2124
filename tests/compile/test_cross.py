"""Cross builds of the generated C (#17): Cortex-M0 and M4F (gcc-arm-none-eabi, -Os -Werror),
armhf run under qemu-arm against the engine, the AVR Arduino library, and the size goals.

Each test skips, saying which tool is missing, where a toolchain is absent; ``.ci/run``
installs them all, so CI always runs these.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest

from fuzzydsl.compile.c import generate_c
from fuzzydsl.compile.fixed import generate_fixed
from fuzzydsl.compile.fixed.check import build, check, random_codes, run_codes
from fuzzydsl.compile.lut import compile_lut, parse_grid
from fuzzydsl.compile.targets.arduino import library_files
from fuzzydsl.compile.targets.size import measure
from fuzzydsl.compile.targets.toolchains import TARGETS, WARNINGS, missing
from fuzzydsl.loading import load

ROOT = Path(__file__).resolve().parents[2]
def _type2(path: Path) -> bool:
    """Interval type-2 rule bases (rules/avoidance_type2.fz) are refused by this backend,
    located; tests/type2/ checks them through the type-2 engine, C exact mode and .fis."""
    from fuzzydsl.parser import parse
    from fuzzydsl.type2.fou import is_type2

    return is_type2(parse(path.read_text(encoding="utf-8")))


RULES = sorted(p for p in (ROOT / "rules").glob("*.fz") if not _type2(p))


def _need(target: str) -> None:
    why = missing(target)
    if why:
        pytest.skip(why)


def _variants(path: Path) -> dict[str, dict[str, str]]:
    system = load(str(path))
    table = compile_lut(system, parse_grid("5" if len(system.inputs) > 3 else "17", system))
    return {"fixed-exact": generate_fixed(system).files,
            "fixed-lut": generate_fixed(system, mode="lut", table=table).files,
            "float-exact": generate_c(system, float_type="float")}


@pytest.mark.parametrize("target", ["cortex-m0", "cortex-m4f"])
@pytest.mark.parametrize("path", RULES, ids=lambda p: p.stem)
def test_cortex_m_builds_warning_free(target: str, path: Path, tmp_path: Path) -> None:
    _need(target)
    t = TARGETS[target]
    for variant, files in _variants(path).items():
        d = tmp_path / variant
        d.mkdir()
        for name, text in files.items():
            (d / name).write_text(text)
        c = next(n for n in files if n.endswith(".c"))
        res = subprocess.run([t.cc, *WARNINGS, *t.flags, "-c", c, "-o", "x.o"], cwd=d,
                             capture_output=True, text=True)
        assert res.returncode == 0 and not res.stderr, f"{variant}: {res.stderr}"


@pytest.mark.parametrize("path", RULES, ids=lambda p: p.stem)
def test_armhf_under_qemu_agrees_with_engine(path: Path, tmp_path: Path) -> None:
    _need("armhf")
    t = TARGETS["armhf"]
    system = load(str(path))
    fixed = generate_fixed(system)
    built = build(system, fixed, tmp_path, cc=t.cc, cflags=["-static"], run=t.runner)
    codes = random_codes(system, 400, 11)
    for rep in check(system, built, codes):
        assert rep.violations == 0, rep.line()
    # and the ARM build computes bit for bit what the host build computes
    (tmp_path / "host").mkdir()
    host = build(system, fixed, tmp_path / "host")
    assert np.array_equal(run_codes(built, codes), run_codes(host, codes))


def test_size_goals_table1_fixed_exact() -> None:
    """The issue's goals on Cortex-M0: Table 1 fixed exact within 4 KiB flash, 256 B stack."""
    _need("cortex-m0")
    files = generate_fixed(load(str(ROOT / "rules" / "fuzzy_pi.fz"))).files
    size = measure(files, "cortex-m0")
    assert 0 < size.flash <= 4096, size.row()
    assert 0 < size.stack <= 256, size.row()


def test_size_measures_what_it_builds() -> None:
    """A bigger table of the same system costs more flash: the measurement is not constant."""
    _need("cortex-m0")
    system = load(str(ROOT / "rules" / "fuzzy_pi.fz"))
    small = generate_fixed(system, mode="lut", table=compile_lut(system, parse_grid("9", system)))
    big = generate_fixed(system, mode="lut", table=compile_lut(system, parse_grid("33", system)))
    a, b = measure(small.files, "cortex-m0"), measure(big.files, "cortex-m0")
    # 33^2 - 9^2 = 1008 more nodes, 2 outputs of 2 bytes each
    assert b.flash - a.flash >= 1008 * 4, (a.row(), b.row())


STUB_ARDUINO = """#pragma once
#include <stdint.h>
#define A0 14
#define A1 15
#define A2 16
#define A3 17
#define A4 18
#define A5 19
int analogRead(uint8_t pin);
void delay(unsigned long ms);
struct FzSerial { void begin(long); void print(const char *); void print(double, int);
                  void println(); };
extern FzSerial Serial;
"""


@pytest.mark.parametrize("path", RULES, ids=lambda p: p.stem)
def test_arduino_library_builds_for_atmega328p(path: Path, tmp_path: Path) -> None:
    _need("atmega328p")
    system = load(str(path))
    files = library_files(system, generate_fixed(system))
    for rel, text in files.items():
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(text)
    t = TARGETS["atmega328p"]
    src = next(tmp_path.glob("src/*.c"))
    res = subprocess.run([t.cc, *WARNINGS, *t.flags, "-c", str(src), "-o", str(tmp_path / "l.o")],
                         capture_output=True, text=True)
    assert res.returncode == 0 and not res.stderr, res.stderr
    # the example sketch compiles as the Arduino IDE does (C++), against a stub of the core
    (tmp_path / "stub").mkdir()
    (tmp_path / "stub" / "Arduino.h").write_text(STUB_ARDUINO)
    ino = next(tmp_path.glob("examples/*/*.ino"))
    cpp = tmp_path / "sketch.cpp"
    cpp.write_text('#include "Arduino.h"\n' + ino.read_text())
    res = subprocess.run(["avr-g++", "-mmcu=atmega328p", "-Os", "-Wall", "-Wextra", "-Werror",
                          "-I", str(tmp_path / "stub"), "-I", str(tmp_path / "src"), "-c",
                          str(cpp), "-o", str(tmp_path / "s.o")], capture_output=True, text=True)
    assert res.returncode == 0 and not res.stderr, res.stderr
    props = (tmp_path / "library.properties").read_text()
    for key in ("name=", "version=", "author=", "sentence=", "paragraph=", "category=", "url=",
                "architectures="):
        assert key in props


def test_cli_report_size(tmp_path: Path) -> None:
    _need("cortex-m0")
    import sys

    res = subprocess.run([sys.executable, "-m", "fuzzydsl.cli", "compile", "rules/fuzzy_pi.fz",
                          "--target", "c", "--float", "fixed", "-o", str(tmp_path),
                          "--report", "size"], capture_output=True, text=True, cwd=ROOT)
    assert res.returncode == 0, res.stderr
    rows = [line for line in res.stdout.splitlines() if line.startswith("cortex-m")]
    assert [r.split(":")[0] for r in rows] == ["cortex-m0", "cortex-m4f"]
    files = {p.name: p.read_text() for p in tmp_path.iterdir()}
    assert rows[0].startswith(measure(files, "cortex-m0").row())


@pytest.mark.parametrize("cc", ["gcc", "clang"])
def test_host_compilers_warning_free(cc: str, tmp_path: Path) -> None:
    import shutil

    if shutil.which(cc) is None:
        pytest.skip(f"{cc} not found")
    for path in RULES:
        for variant, files in _variants(path).items():
            if not variant.startswith("fixed"):
                continue
            d = tmp_path / f"{path.stem}-{variant}"
            d.mkdir()
            for name, text in files.items():
                (d / name).write_text(text)
            c = next(n for n in files if n.endswith(".c"))
            res = subprocess.run([cc, *WARNINGS, "-O2", "-c", c, "-o", "x.o"], cwd=d,
                                 capture_output=True, text=True)
            assert res.returncode == 0 and not res.stderr, f"{path.stem} {variant}: {res.stderr}"
