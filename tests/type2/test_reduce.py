"""Type reduction: the four algorithms against hand-computed Karnik-Mendel results and against an
exhaustive search of every switch point (sharing no code with ``fuzzydsl.type2.reduce``)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzydsl.type2.reduce import METHODS, reduce, reduce_unsorted

METHOD_NAMES = tuple(METHODS)


def exhaustive(x: list[float], lo: list[float], hi: list[float]) -> tuple[float, float]:
    """min and max of Σxw/Σw over every switch point, sums written out term by term."""
    n = len(x)
    left, right = [], []
    for k in range(n + 1):
        wl = [hi[i] if i < k else lo[i] for i in range(n)]
        wr = [lo[i] if i < k else hi[i] for i in range(n)]
        if sum(wl) > 0:
            left.append(sum(a * b for a, b in zip(x, wl)) / sum(wl))
        if sum(wr) > 0:
            right.append(sum(a * b for a, b in zip(x, wr)) / sum(wr))
    return min(left), max(right)


@pytest.mark.parametrize("method", METHOD_NAMES)
def test_hand_computed_symmetric(method: str) -> None:
    # x = 1, 2, 3 with degrees [0.5, 1] each: hi on x=1 only gives (1 + 1 + 1.5) / 2 = 1.75
    yl, yr, ok = reduce(np.array([1.0, 2.0, 3.0]), np.full((3, 1), 0.5), np.ones((3, 1)), method)
    assert ok[0]
    assert yl[0] == pytest.approx(1.75, abs=1e-15) and yr[0] == pytest.approx(2.25, abs=1e-15)


@pytest.mark.parametrize("method", METHOD_NAMES)
def test_hand_computed_skewed(method: str) -> None:
    # x = 0..3, lo = (0, .2, .4, 0), hi = (.5, 1, 1, .5):
    # yl: hi on x=0 only: (0·.5 + 1·.2 + 2·.4) / (.5 + .2 + .4) = 1 / 1.1 = 10/11
    # yr: hi on x=3 only: (1·.2 + 2·.4 + 3·.5) / (.2 + .4 + .5) = 2.5 / 1.1 = 25/11
    lo = np.array([[0.0], [0.2], [0.4], [0.0]])
    hi = np.array([[0.5], [1.0], [1.0], [0.5]])
    yl, yr, _ = reduce(np.arange(4.0), lo, hi, method)
    assert yl[0] == pytest.approx(10 / 11, abs=1e-14)
    assert yr[0] == pytest.approx(25 / 11, abs=1e-14)


@pytest.mark.parametrize("method", METHOD_NAMES)
def test_nothing_fires(method: str) -> None:
    yl, yr, ok = reduce(np.arange(3.0), np.zeros((3, 2)), np.zeros((3, 2)), method)
    assert not ok.any() and np.isnan(yl).all() and np.isnan(yr).all()


degree = st.floats(0.0, 1.0, allow_nan=False)


@st.composite
def interval_sets(draw: st.DrawFn) -> tuple[list[float], list[float], list[float]]:
    n = draw(st.integers(1, 30))
    x = sorted(draw(st.lists(st.floats(-50, 50, allow_nan=False), min_size=n, max_size=n)))
    hi = draw(st.lists(st.one_of(st.just(0.0), degree), min_size=n, max_size=n))
    frac = draw(st.lists(st.one_of(st.just(0.0), st.just(1.0), degree), min_size=n, max_size=n))
    lo = [h * f for h, f in zip(hi, frac)]
    return x, lo, hi


def _every_method_reaches_the_exhaustive_optimum(
        case: tuple[list[float], list[float], list[float]]) -> None:
    x, lo, hi = case
    if not any(h > 0 for h in hi):
        return
    want_l, want_r = exhaustive(x, lo, hi)
    scale = max(1.0, max(abs(v) for v in x))
    for method in METHOD_NAMES:
        yl, yr, ok = reduce(np.array(x), np.array(lo)[:, None], np.array(hi)[:, None], method)
        assert ok[0]
        assert abs(yl[0] - want_l) <= 1e-12 * scale, (method, yl[0], want_l)
        assert abs(yr[0] - want_r) <= 1e-12 * scale, (method, yr[0], want_r)


@settings(max_examples=300, deadline=None)
@given(interval_sets())
def test_every_method_is_the_exhaustive_optimum(case: tuple[list[float], list[float], list[float]]) -> None:
    _every_method_reaches_the_exhaustive_optimum(case)


def test_columns_are_independent_and_unsorted_points_are_sorted() -> None:
    rng = np.random.default_rng(7)
    z = rng.uniform(-1, 1, (9, 40))
    hi = rng.uniform(0, 1, (9, 40))
    lo = hi * rng.uniform(0, 1, (9, 40))
    for method in METHOD_NAMES:
        yl, yr, ok = reduce_unsorted(z, lo, hi, method)
        for j in range(40):
            order = np.argsort(z[:, j])
            want = exhaustive(list(z[order, j]), list(lo[order, j]), list(hi[order, j]))
            assert yl[j] == pytest.approx(want[0], abs=1e-12)
            assert yr[j] == pytest.approx(want[1], abs=1e-12)


@pytest.mark.parametrize("method", METHOD_NAMES)
def test_a_tiny_far_weight_is_not_lost_in_rounding(method: str) -> None:
    # found by hypothesis: yr takes lo (0) on the first two points and hi on the last, so only
    # x = 1 has weight and yr = 1; the rounded centroid of 0.277 at −2e-274 and 2e-309 at 1 is
    # −2e-274 exactly, which stalled Karnik-Mendel one point short
    x = [-1.0, -2.1237119512082852e-274, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
    lo = [0.0] * 8
    hi = [0.0, 0.27734375, 0.0, 0.0, 0.0, 0.0, 0.0, 2.225073858507203e-309]
    want_l, want_r = exhaustive(x, lo, hi)
    yl, yr, ok = reduce(np.array(x), np.array(lo)[:, None], np.array(hi)[:, None], method)
    assert ok[0] and want_r == 1.0
    assert yl[0] == pytest.approx(want_l, abs=1e-15) and yr[0] == want_r


tiny = st.floats(0.0, 1e-300, allow_nan=False, allow_subnormal=True)


@st.composite
def extreme_interval_sets(draw: st.DrawFn) -> tuple[list[float], list[float], list[float]]:
    """Degrees and points spanning every magnitude down to subnormals: where a rounded
    centroid loses a weight that still decides the switch point."""
    n = draw(st.integers(1, 12))
    coord = st.one_of(st.floats(-50, 50, allow_nan=False), tiny, tiny.map(lambda v: -v))
    x = sorted(draw(st.lists(coord, min_size=n, max_size=n)))
    hi = draw(st.lists(st.one_of(st.just(0.0), degree, tiny), min_size=n, max_size=n))
    frac = draw(st.lists(st.one_of(st.just(0.0), st.just(1.0), degree), min_size=n, max_size=n))
    lo = [h * f for h, f in zip(hi, frac)]
    return x, lo, hi


@settings(max_examples=300, deadline=None)
@given(extreme_interval_sets())
def test_every_method_is_the_exhaustive_optimum_at_every_magnitude(
        case: tuple[list[float], list[float], list[float]]) -> None:
    _every_method_reaches_the_exhaustive_optimum(case)
