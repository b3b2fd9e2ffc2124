"""fuzzyc plot and fuzzydsl.plot: figures for every rule file, and the numbers they show.

The figures themselves are looked at by a person; what is tested here is that they are produced
without a display, in every format, atomically, and that the curves and surfaces they draw are
the engine's: the centroid of the drawn aggregated set is the engine's output, the surface grid
holds engine values, the firing bars are the min of the memberships.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl import defuzz, plot
from fuzzydsl.cli import main
from fuzzydsl.membership import evaluate as membership

ROOT = Path(__file__).resolve().parents[1]
def _type2(path: Path) -> bool:
    """Interval type-2 rule bases (rules/avoidance_type2.fz) are refused by this backend,
    located; tests/type2/ checks them through the type-2 engine, C exact mode and .fis."""
    from fuzzydsl.parser import parse
    from fuzzydsl.type2.fou import is_type2

    return is_type2(parse(path.read_text(encoding="utf-8")))


RULES = sorted(p for p in (ROOT / "rules").glob("*.fz") if not _type2(p))
SYSTEMS = sorted((ROOT / "tests" / "systems").glob("*.fz"))
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

ONE_INPUT = """
system one "one input, a Mamdani and a Sugeno output" {
    and = min  or = max  implication = prod  aggregation = sum  defuzzifier = centroid
}
input temp [0, 40] unit degC {
    cold = trapezoid(0, 0, 10, 20)
    warm = triangle(10, 20, 30)
    hot = trapezoid(20, 30, 40, 40)
}
output fan [0, 100] unit "%" default 0 {
    off = triangle(0, 0, 30)
    mid = triangle(20, 50, 80)
    full = triangle(70, 100, 100)
}
output level [0, 10] {
    low = constant(1)
    high = constant(9)
}
rules {
    if temp is cold then fan is off, level is low
    if temp is warm then fan is mid
    if temp is hot then fan is full, level is high
}
"""


@pytest.fixture(scope="module")
def systems() -> dict[str, fuzzydsl.System]:
    return {p.stem: fuzzydsl.load(p) for p in RULES + SYSTEMS}


def svg_texts(path: Path) -> list[str]:
    tree = ET.parse(path)  # also proves the file is well-formed XML
    return ["".join(e.itertext()) for e in tree.iter() if e.tag.endswith("text")]


def no_leftovers(folder: Path) -> list[str]:
    return [p.name for p in folder.iterdir() if p.name.startswith(".")]


# --- every rule file, every format, no display ----------------------------------------------------


@pytest.mark.parametrize("path", RULES, ids=lambda p: p.stem)
def test_every_rule_file_plots_to_png_and_svg(path: Path, tmp_path: Path,
                                              systems: dict[str, fuzzydsl.System]) -> None:
    system = systems[path.stem]
    png = plot.plot_system(system, tmp_path / f"{path.stem}.png")
    data = png.read_bytes()
    assert data.startswith(PNG_MAGIC) and len(data) > 50_000
    svg = plot.plot_system(system, tmp_path / f"{path.stem}.svg")
    texts = svg_texts(svg)
    joined = "\n".join(texts)
    for var in system.inputs + system.outputs:
        assert var.name in joined
        axis = f"{var.name} ({var.unit})" if var.unit else var.name
        assert axis in texts, f"no axis labelled {axis!r}"
        # linear Sugeno terms are listed as equations ("Creep = 0.98·d"), the others label a curve
        equations = {line for t in texts for line in t.splitlines() if " = " in line}
        for term in var.terms:
            labelled = (any(e.startswith(f"{term.name} = ") for e in equations)
                        if term.shape == "linear" else term.name in texts)
            assert labelled, f"term {term.name} of {var.name} is not labelled"
    if all(o.is_sugeno for o in system.outputs):  # the rule outputs and their weighted mean
        assert re.search(r"weighted (average|sum) = ", joined)
    else:
        assert "rules fired" in joined and "centroid = " in joined
    assert no_leftovers(tmp_path) == []


def test_cli_without_a_display_or_backend(tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items()
           if k not in ("MPLBACKEND", "DISPLAY", "WAYLAND_DISPLAY")}
    out = tmp_path / "avoid.pdf"
    r = subprocess.run([sys.executable, "-m", "fuzzydsl.cli", "plot", "rules/avoidance.fz", "-o",
                        str(out), "--surface", "IR1,IR9", "--at", "IR2=0.3", "IR3=0.3",
                        "IR8=0.3", "--point", "IR1=1.1", "IR9=0.8", "--style", "3d"],
                       cwd=ROOT, env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == f"wrote {out}" and r.stderr == ""
    assert out.read_bytes().startswith(b"%PDF")


def test_one_input_sugeno_and_sampled_systems_plot(tmp_path: Path,
                                                   systems: dict[str, fuzzydsl.System]) -> None:
    one = fuzzydsl.loads(ONE_INPUT)
    svg = plot.plot_system(one, tmp_path / "one.svg", point={"temp": 17})
    texts = svg_texts(svg)
    assert "Control curves over temp" in texts and "fan(temp)" in texts
    assert "temp (degC)" in texts and "fan (%)" in texts
    assert "level: rule outputs" in texts and "weighted average = 1" in texts
    for name in ("s12_sugeno_linear", "s13_sampled", "s01_mamdani_min"):
        texts = svg_texts(plot.plot_system(systems[name], tmp_path / f"{name}.svg"))
        assert any(t.startswith("rules fired") for t in texts)


# --- what the figure shows is what the engine computes ---------------------------------------------


def _points(system: fuzzydsl.System, n: int, seed: int) -> list[dict[str, float]]:
    rng = np.random.default_rng(seed)
    return [{v.name: float(rng.uniform(v.low, v.high)) for v in system.inputs} for _ in range(n)]


@pytest.mark.parametrize("name", [p.stem for p in RULES + SYSTEMS])
def test_aggregated_set_defuzzifies_to_the_engine_output(name: str,
                                                         systems: dict[str, fuzzydsl.System]) -> None:
    """Exact-centroid outputs: ∫xμ/∫μ of the drawn curve (trapezoid rule on ~1000 points plus the
    term vertices) within 2e-5 of the range. Sampled outputs (resolution, bisector, mom, ...):
    the helper sampled on the engine's own grid and reduced by the same defuzzifier, to 1e-9."""
    system = systems[name]
    ir = system.engine.ir
    checked = 0
    for pt in _points(system, 8, seed=len(name)):
        for o, out in enumerate(system.outputs):
            if out.is_sugeno:
                continue
            oir = ir.outputs[o]
            span = out.high - out.low
            if oir.exact:
                a = plot.aggregated_set(system, out.name, pt)
                if a.fallback:
                    assert np.all(a.mu == 0)
                    continue
                value = np.trapezoid(a.mu * a.x, a.x) / np.trapezoid(a.mu, a.x)
                assert abs(value - a.value) < 2e-5 * span, (out.name, pt)
            else:
                grid = defuzz.sample_grid(oir.low, oir.high, oir.resolution)
                a = plot.aggregated_set(system, out.name, pt, x=grid)
                if a.fallback:
                    continue
                v, ok = defuzz.SAMPLED[oir.defuzzifier](grid, a.mu[:, None])
                assert ok[0] and abs(v[0] - a.value) < 1e-9 * span, (out.name, pt)
            assert a.value == system.evaluate(pt)[out.name]
            checked += 1
    if any(not o.is_sugeno for o in system.outputs):
        assert checked >= 4


def test_aggregated_set_of_fuzzy_pi_is_the_clipped_union(systems: dict[str, fuzzydsl.System]) -> None:
    """At e = 0.1, ed = -0.2 four cells fire; the set is max over them of min(w, μ_term)."""
    s = systems["fuzzy_pi"]
    pt = {"e": 0.1, "ed": -0.2}
    a = plot.aggregated_set(s, "dKp", pt)
    idx, w, total = plot.fired_rules(s, pt)
    assert total == 4
    by_term: dict[str, float] = {}
    for r, wr in zip(idx, w):
        term = next(c.term for c in s.rules[r].consequents if c.variable == "dKp")
        by_term[term] = max(by_term.get(term, 0.0), wr)
    out = s.output("dKp")
    expected = np.max([np.minimum(h, membership(out.term(t).shape, out.term(t).params, a.x))
                       for t, h in by_term.items()], axis=0)
    np.testing.assert_allclose(a.mu, expected, atol=1e-12)


def test_firing_bars_are_min_of_memberships_strongest_first(systems: dict[str, fuzzydsl.System]) -> None:
    s = systems["fuzzy_pi"]
    pt = {"e": 0.42, "ed": -0.13}
    idx, w, total = plot.fired_rules(s, pt)
    assert list(w) == sorted(w, reverse=True) and np.all(w > 0)
    for r, wr in zip(idx, w):
        cell = s.rules[r].cell
        mu_e = membership("triangle", s.input("e").term(cell.row).params, np.array([0.42]))[0]
        mu_ed = membership("triangle", s.input("ed").term(cell.column).params, np.array([-0.13]))[0]
        assert wr == pytest.approx(min(mu_e, mu_ed), abs=1e-12)
    assert total == int(np.count_nonzero(s.evaluate(pt, firing=True).firing))
    assert plot.rule_label(s, int(idx[0])).startswith(f"#{idx[0] + 1} L")  # numbered from 1
    angular = systems["angular_pi"]
    ids, _, n = plot.fired_rules(angular, {"e": 0.1, "de": 0.2, "d": 0.3}, limit=3)
    assert len(ids) == 3 and n == 8  # 2 × 2 cells in each of two d layers


def test_sugeno_rule_outputs_average_to_the_engine_output(systems: dict[str, fuzzydsl.System]) -> None:
    s = systems["s12_sugeno_linear"]
    for pt in _points(s, 6, seed=3):
        f = plot.sugeno_rules(s, "f", pt)
        g = plot.sugeno_rules(s, "g", pt)
        assert f.defuzzifier == "weighted_average" and g.defuzzifier == "weighted_sum"
        assert (f.w @ f.z) / f.w.sum() == pytest.approx(f.value, abs=1e-9)
        assert g.w @ g.z == pytest.approx(g.value, abs=1e-9)
        # linear consequents evaluated by hand: f is a = 2x − y + 0.5 in rule 0
        assert f.z[0] == pytest.approx(2 * pt["x"] - pt["y"] + 0.5)


def test_surface_grid_holds_engine_values_in_one_call(systems: dict[str, fuzzydsl.System],
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    s = systems["avoidance"]
    engine = s.engine
    calls: list[int] = []
    real = engine.evaluate

    def counting(inputs, **kw):  # type: ignore[no-untyped-def]
        calls.append(1)
        return real(inputs, **kw)

    monkeypatch.setattr(engine, "evaluate", counting)
    at = {"IR2": 0.3, "IR3": 0.4, "IR8": 1.0}
    surf = plot.surface(s, "IR1,IR9", at=at, n=41)
    assert len(calls) == 1, "the surface must be one batched engine call"
    monkeypatch.undo()
    assert surf.values["Omegaob"].shape == (41, 41) and surf.at == at
    for i, j in [(0, 0), (7, 13), (20, 33), (40, 40), (40, 0)]:
        pt = dict(at, IR1=surf.x[j], IR9=surf.y[i])
        res = s.evaluate(pt)
        for name, grid in surf.values.items():
            assert grid[i, j] == pytest.approx(res[name], abs=1e-12), (name, i, j)
    curve = plot.surface(fuzzydsl.loads(ONE_INPUT), n=5)
    assert curve.y is None and curve.values["fan"].shape == (5,)


def test_draw_functions_take_the_users_axes(systems: dict[str, fuzzydsl.System]) -> None:
    from matplotlib.figure import Figure

    s = systems["fuzzy_pi"]
    fig = Figure()
    axs = fig.subplots(2, 2)
    plot.draw_memberships(axs[0, 0], s, "e", 0.2)
    plot.draw_surface(axs[0, 1], s, "dKp", n=11)
    plot.draw_firing(axs[1, 0], s, {"e": 0.2, "ed": 0.1})
    plot.draw_aggregate(axs[1, 1], s, "dKi", {"e": 0.2, "ed": 0.1})
    assert axs[0, 0].get_xlabel() == "e" and axs[0, 1].get_title() == "dKp(e, ed)"
    assert axs[1, 1].get_legend().get_texts()[0].get_text().startswith("centroid = ")


# --- failures: one line, non-zero, nothing written ----------------------------------------------------


BAD = [
    (["rules/fuzzy_pi.fz", "-o", "{out}.jpg"], "cannot tell the format"),
    (["rules/fuzzy_pi.fz", "-o", "{out}"], "cannot tell the format"),
    (["rules/fuzzy_pi.fz", "-o", "{out}.png", "--at", "q=1"], "'q' is not an input of fuzzy_pi"),
    (["rules/fuzzy_pi.fz", "-o", "{out}.png", "--at", "e=0.1"], "'e' is an axis of the surface"),
    (["rules/fuzzy_pi.fz", "-o", "{out}.png", "--surface", "e,eed"], "did you mean 'ed'"),
    (["rules/fuzzy_pi.fz", "-o", "{out}.png", "--surface", "e,e"], "'e' is given twice"),
    (["rules/fuzzy_pi.fz", "-o", "{out}.png", "--surface", "e,ed,e"], "one or two input names"),
    (["rules/fuzzy_pi.fz", "-o", "{out}.png", "--surface", "dKp,e"], "'dKp' is an output"),
    (["rules/fuzzy_pi.fz", "-o", "{out}.png", "--point", "e=abc"], "e=abc: not a number"),
    (["rules/fuzzy_pi.fz", "-o", "{out}.png", "--point", "e=nan"], "finite number"),
    (["rules/fuzzy_pi.fz", "-o", "{out}.png", "--point", "e=3"], "outside the range of e"),
    (["rules/fuzzy_pi.fz", "-o", "{out}.png", "--point", "e"], "expected name=value"),
    (["rules/fuzzy_pi.fz", "-o", "{out}.png", "--variables", "dKx"], "did you mean 'dKp'"),
    (["rules/fuzzy_pi.fz", "-o", "{out}.png", "--grid", "1"], "--grid 1"),
    (["{one}", "-o", "{out}.png", "--surface", "temp,temp"], "one has one input"),
    (["rules/missing.fz", "-o", "{out}.png"], "no such file"),
    (["rules/fuzzy_pi.fz", "-o", "{tmp}/nowhere/x.png"], "does not exist"),
]


@pytest.mark.parametrize("argv,message", BAD, ids=[m for _, m in BAD])
def test_bad_arguments_one_line_nonzero_nothing_written(argv: list[str], message: str,
                                                        tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str],
                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    one = tmp_path / "one.fz"
    one.write_text(ONE_INPUT)
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    args = [a.format(out=out_dir / "fig", one=one, tmp=tmp_path) for a in argv]
    status = main(["plot", *args])
    err = capsys.readouterr()
    assert status != 0
    assert err.out == ""
    lines = err.err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], err.err
    assert "Traceback" not in err.err
    assert list(out_dir.iterdir()) == []


def test_fz_errors_print_like_check(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.fz"
    bad.write_text("system s {}\ninput x [0, 1] { lo = ramp(1, 0) }\noutput y [0, 1] { a = ramp(0, 1) }\n"
                   "rules {\n  if x is low then y is a\n}\n")
    out = tmp_path / "bad.png"
    assert main(["plot", str(bad), "-o", str(out)]) == 1
    head, source, caret = capsys.readouterr().err.splitlines()
    assert head == f"{bad}:5:11: 'x' has no term 'low' (did you mean 'lo'?)"
    assert source.strip() == "if x is low then y is a" and caret.strip() == "^^^"
    assert not out.exists()


def test_a_failing_save_leaves_the_old_file_and_no_temporary(tmp_path: Path,
                                                             monkeypatch: pytest.MonkeyPatch,
                                                             systems: dict[str, fuzzydsl.System]) -> None:
    from matplotlib.figure import Figure

    target = tmp_path / "fig.png"
    target.write_bytes(b"old")

    def broken(self, fname, **kw):  # type: ignore[no-untyped-def]
        Path(fname).write_bytes(b"\x89PNG half")
        raise RuntimeError("disk full")

    monkeypatch.setattr(Figure, "savefig", broken)
    with pytest.raises(RuntimeError):
        plot.plot_system(systems["fuzzy_pi"], target)
    assert target.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig.png"]
