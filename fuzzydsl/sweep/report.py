"""What a user looks at: failures as replayable scenario files, and figures."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Sequence

from ..atomic import write_text
from .families import build
from .spec import SweepSpec

Row = dict[str, Any]


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"cannot write a non-finite number {v!r} to a scenario")
        r = repr(v)
        return r if any(c in r for c in ".e") else r + ".0"  # repr round-trips exactly
    if isinstance(v, str):
        return json.dumps(v)  # a TOML basic string is a JSON string for these characters
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def to_toml(d: dict[str, Any], header: str = "") -> str:
    """A scenario dict as TOML: scalars, then tables, then arrays of tables (one level deep)."""
    out = [f"# {line}" for line in header.splitlines()]
    tables, arrays = [], []
    for k, v in d.items():
        if isinstance(v, dict):
            tables.append((k, v))
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            arrays.append((k, v))
        elif isinstance(v, list) and not v:
            continue
        else:
            out.append(f"{k} = {_toml_value(v)}")

    def table(name: str, t: dict[str, Any]) -> None:
        out.append(f"\n[{name}]")
        subs = []
        for k, v in t.items():
            if isinstance(v, dict) and k != "params":
                subs.append((k, v))
            else:
                out.append(f"{k} = {_toml_value(v)}")
        for k, v in subs:
            table(f"{name}.{k}", v)

    for k, v in tables:
        table(k, v)
    for k, v in arrays:
        for item in v:
            out.append(f"\n[[{k}]]")
            out.extend(f"{kk} = {_toml_value(vv)}" for kk, vv in item.items())
    return "\n".join(out) + "\n"


def failure_scenario(spec: SweepSpec, row: Row) -> str:
    """Run ``row['run']`` of the spec with the row's controller, as a scenario file's text."""
    d, _ = build(spec, int(row["run"]))
    entry = next(c for c in spec.controllers if c.title == row["controller"])
    d["controller"] = {"name": entry.name, "params": entry.params}
    # the sweep's loop, so that the replay gives the row's floats bit for bit
    d.setdefault("simulation", {})["loop"] = "batched"
    head = (f"fuzzyc sweep {spec.source}: run {row['run']} with {row['controller']} ended "
            f"{row['reason']} ({row['position_error'] * 1e3:.1f} mm, {row['angle_error_deg']:+.2f} deg, "
            f"{row['collisions']} collisions).\nReplay: fuzzyc simulate THIS_FILE")
    return to_toml(d, head)


def write_failures(spec: SweepSpec, rows: Sequence[Row], folder: Path) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for r in rows:
        if r["success"]:
            continue
        p = folder / f"{r['controller']}_{r['kind']}_{int(r['run']):06d}.toml"
        write_text(p, failure_scenario(spec, r))
        out.append(p)
    return out


def worst_runs(rows: Sequence[Row], k: int = 3) -> list[Row]:
    """Failures first (contact, then the largest final error), else the largest final errors."""
    return sorted(rows, key=lambda r: (r["success"], -int(r["collisions"] > 0), -float(r["position_error"])))[:k]


def _replay(spec: SweepSpec, row: Row) -> Any:
    """The run of a row again, recorded (the same floats: the simulator is batch-independent)."""
    from ..sim.batch import simulate_runs
    from ..sim.registry import make_batch_controller
    from ..sim.scenario import Scenario

    d, _ = build(spec, int(row["run"]))
    sc = Scenario.model_validate(d)
    entry = next(c for c in spec.controllers if c.title == row["controller"])
    robot = sc.robot_params()
    (_, tr), = simulate_runs(make_batch_controller(entry.name, entry.params, robot), [sc.to_run()], robot, record=True)
    return tr


def plot_sweep(rows: Sequence[Row], controllers: Sequence[str], path: str | Path,
               spec: SweepSpec | None = None) -> None:
    """Success over bearing × final heading, CDFs of clearance and path ratio, and (with the
    spec) the worst runs drawn, one row of panels per controller."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from ..sim.plotting import save_figure

    n = len(controllers)
    cols = 4 if spec is not None else 3
    fig, axes = plt.subplots(n, cols, figsize=(4.7 * cols, 4 * n), squeeze=False)
    for i, c in enumerate(controllers):
        rs = [r for r in rows if r["controller"] == c]
        ax = axes[i][0]
        ok = [r for r in rs if r["success"]]
        bad = [r for r in rs if not r["success"]]
        ax.scatter([r["bearing"] for r in ok], [r["heading"] for r in ok], s=8, c="tab:green", label="success")
        ax.scatter([r["bearing"] for r in bad], [r["heading"] for r in bad], s=14, c="tab:red", marker="x",
                   label="failure")
        ax.set(xlabel="target bearing °", ylabel="final heading °", title=f"{c}: {len(ok)}/{len(rs)} succeeded")
        ax.legend(loc="upper right", fontsize=8)
        for ax, key, label in ((axes[i][1], "min_clearance", "min clearance (m)"),
                               (axes[i][2], "path_ratio", "path / straight line")):
            v = np.sort([float(r[key]) for r in rs if math.isfinite(float(r[key]))])
            if v.size:
                ax.step(v, np.arange(1, v.size + 1) / v.size, where="post")
            ax.set(xlabel=label, ylabel="fraction of runs", title=f"{c}: CDF of {label}")
            ax.grid(alpha=0.3)
        if spec is not None and rs:
            from ..sim.plotting import draw_path, draw_world

            ax = axes[i][3]
            for r in worst_runs(rs):
                tr = _replay(spec, r)
                draw_world(ax, tr.world)
                draw_path(ax, tr, label=f"run {r['run']}: {r['reason']}", outline_every=None)
            ax.set(xlabel="x mm", ylabel="y mm", title=f"{c}: worst runs", aspect="equal")
            ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    save_figure(fig, path)
