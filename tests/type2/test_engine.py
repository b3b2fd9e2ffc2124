"""The type-2 engine against the independent reference (tests/type2/reference.py) on random
systems, against the type-1 engine where every footprint is empty, and on hand-computed cases."""

from __future__ import annotations

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.engine import Engine
from fuzzydsl.parser import parse
from fuzzydsl.printer import to_fz
from fuzzydsl.type2.engine import Type2Engine

from . import reference
from .systems import random_system

SEEDS = range(40)


@pytest.mark.parametrize("seed", SEEDS)
def test_random_systems_match_the_reference(seed: int) -> None:
    rng = np.random.default_rng(seed)
    system = parse(random_system(rng))
    engine = system.engine
    assert isinstance(engine, Type2Engine)
    points = {v.name: rng.uniform(v.low - 0.1, v.high + 0.1, 25) for v in system.inputs}
    with pytest.warns(fuzzydsl.FuzzyRangeWarning) if _outside(system, points) else _nothing():
        got = engine.interval(points)
        values = engine.evaluate(points)
    for k in range(25):
        want = reference.evaluate(system, {n: float(a[k]) for n, a in points.items()})
        for out in system.outputs:
            span = out.high - out.low
            w = want[out.name]
            if w is None:
                assert not got[out.name].fired[k]
                fb = out.default if out.default is not None else 0.5 * (out.low + out.high)
                assert values[out.name][k] == fb
                continue
            assert got[out.name].fired[k]
            assert abs(got[out.name].yl[k] - w[0]) <= 1e-9 * span
            assert abs(got[out.name].yr[k] - w[1]) <= 1e-9 * span
            assert abs(values[out.name][k] - 0.5 * (w[0] + w[1])) <= 1e-9 * span


@pytest.mark.parametrize("seed", range(15))
def test_random_systems_print_and_read_back(seed: int) -> None:
    system = parse(random_system(np.random.default_rng(seed)))
    assert parse(to_fz(system)) == system


def test_empty_footprints_are_the_type1_sampled_centroid() -> None:
    text = """
    system s { resolution = 201 }
    input x [0, 10] { lo = trapezoid(0, 0, 3, 6, lower_scale=1)  hi = triangle(3, 7, 10) }
    output y [0, 1] { a = triangle(0, 0.2, 0.6)  b = gaussian(0.7, 0.1) }
    rules { if x is lo then y is a
            if x is hi then y is b
            if x is not hi then y is b weight 0.3 }
    """
    two = fuzzydsl.loads(text)
    one = fuzzydsl.loads(text.replace(", lower_scale=1", ""))
    xs = {"x": np.linspace(0, 10, 301)}
    got = two.evaluate(xs)["y"]
    assert np.max(np.abs(got - Engine(one).evaluate(xs)["y"])) <= 1e-12


def test_sugeno_by_hand() -> None:
    # at x = 0.5 both terms are 1 above; below 1/3 and 0.2. Weights 0.6 and 0.5 make the firing
    # intervals [0.2, 0.6] (z = 0) and [0.1, 0.5] (z = 1): yl = 0.1 / 0.7, yr = 0.5 / 0.7.
    system = fuzzydsl.loads("""
    system s { }
    input x [0, 1] { A = triangle(-1, 0.5, 2, lower_scale=0.3333333333333333)
                     B = triangle(-1, 0.5, 2, lower_scale=0.2) }
    output z [0, 1] { zero = constant(0)  one = constant(1) }
    rules { if x is A then z is zero weight 0.6
            if x is B then z is one weight 0.5 }
    """)
    i = system.engine.interval({"x": 0.5})["z"]
    assert i.yl[0] == pytest.approx(1 / 7, abs=1e-12) and i.yr[0] == pytest.approx(5 / 7, abs=1e-12)
    assert system.evaluate({"x": 0.5})["z"] == pytest.approx(3 / 7, abs=1e-12)


def test_lag_moves_a_triangles_feet_as_matlab_describes() -> None:
    # LowerLag 0.3, LowerScale 0.8 on trimf [5 7 9] (MATLAB's evalmf example): the lower MF is
    # 0.8 · trimf [5.6 7 8.4], zero until the upper MF reaches 0.3
    from fuzzydsl.membership import triangle
    from fuzzydsl.type2.fou import lower_mu

    term = fuzzydsl.loads("""system s {}
        input x [0, 10] { t = trimf(5, 7, 9, lower_lag=0.3, lower_scale=0.8) }
        output y [0, 1] { a = triangle(0, 0.5, 1) }
        rules { if x is t then y is a }""").inputs[0].terms[0]
    x = np.linspace(0, 10, 1001)
    assert np.max(np.abs(lower_mu(term, x) - 0.8 * triangle(x, 5.6, 7, 8.4))) <= 1e-12


def test_the_type1_engine_refuses_a_type2_system_located() -> None:
    system = fuzzydsl.loads("system s {}\ninput x [0, 1] {\n  t = triangle(0, 0.5, 1, lower_scale=0.5)\n}\n"
                            "output y [0, 1] { a = triangle(0, 0.5, 1) }\nrules { if x is t then y is a }")
    with pytest.raises(fuzzydsl.FuzzyValueError) as err:
        Engine(system)
    assert err.value.span is not None and err.value.span.line == 3
    assert "type-2" in str(err.value)


def _outside(system: fuzzydsl.System, points: dict[str, np.ndarray]) -> bool:
    return any(np.any((points[v.name] < v.low) | (points[v.name] > v.high)) for v in system.inputs)


class _nothing:
    def __enter__(self) -> None:
        return None

    def __exit__(self, *exc: object) -> None:
        return None
