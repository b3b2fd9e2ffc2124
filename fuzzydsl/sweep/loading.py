"""Reading a sweep spec: TOML → :class:`~fuzzydsl.sweep.spec.SweepSpec`, located errors, and the
check that every family can be drawn (a passable gap, placeable obstacles, scenario files)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..sim.scenario import ScenarioIssue, _line_of
from ..sim.spec_files import read_spec_text, validated
from .families import scenario_files, try_place
from .spec import ScenariosFamily, ScenesFamily, SpecError, SweepSpec

__all__ = ["load_spec", "parse_spec"]


def load_spec(path: str | Path) -> SweepSpec:
    text, base = read_spec_text(path, SpecError)
    return parse_spec(text, str(path), base)


def parse_spec(text: str, source: str = "<spec>", base: Path | None = None) -> SweepSpec:
    spec = validated(SweepSpec, text, source, SpecError)
    spec._source = source
    spec._base = base or Path.cwd()
    _check_feasible(spec, text)
    return spec


def _check_feasible(spec: SweepSpec, text: str) -> None:
    """Refuse before running what cannot be drawn: a gap the robot cannot pass, obstacles that
    cannot all be placed with their gaps, scenario folders that hold nothing."""
    issues: list[ScenarioIssue] = []
    for i, f in enumerate(spec.families):
        loc: tuple[Any, ...] = ("families", i)
        if isinstance(f, ScenesFamily):
            if f.gap < 2 * spec.body_radius_mm:
                issues.append(ScenarioIssue(f"families[{i}].gap", f"a gap of {f.gap:g} mm is narrower than the robot "
                                            f"({2 * spec.body_radius_mm:g} mm across): no scene would be passable",
                                            _line_of(text, loc + ("gap",))))
            elif not try_place(f, spec.body_radius_mm):
                issues.append(ScenarioIssue(f"families[{i}].obstacles",
                                            f"cannot place {f.obstacles[1]} obstacles of size up to {f.size[1]:g} mm "
                                            f"with a {f.gap:g} mm gap within along {f.along} and offset {f.offset}: "
                                            "no passable scene; widen the offset range or lower the count",
                                            _line_of(text, loc + ("obstacles",))))
        elif isinstance(f, ScenariosFamily):
            try:
                if not scenario_files(f, spec.base):
                    issues.append(ScenarioIssue(f"families[{i}].path", "no scenario .toml file there",
                                                _line_of(text, loc + ("path",))))
            except OSError as e:
                issues.append(ScenarioIssue(f"families[{i}].path", str(e), _line_of(text, loc + ("path",))))
    if issues:
        raise SpecError(spec.source, issues, text)
