"""What a differential check reports: one ``Failure`` per disagreement, with a one-line reason."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from typing import Any

NEAR_TIE = 1e-12  # a rounding-sensitive comparison this close (relative) is a near tie


@dataclass
class Failure:
    check: str  # which comparison: engine, c-double, c-float, c-build, lut, peer, fis, fcl, fll, spec, load
    category: str  # what kind: value, fired, firing, error-mode, exception, warning, ...
    detail: str  # human-readable specifics (values, tolerance)
    output: str | None = None
    point: dict[str, float] | None = None
    expected: float | None = None
    got: float | None = None
    construct: str = ""  # mode/defuzzifier or similar, for grouping
    tie: str = ""  # "", "near tie 3e-17", "exact tie": rounding may decide (see Margin)
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def key(self) -> str:
        """The grouping key of the long run's summary."""
        parts = [self.check, self.category]
        if self.construct:
            parts.append(self.construct)
        if self.tie:
            parts.append(self.tie.split(" ")[0] + "-tie")
        return "/".join(parts)

    def line(self) -> str:
        where = f" at {json.dumps(self.point)}" if self.point is not None else ""
        out = f" output {self.output}" if self.output else ""
        tie = f" [{self.tie}]" if self.tie else ""
        return f"{self.check}: {self.category}{out}{where}: {self.detail}{tie}"

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def tie_note(near: float | None, ties: int) -> str:
    if ties:
        return "exact tie"
    if near is not None and near < NEAR_TIE:
        return f"near tie {near:.1e}"
    return ""
