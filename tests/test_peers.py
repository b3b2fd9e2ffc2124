"""Our engine against pyfuzzylite 8.0.6 and scikit-fuzzy 0.5.0, from stored reference data.

The peers need numpy < 2, so they never run here: ``peers/regenerate.sh`` exports every system in
tests/systems and rules/ as FLL (``fuzzydsl.interop.fll``), draws seeded points (2000 inside the
ranges, the four range ends, 40 beyond them), evaluates them in the isolated peers venv and stores
the outputs in tests/reference/<system>.npz. This file only reads those.

Comparisons, each with the tolerance it can honestly promise (``range`` = the output's width):

like      Our sampled mode on fuzzylite's own grid, ``Engine(resolution=N, grid="midpoint")``,
          against pyfuzzylite at the same N (100, or the system's own resolution). Same samples,
          same sums:
          - centroid, mom, som, lom: 1e-9·range. Only rounding differs (our triangles are
            evaluated as clipped trapezoids, max_r I(w_r, μ) is computed as I(max_r w_r, μ)).
          - bisector: ours is MATLAB's rule (the first sample whose running sum reaches half
            the total), fuzzylite's the mean of the samples whose running sum is closest to half
            (all of them when there are ties). Those are the samples just below or just above
            the crossing, together with the run of equal sums each belongs to: where the
            half-area point falls in a run of zeros between two parts of the set, fuzzylite
            answers the middle of the run, we its end (s13_sampled's 'gap' output). So
            fuzzylite's value lies in [x_L, x_R], x_L the first sample whose running sum equals
            the sum just before our sample, x_R the last whose sum equals ours, computed on our
            own aggregate (``Engine.sampled_aggregate``); plus one cell and 1e-9·range for
            rounding at the crossing.
exact     Our closed-form centroid (piecewise-linear terms, min/prod, max/sum) against pyfuzzylite
          at resolution 10 000. The midpoint rule is exact on every cell where the aggregate is
          linear; a cell holding a kink errs by at most h²·|Δslope|/8 (h = range/10⁴), i.e. ~1e-9
          of the range per kink for the slopes here; summed over the kinks and divided by the
          area this stays below 1e-6·range (measured: max 2.3e-7·range, at a point whose only
          rule fires at 0.006: the error grows as the cut level, hence the area, shrinks).
sugeno    Weighted average / weighted sum: no integration on either side, 1e-9·(1 + |value|).
skfuzzy   scikit-fuzzy integrates the polyline through its universe samples exactly; its universe
          (2001 points plus every breakpoint) misses only the kinks where a clipped term meets its
          cut level, an O(h²) error with h = range/2000, 25 times fuzzylite's at 10 000 cells:
          4e-6·range for the exact centroid (measured: max 9e-7·range, on angular_pi, whose
          steep narrow terms give the largest slope changes). For bisector/mom/som/lom
          we use our sampled mode on the same 2001-point linspace (which its universe contains),
          tolerance two of its steps, 2·range/2000: the breakpoints it adds move its maxima and
          its bisector (interpolated inside a cell) by less than a step each.
fired     Where fuzzylite says no rule fired for an output (every activation degree 0), ours must
          fall back to the declared default exactly; where fuzzylite gives NaN (0/0) likewise.
          Our ``fallback`` flag must agree with fuzzylite's "nothing fired" point for point.
"""

from __future__ import annotations

import json
from functools import lru_cache
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.model import System
from fuzzydsl.type2.fou import is_type2

ROOT = Path(__file__).resolve().parents[1]
REF = ROOT / "tests" / "reference"
MANIFEST = json.loads((REF / "manifest.json").read_text())["systems"]

FINE = 10_000  # the 'fine' variant's resolution (peers/export.py)
SK_UNIVERSE = 2001  # scikit-fuzzy's linspace part (peers/make_reference.py)
EXACT_TOL = 1e-6
SK_EXACT_TOL = 4e-6
LIKE_TOL = 1e-9


@lru_cache(maxsize=None)
def system(name: str) -> System:
    entry = _entry(name)
    return fuzzydsl.load(ROOT / entry["source"])


def _entry(name: str) -> dict[str, Any]:
    return next(e for e in MANIFEST if e["name"] == name)


@lru_cache(maxsize=None)
def data(name: str) -> dict[str, np.ndarray]:
    with np.load(REF / _entry(name)["data"]) as z:
        return {k: z[k] for k in z.files}


@lru_cache(maxsize=None)
def stale(name: str) -> bool:
    """The stored FLL is not what the exporter writes for the system today (someone edited the
    .fz, or the parser's partitions): its reference numbers no longer describe this system."""
    from fuzzydsl.interop.fll import to_fll

    e = _entry(name)
    return to_fll(system(name), resolution=e["variants"].get("fine")) != \
        (REF / e["fll"]).read_text(encoding="utf-8")


def fresh(name: str) -> None:
    if stale(name):
        pytest.skip(f"{name}: reference is stale (see test_reference_is_fresh); run "
                    "bash peers/regenerate.sh")


def inputs(name: str) -> dict[str, np.ndarray]:
    d = data(name)
    return {v.name: d[f"in:{v.name}"] for v in system(name).inputs}


@lru_cache(maxsize=None)
def ours(name: str, resolution: int | None = None, grid: str = "linspace") -> Any:
    from fuzzydsl.engine import Engine

    return Engine(system(name), resolution=resolution, grid=grid).evaluate(inputs(name),
                                                                           firing=True)


def expected(name: str, out: str, key: str) -> np.ndarray:
    """The peer's output with 'no rule fired' (or its NaN) replaced by our declared default."""
    d = data(name)
    raw = d[key]
    var = system(name).output(out)
    default = var.default if var.default is not None else 0.5 * (var.low + var.high)
    return np.where(~d[f"fired:{out}"] | np.isnan(raw), default, raw)


def assert_close(name: str, out: str, got: np.ndarray, want: np.ndarray, tol: float,
                 what: str) -> None:
    err = np.abs(got - want)
    bad = np.nonzero(~(err <= tol))[0]
    if len(bad):
        pts = inputs(name)
        worst = bad[np.argsort(-err[bad])][:5]
        lines = [f"{what}: {name}.{out}: {len(bad)} of {len(err)} points differ by more than "
                 f"{tol:.3g} (max {err[bad].max():.3g})"]
        for k in worst:
            at = ", ".join(f"{n}={v[k]!r}" for n, v in pts.items())
            lines.append(f"  at {at}: ours {got[k]!r}, theirs {want[k]!r}")
        pytest.fail("\n".join(lines))


def _cases(kind: str) -> list[Any]:
    """(system, output, ...) parameter sets for one comparison kind."""
    from fuzzydsl.ir import exact_obstacle

    cases = []
    for e in MANIFEST:
        s = fuzzydsl.load(ROOT / e["source"])
        for o in s.outputs:
            defuzz = s.defuzzifier_of(o)
            case_id = f"{s.name}.{o.name}:{defuzz}"
            if kind == "sugeno" and o.is_sugeno:
                cases.append(pytest.param(s.name, o.name, id=case_id))
            if o.is_sugeno:
                continue
            if kind == "like":
                for tag, res in e["variants"].items():
                    if tag == "fine":
                        continue
                    n = res if res is not None else s.resolution_of(o)
                    cases.append(pytest.param(s.name, o.name, tag, n, defuzz,
                                              id=f"{case_id}@{n}"))
            if kind == "exact" and "fine" in e["variants"] and exact_obstacle(s, o) is None \
                    and not isinstance(s.resolution_of(o), int):
                cases.append(pytest.param(s.name, o.name, id=case_id))
            if kind == "skfuzzy" and e["skfuzzy"]:
                exact = exact_obstacle(s, o) is None and not isinstance(s.resolution_of(o), int)
                cases.append(pytest.param(s.name, o.name, exact, id=case_id))
    return cases


@pytest.mark.parametrize("name,out,tag,n,defuzz", _cases("like"))
def test_like_with_like_fuzzylite(name: str, out: str, tag: str, n: int, defuzz: str) -> None:
    fresh(name)
    var = system(name).output(out)
    width = var.high - var.low
    got = ours(name, n, "midpoint")[out]
    want = expected(name, out, f"fll:{tag}:{out}")
    if defuzz == "bisector":
        lo, hi = bisector_interval(name, out, n)
        slack = width / n + LIKE_TOL * width
        fired = ~np.asarray(ours(name, n, "midpoint").fallback[out])
        # where fuzzylite lies in the interval, compare with that point; elsewhere with ours
        want = np.where(fired & (want >= lo - slack) & (want <= hi + slack), got, want)
        assert_close(name, out, got, want, 0.0, f"bisector interval, resolution {n}")
        return
    assert_close(name, out, got, want, LIKE_TOL * width, f"midpoint grid, resolution {n}")


def bisector_interval(name: str, out: str, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(x_L, x_R) per point: the samples from the start of the run of equal running sums just
    before our bisector sample to the end of the run ours is in (see the module docstring)."""
    from fuzzydsl.engine import Engine

    x, mu = Engine(system(name), resolution=n, grid="midpoint").sampled_aggregate(inputs(name),
                                                                                  out)
    cs = np.cumsum(mu, axis=0)
    k0 = np.argmax(cs >= 0.5 * cs[-1], axis=0)  # ours (MATLAB's rule), as defuzz.bisector
    cols = np.arange(cs.shape[1])
    before = cs[np.maximum(k0 - 1, 0), cols]
    at = cs[k0, cols]
    rows = np.arange(cs.shape[0])[:, None]
    first = np.argmax((cs == before) | (rows >= k0), axis=0)  # start of the run before k0
    last = cs.shape[0] - 1 - np.argmax((cs == at)[::-1], axis=0)  # end of the run at k0
    first = np.where(k0 > 0, first, k0)
    return x[first], x[last]


def test_bisector_cross_check_reaches_runs_of_zeros() -> None:
    """The interval is not vacuous: s13_sampled's 'gap' output has points where fuzzylite's
    bisector is far (> 0.1 of the range) from ours, all inside the run of zeros of our set."""
    name, out, n = "s13_sampled", "gap", system("s13_sampled").resolution_of(
        system("s13_sampled").output("gap"))
    fresh(name)
    got = ours(name, n, "midpoint")[out]
    want = expected(name, out, f"fll:own:{out}")
    far = np.abs(got - want) > 0.1
    assert far.sum() >= 100
    lo, hi = bisector_interval(name, out, n)
    assert np.all((want[far] >= lo[far]) & (want[far] <= hi[far]))


@pytest.mark.parametrize("name,out", _cases("exact"))
def test_exact_centroid_vs_fine_fuzzylite(name: str, out: str) -> None:
    fresh(name)
    var = system(name).output(out)
    got = ours(name)[out]
    assert_close(name, out, got, expected(name, out, f"fll:fine:{out}"),
                 EXACT_TOL * (var.high - var.low), f"exact centroid vs resolution {FINE}")


@pytest.mark.parametrize("name,out", _cases("sugeno"))
def test_sugeno_vs_fuzzylite(name: str, out: str) -> None:
    fresh(name)
    want = expected(name, out, f"fll:own:{out}")
    got = ours(name)[out]
    err = np.abs(got - want) / (1.0 + np.abs(want))
    assert_close(name, out, err, np.zeros_like(err), LIKE_TOL, "Takagi-Sugeno (relative)")


@pytest.mark.parametrize("name,out,exact", _cases("skfuzzy"))
def test_vs_skfuzzy(name: str, out: str, exact: bool) -> None:
    fresh(name)
    var = system(name).output(out)
    width = var.high - var.low
    d = data(name)
    sk = d[f"skfuzzy:{out}"]
    have = ~np.isnan(sk)  # scikit-fuzzy was asked only where every output had a firing rule
    assert have.sum() >= min(200, _entry(name)["skfuzzy_points"]), "too few scikit-fuzzy points"
    if exact:
        got, tol = ours(name)[out], SK_EXACT_TOL * width
    else:
        got, tol = ours(name, SK_UNIVERSE)[out], 2 * width / (SK_UNIVERSE - 1)
    assert_close(name, out, got[have], sk[have], tol, "scikit-fuzzy")


@pytest.mark.parametrize("name", [e["name"] for e in MANIFEST])
def test_fallback_where_fuzzylite_fires_nothing(name: str) -> None:
    fresh(name)
    d = data(name)
    ev = ours(name)
    for o in system(name).outputs:
        fired = d[f"fired:{o.name}"]
        flagged = np.asarray(ev.fallback[o.name])
        disagree = np.nonzero(flagged == fired)[0]  # fallback must be exactly "nothing fired"
        if len(disagree):
            k = disagree[0]
            at = ", ".join(f"{n}={v[k]!r}" for n, v in inputs(name).items())
            pytest.fail(f"{name}.{o.name}: {len(disagree)} points where our fallback flag "
                        f"disagrees with fuzzylite's 'no rule fired'; first at {at}: fuzzylite "
                        f"fired={bool(fired[k])}, ours fallback={bool(flagged[k])}")
        default = o.default if o.default is not None else 0.5 * (o.low + o.high)
        assert np.all(np.asarray(ev[o.name])[~fired] == default)


def test_reference_covers_every_system_and_stays_small() -> None:
    names = {e["name"] for e in MANIFEST}
    files = sorted((ROOT / "tests" / "systems").glob("*.fz")) + sorted((ROOT / "rules").glob("*.fz"))
    systems = [fuzzydsl.load(p) for p in files]
    # fuzzylite has no type-2 systems: peers/export.py leaves them out (tests/type2/ checks them)
    assert {s.name for s in systems if not is_type2(s)} <= names, "run peers/regenerate.sh"
    total = sum(p.stat().st_size for p in REF.iterdir())
    assert total < 4_000_000, f"tests/reference is {total / 1e6:.1f} MB"


def test_reference_is_fresh() -> None:
    """Every stored FLL is what the exporter writes today; the comparisons above skip a stale
    system rather than report numbers that describe an older version of it."""
    old = [e["name"] for e in MANIFEST if stale(e["name"])]
    assert not old, (f"reference data is stale for {', '.join(old)}: run 'bash "
                     "peers/regenerate.sh' (it sets up the peers venv) and commit tests/reference")


# --- the systems cover the vocabulary; the exporter refuses what FLL cannot say ---------------


def test_cross_check_systems_cover_the_vocabulary() -> None:
    """Every t-norm as 'and', every s-norm as 'or' and as aggregation, implication min and prod,
    every defuzzifier, every shape, every hedge, 'not', weights: each is compared above."""
    from fuzzydsl.membership import SHAPES
    from fuzzydsl.model import DEFUZZIFIERS, HEDGES, SNORMS, TNORMS, And, Not, Or, propositions

    systems = [system(e["name"]) for e in MANIFEST]
    used: dict[str, set[str]] = {k: set() for k in ("and", "or", "agg", "impl", "defuzz", "shape",
                                                    "hedge", "misc")}

    def walk(expr: Any, s: System) -> None:
        if isinstance(expr, Not):
            used["misc"].add("not")
            walk(expr.operand, s)
        elif isinstance(expr, (And, Or)):
            used["and" if isinstance(expr, And) else "or"].add(
                s.settings.and_ if isinstance(expr, And) else s.settings.or_)
            for op in expr.operands:
                walk(op, s)

    for s in systems:
        used["agg"].add(s.settings.aggregation)
        if any(not o.is_sugeno for o in s.outputs):
            used["impl"].add(s.settings.implication)
        used["defuzz"].update(s.defuzzifier_of(o) for o in s.outputs)
        used["shape"].update(t.shape for v in s.inputs + s.outputs for t in v.terms)
        for r in s.rules:
            walk(r.antecedent, s)
            for p in propositions(r.antecedent):
                used["hedge"].update(p.hedges)
                if p.negated:
                    used["misc"].add("is not")
            if r.weight != 1.0:
                used["misc"].add("weight")
    assert used["and"] >= set(TNORMS)
    # normalized_sum (fuzzylite's) is checked against pyfuzzylite on the random systems of
    # tests/fuzz/test_vocab.py, not in these fixed cross-check systems
    assert used["or"] >= set(SNORMS) - {"normalized_sum"}
    assert used["agg"] >= (set(SNORMS) - {"normalized_sum"}) | {"sum"}
    assert used["impl"] >= {"min", "prod"}
    assert used["defuzz"] >= set(DEFUZZIFIERS)
    # issue 16's terms (arc, binary, concave, semi_ellipse, function) are checked against
    # pyfuzzylite in tests/test_terms.py (test_pyfuzzylite_agrees_on_every_new_term), on the
    # shapes its _c_cases draw: those count as compared, the rest must be in these systems
    sys.path.insert(0, str(ROOT))
    from tests.test_terms import _c_cases

    assert used["shape"] | {shape for shape, _ in _c_cases(13)} >= set(SHAPES)
    assert used["hedge"] >= set(HEDGES)
    assert used["misc"] >= {"not", "is not", "weight"}


def test_fll_refuses_not_over_compound_without_de_morgan_duals() -> None:
    from fuzzydsl.interop.fll import FllExportError, to_fll

    text = """system t { and = min  or = probor }
    input x [0, 1] { lo = triangle(0, 0, 1)  hi = triangle(0, 1, 1) }
    output y [0, 1] default 0 { a = triangle(0, 0.5, 1) }
    rules { if not (x is lo and x is hi) then y is a }"""
    with pytest.raises(FllExportError, match="De Morgan"):
        to_fll(fuzzydsl.loads(text))
    # with min/max the negation is pushed to the leaves: not (a and b) = not a or not b
    fll = to_fll(fuzzydsl.loads(text.replace("or = probor", "or = max")))
    assert "rule: if x is not lo or x is not hi then y is a" in fll


def test_fll_refuses_names_it_would_read_as_hedges() -> None:
    from fuzzydsl.interop.fll import FllExportError, to_fll

    text = """system t {}
    input x [0, 1] { seldom = triangle(0, 0, 1) }
    output y [0, 1] { a = triangle(0, 0.5, 1) }
    rules { if x is seldom then y is a }"""
    with pytest.raises(FllExportError, match="'seldom'"):
        to_fll(fuzzydsl.loads(text))


def test_fll_carries_clamp_default_sugeno_and_weights() -> None:
    from fuzzydsl.interop.fll import to_fll

    fll = to_fll(system("s11_sugeno_constant"))
    assert "lock-range: true" in fll  # clamp
    assert "defuzzifier: WeightedAverage TakagiSugeno" in fll
    assert "defuzzifier: WeightedSum TakagiSugeno" in fll
    assert "aggregation: none" in fll  # one weight per rule, as our engine
    assert "default: -1" in fll
    assert "with 0.8" in fll
    assert "term: pos Constant 7.5" in fll
    no_default = to_fll(fuzzydsl.loads("""system t {}
    input x [0, 1] { lo = triangle(0, 0, 1) }
    output y [0, 1] { a = triangle(0, 0.5, 1) }
    rules { if x is lo then y is a }"""))
    # no default: our engine answers the middle of the range where no rule fires; so does the FLL
    assert "default: 0.5  # fuzzydsl: no default declared" in no_default
    assert "defuzzifier: Centroid 1000" in no_default
