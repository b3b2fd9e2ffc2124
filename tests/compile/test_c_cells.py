"""The per-cell closed form and rule lists, the crisp-cell lookup and the slot degrees of the
sparse firing
(``sparse.py``) against
the dense C and the engine, on random rule tables drawn where they apply: inputs that are
partitions of triangles or trapezoids (or shoulders and triangles that leave gaps and plateaus),
outputs that are partitions (the closed-form max-min centroid), table rules over random cells
beside rules with ``not``, ``very``, ``or`` and weights (which the cell analysis must keep where
they can fire). A group the cell's list leaves out must be exactly 0 at every point of the cell,
and a crisp cell's looked-up outputs must be the ones its C computes, so the sparse and the
dense C agree bit for bit (double and float) at every foot and peak and
the floats beside them, and the double C agrees with the engine to 1e-9 of the range.
"""

from __future__ import annotations

import random
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.compile.c import _Gen, generate_c
from fuzzydsl.errors import FuzzyError

from tests.compile.test_c_sparse import CC, _build, _points, _run

pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler")
N_SYSTEMS = 10


def _input(rng: random.Random, i: int) -> tuple[str, list[str]]:
    lo = rng.choice([0.0, -1.0, -2.5])
    hi = lo + rng.choice([1.0, 2.0, 3.1])
    k = rng.randint(2, 6)
    names = [f"t{j}" for j in range(k)]
    if rng.random() < 0.7:
        body = f"{' '.join(names)} = partition({rng.choice(['triangle', 'trapezoid'])})"
    else:  # left shoulder, triangles, right shoulder, with plateaus and gaps between them
        cuts = sorted(round(lo + (hi - lo) * rng.random(), 3) for _ in range(2 * k))
        terms = [f"t0 = trapezoid({lo}, {lo}, {cuts[0]}, {cuts[1]})"]
        for j in range(1, k - 1):
            a, b = cuts[2 * j - 2], cuts[2 * j + 1]
            terms.append(f"t{j} = triangle({a}, {round((a + b) / 2, 4)}, {b})")
        terms.append(f"t{k - 1} = trapezoid({cuts[-2]}, {cuts[-1]}, {hi}, {hi})")
        body = "  ".join(terms)
    return f"input x{i} [{lo}, {hi}] {{ {body} }}", names


def cell_system(rng: random.Random) -> str:
    n_in = rng.randint(2, 3)
    ins = [_input(rng, i) for i in range(n_in)]
    n_out = rng.randint(1, 2)
    outs = [[f"o{j}" for j in range(rng.randint(3, 7))] for _ in range(n_out)]
    lines = ["system s {", f"  and = {rng.choice(['min', 'min', 'prod'])}  or = max",
             "  implication = min  aggregation = max  defuzzifier = centroid", "}"]
    lines += [text for text, _ in ins]
    for j, terms in enumerate(outs):
        shape = rng.choice(["triangle", "triangle", "trapezoid"])
        lines.append(f"output y{j} [-1, 1] {{ {' '.join(terms)} = partition({shape}) }}")
    rules = []
    cells = [[]]  # every combination of input terms, a random share of them as rules
    for _, names in ins:
        cells = [c + [t] for c in cells for t in names]
    for cell in cells:
        if rng.random() < 0.6:
            lits = [f"x{i} is {t}" for i, t in enumerate(cell) if rng.random() < 0.9] or \
                [f"x0 is {cell[0]}"]
            then = ", ".join(f"y{j} is {rng.choice(outs[j])}" for j in range(n_out))
            rules.append(f"  if {' and '.join(lits)} then {then}")
    for _ in range(rng.randint(0, 3)):  # rules outside the mask loop
        a, b = rng.randrange(n_in), rng.randrange(n_in)
        ta, tb = rng.choice(ins[a][1]), rng.choice(ins[b][1])
        lit = rng.choice([f"x{a} is not {ta}", f"x{a} is very {ta}",
                          f"(x{a} is {ta} or x{b} is {tb})"])
        weight = f" weight {rng.choice([0.5, 0.25])}" if rng.random() < 0.3 else ""
        then = ", ".join(f"y{j} is {rng.choice(outs[j])}" for j in range(n_out))
        rules.append(f"  if {lit} and x{b} is {tb} then {then}{weight}")
    lines.append("rules {\n" + "\n".join(rules) + "\n}")
    return "\n".join(lines) + "\n"


def _draw(seed: int) -> list[tuple[str, fuzzydsl.System]]:
    rng = random.Random(seed)
    found: list[tuple[str, fuzzydsl.System]] = []
    while len(found) < N_SYSTEMS:
        text = cell_system(rng)
        try:
            system = fuzzydsl.loads(text)
        except FuzzyError:  # a draw the linter refuses
            continue
        if _Gen(system, "double", "exact").plan_sparse(force=True):
            found.append((text, system))
    return found


def test_per_cell_closed_form_agrees_with_the_dense_c_bit_for_bit(tmp_path) -> None:
    systems = _draw(19)
    jobs = []
    for k, (_, system) in enumerate(systems):
        for real in ("double", "float"):
            for dense in (False, True):
                files = generate_c(system, float_type=real, firing="dense" if dense else "sparse")
                jobs.append((k, real, dense, files, tmp_path / f"s{k}-{real}-{int(dense)}"))
    sources = [files[next(n for n in files if n.endswith(".c"))]
               for _, _, dense, files, _ in jobs if not dense]
    # the forms under test were drawn: cell lists, the straight-line branch of long lists, and
    # slot degrees beside the fz_trap_t loop
    assert sum("_cell[" in s for s in sources) >= len(sources) // 2, "no per-cell closed form"
    assert any("_big[" in s for s in sources), "no cell took the straight-line branch"
    assert sum("fz_sp" in s for s in sources) >= len(sources) // 2, "no slot degrees"
    assert any("fz_crisp[cell]" in s for s in sources), "no crisp-cell lookup"
    assert any("fz_rl[" in s for s in sources), "no per-cell rule lists"
    assert any("fz_rlong[cell]" in s for s in sources), "no cell kept the mask loop"
    with ThreadPoolExecutor(max_workers=2) as pool:
        built = list(pool.map(lambda j: _build(j[3], j[4]), jobs))
    libs = {(k, real, dense): b for (k, real, dense, _, _), b in zip(jobs, built)}
    rng = np.random.default_rng(19)
    for k, (text, system) in enumerate(systems):
        X = _points(system, rng)
        n_out = len(system.outputs)
        for real in ("double", "float"):
            got = _run(*libs[(k, real, False)], X, real, n_out)
            want = _run(*libs[(k, real, True)], X, real, n_out)
            same = (got == want) | (np.isnan(got) & np.isnan(want))
            assert same.all(), (f"sparse and dense {real} C differ at "
                                f"{X[np.nonzero(~same.all(axis=1))[0][0]]}:\n{text}")
        engine = system.evaluate({v.name: X[:, i] for i, v in enumerate(system.inputs)})
        got = _run(*libs[(k, "double", False)], X, "double", n_out)
        # a subnormal coordinate beside a foot at 0 gives subnormal strengths, where the
        # engine's area underflows and its output falls back (a known engine limitation on
        # every path, tests/test_engine_sparse.py): those points are left to the C-C check
        ok = ~np.any((X != 0) & (np.abs(X) < 1e-300), axis=1)
        for j, v in enumerate(system.outputs):
            err = np.where(ok, np.abs(got[:, j] - engine[v.name]), 0.0) / (v.high - v.low)
            assert err.max() <= 1e-9, f"{err.max():.3g} of the range at {X[np.argmax(err)]}:\n{text}"


def test_degree_one_slots_hold_on_ranges_far_from_zero(tmp_path) -> None:
    """A term whose degree is 1 on a whole segment is written (x - p)/1 with p below the
    segment: on a float range reaching -1e35 a fixed p = -1e30 would give x - p < 0 there
    (degree 0); p is checked in the target type, so sparse and dense agree bit for bit."""
    system = fuzzydsl.loads(
        "system s { and = min  or = max  implication = min  aggregation = max }\n"
        "input x0 [-1e35, 1e35] { a b c = partition(trapezoid) }\n"
        "input x1 [-1e6, -9e5] { a b c = partition(trapezoid) }\n"
        "output y [-1, 1] { p q r = partition(triangle) }\n"
        "rules {\n  if x0 is a and x1 is a then y is p\n  if x0 is b and x1 is b then y is q\n"
        "  if x0 is c then y is r\n  if x1 is c and x0 is a then y is q\n}\n")
    X = _points(system, np.random.default_rng(3))
    for real in ("float", "double"):
        files = generate_c(system, float_type=real, firing="sparse")
        assert "fz_sp" in files["s.c"]  # the slot form was taken
        got = _run(*_build(files, tmp_path / f"sparse-{real}"), X, real, 1)
        want = _run(*_build(generate_c(system, float_type=real, firing="dense"),
                            tmp_path / f"dense-{real}"), X, real, 1)
        assert (got == want).all(), f"{real}: {X[np.nonzero(got[:, 0] != want[:, 0])[0][0]]}"
