"""The generated C under AddressSanitizer and UndefinedBehaviorSanitizer, on hostile inputs.

The C of ``rules/*.fz``, ``tests/systems/*.fz``, N random systems (``random_systems.py``) and V
systems of fuzzylite's vocabulary (``tests/fuzz/vocab_generate.py``: rule blocks, Tsukamoto,
lock_previous, ...; each point evaluated afresh, as ``fz_<sys>_eval`` does) is
built in the four combinations (exact/lut x double/float) with
``-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all``, linked with a
generated harness (one executable per combination) and run on, per input: NaN, ±inf, ±DBL_MAX,
the smallest denormal and normal, ±0.0, the range ends, the doubles just outside them, values
far out of range, and random points inside. Any sanitizer report fails the run. Then:

* every output is finite;
* a NaN input gives every output its no-rule value (DESIGN.md: "NaN input: the declared default
  in C"), and so does an out-of-range value of an input declared ``out_of_range = error``;
  ``check()`` names the first such input;
* double, exact mode: the outputs equal the engine's at the point (±inf clamped to the range
  end, as the engine clamps) to 1e-9 of the larger of each output's range and the value;
  double, lut mode: they equal the numpy table (``LookupTable.evaluate``) to 1e-9 of the
  larger of the range, the value and the table's largest magnitude (the two interpolate in
  different orders). Float builds are checked for the sanitizers,
  finiteness and the no-rule values only (their agreement is ``test_c.py``'s).

    python tests/compile/sanitize.py            # CI: rules/, tests/systems/, 12 random, 8 vocab
    python tests/compile/sanitize.py -n 50 --seed 3 --cc gcc
"""

from __future__ import annotations

import argparse
import math
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(HERE))

SANITIZE = ["-fsanitize=address,undefined,float-cast-overflow", "-fno-sanitize-recover=all",
            "-fno-omit-frame-pointer", "-g", "-O0", "-std=c99"]
COMBOS = [("exact", "double"), ("exact", "float"), ("lut", "double"), ("lut", "float")]
DBL_MAX = sys.float_info.max
SPECIALS = [math.nan, math.inf, -math.inf, DBL_MAX, -DBL_MAX, 5e-324, -5e-324,
            sys.float_info.min, -0.0, 0.0]


def _points(system: Any, rng: np.random.Generator, n_random: int = 8) -> np.ndarray:
    """(N, d) hostile points: each special value on each input (the others random in range),
    then random mixes of specials, then random points inside."""
    lo = np.array([v.low for v in system.inputs])
    hi = np.array([v.high for v in system.inputs])
    d = len(lo)
    rows = []
    for i in range(d):
        span = hi[i] - lo[i]
        edges = [lo[i], hi[i], np.nextafter(lo[i], -np.inf), np.nextafter(hi[i], np.inf),
                 lo[i] - span, hi[i] + span, 0.5 * (lo[i] + hi[i])]
        for v in SPECIALS + edges:
            x = rng.uniform(lo, hi)
            x[i] = v
            rows.append(x)
    values = np.array(SPECIALS + [0.0])
    for _ in range(n_random):
        x = rng.uniform(lo, hi)
        pick = rng.random(d) < 0.5
        x[pick] = rng.choice(values, int(pick.sum()))
        rows.append(x)
    rows.extend(rng.uniform(lo, hi, (n_random, d)))
    with np.errstate(all="ignore"):
        return np.array(rows, dtype=np.float64)


def _harness(entries: list[dict], real: str) -> str:
    """main(): read 'k x1 ... xd' lines (hex floats), evaluate system k, print its outputs and
    check() as hex floats; eval_batch must agree with eval."""
    out = ["#include <float.h>", "#include <math.h>", "#include <stdio.h>", "#include <string.h>"]
    out += [f'#include "{e["cname"]}.h"' for e in entries]
    saturate = ("    if (v > FLT_MAX) return HUGE_VALF;\n    if (v < -FLT_MAX) return -HUGE_VALF;\n"
                if real == "float" else "")
    out.append(f"""
/* a double beyond float's range is +-inf to a float caller (converting it is undefined) */
static {real} to_real(double v)
{{
{saturate}    return ({real})v;
}}

int main(void)
{{
    int k;
    double x[64];
    while (scanf("%d", &k) == 1) {{
        int i, n = 0;
        switch (k) {{""")
    for k, e in enumerate(entries):
        c, d = e["cname"], len(e["inputs"])
        out.append(f"        case {k}: {{")
        out.append(f"            fz_{c}_in in[1];\n            fz_{c}_out o[1], b[1];")
        out.append(f"            for (i = 0; i < {d}; i++) if (scanf(\"%la\", &x[i]) != 1) return 2;")
        for i, f in enumerate(e["inputs"]):
            out.append(f"            in[0].{f} = to_real(x[{i}]);")
        out.append(f"            fz_{c}_eval(in, o);\n            fz_{c}_eval_batch(in, b, 1);")
        out.append("            if (memcmp(o, b, sizeof o[0]) != 0) return 3;")
        vals = ", ".join(f"(double)o[0].{f}" for f in e["outputs"])
        fmt = " ".join(["%a"] * len(e["outputs"]))
        out.append(f"            printf(\"{fmt} %d\\n\", {vals}, fz_{c}_check(in));")
        out.append("            n = 1;\n            break;\n        }")
    out.append("""        default:
            return 4;
        }
        if (!n) return 5;
    }
    return 0;
}
""")
    return "\n".join(out)


def _systems(n: int, seed: int, work: Path, vocab: int = 0) -> list[tuple[str, Any]]:
    import fuzzydsl
    import random_systems
    from fuzzydsl.errors import FuzzyError
    from fuzzydsl.parser import parse

    sys.path.insert(0, str(ROOT))
    from tests.fuzz.vocab_generate import system as vocab_system

    paths = sorted((ROOT / "rules").glob("*.fz")) + sorted((ROOT / "tests" / "systems").glob("*.fz"))
    out = [(str(p.relative_to(ROOT)), fuzzydsl.load(p)) for p in paths]
    rng = random.Random(seed)
    k = 0
    while sum(1 for name, _ in out if name.startswith("random")) < n and k < 20 * n + 20:
        text = random_systems.random_system(rng, k)
        p = work / f"random{k}.fz"
        p.write_text(text, encoding="utf-8")
        k += 1
        try:
            with np.errstate(all="ignore"):
                out.append((f"random{k - 1} (seed {seed})", fuzzydsl.load(p)))
        except FuzzyError:
            continue
        except Exception:  # noqa: BLE001 - loader crashes are not the C backend's (item 9/12)
            continue
    # as tests/fuzz/test_vocab.py reads them: parsed, not linted
    out += [(f"vocab{v} (seed {seed + v})", parse(vocab_system(seed + v))) for v in range(vocab)]
    return out


def run(n: int, seed: int, cc: str, jobs: int = 2, verbose: bool = False, vocab: int = 8) -> int:
    from fuzzydsl.compile.c import generate_c
    from fuzzydsl.compile.lut import compile_lut
    from fuzzydsl.compile.names import unique_idents
    from fuzzydsl.errors import FuzzyError

    t0 = time.time()
    problems: list[str] = []
    checked = 0
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        systems = _systems(n, seed, work, vocab)
        rng = np.random.default_rng(seed)
        plans: dict[tuple[str, str], list[dict]] = {c: [] for c in COMBOS}
        for name, system in systems:
            grid = 5 if len(system.inputs) >= 3 else 9
            try:
                with np.errstate(all="ignore"):
                    table = compile_lut(system, grid, measure_scale=0.01)
            except FuzzyError:
                table = None  # a located refusal: no lut builds for this system
            except Exception as exc:  # noqa: BLE001 - a crash is a finding, not the end of the run
                problems.append(f"{name}: compile_lut crashed: {type(exc).__name__}: {exc}")
                table = None
            names = unique_idents([system.name] + [v.name for v in system.inputs + system.outputs])
            d = len(system.inputs)
            points = _points(system, rng)
            for mode, real in COMBOS:
                if mode == "lut" and table is None:
                    continue
                try:
                    with np.errstate(all="ignore"):
                        files = generate_c(system, float_type=real, mode=mode, table=table)
                except FuzzyError:
                    continue  # a located refusal (e.g. a range beyond float): nothing to run
                where = work / f"{mode}-{real}"
                where.mkdir(exist_ok=True)
                for fn, text in files.items():
                    (where / fn).write_text(text, encoding="utf-8")
                plans[(mode, real)].append({"name": name, "system": system, "table": table,
                                            "cname": names[0], "inputs": names[1:1 + d],
                                            "outputs": names[1 + d:], "points": points})

        def build(combo: tuple[str, str]) -> tuple[tuple[str, str], str | None]:
            mode, real = combo
            where = work / f"{mode}-{real}"
            entries = plans[combo]
            (where / "main.c").write_text(_harness(entries, real), encoding="utf-8")
            srcs = [where / f"{e['cname']}.c" for e in entries] + [where / "main.c"]
            with ThreadPoolExecutor(jobs) as pool:
                res = list(pool.map(lambda s: subprocess.run(
                    [cc, *SANITIZE, "-c", str(s), "-o", str(s.with_suffix(".o"))],
                    capture_output=True, text=True), srcs))
            for s, r in zip(srcs, res):
                if r.returncode != 0:
                    return combo, f"{s.name}: {r.stderr[:2000]}"
            r = subprocess.run([cc, *SANITIZE, "-o", str(where / "run"),
                                *[str(s.with_suffix(".o")) for s in srcs], "-lm"],
                               capture_output=True, text=True)
            return combo, None if r.returncode == 0 else r.stderr[:2000]

        built = [build(c) for c in COMBOS]
        for (mode, real), err in built:
            if err is not None:
                problems.append(f"{mode}/{real}: build failed: {err}")
                continue
            entries = plans[(mode, real)]
            lines = []
            for k, e in enumerate(entries):
                for x in e["points"]:
                    lines.append(f"{k} " + " ".join(float(v).hex() for v in x))
            env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1:abort_on_error=0",
                       UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1")
            r = subprocess.run([str(work / f"{mode}-{real}" / "run")], input="\n".join(lines) + "\n",
                               capture_output=True, text=True, env=env)
            if r.returncode != 0 or r.stderr.strip():
                problems.append(f"{mode}/{real}: exit {r.returncode}: {r.stderr[:3000]}")
                continue
            rows = r.stdout.splitlines()
            at = 0
            for e in entries:
                n_pts = len(e["points"])
                got = [row.split() for row in rows[at:at + n_pts]]
                at += n_pts
                checked += n_pts
                problems += _check(e, got, mode, real)
    dt = time.time() - t0
    for p in problems[:40]:
        print(p)
    n_sys = len(systems)
    print(f"sanitize ({cc}): {n_sys} systems x 4 builds, {checked} evaluations, "
          f"{len(problems)} problems, {dt:.0f} s")
    return 1 if problems else 0


def _check(e: dict, got: list[list[str]], mode: str, real: str) -> list[str]:
    """The properties of the module docstring, for one system's rows of output."""
    system, points = e["system"], e["points"]
    outs = system.outputs
    fb = np.array([o.default if o.default is not None else 0.5 * (o.low + o.high) for o in outs])
    span = np.array([o.high - o.low for o in outs])
    clamp = [(v.out_of_range or system.settings.out_of_range) == "clamp" for v in system.inputs]
    lo = np.array([v.low for v in system.inputs])
    hi = np.array([v.high for v in system.inputs])
    bad = []
    want_engine = []
    for x, row in zip(points, got):
        if len(row) != len(outs) + 1:
            return [f"{e['name']} {mode}/{real}: malformed output {row}"]
        y = np.array([float.fromhex(v) for v in row[:-1]])
        chk = int(row[-1])
        with np.errstate(all="ignore"):  # float: the comparison happens in float
            xr, lr, hr = ((a.astype(np.float32) for a in (x, lo, hi)) if real == "float"
                          else (x, lo, hi))
            rejected = [np.isnan(v) or (not c and not (l <= v <= h))
                        for v, c, l, h in zip(xr, clamp, lr, hr)]
        first = next((i + 1 for i, r in enumerate(rejected) if r), 0)
        where = f"{e['name']} {mode}/{real} at {[float(v) for v in x]}"
        if not np.all(np.isfinite(y)):
            bad.append(f"{where}: non-finite output {y}")
        if chk != first:
            bad.append(f"{where}: check() = {chk}, expected {first}")
        if first:
            want = fb.astype(np.float32) if real == "float" else fb
            if not np.array_equal(y, want):
                bad.append(f"{where}: rejected input gives {y}, not the no-rule values {want}")
        elif real == "double":
            want_engine.append((x, y, where))
    if want_engine:
        X = np.clip(np.array([p for p, _, _ in want_engine]), lo, hi).T
        Y = np.array([y for _, y, _ in want_engine]).T
        model = e["table"] if mode == "lut" else system
        with np.errstate(all="ignore"):
            if mode == "exact" and system.stateful:  # fz_eval: every point from a fresh state
                one = [model.evaluate({v.name: float(X[i, j]) for i, v in enumerate(system.inputs)})
                       for j in range(X.shape[1])]
                ref = {o.name: np.array([r[o.name] for r in one]) for o in outs}
            else:
                ref = model.evaluate({v.name: X[i] for i, v in enumerate(system.inputs)})
        for k, o in enumerate(outs):
            diff = np.abs(Y[k] - np.asarray(ref[o.name]))
            # the C and numpy interpolate the same table values in different orders (numpy
            # through per-cell polynomial coefficients), so they differ by a few ulps of the
            # largest value in the table, which a Sugeno output of a ±1e38 input makes far
            # larger than the output's declared range
            # (exact mode: a Sugeno output's linear terms can leave a tiny declared range far
            # behind, [0, 1e-30] with values of 16, so the error is relative to the value too)
            scale = np.maximum(span[k], np.abs(np.asarray(ref[o.name], dtype=float)))
            if mode == "lut":
                scale = np.maximum(scale, float(np.max(np.abs(model.values[..., k]))))
            for j in np.flatnonzero(~(diff <= 1e-9 * scale)):
                bad.append(f"{want_engine[j][2]}: '{o.name}' = {Y[k, j]!r}, "
                           f"{'table' if mode == 'lut' else 'engine'} {ref[o.name][j]!r}")
    return bad


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-n", type=int, default=12, help="random systems besides rules/ and tests/systems/")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--cc", default=os.environ.get("CC") or ("clang" if shutil.which("clang") else "gcc"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--vocab", type=int, default=8, help="systems of fuzzylite's vocabulary")
    args = ap.parse_args(argv)
    return run(args.n, args.seed, args.cc, args.jobs, vocab=args.vocab)


if __name__ == "__main__":
    sys.exit(main())
