"""The exact near-tie decisions of mom/som/lom/bisector (fuzzydsl/defuzz/ties.py) against the
direct definition, on generated systems: the fast path groups samples by key, skips blocks that
provably tie, bounds sums with integers, and must give bit for bit what evaluating every near
sample in Fractions gives. (The reference below is that direct definition: each sample near
the maximum, or every sample at a near-half of the bisector, evaluated in rational arithmetic.)
"""

from __future__ import annotations

import sys
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import fuzzydsl  # noqa: E402
from fuzzydsl.defuzz import ties  # noqa: E402
from fuzzydsl.defuzz.ties import AGGREGATIONS, CLOSE, LINEAR, SUBNORMAL, TNORMS  # noqa: E402
from fuzzydsl.engine import Engine  # noqa: E402
from tests.fuzz.generate import seeded  # noqa: E402
from tests.fuzz.points import points  # noqa: E402
from tests.fuzz.spec import render  # noqa: E402

F = Fraction
ZERO = F(0)
Array = Any


class NaiveExact:
    """The direct definition: every near sample evaluated in Fractions, one by one."""

    def __init__(self, x: Array, samples: Array, shapes: list[tuple[str, tuple[float, ...]]],
                 rules: Array, rule_terms: Array, implication: str, aggregation: str,
                 defuzzifier: str) -> None:
        self.x = x
        self.samples = samples  # (T, R) term samples (doubles)
        self.shapes = shapes
        self._degree: dict[tuple[int, int], float] = {}
        self.rules = [int(r) for r in rules]
        self.terms = [int(t) for t in rule_terms]
        self.imp = TNORMS[implication]
        self.agg = AGGREGATIONS[aggregation]
        self.how = defuzzifier
        self.close = CLOSE * (len(self.rules) + 4)
        self.floor = SUBNORMAL * (len(self.rules) + 4)

    def _values(self, w: list[F], ks: Array) -> list[F]:
        """Exact μ at the samples ks for the rules' exact strengths w (0 where none fired)."""
        cache: dict[tuple[float, ...], F] = {}
        out = []
        live = [(wr, t) for wr, t in zip(w, self.terms) if wr > 0]
        for k in ks:
            key = tuple(self.degree(t, int(k)) for _, t in live)
            got = cache.get(key)
            if got is None:
                acc: F | None = None
                for (wr, _), m in zip(live, key):
                    v = self.imp(wr, F(m))
                    acc = v if acc is None else self.agg(acc, v)
                got = ZERO if acc is None else acc
                cache[key] = got
            out.append(got)
        return out

    def degree(self, t: int, k: int) -> float:
        """Term t's degree at sample k, the exact value rounded once to a double (the engine's
        (x − a)/(b − a) rounds b − a first and can be an ulp off, which decides a tie)."""
        got = self._degree.get((t, k))
        if got is None:
            shape, params = self.shapes[t]
            fn = LINEAR.get(shape)
            got = (float(self.samples[t, k]) if fn is None
                   else float(fn(F(float(self.x[k])), *(F(p) for p in params))))
            self._degree[(t, k)] = got
        return got

    def _strengths(self, firing: Array, j: int, strengths: Any) -> list[F]:
        """The rules' strengths at point j: the exact ones where the engine gives them."""
        exact = None if strengths is None else strengths(int(j), self.rules)
        return [F(float(firing[r, j])) for r in self.rules] if exact is None else exact

    def refine(self, firing: Array, mu: Array, value: Array, ok: Array,
               strengths: Any = None) -> None:
        """Overwrite value[j] where the double decision on mu[:, j] was close; firing holds
        the rules' strengths of the same points (n_rules, N), mu the aggregate (R, N)."""
        if not ok.any():
            return
        if self.how == "bisector":
            self._bisector(firing, mu, value, ok, strengths)
            return
        top = np.max(mu, axis=0)
        # relative slack for the roundings, and absolute slack for subnormals (which have none)
        near = mu >= (top * (1.0 - self.close) - self.floor)[None, :]
        for j in np.flatnonzero(ok & (np.count_nonzero(near, axis=0) >= 2)):
            ks = np.flatnonzero(near[:, j])
            w = self._strengths(firing, j, strengths)
            vals = self._values(w, ks)
            best = max(vals)
            at = ks[[v == best for v in vals]]
            if self.how == "mom":
                value[j] = float(np.sum(self.x[at])) / len(at)
            elif self.how == "som":
                value[j] = self.x[at[0]]
            else:
                value[j] = self.x[at[-1]]

    def _bisector(self, firing: Array, mu: Array, value: Array, ok: Array,
                  strengths: Any) -> None:
        cs = np.cumsum(mu, axis=0)
        total = cs[-1]
        slack = total * (self.close * mu.shape[0]) + self.floor * mu.shape[0]
        gap = np.abs(cs - 0.5 * total)
        for j in np.flatnonzero(ok & np.any(gap <= slack[None, :], axis=0)):
            w = self._strengths(firing, j, strengths)
            vals = self._values(w, np.arange(mu.shape[0]))
            whole = sum(vals, ZERO)
            run = ZERO
            for k, v in enumerate(vals):
                run += v
                if 2 * run >= whole:
                    value[j] = self.x[k]
                    break


SAMPLED = ("mom", "som", "lom", "bisector")


def _tie_systems(count: int) -> list[Any]:
    """Generated systems with a sampled output whose decision ties can mislead (not min–max)."""
    out = []
    seed = 0
    while len(out) < count and seed < 4000:
        seed += 1
        try:
            system = fuzzydsl.loads(render(seeded(seed)))
        except Exception:  # noqa: BLE001 - the generator also writes systems the loader refuses
            continue
        st = system.settings
        if any(getattr(o, "terms", None) and (o.defuzzifier or st.defuzzifier) in SAMPLED
               for o in system.outputs) and (st.implication, st.aggregation) != ("min", "max"):
            out.append((seed, system))
    return out


def _evaluate(system: Any, cols: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    with np.errstate(all="ignore"):
        return {k: np.asarray(v, dtype=float) for k, v in Engine(system).evaluate(cols).items()}


@pytest.mark.parametrize("seed, system", _tie_systems(24), ids=lambda v: str(v) if isinstance(v, int) else "")
def test_fast_tie_decisions_equal_the_direct_definition(seed: int, system: Any,
                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    pts = points(system, seed, n_random=40)
    rng = np.random.default_rng(seed)
    # inside the ranges (an input may refuse out-of-range values): ties are about the output
    cols = {v.name: np.clip(np.array([p[v.name] for p in pts]
                                     + list(rng.uniform(v.low, v.high, 300))), v.low, v.high)
            for v in system.inputs}
    fast = _evaluate(system, cols)
    monkeypatch.setattr(ties, "Exact", NaiveExact)
    slow = _evaluate(system, cols)
    for out in system.outputs:
        # a different decision moves the value by at least a sample spacing over the number of
        # maxima (range / resolution²); the same decision can differ in the last bits, as mom's
        # mean is a matrix product in the engine and a sum in the exact path
        tol = 1e-12 * (out.high - out.low)
        f, s = fast[out.name], slow[out.name]
        same = (np.abs(f - s) <= tol) | (np.isnan(f) & np.isnan(s))
        assert same.all(), (seed, out.name, np.flatnonzero(~same)[:5], f[~same][:3], s[~same][:3])


def _plateau_system(rng: np.random.Generator) -> str:
    """Overlapping trapezoids with wide plateaus (clipped levels tie exactly), every t-norm and
    t-conorm the tie module knows, coarse and fine sampling, weights down to 1e-16."""
    # min implication with a (bounded) sum is half the draws: the integer and saturation paths
    imp = rng.choice(["min"] * 6 + sorted(TNORMS))
    agg = rng.choice(["sum", "bounded_sum"] * 4 + sorted(AGGREGATIONS))
    how = rng.choice(SAMPLED)
    res = int(rng.choice([2, 3, 21, 101]))
    outs = []
    for k in range(4):
        a = float(rng.uniform(0, 0.6))
        b, c = sorted(float(v) for v in rng.uniform(a, 1, 2))
        d = min(1.0, c + float(rng.uniform(0, 0.3)))
        outs.append(f"o{k} = trapezoid({a!r}, {b!r}, {c!r}, {d!r})")
    rules = []
    antecedents = [(i, op, j) for i in range(3) for op in ("and", "or") for j in range(3)]
    for k in rng.permutation(len(antecedents))[:int(rng.integers(2, 7))]:
        i, op, j = antecedents[k]  # distinct antecedents: the loader refuses contradictions
        w = float(rng.choice([1.0, 0.5, 1e-16, float(rng.uniform(0, 1))]))
        rules.append(f"if x is i{i} {op} z is j{j} then y is o{rng.integers(4)} weight {w!r}")
    return (f"system p {{ implication = {imp}  aggregation = {agg}  defuzzifier = {how}  "
            f"resolution = {res} }}\n"
            "input x [0, 1] { i0 i1 i2 = partition(trapezoid) }\n"
            "input z [0, 1] { j0 j1 j2 = partition(triangle) }\n"
            f"output y [0, 1] default 0.5 {{ {'  '.join(outs)} }}\n"
            "rules {\n  " + "\n  ".join(rules) + "\n}\n")


@pytest.mark.parametrize("seed", range(60))
def test_fast_tie_decisions_equal_the_direct_definition_on_plateaus(
        seed: int, monkeypatch: pytest.MonkeyPatch) -> None:
    rng = np.random.default_rng(seed)
    system = fuzzydsl.loads(_plateau_system(rng))
    grid = np.linspace(0, 1, 13)
    gx, gz = np.meshgrid(grid, grid)
    cols = {"x": np.concatenate([gx.ravel(), rng.uniform(0, 1, 200)]),
            "z": np.concatenate([gz.ravel(), rng.uniform(0, 1, 200)])}
    fast = _evaluate(system, cols)["y"]
    monkeypatch.setattr(ties, "Exact", NaiveExact)
    slow = _evaluate(system, cols)["y"]
    same = (np.abs(fast - slow) <= 1e-12) | (np.isnan(fast) & np.isnan(slow))
    assert same.all(), (seed, np.flatnonzero(~same)[:5], fast[~same][:3], slow[~same][:3])
