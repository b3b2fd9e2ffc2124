"""The tuned text is the original with only the moved numbers changed: every comment, every
other character and every unmoved number stays as written (property-based, on real files)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

import fuzzydsl
from fuzzydsl.errors import FuzzyError
from fuzzydsl.tune.params import PathError, apply, resolve

ROOT = Path(__file__).resolve().parents[2]
FILES = [ROOT / "rules" / "avoidance.fz", ROOT / "examples" / "tune" / "fit.start.fz",
         ROOT / "examples" / "tune" / "nav_speed.start.fz", ROOT / "examples" / "tune" / "nav_heading.start.fz"]
NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def movable_paths(system: fuzzydsl.System) -> list[str]:
    out = []
    for v in (*system.inputs, *system.outputs):
        for t in v.terms:
            if t.partition is None:
                out += [f"{v.name}.{t.name}.{'abcdefg'[i]}" for i in range(len(t.params))]
                out.append(f"{v.name}.{t.name}")
    return out


def comments(text: str) -> list[str]:
    return [line[line.index("#"):] for line in text.splitlines() if "#" in line]


@st.composite
def moves(draw: st.DrawFn) -> tuple[Path, list[str], list[float]]:
    path = draw(st.sampled_from(FILES))
    system = fuzzydsl.load(path)
    paths = draw(st.lists(st.sampled_from(movable_paths(system)), min_size=1, max_size=6, unique=True))
    text = path.read_text(encoding="utf-8")
    xs = []
    for p in paths:
        par = resolve(system, text, p)
        xs.append(draw(st.floats(par.lo, par.hi, allow_nan=False)))
    return path, paths, xs


@settings(max_examples=60, deadline=None)
@given(moves())
def test_only_moved_numbers_change(case: tuple[Path, list[str], list[float]]) -> None:
    path, paths, xs = case
    text = path.read_text(encoding="utf-8")
    system = fuzzydsl.loads(text, str(path))
    params = [resolve(system, text, p) for p in paths]
    out = apply(text, params, xs)
    # same text between the numbers, and comments kept verbatim
    assert NUMBER.split(out) == NUMBER.split(text)
    assert comments(out) == comments(text)
    # a number that changed is in a moved slot
    moved = {(s.start, s.end) for p in params for s in p.slots}
    old = list(NUMBER.finditer(text))
    new = list(NUMBER.finditer(out))
    assert len(old) == len(new)
    for a, b in zip(old, new):
        if a.group() != b.group():
            assert (a.start(), a.end()) in moved
            assert float(b.group()) != float(a.group())
    # the new numbers read back as the values asked for (6 significant digits), when valid
    try:
        tuned = fuzzydsl.loads(out, str(path))
    except FuzzyError:
        return  # an order broken by the draw: the tuner rejects such candidates
    for k, (p, x) in enumerate(zip(params, xs)):
        later = {(s.start, s.end) for q in params[k + 1:] for s in q.slots}
        if later & {(s.start, s.end) for s in p.slots}:
            continue  # a later move set the same number (the last one wins)
        parts = p.path.split(".")
        var = next(v for v in (*tuned.inputs, *tuned.outputs) if v.name == parts[0])
        term = var.term(parts[1])
        if len(parts) == 3:
            got = term.params["abcdefg".index(parts[2])]
            assert got == pytest.approx(x, rel=1e-5, abs=1e-9)


def test_tied_breakpoints_move_together() -> None:
    """Moving the Middle peak of a Ruspini partition moves Far's end and Close's start with it."""
    path = ROOT / "rules" / "avoidance.fz"
    text = path.read_text(encoding="utf-8")
    system = fuzzydsl.loads(text, str(path))
    out = fuzzydsl.loads(apply(text, [resolve(system, text, "IR1.Middle.b")], [1.0]))
    ir1 = out.inputs[0]
    assert ir1.term("Middle").params == (0.5, 1.0, 1.3)
    assert ir1.term("Far").params == (0.0, 0.0, 0.5, 1.0)
    assert ir1.term("Close").params == (1.0, 1.3, 3.1, 3.1)
    assert out.inputs[1].term("Middle").params == (0.5, 0.9, 1.3)  # another variable: untouched


def test_unchanged_value_keeps_its_spelling() -> None:
    path = ROOT / "examples" / "tune" / "nav_speed.start.fz"
    text = path.read_text(encoding="utf-8")
    system = fuzzydsl.loads(text, str(path))
    p = resolve(system, text, "v.Cruise.a")
    assert apply(text, [p], [p.x0]) == text  # the value it has, written as it is
    assert apply(text, [p], [p.x0 / 2]) != text


@pytest.mark.parametrize("path, why", [
    ("nope.Far.a", "no variable 'nope'"),
    ("IR1.Nope.a", "no term 'Nope'"),
    ("IR1.Far.e", "has 4 parameters"),
    ("Vxob.Zero.a", "partition(triangle)"),
    ("rules[0].weight", "no written weight"),
    ("rules[99].weight", "has 25 rules"),
])
def test_paths_that_name_nothing_movable(path: str, why: str) -> None:
    f = ROOT / "rules" / "avoidance.fz"
    text = f.read_text(encoding="utf-8")
    with pytest.raises(PathError, match=re.escape(why)):
        resolve(fuzzydsl.loads(text, str(f)), text, path)
