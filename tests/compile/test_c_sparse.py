"""The sparse firing of the generated C (``fuzzydsl.compile.c.sparse``) against the dense code it
replaces and against the engine, on random systems drawn where it applies: inputs of triangles
and trapezoids (partitions, shoulders, vertical sides, feet that touch and that overlap),
table rules beside ``or`` / ``not`` / hedged rules, every t-norm, weights, max and sum
aggregation, exact and sampled defuzzifiers. The outputs are partitions (the closed-form max-min centroid of ``closed.py``) or
overlapping terms (the band walk). The points include every foot and peak of every
term exactly, and the floats just beside them, where the segment search decides which degrees
are computed: the sparse and the dense C must agree bit for bit there (double and float), and
the double C must agree with the engine to 1e-9 of each output's range (centroid outputs: the
sampled bisector/mom may move a sample at a tie, as ``test_c.py`` notes).
"""

from __future__ import annotations

import ctypes
import random
import shutil
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.compile.c import _Gen, generate_c, write_c
from fuzzydsl.errors import FuzzyError

CC = shutil.which("cc") or shutil.which("gcc")
CFLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2", "-shared", "-fPIC"]
TNORMS = ["min", "prod", "bounded_difference", "drastic_product", "einstein_product",
          "hamacher_product", "nilpotent_minimum"]
N_SYSTEMS = 12

pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler")


def _terms(rng: random.Random, lo: float, hi: float) -> list[str]:
    """Triangles/trapezoids over [lo, hi]: a partition, or free shapes with vertical sides and
    feet on the range ends or on each other's feet."""
    k = rng.randint(2, 6)
    if rng.random() < 0.4:
        return [f"{' '.join(f't{j}' for j in range(k))} = partition({rng.choice(['triangle', 'trapezoid'])})"]
    cuts = sorted({round(lo + (hi - lo) * rng.random(), 3) for _ in range(2 * k)} | {lo, hi})
    out = []
    for j in range(k):
        pts = sorted(rng.choice(cuts) for _ in range(4))
        if rng.random() < 0.3:
            pts[1] = pts[0]  # a vertical rising side
        if rng.random() < 0.3:
            pts[2] = pts[3]  # a vertical falling side
        if pts[0] == pts[3]:
            pts[3] = hi if pts[0] < hi else pts[3]
            pts[0] = lo if pts[0] == pts[3] else pts[0]
        if rng.random() < 0.5 and pts[1] <= pts[2]:
            out.append(f"t{j} = trapezoid({pts[0]}, {pts[1]}, {pts[2]}, {pts[3]})")
        else:
            out.append(f"t{j} = triangle({pts[0]}, {pts[1]}, {pts[3]})")
    return out


def sparse_system(rng: random.Random, k: int) -> str:
    n_in = rng.randint(1, 4)
    agg = rng.choice(["max", "max", "sum"])
    defuzz = rng.choice(["centroid", "centroid", "mom", "bisector"])
    lines = ["system s {", f"  and = {rng.choice(TNORMS)}  or = max",
             f"  implication = {rng.choice(['min', 'min', 'min', 'prod'])}  aggregation = {agg}",
             f"  defuzzifier = {defuzz}", "}"]
    ins = []
    for i in range(n_in):
        lo = rng.choice([0.0, -1.0, -5.0])
        hi = lo + rng.choice([1.0, 2.0, 3.1])
        terms = _terms(rng, lo, hi)
        body = "\n    ".join(terms)
        lines.append(f"input x{i} [{lo}, {hi}] {{\n    {body}\n}}")
        names = [t.split(" = ")[0].split() for t in terms]
        ins.append([n for group in names for n in group])
    # partitions take the closed-form centroid (closed.py), three overlapping terms the bands
    lines.append("output y [-1, 1] { " + ([
        "a b c = partition(triangle)", "a b c = partition(trapezoid)",
        "a = triangle(-1, -1, 0.2)  b = triangle(-0.8, 0, 0.9)  c = trapezoid(-0.1, 0.5, 1, 1)",
        "a = triangle(-1, -0.5, 1)  b = triangle(-1, 0, 1)  c = triangle(-1, 0.5, 1)"][k % 4]) + " }")
    rules = []
    for _ in range(rng.randint(2, 14)):
        picks = [i for i in range(n_in) if rng.random() < 0.7] or [0]
        lits = [f"x{i} is {rng.choice(ins[i])}" for i in picks]
        if agg == "max" and rng.random() < 0.2:  # a rule the mask loop does not take
            lits[0] = rng.choice([f"x{picks[0]} is not {rng.choice(ins[picks[0]])}",
                                  f"x{picks[0]} is very {rng.choice(ins[picks[0]])}"])
        weight = f" weight {rng.choice([0.5, 0.25])}" if rng.random() < 0.2 else ""
        rules.append(f"  if {' and '.join(lits)} then y is {rng.choice('abc')}{weight}")
    lines.append("rules {\n" + "\n".join(rules) + "\n}")
    return "\n".join(lines) + "\n"


def _build(files: dict[str, str], d: Path) -> tuple[Path, str]:
    write_c(files, d)
    c = next(n for n in files if n.endswith(".c"))
    so = d / "lib.so"
    r = subprocess.run([CC, *CFLAGS, str(d / c), "-o", str(so), "-lm"], capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    return so, c[:-2]


def _run(so: Path, cname: str, X: np.ndarray, real: str, n_out: int) -> np.ndarray:
    dtype = np.float32 if real == "float" else np.float64
    Xc = np.ascontiguousarray(X, dtype=dtype)
    Y = np.empty((len(X), n_out), dtype=dtype)
    fn = ctypes.CDLL(str(so))[f"fz_{cname}_eval_batch"]
    fn(Xc.ctypes.data_as(ctypes.c_void_p), Y.ctypes.data_as(ctypes.c_void_p),
       ctypes.c_long(len(X)))
    return Y


def _points(system: Any, rng: np.random.Generator, n: int = 3000) -> np.ndarray:
    """Random points, with each coordinate often on a term's foot or peak (or a float beside
    it, in double and in float), or on a range end."""
    X = np.empty((n, len(system.inputs)))
    for i, v in enumerate(system.inputs):
        special = [v.low, v.high] + [float(p) for t in v.terms for p in t.params]
        near = []
        for p in special:
            near += [p, float(np.nextafter(p, -np.inf)), float(np.nextafter(p, np.inf)),
                     float(np.nextafter(np.float32(p), np.float32(-np.inf))),
                     float(np.nextafter(np.float32(p), np.float32(np.inf)))]
        x = rng.uniform(v.low, v.high, n)
        pick = rng.random(n) < 0.5
        x[pick] = rng.choice(near, pick.sum())
        X[:, i] = x
    return X


def _draw(seed: int) -> list[tuple[str, Any]]:
    rng = random.Random(seed)
    found: list[tuple[str, Any]] = []
    while len(found) < N_SYSTEMS:
        text = sparse_system(rng, len(found))
        try:
            system = fuzzydsl.loads(text)
        except FuzzyError:  # a draw the linter refuses (two rules that contradict, ...)
            continue
        if _Gen(system, "double", "exact").plan_sparse(force=True):
            found.append((text, system))
    return found


def test_sparse_and_dense_c_agree_bit_for_bit_and_with_the_engine(tmp_path) -> None:
    systems = _draw(2026)
    jobs = []
    for k, (_, system) in enumerate(systems):
        for real in ("double", "float"):
            for dense in (False, True):
                files = generate_c(system, float_type=real, firing="dense" if dense else "sparse")
                src = files[next(n for n in files if n.endswith(".c"))]
                # the sparse firing: the mask loop, or per-cell rule lists (sparse.py)
                assert ("fz_mask" in src or "fz_rl[" in src) != dense
                jobs.append((k, real, dense, files, tmp_path / f"s{k}-{real}-{int(dense)}"))
    with ThreadPoolExecutor(max_workers=4) as pool:
        built = list(pool.map(lambda j: _build(j[3], j[4]), jobs))
    libs = {(k, real, dense): b for (k, real, dense, _, _), b in zip(jobs, built)}
    kinds = {kind for *_, files, _ in jobs for kind in ("closed", "maxmin")
             if f": {kind} */" in files[next(n for n in files if n.endswith(".c"))]}
    assert kinds == {"closed", "maxmin"}, kinds  # both centroid forms were drawn
    rng = np.random.default_rng(11)
    for k, (text, system) in enumerate(systems):
        X = _points(system, rng)
        for real in ("double", "float"):
            got = _run(*libs[(k, real, False)], X, real, 1)
            want = _run(*libs[(k, real, True)], X, real, 1)
            same = (got == want) | (np.isnan(got) & np.isnan(want))
            assert same.all(), (f"sparse and dense {real} C differ at "
                                f"{X[np.nonzero(~same.all(axis=1))[0][0]]}:\n{text}")
        if system.outputs[0].defuzzifier not in (None, "centroid") or \
                system.settings.defuzzifier != "centroid":
            continue  # bisector/mom: a sample whose μ ties a level may go either way (test_c.py)
        engine = system.evaluate({v.name: X[:, i] for i, v in enumerate(system.inputs)})
        got = _run(*libs[(k, "double", False)], X, "double", 1)[:, 0]
        err = np.abs(got - engine["y"]) / 2.0
        assert err.max() <= 1e-9, f"{err.max():.3g} of the range at {X[np.argmax(err)]}:\n{text}"


def test_the_sparse_firing_is_taken_where_it_pays_off() -> None:
    """Table 1 (49 rules, ~4 can fire) and angular_pi (147, ~8) take it by default, and so
    does avoidance (5 inputs, 15 table rules, ~1.7 can fire) now that its inputs take the slot
    form (one division per degree); a system whose inputs need the fz_trap_t loop and whose
    masks skip few rules does not, but can be asked for."""
    root = Path(__file__).resolve().parents[2]
    for name, auto in (("fuzzy_pi", True), ("angular_pi", True), ("avoidance", True)):
        system = fuzzydsl.load(root / "rules" / f"{name}.fz")
        assert _Gen(system, "double", "exact").plan_sparse() == auto, name
        assert _Gen(system, "double", "exact").plan_sparse(force=True), name


def test_fuzzyc_compile_firing_flag_chooses_the_firing_and_both_agree(tmp_path, capsys) -> None:
    """``--firing dense`` writes every strength out (no mask loop, no per-cell lists: the
    smaller code an embedded user may want), the default the sparse firing; the two builds
    give the same outputs bit for bit on random points; the flag where it cannot apply is a
    usage error (exit 2) that writes nothing."""
    from fuzzydsl.cli import main

    root = Path(__file__).resolve().parents[2]
    fz = str(root / "rules" / "avoidance.fz")
    system = fuzzydsl.load(fz)
    built = {}
    for firing in ("dense", None):
        out = tmp_path / str(firing)
        argv = ["compile", fz, "--target", "c", "-o", str(out), "-q"]
        assert main(argv + (["--firing", firing] if firing else [])) == 0
        files = {p.name: p.read_text() for p in out.iterdir()}
        src = files["avoidance.c"]
        assert (("fz_mask" in src) or ("fz_rl[" in src)) == (firing is None), firing
        built[firing] = (_build(files, tmp_path / f"b-{firing}"), len(src))
    assert built["dense"][1] < built[None][1]
    rng = np.random.default_rng(7)
    X = np.column_stack([rng.uniform(v.low, v.high, 5000) for v in system.inputs])
    dense = _run(*built["dense"][0], X, "double", len(system.outputs))
    sparse = _run(*built[None][0], X, "double", len(system.outputs))
    assert np.array_equal(dense, sparse)
    capsys.readouterr()
    for extra in (["--target", "lut", "-o", str(tmp_path / "t.npz")],
                  ["--target", "c", "-o", str(tmp_path / "f"), "--float", "fixed"],
                  ["--target", "c", "-o", str(tmp_path / "l"), "--mode", "lut"]):
        assert main(["compile", fz, "--firing", "dense", *extra]) == 2, extra
        assert "--firing applies to" in capsys.readouterr().err
    assert not any((tmp_path / n).exists() for n in ("t.npz", "f", "l"))
