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
