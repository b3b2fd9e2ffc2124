"""fuzzylite's vocabulary through the pipeline: the docs' example (docs/language.md, "Rule
blocks ...") parses, prints and formats back to itself, lints, evaluates as the exact reference
says (tests/fuzz/reference/vocab.py) as a time series, survives .fll both ways; each new form's
mistakes are located errors; the backends that cannot hold a form refuse it with the reason."""

from __future__ import annotations

import re
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import fuzzydsl  # noqa: E402
from fuzzydsl.errors import FuzzyError  # noqa: E402
from fuzzydsl.fmt import format_text  # noqa: E402
from fuzzydsl.interop import fcl, fis, fll  # noqa: E402
from fuzzydsl.interop.common import UnsupportedError  # noqa: E402
from fuzzydsl.lint import lint  # noqa: E402
from fuzzydsl.printer import to_fz  # noqa: E402
from tests.fuzz.reference.vocab import SequentialReference  # noqa: E402

DOC = (ROOT / "docs" / "language.md").read_text(encoding="utf-8")
EXAMPLE = next(s for s in re.findall(r"```fz\n(.*?)\n```", DOC, re.S) if "activation" in s)


def system() -> fuzzydsl.System:
    return fuzzydsl.loads(EXAMPLE)


def random_points(s: fuzzydsl.System, n: int = 60, seed: int = 5) -> list[dict[str, float]]:
    rng = np.random.default_rng(seed)
    return [{v.name: float(rng.uniform(v.low, v.high)) for v in s.inputs} for _ in range(n)]


def test_the_example_uses_every_new_form() -> None:
    s = system()
    assert len(s.blocks) == 3 and not s.input("food").enabled and not s.input("temperature").terms
    assert {b.activation for b in s.blocks} == {"highest", "threshold", "first"}
    assert s.output("tip").lock_previous and s.output("tip").lock_range
    assert s.output("mood").is_tsukamoto and s.settings.sampling == "midpoint"
    assert any(c.hedges for r in s.rules for c in r.consequents)
    assert any(p.variable == "tip" for r in s.rules for p in fuzzydsl.model.propositions(r.antecedent))
    assert "normalized_sum" in {b.or_ for b in s.blocks}


def test_printer_and_fmt_give_the_same_system_back() -> None:
    s = system()
    assert fuzzydsl.loads(to_fz(s)) == s
    formatted = format_text(EXAMPLE)
    assert fuzzydsl.loads(formatted) == s
    assert format_text(formatted) == formatted


def test_lint_reads_blocks_and_outputs_in_antecedents() -> None:
    found = lint(system(), text=EXAMPLE)
    assert all(d.code.startswith("FZ") for d in found)  # it runs; no rule crashes on the forms


def test_engine_follows_the_reference_as_a_time_series() -> None:
    s = system()
    pts = random_points(s)
    engine = s.engine
    state = engine.new_state()
    batch = engine.evaluate({n: np.array([p[n] for p in pts]) for n in engine.input_names},
                            state=state, firing=True)
    ref, previous = SequentialReference(s), {}
    state2 = engine.new_state()
    for k, p in enumerate(pts):
        want, degrees = ref.evaluate(p, previous)
        one = engine.evaluate(dict(p), state=state2)
        np.testing.assert_allclose(batch.firing[k], [float(d) for d in degrees], atol=1e-9)
        for o in s.outputs:
            tol = (1e-6 if o.is_tsukamoto else 1e-9) * (o.high - o.low)
            assert abs(batch[o.name][k] - float(want[o.name].value)) <= tol, (k, o.name)
            assert abs(one[o.name] - float(want[o.name].value)) <= tol, (k, o.name)
    for name, v in state.previous.items():  # one batch and point by point end alike
        w = state2.previous[name]  # NaN: the output has had no value yet (both alike)
        assert (np.isnan(v) and np.isnan(w)) or abs(v - w) <= 1e-9 * max(1.0, abs(v)), name


def test_lock_previous_holds_the_last_value_only_with_a_state() -> None:
    s = fuzzydsl.loads("system s {}\ninput x [0, 1] { a = triangle(0, 0.2, 0.4) }\n"
                       "output y [0, 10] default 1 lock_previous true { b = triangle(2, 6, 10) }\n"
                       "rules { if x is a then y is b }\n")
    engine = s.engine
    st = engine.new_state()
    held = engine.evaluate({"x": 0.25}, state=st)["y"]  # fires: the centroid of b clipped
    assert held != 1.0
    again = engine.evaluate({"x": 0.8}, state=st)  # no rule fires: the value before
    assert again.fallback["y"] and again["y"] == held and st.previous["y"] == held
    assert engine.evaluate({"x": 0.8})["y"] == 1.0  # no state: the default
    series = engine.evaluate({"x": np.array([0.8, 0.25, 0.8, 0.9])}, state=engine.new_state())
    assert list(series["y"]) == [1.0, held, held, held]  # a batch is a time series


def test_fll_both_ways_keeps_the_outputs() -> None:
    s = system()
    back = fll.loads(fll.dumps(s).text).system
    pts = random_points(s)
    cols = {n: np.array([p[n] for p in pts]) for n in s.engine.input_names}
    a = s.engine.evaluate(cols, state=s.engine.new_state())
    b = back.engine.evaluate(cols, state=back.engine.new_state())
    for o in s.outputs:
        np.testing.assert_allclose(a[o.name], b[o.name], rtol=0, atol=1e-12)


@pytest.mark.parametrize("mod", [fis, fcl], ids=["fis", "fcl"])
def test_fis_and_fcl_refuse_with_the_reason(mod: object) -> None:
    with pytest.raises(UnsupportedError) as info:
        mod.dumps(system())  # type: ignore[attr-defined]
    assert "rule blocks" in info.value.message


BAD = [
    ("non-monotonic Tsukamoto term", "output m [0, 1] defuzzifier weighted_average { a = triangle(0, 0.5, 1) }",
     "not monotonic", "triangle"),
    ("unknown activation", "rules b { activation = higest(2) }", "unknown activation", "higest"),
    ("activation without its comparison", "rules b { activation = threshold(0.5) }",
     "comparison", "threshold"),
    ("a count that is no whole number", "rules b { activation = first(1.5) }", "whole", "first"),
    ("unknown block setting", "rules b { implicaton = min }", "unknown rule block setting",
     "implicaton"),
    ("lock_previous on an input", "input z [0, 1] lock_previous true { a = ramp(0, 1) }",
     "unknown input option", "lock_previous"),
    ("a flag that is not true or false", "output m [0, 1] lock_range yes { a = ramp(0, 1) }",
     "true or false", "yes"),
]


@pytest.mark.parametrize("name, extra, message, at", BAD, ids=[b[0] for b in BAD])
def test_mistakes_are_located(tmp_path: Path, name: str, extra: str, message: str, at: str) -> None:
    text = "system s {}\ninput x [0, 1] { a = ramp(0, 1) }\noutput y [0, 1] { b = ramp(0, 1) }\n" \
        + extra + "\nrules r { if x is a then y is b }\n"
    path = tmp_path / "bad.fz"
    path.write_text(text)
    with pytest.raises(FuzzyError) as info:
        fuzzydsl.load(path)
    err = info.value
    assert message in err.message
    line = text.splitlines()[err.span.line - 1]
    assert line[err.span.column - 1:].startswith(at.split()[0]), (line, err.span)
    r = subprocess.run([sys.executable, "-m", "fuzzydsl.cli", "check", str(path)],
                       capture_output=True, text=True)
    assert r.returncode != 0 and "Traceback" not in r.stderr and f"bad.fz:{err.span.line}:" in r.stderr


def test_c_compiles_and_lut_refuses_with_the_reason(tmp_path: Path) -> None:
    """The C backend runs the rule blocks (tests/compile/test_c_sequential.py holds it to the
    engine); a table cannot hold lock_previous."""
    path = tmp_path / "vocab.fz"
    path.write_text(EXAMPLE)
    out = tmp_path / "out-c"
    r = subprocess.run([sys.executable, "-m", "fuzzydsl.cli", "compile", str(path), "--target",
                        "c", "-o", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert sorted(p.suffix for p in out.iterdir()) == [".c", ".h"]
    npz = tmp_path / "out-lut.npz"
    r = subprocess.run([sys.executable, "-m", "fuzzydsl.cli", "compile", str(path), "--target",
                        "lut", "-o", str(npz)], capture_output=True, text=True)
    assert r.returncode != 0 and "lock_previous" in r.stderr and "Traceback" not in r.stderr, \
        r.stderr
    assert not npz.exists()  # nothing half-written


def test_lut_compiles_a_stateless_block_system() -> None:
    from fuzzydsl.compile.lut import compile_lut

    s = fuzzydsl.loads(EXAMPLE.replace("lock_previous true ", ""))
    table = compile_lut(s, grid=9)
    pts = random_points(s, 20)
    cols = {n: np.array([p[n] for p in pts]) for n in s.engine.input_names}
    got = table.evaluate(cols)
    assert set(got) == {o.name for o in s.outputs}


def test_completion_offers_block_settings_and_activations() -> None:
    from fuzzydsl.lsp.complete import complete

    head = EXAMPLE[: EXAMPLE.index("rules mamdani")]
    labels = {i.label for i in complete(head + "rules b {\n    ", fuzzydsl.loads(EXAMPLE))}
    assert {"activation", "enabled", "and", "or", "implication"} <= labels
    labels = {i.label for i in complete(head + "rules b {\n    activation = ", None)}
    assert "highest(1)" in labels and "proportional" in labels
