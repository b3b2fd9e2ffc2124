"""The paper's experiment sets, run side by side with the paper's own numbers.

Sets (``fuzzyc reproduce SET``):

``table2``     target (3500, 2000) mm at 0/20/40/60/80°, single fuzzy-PI (section 3), Table 2;
``table3``     the same targets, two-controller fuzzy-PI (section 4), Table 3;
``quadrants``  (±3500, ±2000) mm at 10°, single fuzzy-PI (Fig. 9: no numbers printed);
``obstacles``  one, two and three obstacles (sections 5.2, 6), fuzzy-PI + avoidance;
``best``       all twelve scenarios with our ``best`` controller, against the bounds we set
               ourselves: final angle error ≤ 0.5° and path ≤ 1.01 × the straight line on the
               targets and quadrants; no collision and ≥ 5 cm clearance with obstacles.

Scenario files come from ``examples/scenarios`` (override with ``scenarios_dir``); their
``[controller]`` table is replaced by the set's controller.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence, TextIO

from .controllers import make_controller
from .metrics import Metrics, compute_metrics
from .runner import Trajectory, run_scenario
from .scenario import ScenarioError, load_scenario

from .. import data

#: The built-in scenarios (package data; ``examples/scenarios/`` in a checkout).
SCENARIOS_DIR = data.scenarios_dir()

TARGETS = tuple(f"target_3500_2000_phi{a}.toml" for a in (0, 20, 40, 60, 80))
QUADRANTS = (
    "quadrant1_3500_2000_phi10.toml",
    "quadrant2_m3500_2000_phi10.toml",
    "quadrant3_m3500_m2000_phi10.toml",
    "quadrant4_3500_m2000_phi10.toml",
)
OBSTACLES = (
    "obstacle_left_2000_1500_phi40.toml",
    "obstacles_two_2500_2000_phi30.toml",
    "obstacles_three_2500_2000_phi30.toml",
)


@dataclass(frozen=True)
class PaperRow:
    """One column of the paper's Table 2 or 3, as printed."""

    desired_deg: float
    final_deg: float
    angle_error_deg: float
    travelled: float  # m
    distance_error_pct: float


# Masmoudi et al., Table 2: "The travelled distance length related to the final robot angle for
# the target destination (3500, 2000)" — single fuzzy-PI (section 3). Straight line 4.031 m.
PAPER_TABLE2: dict[str, PaperRow] = {
    TARGETS[0]: PaperRow(0, 4.2, -4.2, 4.041, 0.2),
    TARGETS[1]: PaperRow(20, 18.1, 1.9, 4.155, 3),
    TARGETS[2]: PaperRow(40, 40.3, -0.3, 4.742, 17.6),
    TARGETS[3]: PaperRow(60, 57.9, 2.1, 6.159, 55),
    TARGETS[4]: PaperRow(80, 76.7, 3.3, 15.361, 281),
}

# Masmoudi et al., Table 3: "The optimized travelled distance length related to the final robot
# angle the target destination (3500, 2000)" — two fuzzy-PI controllers (section 4).
PAPER_TABLE3: dict[str, PaperRow] = {
    TARGETS[0]: PaperRow(0, 5.3, -5.3, 4.047, 0.3),
    TARGETS[1]: PaperRow(20, 17.74, 2.26, 4.111, 1.9),
    TARGETS[2]: PaperRow(40, 44.1, -4.1, 4.203, 4.2),
    TARGETS[3]: PaperRow(60, 61.75, 1.75, 4.496, 11.5),
    TARGETS[4]: PaperRow(80, 82, 2.2, 8.258, 104),
}

#: Our own bounds for ``best``.
BEST_MAX_ANGLE_ERROR_DEG = 0.5
BEST_MAX_PATH_RATIO = 1.01
BEST_MIN_CLEARANCE = 0.05  # m


@dataclass(frozen=True)
class ExperimentSet:
    key: str
    title: str
    scenarios: tuple[str, ...]
    controller: str
    kind: str  # "table", "quadrants", "obstacles", "best": which columns to print
    paper: Mapping[str, PaperRow] | None = None


SETS: dict[str, ExperimentSet] = {
    "table2": ExperimentSet("table2", "Table 2 — single fuzzy-PI (section 3), target (3500, 2000) mm",
                            TARGETS, "fuzzy_pi", "table", PAPER_TABLE2),
    "table3": ExperimentSet("table3", "Table 3 — two fuzzy-PI controllers (section 4), target (3500, 2000) mm",
                            TARGETS, "two_fuzzy_pi", "table", PAPER_TABLE3),
    "quadrants": ExperimentSet("quadrants", "Fig. 9 — four quadrants (±3500, ±2000) mm at 10°, single fuzzy-PI",
                               QUADRANTS, "fuzzy_pi", "quadrants"),
    "obstacles": ExperimentSet("obstacles", "Sections 5.2 and 6 — obstacles, two fuzzy-PI + fuzzy avoidance",
                               OBSTACLES, "avoidance", "obstacles"),
    "best": ExperimentSet("best", "Ours — speed and heading from rules/nav_*.fz, blended travel-frame IR avoidance",
                          TARGETS + QUADRANTS + OBSTACLES, "best", "best"),
}


@dataclass
class Run:
    scenario: str
    metrics: Metrics
    trajectory: Trajectory
    seconds: float
    paper: PaperRow | None = None
    obstacles: bool = False

    @property
    def path_ratio(self) -> float:
        m = self.metrics
        return m.travelled / m.straight if m.straight > 0 else math.nan

    def passes_best(self) -> bool:
        """Our bounds: angle and path on free runs; collisions and clearance with obstacles."""
        m = self.metrics
        if not m.reached:
            return False
        if self.obstacles:
            return m.collisions == 0 and m.min_clearance >= BEST_MIN_CLEARANCE
        return abs(m.angle_error_deg) <= BEST_MAX_ANGLE_ERROR_DEG and self.path_ratio <= BEST_MAX_PATH_RATIO


@dataclass
class SetResult:
    set: ExperimentSet
    controller: str
    runs: list[Run] = field(default_factory=list)
    seconds: float = 0.0


def progress_bar(stream: TextIO | None = None) -> Callable[[int, int, str], None]:
    """A one-line stderr progress bar: ``[#####.....] 3/5 name``; silent if not a terminal."""
    out = stream if stream is not None else sys.stderr
    if not getattr(out, "isatty", lambda: False)():
        return lambda i, n, label: None

    def show(i: int, n: int, label: str) -> None:
        width = 24
        full = int(width * i / n) if n else width
        out.write(f"\r[{'#' * full}{'.' * (width - full)}] {i}/{n} {label[:40]:<40}")
        if i >= n:
            out.write("\r" + " " * (width + 50) + "\r")
        out.flush()

    return show


def run_set(
    key: str,
    controller: str | None = None,
    params: Mapping[str, Any] | None = None,
    scenarios_dir: str | Path | None = None,
    progress: Callable[[int, int, str], None] | None = None,
) -> SetResult:
    """Run every scenario of set ``key`` with its controller (or ``controller``/``params``).

    Raises KeyError for an unknown set or controller, ScenarioError for a missing or bad
    scenario file.
    """
    if key not in SETS:
        raise KeyError(f"unknown set {key!r}; known: {', '.join(SETS)}")
    es = SETS[key]
    name = controller or es.controller
    folder = Path(scenarios_dir) if scenarios_dir is not None else SCENARIOS_DIR
    res = SetResult(es, name)
    t_all = time.perf_counter()
    n = len(es.scenarios)
    for i, fname in enumerate(es.scenarios):
        if progress:
            progress(i, n, fname)
        sc = load_scenario(folder / fname)
        try:
            ctrl = make_controller(name, params or {}, sc.robot_params())
        except KeyError as e:
            raise KeyError(str(e.args[0])) from None
        t0 = time.perf_counter()
        traj = run_scenario(sc, ctrl)
        dt = time.perf_counter() - t0
        paper = es.paper.get(fname) if es.paper else None
        res.runs.append(Run(fname.removesuffix(".toml"), compute_metrics(traj), traj, dt, paper, bool(sc.obstacles)))
    if progress:
        progress(n, n, "done")
    res.seconds = time.perf_counter() - t_all
    return res


# ------------------------------------------------------------------ text
def _f(x: float, nd: int = 3) -> str:
    if x is None or not math.isfinite(x):
        return "—"
    return f"{x + 0.0 if round(x, nd) != 0 else 0.0:.{nd}f}"  # no "-0.00"


def _render(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    w = [max(len(h), *(len(r[i]) for r in rows)) if rows else len(h) for i, h in enumerate(header)]

    def line(cells: Sequence[str]) -> str:
        return "  ".join(c.rjust(w[i]) if i else c.ljust(w[i]) for i, c in enumerate(cells))

    return "\n".join([line(header), line(["-" * x for x in w]), *(line(r) for r in rows)])


#: What the Table 2/3 reproduction models, printed beside the numbers (see FuzzyPI's docstring).
TABLE_MODEL = (
    "model: the PI's world-frame output (eq. (6)) is sent to the robot-frame velocity interface "
    "without eq. (5)'s rotation P(φ) (coupling = robot). With P(φ) applied (coupling = world) the "
    "path stays straight at every angle and Table 2's growth with the final angle vanishes; the "
    "unrotated send is the one mechanism we found that makes the path grow with the angle, and it "
    "overshoots the paper at large angles (see the 80° column). The paper's 0° column (final "
    "angle 4.2° / 5.3°) cannot be reproduced: starting at 0° with a 0° goal, no model here ever "
    "turns the robot, so its final angle is 0°."
)


def stop_rule(res: SetResult) -> str:
    """The stopping rule the set's figures are measured with."""
    if not res.runs:
        return ""
    c = res.runs[0].trajectory.config
    return (f"stop: settled within {c.pos_tol * 1e3:g} mm and {math.degrees(c.ang_tol):g}° at under "
            f"{c.settle_speed * 1e3:g} mm/s and {math.degrees(c.settle_omega):g}°/s, contact, stalled "
            f"{c.stall_time:g} s, or {c.max_steps * c.dt:g} s; figures are taken at that pose")


def format_result(res: SetResult) -> str:
    """The set's table, our numbers beside the paper's where it printed any."""
    es = res.set
    out = [f"{es.title}", f"controller: {res.controller}", stop_rule(res)]
    if es.kind == "table":
        out.append(TABLE_MODEL)
    out.append("")
    if es.kind == "table":
        # Laid out as the paper prints Tables 2 and 3: one column per desired angle.
        header = ["", ""] + [f"{math.degrees(r.trajectory.target.phi):.0f}°" for r in res.runs]
        rows = []
        # (label, the paper's field, our Metrics field, decimals)
        for label, paper_key, ours_key, nd in (
            ("final angle °", "final_deg", "final_phi_deg", 2),
            ("angle error °", "angle_error_deg", "angle_error_deg", 2),
            ("travelled m", "travelled", "travelled", 3),
            ("distance error %", "distance_error_pct", "distance_error_pct", 1),
        ):
            rows.append([label, "paper"] + [_f(float(getattr(r.paper, paper_key)), nd) if r.paper else "—"
                                            for r in res.runs])
            rows.append(["", "ours"] + [_f(float(getattr(r.metrics, ours_key)), nd) for r in res.runs])
        rows.append(["time s", "ours"] + [_f(r.metrics.time, 1) for r in res.runs])
        rows.append(["stop", "ours"] + [r.metrics.reason for r in res.runs])
    elif es.kind == "quadrants":
        header = ["scenario", "target mm", "final °", "ang. err °", "travelled m", "straight m", "dist. err %",
                  "time s", "stop"]
        rows = [[r.scenario, f"({r.trajectory.target.x * 1e3:.0f}, {r.trajectory.target.y * 1e3:.0f})",
                 _f(r.metrics.final_phi_deg, 2), _f(r.metrics.angle_error_deg, 2), _f(r.metrics.travelled),
                 _f(r.metrics.straight), _f(r.metrics.distance_error_pct, 1), _f(r.metrics.time, 1), r.metrics.reason]
                for r in res.runs]
    elif es.kind == "obstacles":
        header = ["scenario", "obstacles", "travelled m", "straight m", "dist. err %", "min clearance cm",
                  "collisions", "ang. err °", "time s", "stop"]
        rows = [[r.scenario, str(len(r.trajectory.world.obstacles)), _f(r.metrics.travelled), _f(r.metrics.straight),
                 _f(r.metrics.distance_error_pct, 1), _f(r.metrics.min_clearance * 100, 1), str(r.metrics.collisions),
                 _f(r.metrics.angle_error_deg, 2), _f(r.metrics.time, 1), r.metrics.reason] for r in res.runs]
    else:
        header = ["scenario", "ang. err °", "travelled m", "straight m", "ratio", "min clearance cm", "collisions",
                  "time s", "stop", "bound", "pass"]
        rows = []
        for r in res.runs:
            m = r.metrics
            bound = (f"no collision, ≥ {BEST_MIN_CLEARANCE * 100:.0f} cm" if r.obstacles
                     else f"≤ {BEST_MAX_ANGLE_ERROR_DEG}°, ≤ {BEST_MAX_PATH_RATIO}×")
            rows.append([r.scenario, _f(m.angle_error_deg, 2), _f(m.travelled), _f(m.straight), _f(r.path_ratio, 4),
                         _f(m.min_clearance * 100, 1), str(m.collisions), _f(m.time, 1), m.reason, bound,
                         "yes" if r.passes_best() else "NO"])
    out.append(_render(header, rows))
    if es.kind == "best" or res.controller == "best":
        ok = sum(r.passes_best() for r in res.runs)
        out.append(f"\n{ok}/{len(res.runs)} runs within our bounds")
    out.append(f"\n{len(res.runs)} runs in {res.seconds:.2f} s (simulation {sum(r.seconds for r in res.runs):.2f} s)")
    return "\n".join(out)


def _num(x: float) -> float | None:
    return x if math.isfinite(x) else None


def result_json(res: SetResult) -> dict[str, Any]:
    """Machine-readable form of a set result (SI units, angles in degrees; inf → null)."""
    runs = []
    for r in res.runs:
        m = r.metrics
        d: dict[str, Any] = {
            "scenario": r.scenario,
            "desired_phi_deg": math.degrees(r.trajectory.target.phi),
            "target_x": r.trajectory.target.x,
            "target_y": r.trajectory.target.y,
            **{k: (_num(v) if isinstance(v, float) else v) for k, v in m.as_dict().items()},
            "path_ratio": _num(r.path_ratio),
            "obstacles": len(r.trajectory.world.obstacles),
            "wall_seconds": r.seconds,
            "within_best_bounds": r.passes_best(),
        }
        if r.paper is not None:
            d["paper"] = {"final_phi_deg": r.paper.final_deg, "angle_error_deg": r.paper.angle_error_deg,
                          "travelled": r.paper.travelled, "distance_error_pct": r.paper.distance_error_pct}
        runs.append(d)
    out = {"set": res.set.key, "title": res.set.title, "controller": res.controller, "seconds": res.seconds,
           "stop_rule": stop_rule(res), "runs": runs}
    if res.set.kind == "table":
        out["model"] = TABLE_MODEL
    return out


__all__ = [
    "SETS", "ExperimentSet", "PaperRow", "PAPER_TABLE2", "PAPER_TABLE3", "Run", "SetResult", "run_set",
    "format_result", "result_json", "progress_bar", "ScenarioError",
    "BEST_MAX_ANGLE_ERROR_DEG", "BEST_MAX_PATH_RATIO", "BEST_MIN_CLEARANCE",
]
