"""MATLAB's membership function names are aliases of ours, read in MATLAB's parameter order
(gaussmf(sigma, c), gbellmf(a, b, c), sigmf(a, c), ...), checked against MATLAB's formulas as its
documentation gives them, written out here independently of fuzzydsl.membership."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import fuzzydsl
from fuzzydsl.membership import MATLAB_ALIASES, SHAPES, evaluate
from fuzzydsl.printer import to_fz

X = np.linspace(-3, 3, 241)


def sig(x, a, c):
    return 1 / (1 + np.exp(-a * (x - c)))


def smf(x, a, b):
    m = (a + b) / 2
    return np.select([x <= a, x <= m, x <= b], [0.0, 2 * ((x - a) / (b - a)) ** 2,
                                                1 - 2 * ((x - b) / (b - a)) ** 2], 1.0)


def zmf(x, a, b):
    m = (a + b) / 2
    return np.select([x <= a, x <= m, x <= b], [1.0, 1 - 2 * ((x - a) / (b - a)) ** 2,
                                                2 * ((x - b) / (b - a)) ** 2], 0.0)


MATLAB = {  # name: (formula, parameter maker from 4 sorted numbers and 2 positive ones)
    "trimf": (lambda x, a, b, c: np.maximum(np.minimum((x - a) / (b - a), (c - x) / (c - b)), 0),
              lambda s, p: (s[0], s[1], s[2])),
    "trapmf": (lambda x, a, b, c, d: np.maximum(np.minimum.reduce(
        [(x - a) / (b - a), np.ones_like(x), (d - x) / (d - c)]), 0), lambda s, p: tuple(s)),
    "gaussmf": (lambda x, s, c: np.exp(-(x - c) ** 2 / (2 * s * s)), lambda s, p: (p[0], s[1])),
    "gauss2mf": (lambda x, s1, c1, s2, c2: np.where(x < c1, np.exp(-(x - c1) ** 2 / (2 * s1 * s1)), 1)
                 * np.where(x > c2, np.exp(-(x - c2) ** 2 / (2 * s2 * s2)), 1),
                 lambda s, p: (p[0], s[1], p[1], s[2])),
    "gbellmf": (lambda x, a, b, c: 1 / (1 + np.abs((x - c) / a) ** (2 * b)),
                lambda s, p: (p[0], p[1], s[1])),
    "sigmf": (lambda x, a, c: sig(x, a, c), lambda s, p: (p[0] - 1.5, s[1])),
    "dsigmf": (lambda x, a1, c1, a2, c2: sig(x, a1, c1) - sig(x, a2, c2),
               lambda s, p: (p[0], s[0], p[0], s[3])),  # equal slopes, c1 ≤ c2: MATLAB's ≥ 0
    "psigmf": (lambda x, a1, c1, a2, c2: sig(x, a1, c1) * sig(x, a2, c2),
               lambda s, p: (p[0], s[0], -p[1], s[3])),
    "smf": (lambda x, a, b: smf(x, a, b), lambda s, p: (s[0], s[2])),
    "zmf": (lambda x, a, b: zmf(x, a, b), lambda s, p: (s[1], s[3])),
    "pimf": (lambda x, a, b, c, d: smf(x, a, b) * zmf(x, c, d), lambda s, p: tuple(s)),
}


def test_every_matlab_name_of_the_issue_is_an_alias_of_one_of_our_shapes() -> None:
    assert set(MATLAB_ALIASES) == set(MATLAB)
    for alias in MATLAB_ALIASES.values():
        assert SHAPES[alias.shape].matlab == alias.name  # the registry agrees with itself
        assert sorted(alias.order) == list(range(len(SHAPES[alias.shape].params)))


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(sorted(MATLAB)),
       st.lists(st.floats(-2.5, 2.5), min_size=4, max_size=4, unique=True),
       st.lists(st.floats(0.2, 3.0), min_size=2, max_size=2))
def test_an_alias_computes_matlabs_formula_in_matlabs_parameter_order(name: str, four: list[float],
                                                                      two: list[float]) -> None:
    s = sorted(four)
    assume(min(np.diff(s)) > 1e-3)
    formula, make = MATLAB[name]
    params = make(s, two)
    text = (f"system t {{}}\ninput x [-3, 3] {{ a = {name}({', '.join(repr(p) for p in params)}) }}\n"
            "output y [0, 1] default 0 { o = triangle(0, 0.5, 1) }\nrules { if x is a then y is o }\n")
    system = fuzzydsl.loads(text, validate=False)
    term = system.inputs[0].terms[0]
    assert term.shape == MATLAB_ALIASES[name].shape
    np.testing.assert_allclose(evaluate(term.shape, term.params, X), formula(X, *params),
                               atol=1e-12)
    # the printer writes our own name and order; reading it back is the same system
    printed = to_fz(system)
    assert name + "(" not in printed
    assert fuzzydsl.loads(printed, validate=False).inputs[0].terms[0].params == term.params


def test_a_wrong_number_of_parameters_is_told_in_matlabs_terms() -> None:
    with pytest.raises(fuzzydsl.FuzzyValueError) as err:
        fuzzydsl.loads("system t {}\ninput x [0, 1] { a = gaussmf(0.5) }\n")
    assert "gaussmf(sigma, c) takes 2 parameters (MATLAB's order); got 1" in err.value.message
    assert (err.value.line, err.value.column) == (2, 22)


def test_a_misspelt_matlab_name_gets_a_did_you_mean() -> None:
    with pytest.raises(fuzzydsl.FuzzyNameError) as err:
        fuzzydsl.loads("system t {}\ninput x [0, 1] { a = gausmf(0.1, 0.5) }\n")
    assert err.value.hint == "did you mean 'gaussmf'?"
