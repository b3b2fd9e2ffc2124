"""Table forms side by side: size and error against the engine, in one run (issue 19).

    python benchmarks/lut_forms.py                      # rules/avoidance.fz
    python benchmarks/lut_forms.py rules/fuzzy_pi.fz --points 50000

Rows (each compiled here, then measured on points none of them was built on):

* ``output, multilinear``: ``fuzzyc compile --target lut`` (the outputs on the grid): its
  default grid, and the grid that fits 4 MiB;
* ``output, simplex``: the same grid values, interpolated on the mirrored Kuhn simplices of
  ``fuzzydsl.compile.lut_kuhn`` (the form the firing table uses), at ≤ 4 MiB and at a finer grid
  beyond it, to show how the error falls with the cell width;
* ``firing, multilinear``: the rules' strengths on the firing grid, multilinear, then the exact
  output stage;
* ``firing per input group``: the same, one table per group of rules reading the same inputs,
  each over those inputs alone (a measurement of how much smaller the decomposition is; not
  shipped);
* ``firing, simplex``: ``--form firing``, what ships.

The error columns are max |table − engine| in % of each output's range (the worst output), over
(a) fresh uniform random points over the whole box, (b) points on the strengths' creases (two
inputs at equal or mirrored positions between their breakpoints) and (c) points on and 1e-9
beside every breakpoint of an input (the feet and kinks of the terms); rms over (a). These are
measurements on fresh points, not bounds. Also: evaluation speed in numpy (points/s, one batch).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import fuzzydsl  # noqa: E402
from fuzzydsl.compile.lut import compile_lut  # noqa: E402
from fuzzydsl.compile.lut_firing import compile_firing, crease_points, sample_firing  # noqa: E402
from fuzzydsl.compile.lut_grid import axis_nodes, breakpoints  # noqa: E402
from fuzzydsl.compile.lut_interp import Interpolator  # noqa: E402
from fuzzydsl.compile.lut_kuhn import Kuhn, firing_nodes, flips  # noqa: E402
from fuzzydsl.compile.lut_measure import sample  # noqa: E402

MIB4 = 4 * 2**20


def fresh_points(system: fuzzydsl.System, n: int, seed: int) -> tuple[np.ndarray, slice]:
    """(X (d, N), the slice of the uniform ones): uniform, crease and breakpoint points."""
    rng = np.random.default_rng(seed)
    lo = np.array([v.low for v in system.inputs])
    hi = np.array([v.high for v in system.inputs])
    d = len(lo)
    U = rng.uniform(lo[:, None], hi[:, None], (d, n))
    axes = [np.array([v.low, v.high]) for v in system.inputs]
    C = crease_points(system, axes, seed + 1, n // 2)
    parts = [U, C]
    for i, v in enumerate(system.inputs):
        pts = breakpoints(v)[0]
        if len(pts) == 0:
            continue
        m = max(300, n // (10 * d))
        B = rng.uniform(lo[:, None], hi[:, None], (d, m))
        eps = 1e-9 * (hi[i] - lo[i])
        B[i] = rng.choice(pts, m) + rng.choice([-eps, 0.0, eps], m)
        parts.append(B)
    return np.concatenate(parts, axis=1), slice(0, n)


def engine_outputs(engine: Any, X: np.ndarray) -> np.ndarray:
    r = engine.evaluate({nm: X[i] for i, nm in enumerate(engine.input_names)})
    return np.array([r[o] for o in engine.output_names])


def output_stage(engine: Any, fire: Callable[[np.ndarray], np.ndarray]) -> Callable[..., Any]:
    """Outputs from interpolated strengths, through the engine's own output plans."""
    from fuzzydsl import defuzz
    from fuzzydsl.engine import CHUNK

    def run(X: np.ndarray) -> np.ndarray:
        out = np.empty((len(engine.outputs), X.shape[1]))
        ws = defuzz.Workspace()
        for s in range(0, X.shape[1], CHUNK):
            Xb = np.ascontiguousarray(X[:, s:s + CHUNK])
            w = np.ascontiguousarray(fire(Xb))
            for k, plan in enumerate(engine.outputs):
                v, ok = plan.evaluate(w, Xb, ws)
                out[k, s:s + CHUNK] = np.where(ok, v, plan.out.fallback)
        return out

    return run


def by_input_group(system: fuzzydsl.System, engine: Any, axes: list[np.ndarray]
                   ) -> tuple[Callable[[np.ndarray], np.ndarray], int, str]:
    """The strengths tabulated per group of rules that read the same inputs, each table over
    those inputs alone (the other inputs at their low end while sampling: those rules do not
    read them), simplex-interpolated: (strengths (R, N) at X, bytes, "k groups")."""
    from fuzzydsl.ir import OP_LOAD

    ir = engine.ir
    groups: dict[tuple[int, ...], list[int]] = {}
    for r in range(ir.n_rules):
        read = {int(i) for i in np.flatnonzero(ir.terms[r] >= 0)}
        read |= {int(a) for op, a, _, _ in ir.rule_program(r) if op == OP_LOAD}
        groups.setdefault(tuple(sorted(read)), []).append(r)
    parts = []
    nbytes = 0
    lo = [float(v.low) for v in system.inputs]
    for ins, rules in groups.items():
        sub = [axes[i] for i in ins] or [np.array([0.0, 1.0])]
        size = tuple(len(a) for a in sub)
        idx = np.unravel_index(np.arange(int(np.prod(size))), size)
        pts = {v.name: np.full(idx[0].shape, lo[i]) for i, v in enumerate(system.inputs)}
        for k, i in enumerate(ins):
            pts[system.inputs[i].name] = sub[k][idx[k]]
        w = engine.evaluate(pts, firing=True).firing[:, rules].reshape(size + (len(rules),))
        nbytes += w.nbytes
        kuhn = Kuhn(w, sub, [flips(system.inputs[i], a) for i, a in zip(ins, sub)])
        parts.append((list(ins), np.array(rules), kuhn))

    def fire(X: np.ndarray) -> np.ndarray:
        out = np.zeros((ir.n_rules, X.shape[1]))
        for ins, rules, kuhn in parts:
            Z = X[ins] if ins else np.zeros((1, X.shape[1]))
            out[rules] = kuhn(Z)
        return out

    return fire, nbytes, f"{len(groups)} groups"


def rate(fn: Callable[[np.ndarray], object], X: np.ndarray, budget: float) -> float:
    fn(X)
    best, spent, runs = float("inf"), 0.0, 0
    while runs < 3 or spent < budget:
        t = time.perf_counter()
        fn(X)
        dt = time.perf_counter() - t
        best, spent, runs = min(best, dt), spent + dt, runs + 1
    return X.shape[1] / best


def nodes_within(system: fuzzydsl.System, per_value: int, budget: int) -> int:
    """The largest uniform node count per input whose output table fits ``budget`` bytes."""
    k = 2
    while True:
        size = [len(axis_nodes(v, k + 1)) for v in system.inputs]
        if per_value * int(np.prod(size)) > budget:
            return k
        k += 1


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("system", nargs="?", default="rules/avoidance.fz")
    ap.add_argument("--points", type=int, default=100_000, help="fresh uniform points")
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--time", type=float, default=0.3, help="seconds per speed measurement")
    ap.add_argument("--fine", type=int, default=15,
                    help="nodes per input of the finer output-simplex row (beyond 4 MiB)")
    args = ap.parse_args()
    system = fuzzydsl.load(ROOT / args.system)
    engine = system.engine
    X, uni = fresh_points(system, args.points, args.seed)
    want = engine_outputs(engine, X)
    width = np.array([o.high - o.low for o in system.outputs])
    K, R = len(system.outputs), len(system.rules) and engine.ir.n_rules
    rows: list[tuple[str, str, float, Callable[[np.ndarray], np.ndarray]]] = []

    default = compile_lut(system)
    rows.append(("output, multilinear (fuzzyc default)", "x".join(map(str, default.size)),
                 default.nbytes, default.evaluate_array))
    k4 = nodes_within(system, 8 * K, MIB4)
    small = compile_lut(system, k4)
    rows.append(("output, multilinear (≤ 4 MiB)", "x".join(map(str, small.size)), small.nbytes,
                 small.evaluate_array))
    for k in (k4, args.fine):
        axes = [axis_nodes(v, k) for v in system.inputs]
        values = sample(engine, axes)
        kuhn = Kuhn(values, axes, [flips(v, a) for v, a in zip(system.inputs, axes)])
        rows.append((f"output, simplex{' (≤ 4 MiB)' if k == k4 else ''}",
                     "x".join(str(len(a)) for a in axes), values.nbytes, kuhn))
    faxes = [firing_nodes(v) for v in system.inputs]
    fvalues = sample_firing(engine, faxes)
    uniform = tuple(bool(np.array_equal(a, np.linspace(a[0], a[-1], len(a)))) for a in faxes)
    ml = Interpolator(fvalues, faxes, uniform)
    rows.append(("firing, multilinear + exact output stage",
                 "x".join(str(len(a)) for a in faxes), fvalues.nbytes, output_stage(engine, ml)))
    grouped, gbytes, gdesc = by_input_group(system, engine, faxes)
    rows.append((f"firing per input group ({gdesc}), simplex + exact",
                 "per group", gbytes, output_stage(engine, grouped)))
    shipped = compile_firing(system)
    rows.append(("firing, simplex + exact output stage (--form firing)",
                 "x".join(map(str, shipped.size)), shipped.nbytes, shipped.evaluate_array))

    print(f"{args.system}: {len(system.inputs)} inputs, {K} outputs, {R} rules; "
          f"{X.shape[1]:,} fresh points ({args.points:,} uniform, the rest on creases and "
          f"beside breakpoints), seed {args.seed}")
    head = (f"{'form':<52} {'grid':<16} {'MiB':>6} {'max err %':>10} {'rms %':>8} "
            f"{'≤1% in ≤4MiB':>13} {'points/s':>10}")
    print(head)
    print("-" * len(head))
    for name, grid, nbytes, fn in rows:
        got = fn(X)
        err = np.abs(got - want) / width[:, None]
        worst = 100 * float(err.max())
        rms = 100 * float(np.sqrt(np.mean(err[:, uni] ** 2, axis=1)).max())
        ok = "yes" if worst <= 1.0 and nbytes <= MIB4 else "no"
        speed = rate(fn, X[:, :min(X.shape[1], 100_000)], args.time)
        print(f"{name:<52} {grid:<16} {nbytes / 2**20:>6.2f} {worst:>10.3g} {rms:>8.2g} "
              f"{ok:>13} {speed:>10.3g}")
    print(f"\n--form firing recorded max_error: " + ", ".join(
        f"{o} {e:.3g} ({100 * e / w:.2g}% of range, {shipped.meta['error']['kind']})"
        for o, e, w in zip(shipped.output_names, shipped.max_error, width)))
    print(f"engine alone: {rate(lambda Z: engine_outputs(engine, Z), X[:, :100_000], args.time):.3g}"
          " points/s (the firing form runs its output stage)")


if __name__ == "__main__":
    main()
