"""Run one scenario file in the Robotino simulator.

Prints the final pose and its error, the travelled distance against the straight line, the
time, the smallest obstacle clearance and the collisions; ``--json`` prints the same as one
JSON object. ``--csv`` writes the trajectory (one row per control period), ``--plot`` the
paper's kind of figure (path with obstacles and robot outline; x, y, φ; IR voltages; speeds).

Controllers: pi, fuzzy_pi (section 3), two_fuzzy_pi (section 4), avoidance (section 5),
straight and best (ours). ``--param KEY=VALUE`` (repeatable; VALUE is JSON, else a string)
overrides the scenario's [controller.params] (several may follow one --param: ``--param a=1
b=2``). Exit status: 0 reached the target, 1 stopped elsewhere (bumper, step limit) or an
invalid scenario, 2 a bad argument or an unreadable scenario.
"""

from __future__ import annotations

from ..atomic import write_text
from ._common import EXIT_FINDINGS, EXIT_USAGE, split_items
import argparse
import csv
import io
import json
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

if TYPE_CHECKING:
    from ..sim.batch_api import BatchController
    from ..sim.controllers import Controller

NAME = "simulate"
LIST_FLAGS = ("--param",)
HELP = "run one scenario in the Robotino simulator"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", metavar="SCENARIO.toml",
                   help="scenario file (TOML, mm and degrees), or the name of a built-in one "
                        "(e.g. target_3500_2000_phi40) when no file of that name exists")
    p.add_argument("--controller", metavar="NAME", help="controller to use instead of the scenario's")
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                   help="controller parameter (JSON value), repeatable")
    p.add_argument("--plot", metavar="OUT.png", help="write a figure of the run")
    p.add_argument("--csv", metavar="TRAJ.csv", help="write the trajectory as CSV")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.add_argument("--batched", action="store_true",
                   help="run through the sweep's lockstep loop (slower; bit for bit a sweep's row), as "
                        "[simulation] loop = \"batched\" does")


def _error(msg: str) -> int:
    print(f"fuzzyc simulate: {msg}", file=sys.stderr)
    return 2


def parse_params(items: list[str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for item in split_items(items):  # "a=1,b=[1,2]" is two items
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--param expects KEY=VALUE, got {item!r}")
        try:
            out[key.strip()] = json.loads(value)
        except json.JSONDecodeError:
            out[key.strip()] = value
    return out


def _num(x: float) -> float | None:
    return x if math.isfinite(x) else None


def results(traj: Any, metrics: Any, scenario: str, controller: str) -> dict[str, Any]:
    """The run summary printed by ``--json`` (SI units, angles in degrees, inf → null)."""
    g = traj.target
    m = metrics
    return {
        "scenario": scenario,
        "controller": controller,
        "reached": m.reached,
        "reason": m.reason,
        "final_x": m.final_x,
        "final_y": m.final_y,
        "final_phi_deg": m.final_phi_deg,
        "error_x": m.final_x - g.x,
        "error_y": m.final_y - g.y,
        "position_error": m.position_error,
        "angle_error_deg": m.angle_error_deg,
        "travelled": m.travelled,
        "straight": m.straight,
        "distance_error_pct": _num(m.distance_error_pct),
        "time": m.time,
        "steps": m.steps,
        "min_clearance": _num(m.min_clearance),
        "collisions": m.collisions,
    }


CSV_COLUMNS = ("t", "x", "y", "phi", "vx", "vy", "omega", "cmd_vx", "cmd_vy", "cmd_omega", "m1", "m2", "m3",
               *(f"ir{i}" for i in range(1, 10)), "bumper", "mode", "saturated", "accel_limited")


def write_csv(traj: Any, path: str | Path) -> None:
    """Trajectory CSV (SI units, rpm, volts), written to a temporary file and renamed."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for k in range(traj.n):
        w.writerow([
            f"{traj.t[k]:.4f}", f"{traj.x[k]:.6f}", f"{traj.y[k]:.6f}", f"{traj.phi[k]:.6f}",
            f"{traj.vx[k]:.6f}", f"{traj.vy[k]:.6f}", f"{traj.omega[k]:.6f}",
            f"{traj.cmd_vx[k]:.6f}", f"{traj.cmd_vy[k]:.6f}", f"{traj.cmd_omega[k]:.6f}",
            *(f"{v:.3f}" for v in traj.wheel_rpm[k]), *(f"{v:.4f}" for v in traj.ir[k]),
            int(traj.bumper[k]), int(traj.mode[k]), int(traj.saturated[k]), int(traj.accel_limited[k]),
        ])
    write_text(path, buf.getvalue())


def format_text(r: dict[str, Any]) -> str:
    clr = "—" if r["min_clearance"] is None else f"{r['min_clearance'] * 1e3:.0f} mm"
    de = r["distance_error_pct"]
    lines = [
        f"scenario    {r['scenario']}  (controller {r['controller']})",
        f"stopped     {r['reason']}{'' if r['reached'] else '  — target NOT reached'}",
        f"final pose  x {r['final_x'] * 1e3:.1f} mm, y {r['final_y'] * 1e3:.1f} mm, φ {r['final_phi_deg']:.2f}°",
        f"pose error  {r['position_error'] * 1e3:.1f} mm (x {r['error_x'] * 1e3:+.1f}, y {r['error_y'] * 1e3:+.1f}),"
        f" angle {r['angle_error_deg']:+.2f}°",
        f"travelled   {r['travelled']:.3f} m against a {r['straight']:.3f} m straight line"
        + ("" if de is None else f" ({de:+.1f} %)"),
        f"time        {r['time']:.2f} s ({r['steps']} steps)",
        f"clearance   {clr} minimum, {r['collisions']} collision{'s' if r['collisions'] != 1 else ''}",
    ]
    return "\n".join(lines)


def scenario_path(arg: str) -> Path:
    """The file as given; when there is none and ``arg`` is a bare name of a built-in scenario
    (with or without ``.toml``), that scenario from the package data."""
    from .. import data

    p = Path(arg)
    if p.exists() or "/" in arg or "\\" in arg:
        return p
    name = arg if arg.endswith(".toml") else arg + ".toml"
    return data.scenarios_dir() / name if name in data.scenario_names() else p


def _check_out(path: str | None, flag: str) -> str | None:
    if path is None:
        return None
    parent = Path(path).parent
    if str(parent) and not parent.is_dir():
        return f"{flag} {path}: folder {parent} does not exist"
    if Path(path).is_dir():
        return f"{flag} {path}: is a folder"
    return None


def run(args: argparse.Namespace) -> int:
    from pydantic import ValidationError

    from ..sim import ScenarioError, compute_metrics, load_scenario, make_batch_controller, make_controller, simulate_runs
    from ..sim.single import simulate_one

    if args.plot:
        from ..extras import require

        require("matplotlib", "fuzzyc simulate --plot")
    for path, flag in ((args.csv, "--csv"), (args.plot, "--plot")):
        msg = _check_out(path, flag)
        if msg:
            return _error(msg)
    try:
        params = parse_params(args.param)
    except ValueError as e:
        return _error(str(e))
    try:
        sc = load_scenario(scenario_path(args.scenario))
        robot = sc.robot_params()
        batched = args.batched or sc.simulation.loop == "batched"
        if args.controller or params:
            name = args.controller or sc.controller.name
            merged = params if args.controller else {**sc.controller.params, **params}
            try:
                ctrl = (make_batch_controller if batched else make_controller)(name, merged, robot)
            except KeyError as e:
                return _error(str(e.args[0]))
            except ValidationError as e:
                errs = "; ".join(f"{'.'.join(str(x) for x in er['loc'])}: {er['msg']}" for er in e.errors())
                return _error(f"controller {name!r}: {errs}")
            except (TypeError, ValueError) as e:
                return _error(f"controller {name!r}: {e}")
        else:
            name = sc.controller.name
            ctrl = (sc.located(lambda: make_batch_controller(name, sc.controller.params, robot)) if batched
                    else sc.make_controller(robot))
    except ScenarioError as e:
        print(f"fuzzyc simulate: {e}", file=sys.stderr)
        # the one exit-code rule: unreadable input 2, a bad scenario (a bad file) 1
        unreadable = bool(e.issues) and not e.issues[0].key
        return EXIT_USAGE if unreadable else EXIT_FINDINGS
    # ctrl is the batched form when `batched`, else the one-run form (chosen above)
    if batched:  # the lockstep loop with a batch of one: the same floats as inside a sweep
        (_, recorded), = simulate_runs(cast("BatchController", ctrl), [sc.to_run()], robot, record=True)
    else:  # the one-run loop: fast
        one: Controller = cast("Controller", ctrl)
        one.reset()
        _, recorded = simulate_one(one, sc.to_run(), robot)
    assert recorded is not None  # record=True (the default of both loops) always records
    traj = recorded
    res = results(traj, compute_metrics(traj), sc.name or Path(args.scenario).stem, name)
    try:
        if args.csv:
            write_csv(traj, args.csv)
        if args.plot:
            from ..progress import Progress
            from ..sim.plotting import plot_run

            with Progress().stage(f"drawing {args.plot}"):
                plot_run(traj, args.plot, title=f"{res['scenario']} — {name}")
    except OSError as e:
        return _error(f"cannot write output: {e}")
    print(json.dumps(res, indent=2) if args.json else format_text(res))
    return 0 if res["reached"] else 1
