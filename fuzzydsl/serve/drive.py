"""Drive: one scenario in the Robotino simulator with the editor's rule base.

The page names a built-in scenario from ``fuzzydsl.data.scenario_names()`` or a scenario file
the server was given (``files.Workspace.scenarios``; never a path) and a controller; the current text is written to a private temporary file that the controller
loads as its rule base (``rules`` of avoidance/best, ``tuner`` of the fuzzy PIs), exactly as
``fuzzyc simulate --param rules=FILE`` would."""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from .. import data
from ..errors import FuzzyError
from .views import ViewError, system

# which parameter of each controller is the rule base the editor holds
RULE_PARAM = {"avoidance": "rules", "best": "rules", "fuzzy_pi": "tuner",
              "two_fuzzy_pi": "tuner"}
# which rule bases each reads: the IR-sensor avoidance rules, or a fuzzy PI's gain tuner
FAMILY = {"avoidance": "ir", "best": "ir", "fuzzy_pi": "tuner", "two_fuzzy_pi": "tuner"}
MAX_FRAMES = 600  # the page animates at most this many samples of the run


def scenarios() -> list[str]:
    return [n.removesuffix(".toml") for n in data.scenario_names()]


def default_controller(text: str, path: str | None) -> str:
    """avoidance for a base reading the IR sensors, else the single fuzzy PI."""
    names = {v.name for v in system(text, path).inputs}
    return "avoidance" if any(n.upper().startswith("IR") for n in names) else "fuzzy_pi"


def drive(text: str, path: str | None, scenario: str, controller: str | None,
          scenario_file: Path | None = None) -> dict[str, Any]:
    """Run ``scenario`` (a built-in name), or the file ``scenario_file`` the server lists, with
    ``text`` as the controller's rule base. A bad scenario file is a ``ViewError`` whose message
    is the simulator's located one (``file:line:col: key: message``, the line, a caret)."""
    from ..sim.metrics import compute_metrics
    from ..sim.runner import run_scenario
    from ..sim.scenario import ScenarioError, load_scenario
    from ..sim.world import Circle

    if scenario_file is None and scenario not in scenarios():
        raise ViewError(f"no built-in scenario named {scenario!r}", 404)
    given = controller
    controller = controller or default_controller(text, path)
    if controller not in RULE_PARAM:
        raise ViewError(f"controller {controller!r} takes no rule base; one of "
                        f"{', '.join(RULE_PARAM)}", 400)
    sys_ = system(text, path)
    try:
        sc = load_scenario(scenario_file if scenario_file is not None
                           else data.scenarios_dir() / f"{scenario}.toml")
    except ScenarioError as err:
        raise ViewError(str(err), 422) from None
    if (given is None and scenario_file is not None
            and FAMILY.get(sc.controller.name) == FAMILY[controller]):
        controller = sc.controller.name  # a file's own controller, if it reads such rules
    with tempfile.TemporaryDirectory(prefix="fuzzyc-serve-") as tmp:
        rules = Path(tmp) / f"{sys_.name}.fz"
        rules.write_text(text, encoding="utf-8")
        spec = sc.controller.model_copy(update={
            "name": controller,
            "params": {**(sc.controller.params if sc.controller.name == controller else {}),
                       RULE_PARAM[controller]: str(rules)}})
        sc = sc.model_copy(update={"controller": spec})
        try:
            traj = run_scenario(sc)
        except (FuzzyError, ScenarioError, ValueError, KeyError) as err:
            raise ViewError(f"the simulation failed: {err}") from None
    m = compute_metrics(traj)
    step = max(1, -(-traj.n // MAX_FRAMES))
    idx = np.r_[np.arange(0, traj.n, step), traj.n - 1] if traj.n else np.arange(0)
    idx = np.unique(idx)

    def r(a: Any) -> list[float]:
        rounded: list[float] = np.round(np.asarray(a)[idx], 5).tolist()
        return rounded

    return {
        "scenario": scenario if scenario_file is None else scenario_file.name,
        "controller": controller, "reason": m.reason,
        "reached": m.reached, "final": [m.final_x, m.final_y, m.final_phi_deg],
        "time": m.time, "collisions": m.collisions,
        "target": [traj.target.x, traj.target.y, traj.target.phi],
        "radius": float(traj.params.body_radius),
        "obstacles": [{"circle": [o.x, o.y, o.r]} if isinstance(o, Circle)
                      else {"polygon": [list(v) for v in o.vertices]}
                      for o in traj.world.obstacles],
        "t": r(traj.t), "x": r(traj.x), "y": r(traj.y), "phi": r(traj.phi),
        "vx": r(traj.vx), "vy": r(traj.vy), "omega": r(traj.omega), "mode": r(traj.mode),
        "ir": np.round(np.asarray(traj.ir)[idx], 4).tolist(),
    }
