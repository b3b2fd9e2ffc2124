"""Run i of a sweep as a scenario (a TOML-shaped dict in mm and degrees) plus what was drawn.

Everything random about run i comes from ``numpy.random.default_rng(SeedSequence([seed, i]))``,
so a run is the same whichever chunk, worker or order computes it. The run is built through
the scenario schema (``Scenario.model_validate(d).to_run()``), so writing ``d`` out as a TOML
file gives back the same floats: ``fuzzyc simulate`` on it replays the run exactly.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

if sys.version_info >= (3, 11):
    import tomllib
else:  # the tomli backport, a dependency on 3.10
    import tomli as tomllib

from .spec import BODY_RADIUS_MM, PAPER_DIR, ScenariosFamily, ScenesFamily, SweepSpec, TargetsFamily

Drawn = dict[str, Any]


def scenario_files(f: ScenariosFamily, base: Path) -> list[Path]:
    paths = [f.path] if isinstance(f.path, str) else list(f.path)
    out: list[Path] = []
    for p in paths:
        q = PAPER_DIR if p == "paper" else (Path(p) if Path(p).is_absolute() else base / p)
        if q.is_dir():
            out.extend(sorted(q.glob("*.toml")))
        elif q.exists():
            out.append(q)
        else:
            raise OSError(f"{q}: no such file or folder")
    return out


def family_sizes(spec: SweepSpec) -> list[int]:
    sizes = []
    for f in spec.families:
        if isinstance(f, ScenariosFamily):
            sizes.append(len(scenario_files(f, spec.base)) * f.repeat)
        else:
            sizes.append(f.runs)
    return sizes


def total_runs(spec: SweepSpec) -> int:
    return sum(family_sizes(spec))


def rng_of(seed: int, index: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([seed, index]))


def _u(rng: np.random.Generator, r: list[float]) -> float:
    return float(r[0]) if r[0] == r[1] else float(rng.uniform(r[0], r[1]))


def _sim(spec: SweepSpec) -> dict[str, Any]:
    return spec.simulation.model_dump(exclude_none=True)


def _place(f: ScenesFamily, rng: np.random.Generator, d: float, ux: float, uy: float,
           count: int, sizes: list[float], shapes: list[str],
           body_radius: float = BODY_RADIUS_MM) -> list[dict[str, Any]] | None:
    """Obstacles with pairwise free gaps ≥ f.gap (circumscribed circles), clear of start and target."""
    placed: list[tuple[float, float, float]] = []
    out: list[dict[str, Any]] = []
    clear_end = body_radius + 50.0
    for j in range(count):
        rad = sizes[j] * (math.sqrt(2.0) if shapes[j] == "square" else 1.0)
        for _ in range(200):
            s, o = _u(rng, f.along) * d, _u(rng, f.offset)
            cx, cy = s * ux - o * uy, s * uy + o * ux
            if math.hypot(cx, cy) - rad < clear_end or math.hypot(cx - d * ux, cy - d * uy) - rad < clear_end:
                continue
            if all(math.hypot(cx - px, cy - py) - rad - pr >= f.gap for px, py, pr in placed):
                break
        else:
            return None
        placed.append((cx, cy, rad))
        h = sizes[j]
        if shapes[j] == "circle":
            out.append({"type": "circle", "x": cx, "y": cy, "radius": h})
        else:
            out.append({"type": "polygon", "vertices": [[cx - h, cy - h], [cx + h, cy - h], [cx + h, cy + h], [cx - h, cy + h]]})
    return out


def _feasible(f: ScenesFamily, body_radius: float = BODY_RADIUS_MM) -> bool:
    rng = np.random.default_rng(0)
    d = f.distance[0] if f.distance[0] > 0 else f.distance[1]
    n = f.obstacles[1]
    return any(_place(f, rng, d, 1.0, 0.0, n, [f.size[1]] * n, [f.shapes[-1]] * n, body_radius) is not None
               for _ in range(20))


def try_place(f: ScenesFamily, body_radius: float = BODY_RADIUS_MM) -> bool:
    return _feasible(f, body_radius)


def _perturb(spec: SweepSpec, rng: np.random.Generator, d: dict[str, Any], drawn: Drawn, dt: float) -> None:
    p = spec.perturbation
    sens = {**d.get("sensors", {}), **spec.sensors}
    if p.ir_noise > 0:
        sens.update(noise=True, noise_sigma=p.ir_noise)
    sens["seed"] = int(rng.integers(0, 2**63))
    d["sensors"] = sens
    wr = [float(x) for x in rng.normal(0.0, p.wheel_radius_error, 3)] if p.wheel_radius_error > 0 else [0.0, 0.0, 0.0]
    lat_s = _u(rng, p.latency)
    lat = round(lat_s / dt) * dt  # whole periods, written as seconds
    se = [float(x) for x in (rng.normal(0, p.start_error[0], 2).tolist() + [rng.normal(0, p.start_error[1])])] \
        if max(p.start_error) > 0 else [0.0, 0.0, 0.0]
    if any(wr) or lat or any(se):
        d["perturbation"] = {"wheel_radius_error": wr, "latency": lat, "start_error": se}
    drawn.update(ir_noise=sens.get("noise_sigma", 0.005) if sens.get("noise") else 0.0,
                 wheel_err_1=wr[0], wheel_err_2=wr[1], wheel_err_3=wr[2], latency=lat,
                 start_err_x=se[0], start_err_y=se[1], start_err_phi=se[2])


def build(spec: SweepSpec, index: int) -> tuple[dict[str, Any], Drawn]:
    """(scenario dict, drawn parameters) of run ``index`` (0-based over all families)."""
    sizes = family_sizes(spec)
    j, local = 0, index
    while local >= sizes[j]:
        local -= sizes[j]
        j += 1
    f = spec.families[j]
    rng = rng_of(spec.seed, index)
    drawn: Drawn = {"run": index, "family": j, "kind": f.kind}
    if isinstance(f, ScenariosFamily):
        path = scenario_files(f, spec.base)[local % (sizes[j] // f.repeat)]
        d = tomllib.loads(path.read_text(encoding="utf-8"))
        d.pop("controller", None)
        d["name"] = f"{path.stem}" + (f"_{local // (sizes[j] // f.repeat)}" if f.repeat > 1 else "")
        drawn["scenario"] = str(path)
    else:
        for _attempt in range(100):
            dist, bear = _u(rng, f.distance), _u(rng, f.bearing)
            head, ux, uy = _u(rng, f.heading), math.cos(math.radians(bear)), math.sin(math.radians(bear))
            sh = _u(rng, f.start_heading) if isinstance(f, TargetsFamily) else 0.0
            obst: list[dict[str, Any]] = []
            if isinstance(f, ScenesFamily):
                n = int(rng.integers(f.obstacles[0], f.obstacles[1] + 1))
                sz = [_u(rng, f.size) for _ in range(n)]
                shp = [str(rng.choice(f.shapes)) for _ in range(n)]
                placed = _place(f, rng, dist, ux, uy, n, sz, shp, spec.body_radius_mm)
                if placed is None:
                    continue
                obst = placed
            break
        else:
            raise ValueError(f"families[{j}]: could not place a passable scene for run {index} in 100 draws")
        d = {"name": f"{f.kind}{index:06d}", "start": {"x": 0.0, "y": 0.0, "phi": sh},
             "target": {"x": dist * ux, "y": dist * uy, "phi": head}, "obstacles": obst, "simulation": _sim(spec)}
        drawn.update(distance=dist, bearing=bear, heading=head, start_heading=sh, obstacles=len(obst))
    if spec.robot is not None:  # the spec's [robot] over the file's
        d["robot"] = {**d.get("robot", {}), **spec.robot_overrides()}
    dt = float(d.get("simulation", {}).get("dt", 0.05))
    _perturb(spec, rng, d, drawn, dt)
    drawn.setdefault("distance", math.hypot(d["target"]["x"] - d.get("start", {}).get("x", 0.0),
                                            d["target"]["y"] - d.get("start", {}).get("y", 0.0)))
    drawn.setdefault("bearing", math.degrees(math.atan2(d["target"]["y"], d["target"]["x"])))
    drawn.setdefault("heading", d["target"]["phi"])
    drawn.setdefault("obstacles", len(d.get("obstacles", [])))
    return d, drawn
