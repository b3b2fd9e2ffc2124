"""The generated C of type-2 systems (exact mode) against the type-2 engine on random systems:
within 1e-9 of each output's range in double precision; it builds warning-free."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.compile.c import generate_c
from fuzzydsl.compile.errors import CompileError
from fuzzydsl.parser import parse

from .systems import random_system

CC = shutil.which("cc") or shutil.which("gcc")
needs_cc = pytest.mark.skipif(CC is None, reason="no C compiler on PATH")


@needs_cc
@pytest.mark.parametrize("seed", range(25))
def test_c_matches_the_engine(seed: int) -> None:
    rng = np.random.default_rng(1000 + seed)
    system = parse(random_system(rng))
    native = system.compile("c")
    pts = {v.name: rng.uniform(v.low, v.high, 300) for v in system.inputs}
    a, b = system.evaluate(pts), native.evaluate(pts)
    for o in system.outputs:
        assert np.max(np.abs(a[o.name] - b[o.name])) <= 1e-9 * (o.high - o.low), o.name


@needs_cc
@pytest.mark.parametrize("seed", range(4))
def test_c_builds_without_warnings(seed: int, tmp_path: Path) -> None:
    system = parse(random_system(np.random.default_rng(2000 + seed)))
    for name, text in generate_c(system).items():
        (tmp_path / name).write_text(text)
    c_file = next(tmp_path.glob("*.c"))
    r = subprocess.run([str(CC), "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-c",
                        str(c_file), "-o", str(tmp_path / "x.o")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_lut_mode_and_float_are_refused_located() -> None:
    system = fuzzydsl.load(Path(__file__).parents[2] / "rules" / "avoidance_type2.fz")
    for kwargs in ({"mode": "lut"}, {"float_type": "float"}):
        with pytest.raises(CompileError) as err:
            generate_c(system, **kwargs)  # type: ignore[arg-type]
        assert err.value.span is not None


def test_an_unsupported_shape_is_refused_at_its_term() -> None:
    system = parse("system s {}\ninput x [0, 1] {\n  t = bell(0.5, 0.2, 2, lower_scale=0.5)\n}\n"
                   "output y [0, 1] { a = triangle(0, 0.5, 1) }\nrules { if x is t then y is a }")
    with pytest.raises(CompileError) as err:
        generate_c(system)
    assert err.value.span is not None and err.value.span.line == 3
