"""Step 1 of ``peers/regenerate.sh``, in fuzzydsl's own environment: export every cross-check
system as FLL, draw its input points, and write a manifest that step 2 (``make_reference.py``, in
the peers venv) reads. Nothing here needs the peers; nothing there needs fuzzydsl.

    python peers/export.py OUT_DIR BUILD_DIR

OUT_DIR (tests/reference) receives ``<name>.fll`` and ``manifest.json``; BUILD_DIR receives
``<name>.points.json`` (the points go into the committed ``.npz`` in step 2).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import fuzzydsl  # noqa: E402
from fuzzydsl.interop.fll import to_fll  # noqa: E402
from fuzzydsl.model import System, propositions  # noqa: E402

N_POINTS = 2000  # random points inside the ranges, per system
N_OUTSIDE = 40  # and a few beyond them, to check clamping against fuzzylite's lock-range
FINE = 10_000  # fuzzylite resolution that stands in for our exact centroid (midpoint error ~h²)
LIKE = 100  # our sampled mode compared with fuzzylite at the same resolution
SEED = 20240611
SK_RULE_POINTS = 30_000  # scikit-fuzzy points × rules per system: about a minute each


def sources() -> list[Path]:
    # Interval type-2 rule bases (rules/avoidance_type2.fz) are left out: fuzzylite and
    # scikit-fuzzy have no type-2 systems (FLL export refuses them); tests/type2/ checks them
    # against pyit2fls and an independent reference instead.
    from fuzzydsl.parser import parse
    from fuzzydsl.type2.fou import is_type2

    paths = sorted((ROOT / "tests" / "systems").glob("*.fz")) + sorted((ROOT / "rules").glob("*.fz"))
    return [p for p in paths if not is_type2(parse(p.read_text(encoding="utf-8")))]


def skfuzzy_supports(system: System) -> bool:
    """scikit-fuzzy's control API: Mamdani, min/max/min/max, no hedges; we also keep to shapes
    that are piecewise-linear without vertical edges, so sampling its universes loses nothing."""
    s = system.settings
    if (s.and_, s.or_, s.implication, s.aggregation) != ("min", "max", "min", "max"):
        return False
    if any(o.is_sugeno for o in system.outputs):
        return False
    shapes = {t.shape for v in system.inputs + system.outputs for t in v.terms}
    if not shapes <= {"triangle", "trapezoid", "ramp"}:
        return False
    return all(not p.hedges for r in system.rules for p in propositions(r.antecedent))


def variants(system: System) -> dict[str, int | None]:
    """Which fuzzylite resolutions to evaluate: 'own' uses the FLL as written."""
    if all(o.is_sugeno for o in system.outputs):
        return {"own": None}  # no integration, nothing to vary
    if all(isinstance(system.resolution_of(o), int) for o in system.outputs if not o.is_sugeno):
        return {"own": None}  # sampled already: like with like at its own resolution
    return {"fine": FINE, "r100": LIKE}


def points(system: System, rng: np.random.Generator) -> dict[str, list[float]]:
    cols: dict[str, np.ndarray] = {}
    for v in system.inputs:
        inside = rng.uniform(v.low, v.high, N_POINTS)
        span = v.high - v.low
        outside = np.where(rng.random(N_OUTSIDE) < 0.5, v.low - rng.uniform(0, 0.2 * span, N_OUTSIDE),
                           v.high + rng.uniform(0, 0.2 * span, N_OUTSIDE))
        ends = np.array([v.low, v.high, v.low, v.high])  # the range ends exactly
        cols[v.name] = np.concatenate([inside, ends, outside])
    return {k: c.tolist() for k, c in cols.items()}


def main(out_dir: Path, build_dir: Path) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    build_dir.mkdir(parents=True, exist_ok=True)
    manifest: list[dict[str, Any]] = []
    for i, path in enumerate(sources()):
        system = fuzzydsl.load(path)
        var = variants(system)
        fll = to_fll(system, resolution=var.get("fine"))
        (out_dir / f"{system.name}.fll").write_text(fll, encoding="utf-8")
        rng = np.random.default_rng(SEED + i)
        (build_dir / f"{system.name}.points.json").write_text(json.dumps(points(system, rng)))
        manifest.append({
            "name": system.name,
            "source": str(path.relative_to(ROOT)),
            "fll": f"{system.name}.fll",
            "data": f"{system.name}.npz",
            "seed": SEED + i,
            "variants": var,
            "skfuzzy": skfuzzy_supports(system),
            "n_inside": N_POINTS,
            # scikit-fuzzy costs ~1 ms per rule and point: cap it on the big rule bases
            "skfuzzy_points": min(N_POINTS, max(300, SK_RULE_POINTS // len(system.rules))),
        })
        print(f"exported {system.name}: variants {var}, skfuzzy {manifest[-1]['skfuzzy']}")
    (out_dir / "manifest.json").write_text(json.dumps({"systems": manifest}, indent=1) + "\n")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
