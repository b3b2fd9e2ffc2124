"""Round trips .fz → FIS / FCL / FLL → .fz for every shipped rule base and cross-check system.

Where the target format keeps everything the round trip gives the same system (same meaning,
see ``interop_semantics``) and identical engine outputs. Where the exporter reports a loss, the
round trip gives exactly the original with that loss applied (e.g. a .fis brings back MATLAB's
101-point grid and mid-range default), and identical outputs to that. Where it refuses, the
refusal names the construct and points into the .fz file. Every result is also printed back to
.fz (tables regrouped) and parsed again, with the same outputs.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

from interop_semantics import meaning  # noqa: E402

from fuzzydsl.interop import fcl, fis, fll  # noqa: E402
from fuzzydsl.interop.common import LOST, UnsupportedError  # noqa: E402
from fuzzydsl.ir import exact_obstacle  # noqa: E402
from fuzzydsl.model import System  # noqa: E402
from fuzzydsl.loading import load, loads  # noqa: E402
from fuzzydsl.printer import to_fz  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
FILES = sorted((ROOT / "rules").glob("*.fz")) + sorted((ROOT / "tests" / "systems").glob("*.fz"))
MODULES = {"fis": fis, "fcl": fcl, "fll": fll}

# What each format refuses among the shipped systems, and why (by a word of the message).
REFUSED = {
    "fis": {"s01_mamdani_min": "DefuzzMethod", "s02_maxima": "DefuzzMethod",
            "s04_bounded": "AndMethod", "s05_drastic": "AndMethod", "s06_einstein": "AndMethod",
            "s07_hamacher": "AndMethod", "s08_nilpotent": "AndMethod", "s09_sum": "DefuzzMethod",
            "s10_hedges": "hedge", "s11_sugeno_constant": "DefuzzMethod",
            "s12_sugeno_linear": "DefuzzMethod", "s13_sampled": "DefuzzMethod"},
    "fcl": {"avoidance_type2": "type-2"},  # interval type-2: only .fis holds it
    "fll": {"avoidance_type2": "type-2"},
}


def points(system: System, n: int = 400, seed: int = 7) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {v.name: rng.uniform(v.low, v.high, n) for v in system.inputs}


def outputs(system: System, at: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    # system.evaluate: the engine the system's kind needs (type-1, or fuzzydsl.type2's)
    return {k: np.asarray(v) for k, v in system.evaluate(at).items()}


def expected_after(fmt: str, s: System) -> System:
    """The original with the documented losses of ``fmt`` applied: what the round trip keeps."""
    outs = []
    for o in s.outputs:
        upd: dict = {"unit": None} if fmt == "fll" else {}
        if not o.is_sugeno:
            res = s.resolution_of(o)
            exact = not isinstance(res, int) and exact_obstacle(s, o) is None
            if fmt == "fis":
                upd["resolution"] = 101
                upd["default"] = (o.low + o.high) / 2
            elif fmt == "fll" and not exact:
                upd["resolution"] = res if isinstance(res, int) else 1000
            elif fmt == "fcl":
                upd["resolution"] = None
        elif fmt == "fis":
            upd["default"] = (o.low + o.high) / 2
        outs.append(o.model_copy(update=upd))
    ins = [v.model_copy(update={"unit": None}) for v in s.inputs] if fmt == "fll" else s.inputs
    settings = s.settings.model_copy(update={"resolution": None}) if fmt in ("fis", "fcl") \
        else s.settings
    sampled = [o for o in s.outputs if not o.is_sugeno and (isinstance(s.resolution_of(o), int)
                                                             or exact_obstacle(s, o) is not None)]
    if fmt == "fll" and sampled:  # fuzzylite samples the midpoints of its cells
        settings = settings.model_copy(update={"sampling": "midpoint"})
    return System(name=s.name, doc=s.doc, settings=settings, inputs=tuple(ins),
                  outputs=tuple(outs), rules=s.rules)


@pytest.mark.parametrize("fmt", MODULES)
@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
def test_round_trip(path: Path, fmt: str) -> None:
    original = load(path)
    mod = MODULES[fmt]
    why = REFUSED[fmt].get(path.stem)
    if why is not None:
        with pytest.raises(UnsupportedError) as info:
            mod.dumps(original)
        assert why in info.value.message
        assert info.value.span.line > 1  # points at the construct in the .fz file
        return
    exported = mod.dumps(original)
    back = mod.loads(exported.text, f"{path.stem}.{fmt}").system
    lost = [l for l in exported.losses if l.severity == LOST]
    want = expected_after(fmt, original)
    split = any("written as" in l.message for l in exported.losses)  # and/or rules split for .fis
    keep = slice(None, -2) if split else slice(None)  # without the rules (and the blocks)
    assert meaning(back)[keep] == meaning(want)[keep], [l.message for l in lost]
    if not lost and not split:  # nothing that changes numbers: only notes (units) may differ
        assert meaning(back) == meaning(want)
        notes = [l.message for l in exported.losses if l.severity != LOST]
        assert meaning(back) == meaning(original) or any("unit" in n for n in notes)
    at = points(original)
    got, ref = outputs(back, at), outputs(want, at)
    for name in ref:
        np.testing.assert_array_equal(got[name], ref[name], err_msg=f"{fmt}: {name}")
    # ... and written as a readable .fz (grids regrouped into tables), it parses to the same
    again = loads(to_fz(back, regroup_tables=True), f"{path.stem}.fz")
    assert meaning(again) == meaning(back)
    for name, v in outputs(again, at).items():
        np.testing.assert_array_equal(v, got[name])


def test_fis_rules_mixing_and_or_are_split_exactly() -> None:
    """avoidance.fz has rules like 'IR1 is Close and ((IR2 is Close and ...) or (...))': a .fis
    writes each as several AND rules, exact because 'or' and the aggregation are max."""
    original = load(ROOT / "rules" / "avoidance.fz")
    exported = fis.dumps(original)
    back = fis.loads(exported.text).system
    assert len(back.rules) > len(original.rules)
    assert any("written as 2 .fis rules" in l.message for l in exported.losses)
    at = points(original, 2000)
    want = outputs(expected_after("fis", original), at)
    for name, v in outputs(back, at).items():
        np.testing.assert_array_equal(v, want[name])


def test_lossless_where_the_format_keeps_everything() -> None:
    """A system already in MATLAB's terms (101 samples, mid-range defaults) survives .fis as is."""
    original = expected_after("fis", load(ROOT / "rules" / "fuzzy_pi.fz"))
    exported = fis.dumps(original)
    assert not [l for l in exported.losses if l.severity == LOST]
    back = fis.loads(exported.text).system
    assert meaning(back) == meaning(original)


@pytest.mark.parametrize("fixture", ["heater.fis", "heater.fcl", "heater.fll",
                                     "generated_style.fcl"])
def test_foreign_file_round_trips_to_an_equal_model(fixture: str) -> None:
    """foreign → model → foreign → model gives an ``==`` model (spans aside)."""
    path = Path(__file__).with_name("fixtures") / fixture
    mod = MODULES[path.suffix[1:]]
    first = mod.loads(path.read_text(), str(path)).system
    second = mod.loads(mod.dumps(first).text).system
    assert meaning(second) == meaning(first)
    if all(o.default is not None for o in first.outputs):  # a nan default comes back as a number
        assert second.model_copy(update={"doc": first.doc}) == first
