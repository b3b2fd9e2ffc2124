"""The type-2 engine against pyit2fls 0.9.0 (in the peers venv, ``bash peers/setup.sh``) on
shared random Mamdani systems: triangles with explicit or lagged lower triangles (pyit2fls's own
``tri_mf``, so the lag is checked against a shape written independently), min/prod and
max/probor, Karnik-Mendel and EIASC. pyit2fls's KM may stop within 1e-6 (its ``isclose``); on
these 340 points both agree with ours to 1e-15, and the test holds them to 1e-9 of the range."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from fuzzydsl.parser import parse
from fuzzydsl.printer import number

ROOT = Path(__file__).parents[2]
PEERS = ROOT / ".peers" / "venv" / "bin" / "python"
SCRIPT = ROOT / "peers" / "pyit2fls_eval.py"


def _peer_ready() -> bool:
    if not PEERS.exists():
        return False
    r = subprocess.run([str(PEERS), "-c", "import pyit2fls"], capture_output=True)
    return r.returncode == 0


pytestmark = pytest.mark.skipif(not _peer_ready(), reason="pyit2fls is not installed in the "
                                "peers venv (.peers/venv): run bash peers/setup.sh")


def _tri(rng: np.random.Generator, lo: float, hi: float) -> tuple[list[float], str]:
    a, b, c = sorted(rng.uniform(lo - 0.2 * (hi - lo), hi + 0.2 * (hi - lo), 3))
    b = min(max(b, a + 1e-3 * (hi - lo)), c - 1e-3 * (hi - lo))
    h = float(round(rng.uniform(0.4, 1.0), 3))
    f, g = float(round(rng.uniform(0, 0.5), 3)), float(round(rng.uniform(0, 0.5), 3))
    a, b, c = (float(round(v, 4)) for v in (a, b, c))
    la, lc = a + f * (b - a), c - g * (c - b)
    text = f"triangle({number(a)}, {number(b)}, {number(c)}"
    if rng.uniform() < 0.5:  # the lag form: f = g, the feet move in to where the upper is f
        la, lc = a + f * (b - a), c - f * (c - b)
        text += f", lower_lag={number(f)}, lower_scale={number(h)})"
    else:
        text += f", lower=triangle({number(la)}, {number(b)}, {number(lc)}), lower_scale={number(h)})"
    return [a, b, c, la, b, lc, h], text


def _system(rng: np.random.Generator) -> tuple[str, dict]:
    tnorm, snorm = str(rng.choice(["min", "prod"])), str(rng.choice(["max", "probor"]))
    algorithm, ours = [("KM", "karnik_mendel"), ("EIASC", "eiasc")][int(rng.integers(0, 2))]
    n = int(rng.integers(21, 121))
    spec: dict = {"tnorm": tnorm, "snorm": snorm, "algorithm": algorithm, "resolution": n,
                  "inputs": {}, "output": {"low": 0.0, "high": 1.0, "terms": {}}, "rules": []}
    lines = [f"system p {{ and = {tnorm}  implication = {tnorm}  aggregation = {snorm}  "
             f"resolution = {n}  type_reduction = {ours} }}"]
    for i in range(int(rng.integers(1, 3))):
        terms = {}
        body = []
        for k in range(int(rng.integers(2, 4))):
            p, text = _tri(rng, 0.0, 10.0)
            terms[f"t{k}"] = p
            body.append(f"t{k} = {text}")
        spec["inputs"][f"x{i}"] = {"terms": terms}
        lines.append(f"input x{i} [0, 10] {{ {'  '.join(body)} }}")
    body = []
    for k in range(3):
        p, text = _tri(rng, 0.0, 1.0)
        spec["output"]["terms"][f"o{k}"] = p
        body.append(f"o{k} = {text}")
    lines.append(f"output y [0, 1] {{ {'  '.join(body)} }}")
    rules = []
    for _ in range(int(rng.integers(1, 6))):
        ante = [(v, str(rng.choice(list(var["terms"])))) for v, var in spec["inputs"].items()]
        concl = f"o{int(rng.integers(0, 3))}"
        spec["rules"].append([ante, concl])
        rules.append("if " + " and ".join(f"{v} is {t}" for v, t in ante) + f" then y is {concl}")
    lines.append("rules {\n" + "\n".join(rules) + "\n}")
    return "\n".join(lines), spec


def test_the_engine_agrees_with_pyit2fls() -> None:
    rng = np.random.default_rng(16)
    cases = []
    for _ in range(25):
        text, spec = _system(rng)
        pts = [{v: float(rng.uniform(0, 10)) for v in spec["inputs"]} for _ in range(20)]
        spec["points"] = pts
        cases.append((parse(text), spec))
    r = subprocess.run([str(PEERS), str(SCRIPT)], input=json.dumps({"systems": [s for _, s in cases]}),
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    peer = json.loads(r.stdout)
    compared = 0
    for (system, spec), values in zip(cases, peer):
        for point, (pl, pr) in zip(spec["points"], values):
            got = system.engine.interval({k: np.array([v]) for k, v in point.items()})["y"]
            if not got.fired[0]:
                continue
            assert abs(got.yl[0] - pl) <= 1e-9 and abs(got.yr[0] - pr) <= 1e-9, (spec, point)
            compared += 1
    assert compared >= 200  # most points fire: the comparison is not vacuous
