"""What a tune reports: before/after on the held-out validation, convergence, what moved most."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Sequence

from .optimise import History
from .spec import Problem


def moved(problem: Problem, x: Sequence[float], top: int = 10) -> list[tuple[str, float, float, float]]:
    """(path, before, after, move as a fraction of its range), largest moves first."""
    out = []
    for (key, p), v in zip(problem.params, x):
        name = p.path if key == "gains" or len(problem.files) == 1 else f"{key}:{p.path}"
        before = p.x0
        out.append((name, before, v, abs(v - before) / (p.hi - p.lo)))
    return sorted(out, key=lambda t: -t[3])[:top]


def format_moved(rows: Sequence[tuple[str, float, float, float]]) -> str:
    lines = [f"  {'parameter':34s} {'before':>10s} {'after':>10s} {'moved':>7s}"]
    lines += [f"  {n:34s} {b:10.4g} {a:10.4g} {100 * f:6.1f}%" for n, b, a, f in rows]
    return "\n".join(lines)


def format_data(before: dict[str, float], after: dict[str, float], label: str) -> str:
    lines = [f"RMS error on {label}:", f"  {'output':16s} {'before':>12s} {'after':>12s}"]
    lines += [f"  {k:16s} {before[k]:12.6g} {after[k]:12.6g}" for k in before]
    return "\n".join(lines)


def sweep_table(summ_before: dict[str, Any], summ_after: dict[str, Any]) -> str:
    """Side by side: success, collisions, position/angle error, path ratio, clearance."""
    def get(s: dict[str, Any], k: str, stat: str, scale: float = 1.0) -> str:
        v = s.get(k)
        return "—" if v is None else f"{v[stat] * scale:.4g}"

    rows = [("runs", str(summ_before["runs"]), str(summ_after["runs"])),
            ("success", str(summ_before["success"]), str(summ_after["success"])),
            ("collisions", str(summ_before["collisions"]), str(summ_after["collisions"]))]
    for k, stat, scale, unit in (("position_error", "p95", 1e3, "mm"), ("angle_error_abs", "p95", 1.0, "deg"),
                                 ("path_ratio", "median", 1.0, ""), ("path_ratio", "p95", 1.0, ""),
                                 ("time_to_settle", "median", 1.0, "s"), ("min_clearance", "median", 1e3, "mm")):
        rows.append((f"{k} {stat}" + (f" ({unit})" if unit else ""), get(summ_before, k, stat, scale),
                     get(summ_after, k, stat, scale)))
    lines = [f"  {'':30s} {'before':>10s} {'after':>10s}"]
    lines += [f"  {a:30s} {b:>10s} {c:>10s}" for a, b, c in rows]
    return "\n".join(lines)


def plot_convergence(h: History, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..atomic import replacing

    gens = list(range(1, len(h.best) + 1))
    fig, ax = plt.subplots(figsize=(6, 3.5))
    best_so_far, b = [], math.inf
    for c in h.best:
        b = min(b, c)
        best_so_far.append(b)
    ax.plot(gens, best_so_far, label="best so far")
    ax.plot(gens, [m if m < 1e9 else math.nan for m in h.median], label="generation median", alpha=0.7)
    if h.start_cost is not None:
        ax.axhline(h.start_cost, color="grey", ls=":", label="start")
    ax.set_xlabel("generation")
    ax.set_ylabel("cost")
    ax.legend()
    fig.tight_layout()
    with replacing(path) as tmp:
        fig.savefig(tmp, format=path.suffix.lstrip(".") or "png")
    plt.close(fig)


#: Issue 15's goals for the navigator on its validation family.
GOALS = (("settled without contact", "≥ 99.5 %"), ("position error (settled, max)", "≤ 5 mm"),
         ("angle error (settled, max)", "≤ 0.5°"), ("free-space path ratio (max)", "≤ 1.02"),
         ("obstacle runs with clearance ≥ 5 cm", "≥ 99 %"), ("runs with a collision", "0"))


def goal_figures(rows: Sequence[dict[str, Any]]) -> list[str]:
    """The measured value of each of :data:`GOALS`, from sweep rows (as written by
    ``fuzzyc sweep -o``: one row per run)."""
    n = len(rows)
    ok = [r for r in rows if _true(r["success"])]
    settled = [r for r in rows if _true(r["reached"])]
    free = [r for r in rows if int(float(r["obstacles"])) == 0 and math.isfinite(float(r["path_ratio"]))]
    scenes = [r for r in rows if int(float(r["obstacles"])) > 0]
    clear = [r for r in scenes if float(r["min_clearance"]) >= 0.05]

    def mx(rs: Sequence[dict[str, Any]], k: str, scale: float = 1.0, f: Any = float) -> str:
        return f"{max(abs(f(r[k])) for r in rs) * scale:.4g}" if rs else "—"

    return [f"{len(ok)}/{n} = {100 * len(ok) / max(n, 1):.2f} %",
            mx(settled, "position_error", 1e3) + " mm", mx(settled, "angle_error_deg") + "°",
            mx(free, "path_ratio") + f" (p95 {_p95([float(r['path_ratio']) for r in free]):.4g}, {len(free)} runs)",
            f"{len(clear)}/{len(scenes)} = {100 * len(clear) / max(len(scenes), 1):.2f} %",
            str(sum(int(float(r["collisions"])) > 0 for r in rows))]


def format_goals(columns: dict[str, list[str]]) -> str:
    """One row per goal, one column per label (e.g. before / after)."""
    labels = list(columns)
    lines = [f"  {'goal':38s} {'target':>9s} " + " ".join(f"{lab:>34s}" for lab in labels)]
    for i, (name, target) in enumerate(GOALS):
        lines.append(f"  {name:38s} {target:>9s} " + " ".join(f"{columns[lab][i]:>34s}" for lab in labels))
    return "\n".join(lines)


def _true(v: Any) -> bool:
    return v is True or str(v) == "True"


def _p95(v: list[float]) -> float:
    import numpy as np

    return float(np.percentile(v, 95)) if v else math.nan


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m fuzzydsl.tune.report ROWS.csv...``: the goals table of sweep result files."""
    import csv
    import sys

    paths = list(argv if argv is not None else sys.argv[1:])
    cols: dict[str, list[str]] = {}
    for p in paths:
        with open(p, encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
        for c in dict.fromkeys(r["controller"] for r in rows):
            cols[f"{Path(p).stem}:{c}"] = goal_figures([r for r in rows if r["controller"] == c])
    print(format_goals(cols))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
