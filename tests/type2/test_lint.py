"""FZ320: an explicit lower MF above its upper one is an error at the lower MF, with the point;
lagged and scaled lower MFs never are (they lie under the upper one by construction)."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzydsl.lint import lint
from fuzzydsl.parser import parse

from .systems import random_system

BAD = """system s {}
input x [0, 1] {
    Near = triangle(0, 0.5, 1, lower=triangle(0, 0.6, 1))
    Far = triangle(0.5, 1, 1)
}
output y [0, 1] default 0 { a = triangle(0, 0.3, 0.6)  b = triangle(0.4, 0.7, 1) }
rules { if x is Near then y is a
        if x is Far then y is b }
"""


def test_lower_above_upper_is_an_error_located_at_the_lower_mf() -> None:
    found = [d for d in lint(parse(BAD)) if d.code == "FZ320"]
    assert len(found) == 1
    d = found[0]
    assert d.is_error and (d.line, d.column) == (3, 32)
    x = d.witness["x"]
    assert 0.5 < x < 1.0  # where the lower triangle (peak 0.6) exceeds the upper (peak 0.5)


def test_scaled_down_enough_it_is_clean() -> None:
    ok = BAD.replace("lower=triangle(0, 0.6, 1))", "lower=triangle(0.1, 0.5, 0.9), lower_scale=0.8)")
    assert not [d for d in lint(parse(ok)) if d.code == "FZ320"]


@pytest.mark.parametrize("seed", range(20))
def test_lagged_lowers_lie_under_their_upper_mf(seed: int) -> None:
    # why FZ320 need not look at them: s·max(0, (u − λ)/(1 − λ)) ≤ u for u ≤ 1, on every shape
    from fuzzydsl.membership import evaluate
    from fuzzydsl.type2.fou import lower_mu

    system = parse(random_system(np.random.default_rng(seed), matlab=True))
    for v in system.inputs + system.outputs:
        x = np.linspace(v.low - 1, v.high + 1, 4001)
        for t in v.terms:
            if t.lower is not None and t.lower.shape is None:
                up = evaluate(t.shape, t.params, x)
                low = lower_mu(t, x, up)
                assert np.all(low <= up) and np.all(low >= 0)
                if t.shape in ("triangle", "gaussian"):  # at the peak the lower MF is its scale
                    top = np.array([t.params[1] if t.shape == "triangle" else t.params[0]])
                    assert lower_mu(t, top)[0] == pytest.approx(t.lower.scale, abs=1e-12)
