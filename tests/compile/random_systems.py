"""Random .fz systems for the C backend's compiler-warning sweep, and the sweep itself.

``random_system(rng)`` writes the text of a valid system drawn over the whole language: every
input shape (and partitions, with and without shoulders), every norm, implication, aggregation
and defuzzifier, hedges, ``not`` on literals and on groups, weights, free rules, tables and
stacks with ``-`` cells, Mamdani and Sugeno (constant and linear) outputs, exact and sampled
resolutions, ``out_of_range = error``, C keywords and very long names, and extreme ranges.

Run as a script, it generates N systems and builds the C of each in all four combinations
(exact/lut x double/float) with every compiler given, under
``-std=c99 -Wall -Wextra -Werror -pedantic``; a system the compiler refuses with a located
message counts as refused, any other exception or compiler diagnostic as a failure (its .fz is
written to --out)::

    python tests/compile/random_systems.py -n 300 --seed 1 --cc gcc,clang
"""

from __future__ import annotations

import argparse
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

CFLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-c"]
OPT = ["-O2", "-O3", "-O0", "-Os"]  # by system: -Warray-bounds and friends depend on it
TNORMS = ["min", "prod", "bounded_difference", "drastic_product", "einstein_product",
          "hamacher_product", "nilpotent_minimum"]
SNORMS = ["max", "probor", "bounded_sum", "drastic_sum", "einstein_sum", "hamacher_sum",
          "nilpotent_maximum"]
MAMDANI_DEFUZZ = ["centroid", "bisector", "mom", "som", "lom"]
HEDGES = ["very", "somewhat", "extremely", "seldom", "any"]
C_WORDS = ["int", "for", "auto", "NAN", "errno", "linux", "I", "double", "_x", "x0", "w0", "h",
           "mu", "W", "out", "in", "k", "t", "v", "fz_trap", "fz_eval_one", "main", "c", "b"]


def _num(rng: random.Random, lo: float, hi: float) -> float:
    v = rng.uniform(lo, hi)
    return float(f"{v:.6g}") if rng.random() < 0.8 else v


def _name(rng: random.Random, taken: set[str]) -> str:
    while True:
        r = rng.random()
        if r < 0.15:
            n = rng.choice(C_WORDS)
        elif r < 0.18:
            n = "L" + "o" * rng.randint(4000, 5000)
        else:
            n = rng.choice("abcdefgXYZ") + str(rng.randint(0, 99))
        if n not in taken:
            taken.add(n)
            return n


def _range(rng: random.Random) -> tuple[float, float]:
    r = rng.random()
    if r < 0.05:
        return 1.0, 1e308
    if r < 0.08:
        return -1e300, 1e300
    if r < 0.11:
        return 0.0, 1e-30
    if r < 0.14:
        return -3e38, 3e38
    lo = _num(rng, -10, 5)
    return lo, float(f"{lo + rng.choice([1, 2, 10, 0.5]) * rng.uniform(0.5, 2):.6g}") or lo + 1


def _sorted_params(rng: random.Random, lo: float, hi: float, k: int) -> list[float]:
    span = hi - lo
    ps = sorted(_num(rng, lo - 0.1 * span, hi + 0.1 * span) for _ in range(k))
    if rng.random() < 0.2 and k > 1:  # vertical sides, shoulders
        j = rng.randrange(k - 1)
        ps[j + 1] = ps[j]
    if ps[0] == ps[-1]:
        ps[-1] = ps[0] + span / 3
    return ps


def _input_term(rng: random.Random, lo: float, hi: float) -> str:
    span = hi - lo
    mid = lambda: _num(rng, lo, hi)  # noqa: E731
    width = lambda: max(span * rng.uniform(0.05, 0.6), 1e-300)  # noqa: E731
    shape = rng.choice(["triangle", "trapezoid", "rectangle", "ramp", "gaussian", "gaussian2",
                        "bell", "sigmoid", "sigmoid_difference", "sigmoid_product", "s_shape",
                        "z_shape", "pi_shape", "cosine", "spike", "singleton", "points"])
    if shape == "triangle":
        return "triangle({}, {}, {})".format(*_sorted_params(rng, lo, hi, 3))
    if shape == "trapezoid":
        return "trapezoid({}, {}, {}, {})".format(*_sorted_params(rng, lo, hi, 4))
    if shape == "rectangle":
        return "rectangle({}, {})".format(*_sorted_params(rng, lo, hi, 2))
    if shape == "ramp":
        a, b = _sorted_params(rng, lo, hi, 2)
        return f"ramp({b}, {a})" if rng.random() < 0.5 else f"ramp({a}, {b})"
    if shape == "gaussian":
        return f"gaussian({mid()}, {width()})"
    if shape == "gaussian2":
        a, b = sorted([mid(), mid()])
        return f"gaussian2({a}, {width()}, {b}, {width()})"
    if shape == "bell":
        return f"bell({mid()}, {width()}, {rng.choice([0.5, 1, 2, 3.5])})"
    if shape == "sigmoid":
        return f"sigmoid({mid()}, {rng.choice([-1, 1]) * 8 / max(span, 1e-300):.6g})"
    if shape in ("sigmoid_difference", "sigmoid_product"):
        a, b = sorted([mid(), mid()])
        s = 8 / max(span, 1e-300)
        return f"{shape}({a}, {s:.6g}, {s * rng.uniform(0.5, 2):.6g}, {b})"
    if shape in ("s_shape", "z_shape"):
        a, b = sorted([mid(), mid()])
        return f"{shape}({a}, {b if b > a else a + span / 4})"
    if shape == "pi_shape":
        a, b, c, d = sorted(mid() for _ in range(4))
        if not (a < b and c < d):
            a, b, c, d = lo, lo + span / 4, lo + span / 2, hi
        return f"pi_shape({a}, {b}, {c}, {d})"
    if shape in ("cosine", "spike"):
        return f"{shape}({mid()}, {width()})"
    if shape == "singleton":
        return f"singleton({mid()})"
    xs = _sorted_params(rng, lo, hi, rng.randint(2, 5))
    return "points(" + ", ".join(f"{x}, {rng.choice([0, 1, round(rng.random(), 3)])}"
                                 for x in xs) + ")"


def _output_term(rng: random.Random, lo: float, hi: float, sugeno: bool, n_in: int) -> str:
    if sugeno:
        if rng.random() < 0.5:
            return f"constant({_num(rng, lo, hi)})"
        return "linear(" + ", ".join(f"{rng.uniform(-2, 2):.3g}" for _ in range(n_in + 1)) + ")"
    if rng.random() < 0.15:
        return _input_term(rng, lo, hi)  # smooth output terms: sampled
    shape = rng.choice(["triangle", "trapezoid", "rectangle", "ramp", "points"])
    if shape == "triangle":
        return "triangle({}, {}, {})".format(*_sorted_params(rng, lo, hi, 3))
    if shape == "trapezoid":
        return "trapezoid({}, {}, {}, {})".format(*_sorted_params(rng, lo, hi, 4))
    if shape == "rectangle":
        return "rectangle({}, {})".format(*_sorted_params(rng, lo, hi, 2))
    if shape == "ramp":
        a, b = _sorted_params(rng, lo, hi, 2)
        return f"ramp({a}, {b})"
    xs = _sorted_params(rng, lo, hi, rng.randint(2, 4))
    return "points(" + ", ".join(f"{x}, {rng.choice([0, 1, 0.5])}" for x in xs) + ")"


def _literal(rng: random.Random, var: str, terms: list[str]) -> str:
    hedges = " ".join(rng.choice(HEDGES) for _ in range(rng.choice([0, 0, 0, 1, 1, 2])))
    neg = "not " if rng.random() < 0.2 else ""
    return f"{var} is {neg}{hedges + ' ' if hedges else ''}{rng.choice(terms)}"


def _expr(rng: random.Random, ins: list[tuple[str, list[str]]], depth: int = 0) -> str:
    r = rng.random()
    if depth >= 2 or r < 0.45:
        v, ts = rng.choice(ins)
        return _literal(rng, v, ts)
    op = rng.choice([" and ", " or "])
    parts = [_expr(rng, ins, depth + 1) for _ in range(rng.randint(2, 3))]
    e = op.join(f"({p})" if rng.random() < 0.5 else p for p in parts)
    return f"not ({e})" if rng.random() < 0.15 else e


def random_system(rng: random.Random, index: int = 0) -> str:
    taken: set[str] = set(["is"])
    settings = [f"and = {rng.choice(TNORMS)}", f"or = {rng.choice(SNORMS)}",
                f"implication = {rng.choice(['min', 'prod'] + TNORMS)}",
                f"aggregation = {rng.choice(['max', 'sum', 'max'] + SNORMS)}",
                f"defuzzifier = {rng.choice(MAMDANI_DEFUZZ + ['centroid'] * 3)}"]
    if rng.random() < 0.3:
        settings.append(f"resolution = {rng.choice([2, 3, 11, 101, 501])}")
    if rng.random() < 0.15:
        settings.append("out_of_range = error")
    lines = [f"system {_name(rng, taken)}_{index} {{ {'  '.join(settings)} }}"]
    ins: list[tuple[str, list[str]]] = []
    for _ in range(rng.choice([1, 1, 2, 2, 3, 4, 4, 7])):
        name = _name(rng, taken)
        lo, hi = _range(rng)
        tn: list[str] = []
        if rng.random() < 0.3:
            k = rng.randint(2, 5)
            tn = [_name(rng, taken) for _ in range(k)]
            shape = rng.choice(["triangle", "trapezoid", "cosine", "gaussian"])
            opt = ", shoulders=false" if rng.random() < 0.3 else ""
            body = f"{' '.join(tn)} = partition({shape}{opt})"
        else:
            defs = []
            for _ in range(rng.randint(1, 4)):
                t = _name(rng, taken)
                tn.append(t)
                defs.append(f"{t} = {_input_term(rng, lo, hi)}")
            body = "\n    ".join(defs)
        extra = " out_of_range error" if rng.random() < 0.1 else ""
        lines.append(f"input {name} [{lo!r}, {hi!r}]{extra} {{\n    {body}\n}}")
        ins.append((name, tn))
    outs: list[tuple[str, list[str]]] = []
    for _ in range(rng.randint(1, 3)):
        name = _name(rng, taken)
        sugeno = rng.random() < 0.3
        lo, hi = _range(rng) if rng.random() < 0.3 else (0.0, float(rng.choice([1, 10])))
        tn = [_name(rng, taken) for _ in range(rng.randint(1, 4))]
        defs = "\n    ".join(f"{t} = {_output_term(rng, lo, hi, sugeno, len(ins))}" for t in tn)
        attrs = ""
        if rng.random() < 0.6:
            attrs += f" default {_num(rng, lo, hi)!r}"
        if sugeno:
            attrs += f" defuzzifier {rng.choice(['weighted_average', 'weighted_sum'])}"
        elif rng.random() < 0.3:
            attrs += f" defuzzifier {rng.choice(MAMDANI_DEFUZZ)}"
        if not sugeno and rng.random() < 0.2:
            attrs += f" resolution {rng.choice([2, 5, 51])}"
        lines.append(f"output {name} [{lo!r}, {hi!r}]{attrs} {{\n    {defs}\n}}")
        outs.append((name, tn))
    rules: list[str] = []
    for _ in range(rng.choice([0, 1, 2, 3, 5, 8])):
        cons = rng.sample(outs, rng.randint(1, len(outs)))
        then = ", ".join(f"{o} is {rng.choice(ts)}" for o, ts in cons)
        weight = f" weight {rng.choice([0, 0.5, 1e-16, 0.25, 1])}" if rng.random() < 0.25 else ""
        rules.append(f"    if {_expr(rng, ins)} then {then}{weight}")
    if len(ins) >= 2 and rng.random() < 0.3:
        (rv, rt), (cv, ct) = rng.sample(ins, 2)
        o, ot = rng.choice(outs)
        when = ""
        rest = [v for v in ins if v[0] not in (rv, cv)]
        if rest and rng.random() < 0.4:
            wv, wt = rng.choice(rest)
            when = f" when {wv} is {rng.choice(wt)}"
        body = ["        " + " ".join(ct)]
        for r in rt:
            cells = [rng.choice(ot + ["-"]) for _ in ct]
            body.append(f"        {r} " + " ".join(cells))
        rules.append(f"    table {rv} \\ {cv}{when} -> {o} {{\n" + "\n".join(body) + "\n    }")
    lines.append("rules {\n" + "\n".join(rules) + "\n}")
    return "\n".join(lines) + "\n"


# --- the sweep -------------------------------------------------------------------------------

COMBOS = [("exact", "double"), ("exact", "float"), ("lut", "double"), ("lut", "float")]


def generate_all(text: str, path: Path) -> tuple[str, dict | str]:
    """('ok', {combo: files}) or ('invalid', why) / ('refused', message) / ('crash', traceback)."""
    import traceback

    import fuzzydsl
    from fuzzydsl.compile.c import generate_c
    from fuzzydsl.compile.lut import compile_lut
    from fuzzydsl.errors import FuzzyError

    path.write_text(text, encoding="utf-8")
    try:
        system = fuzzydsl.load(path)
    except FuzzyError as exc:
        return "invalid", exc.headline()
    except Exception as exc:  # noqa: BLE001 - a loader bug (not the C backend's): skip
        return "invalid", f"load crash: {type(exc).__name__}"
    files: dict = {}
    refused = []
    table = None
    for mode, real in COMBOS:
        try:
            if mode == "lut" and table is None:
                grid = 2 if len(system.inputs) > 4 else 3
                table = compile_lut(system, grid, measure_scale=0.01)
            files[(mode, real)] = generate_c(system, float_type=real, mode=mode, table=table)
        except FuzzyError as exc:
            if not re.match(r"[^\n]*:\d+:\d+: ", exc.render()):
                return "crash", f"unlocated refusal: {exc.render()}"
            refused.append(f"{mode}/{real}: {exc.headline()}")
        except Exception:  # noqa: BLE001 - the sweep reports every crash
            return "crash", traceback.format_exc()
    return "ok", {"files": files, "refused": refused}


def build(files: dict[str, str], cc: str, where: Path, opt: str = "-O2") -> str | None:
    """Compiler diagnostics of the pair's .c (None when it builds cleanly)."""
    where.mkdir(parents=True, exist_ok=True)
    try:
        for name, text in files.items():
            (where / name).write_text(text, encoding="utf-8")
    except OSError as exc:  # e.g. a file name beyond the file system's limit
        return f"error: cannot write the pair: {exc.strerror}"
    src = next(where / n for n in files if n.endswith(".c"))
    r = subprocess.run([cc, *CFLAGS, opt, str(src), "-o", os.devnull], capture_output=True,
                       text=True)
    return None if r.returncode == 0 and not r.stderr.strip() else (r.stderr or "exit status")


def sweep(n: int, seed: int, compilers: list[str], out: Path | None, jobs: int = 2,
          start: int = 0) -> dict[str, int]:
    rng = random.Random(seed)
    counts = {"systems": 0, "invalid": 0, "builds": 0, "failures": 0, "refused": 0, "crash": 0}
    failures: list[str] = []
    reasons: dict[str, int] = {}
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        tasks = []
        for k in range(start + n):
            text = random_system(rng, k)
            if k < start:
                continue
            status, res = generate_all(text, work / f"s{k}.fz")
            if status == "invalid":
                counts["invalid"] += 1
                continue
            counts["systems"] += 1
            if status == "crash":
                counts["crash"] += 1
                failures.append(f"system {k}: {res}")
                _keep(out, k, text)
                continue
            counts["refused"] += len(res["refused"])
            for why in res["refused"]:  # by kind: the message without names and numbers
                kind = re.sub(r"'[^']*'|\S*\d\S*", "_", why.split(": ", 2)[-1])[:90]
                reasons[kind] = reasons.get(kind, 0) + 1
            for (mode, real), files in res["files"].items():
                for cc in compilers:
                    tasks.append((k, text, mode, real, cc, files))
        with ThreadPoolExecutor(jobs) as pool:
            results = list(pool.map(
                lambda t: (t, build(t[5], t[4], work / f"{t[0]}-{t[2]}-{t[3]}-{Path(t[4]).name}",
                                    OPT[t[0] % len(OPT)])),
                tasks))
        for (k, text, mode, real, cc, _), diag in results:
            counts["builds"] += 1
            if diag is not None:
                counts["failures"] += 1
                first = [ln for ln in diag.splitlines() if "error" in ln or "warning" in ln][:2]
                failures.append(f"system {k} {mode}/{real} {cc} {OPT[k % len(OPT)]}: "
                                + " | ".join(first))
                _keep(out, k, text)
    for f in failures:
        print(f[:400])
    for kind, k in sorted(reasons.items(), key=lambda r: -r[1]):
        print(f"refused {k}x: {kind}")
    return counts


def _keep(out: Path | None, k: int, text: str) -> None:
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        (out / f"fail_{k}.fz").write_text(text, encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-n", type=int, default=300)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--start", type=int, default=0, help="skip the first systems of the seed")
    ap.add_argument("--cc", default="gcc,clang")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", type=Path, default=None, help="write failing systems here")
    args = ap.parse_args(argv)
    compilers = [c for c in args.cc.split(",") if shutil.which(c)]
    counts = sweep(args.n, args.seed, compilers, args.out, args.jobs, args.start)
    print(f"compilers {', '.join(compilers)}; " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    return 1 if counts["failures"] or counts["crash"] else 0


if __name__ == "__main__":
    sys.exit(main())
