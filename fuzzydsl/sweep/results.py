"""The result table: rows → CSV / Parquet, and the summary per controller."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..atomic import write_text

Row = dict[str, Any]
#: Metrics summarised per controller (median / p95 / max).
SUMMARY_METRICS = ("position_error", "angle_error_abs", "path_ratio", "time_to_settle", "min_clearance",
                   "peak_wheel_rpm", "peak_accel")


def sort_rows(rows: Sequence[Row], controllers: Sequence[str]) -> list[Row]:
    order = {c: i for i, c in enumerate(controllers)}
    return sorted(rows, key=lambda r: (order.get(r["controller"], 1 << 30), r["run"]))


def columns(rows: Sequence[Row]) -> list[str]:
    cols: list[str] = []
    for r in rows:
        for k in r:
            if k not in cols:
                cols.append(k)
    return cols


def write_table(rows: Sequence[Row], path: str | Path) -> None:
    path = Path(path)
    if path.suffix == ".parquet":
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            raise RuntimeError(f"{path}: writing Parquet needs pyarrow (pip install pyarrow); use .csv") from None
        cols = columns(rows)
        table = pa.table({c: [r.get(c) for r in rows] for c in cols})
        tmp = path.with_name(f".{path.name}.tmp")
        try:
            pq.write_table(table, tmp)
            tmp.replace(path)
        finally:
            tmp.unlink(missing_ok=True)  # a failed write leaves no half-written file
        return
    buf = io.StringIO()
    cols = columns(rows)
    w = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()})
    write_text(path, buf.getvalue())


def _val(r: Row, k: str) -> float:
    if k == "angle_error_abs":
        return abs(float(r["angle_error_deg"]))
    return float(r[k])


def summary(rows: Sequence[Row], controllers: Sequence[str]) -> list[dict[str, Any]]:
    out = []
    for c in controllers:
        rs = [r for r in rows if r["controller"] == c]
        if not rs:
            continue
        s: dict[str, Any] = {"controller": c, "runs": len(rs), "success": sum(r["success"] for r in rs),
                             "settled": sum(r["reached"] for r in rs),
                             "collisions": sum(r["collisions"] > 0 for r in rs),
                             "reasons": {k: sum(r["reason"] == k for r in rs) for k in
                                         ("settled", "contact", "stalled", "time_limit")}}
        for k in SUMMARY_METRICS:
            v = np.array([_val(r, k) for r in rs], dtype=float)
            v = v[np.isfinite(v)]
            s[k] = {"median": float(np.median(v)), "p95": float(np.percentile(v, 95)), "max": float(v.max())} \
                if v.size else None
        out.append(s)
    return out


def _f(x: float | None, nd: int = 3) -> str:
    return "—" if x is None or not math.isfinite(x) else f"{x:.{nd}f}"


def format_summary(summ: Sequence[dict[str, Any]]) -> str:
    lines = []
    for s in summ:
        r = s["reasons"]
        lines.append(f"{s['controller']}: {s['success']}/{s['runs']} succeeded (settled without contact); "
                     f"settled {r['settled']}, contact {r['contact']}, stalled {r['stalled']}, time limit {r['time_limit']}")
        lines.append(f"  {'metric':22s} {'median':>10s} {'p95':>10s} {'max':>10s}")
        for k in SUMMARY_METRICS:
            v = s[k]
            if v is None:
                lines.append(f"  {k:22s} {'—':>10s} {'—':>10s} {'—':>10s}")
                continue
            scale, unit = {"position_error": (1e3, "mm"), "min_clearance": (1e3, "mm")}.get(k, (1.0, ""))
            lines.append(f"  {(k + (' ' + unit if unit else '')):22s} {_f(v['median'] * scale):>10s} "
                         f"{_f(v['p95'] * scale):>10s} {_f(v['max'] * scale):>10s}")
    return "\n".join(lines)
