"""The engine's fast batch paths against its general ones, on random systems, bit for bit.

``engine/sparse.py`` (the candidate rules of a rule grid over partition-like inputs) and
``ExactPairwise``'s in-place clipping (``one_band``) claim the same doubles as the dense firing,
levels and gathers: every output value and every fallback flag must be equal (``==``: the fast
paths may differ from the general ones only in the sign of a zero strength, which no output
sees). The systems are random: partitions of triangles/trapezoids with random breakpoints (and
some inputs that are not partitions, where the fast path must stand down), random grids of
rules with missing cells, min or prod, outputs of random terms, every aggregation the exact and
sampled defuzzifiers take; the points include every breakpoint, where the candidates change.
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import fuzzydsl
from fuzzydsl.defuzz.pairwise import ExactPairwise
from fuzzydsl.engine import Engine
from fuzzydsl.engine.sparse import SparseFiring

NAMES = "ABCDEFG"


@st.composite
def variable(draw: st.DrawFn, kind: str, name: str, partition: bool) -> tuple[str, list[float]]:
    """An input/output block and its breakpoints; ``partition``: each term overlaps at most its
    neighbours (else random overlapping triangles)."""
    lo = draw(st.sampled_from([-1.0, 0.0, -3.5, 10.0]))
    hi = lo + draw(st.sampled_from([1.0, 2.0, 0.7, 100.0]))
    n = draw(st.integers(2, 6))
    cuts = sorted(draw(st.lists(st.integers(1, 999), min_size=2 * n, max_size=2 * n, unique=True)))
    xs = [lo + (hi - lo) * c / 1000.0 for c in cuts]
    terms = []
    if partition:
        # term p is 1 on [b_p, c_p] (consecutive cuts) and 0 outside (c_{p−1}, b_{p+1}), so term
        # p + 2 starts where term p + 1's plateau ends, after term p has ended
        plateaus = [(xs[2 * p], xs[2 * p + 1]) for p in range(n)]
        for p, (b, c) in enumerate(plateaus):
            a = plateaus[p - 1][1] if p > 0 else (lo if draw(st.booleans()) else b)
            d = plateaus[p + 1][0] if p + 1 < n else (hi if draw(st.booleans()) else c)
            if draw(st.booleans()):
                terms.append(f"T{p} = triangle({a!r}, {b!r}, {d!r})")
            else:
                terms.append(f"T{p} = trapezoid({a!r}, {b!r}, {c!r}, {d!r})")
    else:
        for p in range(n):
            a, b, c = sorted(draw(st.lists(st.sampled_from(xs), min_size=3, max_size=3,
                                                unique=True)))
            terms.append(f"T{p} = triangle({a!r}, {b!r}, {c!r})")
    extra = f" default {lo!r}" if kind == "output" and draw(st.booleans()) else ""
    body = "\n    ".join(terms)
    return f"{kind} {name} [{lo!r}, {hi!r}]{extra} {{\n    {body}\n}}\n", [lo, hi, *xs]


@st.composite
def systems(draw: st.DrawFn) -> tuple[str, list[list[float]], bool]:
    """(source, each input's breakpoints, every input a partition)."""
    n_in = draw(st.integers(1, 3))
    n_out = draw(st.integers(1, 2))
    parts = [draw(st.booleans()) or draw(st.booleans()) for _ in range(n_in)]
    ins = [draw(variable("input", f"x{i}", parts[i])) for i in range(n_in)]
    outs = [draw(variable("output", f"y{j}", draw(st.booleans()))) for j in range(n_out)]
    and_ = draw(st.sampled_from(["min", "prod"]))
    imp = draw(st.sampled_from(["min", "prod"]))
    agg = draw(st.sampled_from(["max", "sum", "probor"]))
    defuzz = draw(st.sampled_from(["centroid", "centroid", "bisector", "mom"]))
    n_terms_in = [src.count(" = ") for src, _ in ins]
    n_terms_out = [src.count(" = ") for src, _ in outs]
    rules = []
    for combo in np.ndindex(*n_terms_in):
        if draw(st.integers(0, 9)) == 0:
            continue  # a missing cell
        ante = " and ".join(f"x{i} is T{t}" for i, t in enumerate(combo))
        cons = ", ".join(f"y{j} is T{draw(st.integers(0, n_terms_out[j] - 1))}"
                         for j in range(n_out))
        rules.append(f"    if {ante} then {cons}")
    if not rules:
        rules.append("    if " + " and ".join(f"x{i} is T0" for i in range(n_in)) + " then " +
                     ", ".join(f"y{j} is T0" for j in range(n_out)))
    head = (f"system s {{\n    and = {and_}\n    implication = {imp}\n    aggregation = {agg}\n"
            f"    defuzzifier = {defuzz}\n    out_of_range = clamp\n}}\n")
    src = head + "".join(s for s, _ in ins) + "".join(s for s, _ in outs)
    src += "rules {\n" + "\n".join(rules) + "\n}\n"
    return src, [bp for _, bp in ins], all(parts)


def general(system: fuzzydsl.System) -> Engine:
    """The engine with its fast paths switched off: the dense firing and the pairwise gathers."""
    eng = Engine(system)
    eng._sparse = None
    eng._sparse_point = False
    for plan in eng.outputs:
        if isinstance(getattr(plan, "exact_form", None), ExactPairwise):
            plan.exact_form.one_band = False
    return eng


def points(breaks: list[list[float]], seed: int, n: int = 3000) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    out = {}
    for i, bp in enumerate(breaks):
        lo, hi = bp[0], bp[1]
        x = rng.uniform(lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo), n)
        exact = np.array(bp)
        near = np.concatenate([exact, np.nextafter(exact, -np.inf), np.nextafter(exact, np.inf)])
        x[:len(near)] = rng.permutation(near) if i % 2 else near
        out[f"x{i}"] = x
    return out


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(systems(), st.integers(0, 1000))
def test_fast_paths_equal_the_general_ones(case: tuple[str, list[list[float]], bool],
                                           seed: int) -> None:
    src, breaks, partition = case
    system = fuzzydsl.loads(src)
    fast, ref = Engine(system), general(system)
    if partition:  # a full or partial grid of and-rules over partitions: the fast path runs
        assert fast._sparse is not None, src
        if "centroid" in src and "aggregation = max" in src and "implication = min" in src:
            outs = [p for p in fast.outputs if type(p.exact_form).__name__ == "ExactPairwise"]
            assert fast._sparse_point == (len(outs) == len(fast.outputs)), src
    p = points(breaks, seed)
    got, want = fast.evaluate(p, firing=False), ref.evaluate(p, firing=False)
    for name in want:
        assert np.array_equal(got[name], want[name]), (name, src)
        assert np.array_equal(got.fallback[name], want.fallback[name]), (name, src)
    # a smaller batch agrees with the big one
    half = {k: v[:1000] for k, v in p.items()}
    small = fast.evaluate(half)
    for name in want:
        assert np.array_equal(small[name], want[name][:1000]), (name, src)
    # one point at a time (the sparse one-point path in floats where it applies, against the
    # general one-point path), the breakpoints first
    for k in range(0, 120, 3):
        one = {name: float(v[k]) for name, v in p.items()}
        got1, want1 = fast.evaluate(one), ref.evaluate(one)
        assert got1 == want1 and got1.fallback == want1.fallback, (one, src)
        if fast._sparse_point:  # the same doubles as the batch (not promised by every path)
            assert got1 == {name: float(want[name][k]) for name in want}, (one, src)


def test_not_a_partition_or_not_a_grid_stands_down() -> None:
    """Where three terms overlap, or a rule is no and of every input's plain term, the candidate
    rules would miss some that fire: no fast path."""
    base = ("system s { and = min }\ninput x [0, 1] { A = triangle(0, 0.2, 0.6)\n"
            " B = triangle(0.1, 0.5, 0.9)\n C = triangle(0.4, 0.8, 1) }\n"
            "input z [0, 1] { P Q = partition(triangle) }\n"
            "output y [0, 1] { L H = partition(triangle) }\nrules {\n")
    overlapping = base + "  if x is A and z is P then y is L\n  if x is C and z is Q then y is H\n}"
    assert SparseFiring.build(Engine(fuzzydsl.loads(overlapping)).ir,
                              Engine(fuzzydsl.loads(overlapping)).inputs) is None
    part = base.replace("A = triangle(0, 0.2, 0.6)\n B = triangle(0.1, 0.5, 0.9)\n"
                        " C = triangle(0.4, 0.8, 1)", "A B C = partition(triangle)")
    grid = part + "  if x is A and z is P then y is L\n  if x is C and z is Q then y is H\n}"
    assert Engine(fuzzydsl.loads(grid))._sparse is not None
    for rule in ("if x is A then y is L", "if x is A or z is P then y is L",
                 "if x is very A and z is P then y is L", "if x is A and z is P then y is L with 0.5"):
        src = part + f"  {rule}\n  if x is C and z is Q then y is H\n}}"
        assert Engine(fuzzydsl.loads(src))._sparse is None, rule


def test_table1_fast_path_runs_and_agrees() -> None:
    system = fuzzydsl.load("rules/fuzzy_pi.fz")
    fast, ref = Engine(system, resolution="exact"), general(system)
    assert fast._sparse is not None
    assert all(p.exact_form.one_band for p in fast.outputs)
    rng = np.random.default_rng(5)
    p = {"e": rng.uniform(-1.2, 1.2, 20000), "ed": rng.uniform(-1.2, 1.2, 20000)}
    p["e"][:7] = p["ed"][7:14] = np.linspace(-1, 1, 7)  # the peaks: one term is 1, its
    got, want = fast.evaluate(p), ref.evaluate(p)            # neighbours exactly 0
    for name in want:
        assert np.array_equal(got[name], want[name])


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False), min_size=1,
                max_size=9),
       st.lists(st.floats(allow_nan=False), max_size=50), st.integers(0, 3))
def test_foot_counter_equals_a_binary_search(feet: list[float], xs: list[float],
                                             twins: int) -> None:
    """The grid count of feet below x is searchsorted's, for any sorted feet (repeated ones,
    ones an ulp apart) at any x (the feet themselves, their neighbours, ±inf, huge values)."""
    from fuzzydsl.defuzz import Workspace
    from fuzzydsl.engine.sparse import FootCounter

    A = np.sort(np.array(feet + [np.nextafter(feet[0], np.inf)] * twins))
    x = np.concatenate([np.array(xs, dtype=float), A, np.nextafter(A, -np.inf),
                        np.nextafter(A, np.inf)])
    out = np.empty(x.shape, dtype=np.intp)
    FootCounter(A)(x, out, Workspace())
    assert np.array_equal(out, np.searchsorted(A, x, side="left"))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(systems(), st.integers(0, 1000))
def test_fast_paths_against_the_exact_reference(case: tuple[str, list[list[float]], bool],
                                                seed: int) -> None:
    """The sparse batch and one-point paths against the independent exact reference
    (tests/fuzz/reference), with check_engine's tolerance (1e-9 of the output's scale). The
    differential corpus checks with ``firing=True``, which takes the dense path: this is where
    the sparse one is compared with something that shares no code with it."""
    from tests.fuzz.reference import Reference

    src, breaks, _ = case
    src = src.replace("bisector", "centroid").replace("mom", "centroid")
    system = fuzzydsl.loads(src)
    fast = Engine(system)
    p = points(breaks, seed, n=60)
    ref = Reference(system)
    batch = fast.evaluate(p)
    for k in range(40):
        one = {name: float(v[k]) for name, v in p.items()}
        want = ref.evaluate(one)
        if any(0 < f < 2.0 ** -1000 for f in want.firing):
            # a known engine limitation, on every path (dense and sparse, batch and point): a
            # strength of a few subnormals makes the pairwise area underflow to 0, and the
            # output falls back although a rule fired (x0 = -5e-324 on a foot at 0): reported
            continue
        single = fast.evaluate(one)
        for o in system.outputs:
            w = want.outputs[o.name]
            scale = float(max(w.scale, abs(w.value)))
            for got, fell in ((float(batch[o.name][k]), bool(batch.fallback[o.name][k])),
                              (single[o.name], single.fallback[o.name])):
                assert abs(got - float(w.value)) <= 1e-9 * scale, (one, o.name, src)
                assert fell == (not w.fired), (one, o.name, src)
