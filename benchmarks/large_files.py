"""How long loading (parse + validate) and linting take on large legal files.

    python benchmarks/large_files.py            # 50x50, 100x100, 200x200 tables; 10,000 rules
    python benchmarks/large_files.py --sizes 100 --rules 10000

Prints wall and CPU time (CPU is what to compare on a shared machine) and peak memory (RSS growth, from a child process per case so cases do not
share their high-water mark) and, per case, the ratio to the smallest table: validation should
grow about linearly with the number of rules.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import resource
import time


def table_text(n: int) -> str:
    """Two inputs with n terms each, one output with n terms, an n×n table filling every cell."""
    names = [f"t{i}" for i in range(n)]
    lines = ["system big { }",
             f"input a [0, 1] {{ {' '.join(names)} = partition(triangle) }}",
             f"input b [0, 1] {{ {' '.join(names)} = partition(triangle) }}",
             f"output y [0, 1] {{ {' '.join(names)} = partition(triangle) }}",
             "rules {", "  table a \\ b -> y {", "    " + " ".join(names)]
    for i in range(n):
        lines.append(f"    t{i} " + " ".join(names[(i + j) % n] for j in range(n)))
    lines += ["  }", "}"]
    return "\n".join(lines) + "\n"


def rules_text(n: int) -> str:
    """n free-form rules over three inputs of 22 terms (22³ > n distinct antecedents)."""
    k = 22
    names = [f"t{i}" for i in range(k)]
    head = ["system many { }"]
    for v in "abc":
        head.append(f"input {v} [0, 1] {{ {' '.join(names)} = partition(triangle) }}")
    head.append(f"output y [0, 1] {{ {' '.join(names)} = partition(triangle) }}")
    body = []
    for r in range(n):
        i, j, m = r % k, (r // k) % k, (r // (k * k)) % k
        body.append(f"  if a is t{i} and b is t{j} and c is t{m} then y is t{(i + j + m) % k}")
    return "\n".join(head + ["rules {"] + body + ["}"]) + "\n"


def _run(what: str, text: str, queue: "mp.Queue[tuple[float, float, float]]") -> None:
    from fuzzydsl.lint import lint, parse
    from fuzzydsl.loading import loads

    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0, c0 = time.perf_counter(), time.process_time()
    if what == "load":
        loads(text)
    else:
        lint(parse(text), text=text)
    dt, cpu = time.perf_counter() - t0, time.process_time() - c0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
    queue.put((dt, cpu, peak / 1024.0))


def measure(what: str, text: str, timeout: float) -> tuple[float, float, float] | None:
    queue: "mp.Queue[tuple[float, float, float]]" = mp.Queue()
    proc = mp.Process(target=_run, args=(what, text, queue))
    proc.start()
    proc.join(timeout)
    if proc.is_alive():
        proc.kill()
        proc.join()
        return None
    return queue.get() if not queue.empty() else None


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="*", default=[50, 100, 200])
    ap.add_argument("--rules", type=int, nargs="*", default=[10_000])
    ap.add_argument("--timeout", type=float, default=300.0)
    args = ap.parse_args()
    cases = [(f"{n}x{n} table", n * n, table_text(n)) for n in args.sizes]
    cases += [(f"{n} rules", n, rules_text(n)) for n in args.rules]
    base: float | None = None
    print(f"{'case':>16} {'rules':>7} {'step':>5} {'wall s':>8} {'CPU s':>8} {'peak MB':>8} "
          f"{'CPU µs/rule':>11}")
    for label, n_rules, text in cases:
        for what in ("load", "lint"):
            got = measure(what, text, args.timeout)
            if got is None:
                print(f"{label:>16} {n_rules:>7} {what:>5} {'timeout/failed':>17}")
                continue
            dt, cpu, mb = got
            per = cpu / n_rules * 1e6
            base = base or per
            print(f"{label:>16} {n_rules:>7} {what:>5} {dt:8.2f} {cpu:8.2f} {mb:8.0f} {per:11.0f}"
                  f"  (×{per / base:.1f} per rule vs the first)")


if __name__ == "__main__":
    main()
