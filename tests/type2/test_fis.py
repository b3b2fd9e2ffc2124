"""MATLAB .fis type-2 files: random type-2 systems written and read back evaluate the same; the
lower MF vector and TypeReductionMethod are read; what MATLAB cannot hold is a loss."""

from __future__ import annotations

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.interop.common import lost
from fuzzydsl.interop.fis import dumps, loads
from fuzzydsl.parser import parse

from .systems import random_system


@pytest.mark.parametrize("seed", range(30))
def test_round_trip_evaluates_the_same(seed: int) -> None:
    rng = np.random.default_rng(seed)
    system = parse(random_system(rng, matlab=True))
    out = dumps(system)
    assert not lost(out.losses), [l.message for l in lost(out.losses)]
    assert ("type2'" in out.text) == any(t.lower is not None for v in system.inputs + system.outputs
                                          for t in v.terms)
    back = loads(out.text).system
    assert back.settings.type_reduction == system.settings.type_reduction
    pts = {v.name: rng.uniform(v.low, v.high, 200) for v in system.inputs}
    a, b = system.evaluate(pts, firing=True), back.evaluate(pts, firing=True)
    for o in system.outputs:
        fired = ~a.fallback[o.name]
        assert np.array_equal(fired, ~b.fallback[o.name])
        assert np.max(np.abs(a[o.name] - b[o.name]) * fired, initial=0) <= 1e-12 * (o.high - o.low)


TYPE2_FIS = """[System]
Name='t2'
Type='mamdanitype2'
NumInputs=1
NumOutputs=1
NumRules=2
AndMethod='min'
OrMethod='max'
ImpMethod='min'
AggMethod='max'
DefuzzMethod='centroid'
TypeReductionMethod='eiasc'

[Input1]
Name='x'
Range=[0 1]
NumMFs=2
MF1='lo':'trapmf',[0 0 0.3 0.7],[0.9 0.1 0.3]
MF2='hi':'trimf',[0.3 1 1],[0.8 0.2]

[Output1]
Name='y'
Range=[0 1]
NumMFs=2
MF1='a':'gaussmf',[0.1 0.2],[1 0]
MF2='b':'trimf',[0.5 0.8 1]

[Rules]
1, 1 (1) : 1
2, 2 (1) : 1
"""


def test_reads_the_lower_vector_and_the_method() -> None:
    system = loads(TYPE2_FIS).system
    lo, hi = system.inputs[0].terms
    assert lo.lower is not None and lo.lower.scale == 0.9 and lo.lower.lag == (0.1, 0.3)
    assert hi.lower is not None and hi.lower.lag == (0.2, 0.2)
    assert system.outputs[0].terms[1].lower is None  # no vector: type-1 (lower = upper)
    assert system.settings.type_reduction == "eiasc"
    assert 0 < system.evaluate({"x": 0.4})["y"] < 1


def test_a_bad_lower_vector_is_located() -> None:
    bad = TYPE2_FIS.replace("[0.8 0.2]", "[0.8 0.2 0.1 0.5]")
    with pytest.raises(fuzzydsl.FuzzyError) as err:
        loads(bad)
    assert err.value.span is not None and err.value.span.line == 19


def test_an_explicit_lower_shape_is_a_loss() -> None:
    system = parse("""system s {}
        input x [0, 1] { t = triangle(0, 0.5, 1, lower=triangle(0.2, 0.5, 0.8)) }
        output y [0, 1] { a = triangle(0, 0.5, 1) }
        rules { if x is t then y is a }""")
    assert any("explicit lower" in l.message for l in lost(dumps(system).losses))
