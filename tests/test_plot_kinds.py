"""fuzzyc plot --kind mf|surface|rules|all, --variables, --size, and a layout that fits the
system (issue 13, item 15): few variables get fewer, wider columns; term labels stay inside
their panels."""

from __future__ import annotations

import io
import xml.etree.ElementTree as ET
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest

pytest.importorskip("matplotlib")

import fuzzydsl  # noqa: E402
from fuzzydsl import plot  # noqa: E402
from fuzzydsl.cli import main  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
RULES = sorted((ROOT / "rules").glob("*.fz"))
PI = ROOT / "rules" / "fuzzy_pi.fz"
ONE_INPUT = """system heater {
}
input t [0, 40] unit degC {
    cold warm hot = partition(triangle)
}
output p [0, 100] unit percent default 50 {
    low mid high = partition(triangle)
}
rules {
    if t is cold then p is high
    if t is warm then p is mid
    if t is hot then p is low
}
"""


def texts(path: Path) -> list[str]:
    return ["".join(e.itertext()) for e in ET.parse(path).iter() if e.tag.endswith("text")]


def plot_cli(*args: object) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        status = main(["plot", *map(str, args)])
    return status, err.getvalue()


@pytest.mark.parametrize("kind,present,absent", [
    ("mf", ["Membership functions", "input e = 0", "output dKi", "PB"],
     ["rules fired", "dKp(e, ed)"]),
    ("surface", ["dKp(e, ed)", "dKi(e, ed)"], ["Membership functions", "rules fired"]),
    ("rules", ["dKp: aggregated set", "At the point e = 0, ed = 0"],
     ["Membership functions", "dKp(e, ed)"]),
    ("all", ["Membership functions", "dKp(e, ed)", "dKi: aggregated set"], []),
])
def test_each_kind_draws_its_panels_only(kind: str, present: list[str], absent: list[str],
                                         tmp_path: Path) -> None:
    out = tmp_path / f"{kind}.svg"
    status, err = plot_cli(PI, "-o", out, "--kind", kind)
    assert status == 0, err
    got = texts(out)
    joined = "\n".join(got)
    for t in present:
        assert t in joined, t
    for t in absent:
        assert t not in joined, t
    assert any(t.startswith("rules fired") for t in got) == (kind in ("rules", "all"))


def test_variables_pick_the_panels_and_outputs(tmp_path: Path) -> None:
    out = tmp_path / "v.svg"
    assert plot_cli(PI, "-o", out, "--variables", "e,dKp")[0] == 0
    got = "\n".join(texts(out))
    assert "input e = 0" in got and "output dKp" in got
    assert "input ed" not in got and "output dKi" not in got
    assert "dKp(e, ed)" in got and "dKi(e, ed)" not in got and "dKi: aggregated" not in got
    status, err = plot_cli(PI, "-o", out, "--variables", "q")
    assert status == 2 and "'q' is not a variable of fuzzy_pi" in err


def test_size_sets_the_page(tmp_path: Path) -> None:
    out = tmp_path / "s.svg"
    assert plot_cli(PI, "-o", out, "--kind", "mf", "--size", "10,6")[0] == 0
    root = ET.parse(out).getroot()
    assert (root.get("width"), root.get("height")) == ("720pt", "432pt")  # 72 pt per inch
    assert plot_cli(PI, "-o", out, "--size", "big")[0] == 2


def test_out_is_a_deprecated_alias_of_dash_o(tmp_path: Path) -> None:
    out = tmp_path / "a.png"
    status, err = plot_cli(PI, "--out", out, "--kind", "mf")
    assert status == 0 and out.exists() and "--out is deprecated" in err


def _columns(fig: object) -> int:
    """The number of membership panels in the figure's widest row."""
    axes = [ax for ax in fig.get_axes()  # type: ignore[attr-defined]
            if ax.get_title().startswith(("input ", "output "))]
    return max(sum(1 for b in axes if abs(b.get_position().y0 - a.get_position().y0) < 1e-6)
               for a in axes)


def test_few_variables_get_fewer_wider_columns() -> None:
    one = plot.figure(fuzzydsl.loads(ONE_INPUT))
    pi = plot.figure(fuzzydsl.load(PI))
    assert one.get_size_inches()[0] < pi.get_size_inches()[0]
    assert _columns(one) == 2 and _columns(pi) == 4
    # a section with fewer panels than columns spreads them: the one curve is page-wide
    curve = next(ax for ax in one.get_axes() if ax.get_title() == "p(t)")
    panel = next(ax for ax in one.get_axes() if ax.get_title().startswith("input t"))
    assert curve.get_window_extent().width > 1.8 * panel.get_window_extent().width


@pytest.mark.parametrize("source", [*RULES, "one"], ids=lambda p: getattr(p, "stem", p))
def test_term_labels_stay_inside_their_panels(source: object) -> None:
    system = fuzzydsl.loads(ONE_INPUT) if source == "one" else fuzzydsl.load(source)
    fig = plot.figure(system, kind="mf")
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig).draw()
    renderer = fig.canvas.get_renderer()
    checked = 0
    for ax in fig.get_axes():
        var = ax.get_title().split(" ")[1] if " " in ax.get_title() else ""
        if var not in system.variables or system.variables[var].is_sugeno:
            continue
        box = ax.get_window_extent(renderer)
        names = {t.name for t in system.variables[var].terms}
        for t in ax.texts:
            if t.get_text() in names:
                b = t.get_window_extent(renderer)
                assert box.x0 < b.x0 and b.x1 < box.x1, (var, t.get_text(), b, box)
                checked += 1
    assert checked == sum(len(v.terms) for v in system.inputs + system.outputs
                          if not v.is_sugeno)
