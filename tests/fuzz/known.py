"""Record which cases of the default corpus fail today, with minimal reproducers:

    python -m tests.fuzz.known [--systems 200]

Runs the default corpus (``test_differential.py``'s seeds and sampling), shrinks every failing
(seed, check family) to a minimal ``.fz`` in ``tests/fuzz/known/``, and writes
``tests/fuzz/known.json``: ``{"<family>-<seed>": "<one-line reason>; reproducer <path>; <area>"}``.
``test_differential.py`` marks exactly those cases ``xfail(strict=True)``: a fix then shows up as
an unexpected pass, and the file is regenerated. The checks themselves are never loosened.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from .longrun import parser, predicate, reproducer
from .run import run_parallel
from .shrink import shrink

HERE = Path(__file__).resolve().parent
FAMILY_OF = {"spec": "spec", "load": "spec", "engine": "engine", "reference": "engine",
             "c-double": "c", "c-float": "c", "lut": "lut", "fis": "interop", "fcl": "interop",
             "fll": "interop", "peer": "peer"}
# which work owns a fix (issue 11's items)
AREA = {"engine": "engine numerics (issue 11 items 1-6)",
        "c-build": "C generator warnings (issue 11 item 8)",
        "c": "generated C (the engine's formulas, issue 11 items 1-6, or the C backend)",
        "lut": "LUT bound (issue 11 item 7)", "peer": "engine vs fuzzylite (issue 11 items 1-6)",
        "spec": "parser", "interop": "converters"}


def area(check: str, category: str) -> str:
    if check.startswith("c-"):
        return AREA["c-build"] if category == "build" else AREA["c"]
    return AREA[FAMILY_OF[check]]


def _shrink_one(args: tuple) -> tuple[str, str]:
    seed, spec, fam, f, seconds = args
    small, calls = shrink(spec, predicate(seed, f), parser, seconds=seconds)
    path = HERE / "known" / f"{fam}-{seed}.fz"
    path.write_text(reproducer(small, f, seed, f"shrunk with {calls} checks"), encoding="utf-8")
    rel = path.relative_to(HERE.parents[1])
    return f"{fam}-{seed}", f"{f.line()[:300]}; reproducer {rel}; {area(f.check, f.category)}"


def main(argv: list[str] | None = None) -> int:
    from .test_differential import C_EVERY, LUT_EVERY, SYSTEMS

    ap = argparse.ArgumentParser(prog="python -m tests.fuzz.known")
    ap.add_argument("--systems", type=int, default=SYSTEMS)
    ap.add_argument("--shrink-seconds", type=float, default=20.0)
    ap.add_argument("--jobs", type=int, default=2, help="worker processes (a shared machine: 1)")
    a = ap.parse_args(argv)
    out = HERE / "known"
    out.mkdir(exist_ok=True)
    for old in out.glob("*.fz"):
        old.unlink()
    known: dict[str, str] = {}
    cases = run_parallel(range(a.systems), lut_every=LUT_EVERY, c_every=C_EVERY, jobs=a.jobs)
    todo = []
    for case in cases:
        done: set[str] = set()
        for f in case.failures:
            fam = FAMILY_OF[f.check]
            if fam not in done:
                done.add(fam)
                todo.append((case, fam, f))
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(max_workers=a.jobs) as pool:
        for key, line in pool.map(_shrink_one, [(c.seed, c.spec, fam, f, a.shrink_seconds)
                                                for c, fam, f in todo]):
            known[key] = line
            print(f"{key}: {line[:160]}", flush=True)
    (HERE / "known.json").write_text(json.dumps(known, indent=1, sort_keys=True) + "\n",
                                     encoding="utf-8")
    print(f"{len(known)} known failing cases")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
