"""Tune a rule base: let CMA-ES move chosen numbers of ``.fz`` files against a sweep or data.

``fuzzyc tune SPEC.toml`` reads the spec (``fuzzydsl/tune/spec.py``, ``examples/tune/``),
checks every path, bound and CSV column before anything runs, then runs the generations: each
generation's population is one batched sweep on the same executor as ``fuzzyc sweep``
(in process, ``--workers N`` local processes, ``--scheduler`` a dask cluster whose workers
share this machine's temporary folder: the candidates' files are written there), or one
evaluation of the rows for a data objective. Progress goes to stderr per generation. The tuned
files are the originals with only the moved numbers rewritten (comments kept, lint-clean);
the report prints the held-out validation before/after, and the parameters that moved most.
Ctrl-C writes the best so far (exit 130); ``--checkpoint FILE`` saves every generation and
``--resume FILE`` continues from one, with the same numbers as an uninterrupted run.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

NAME = "tune"
HELP = "tune a rule base's numbers with CMA-ES against a sweep or a CSV of data"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("spec", metavar="SPEC.toml", help="tuning spec (see examples/tune/)")
    p.add_argument("-o", "--output", metavar="TUNED.fz|DIR",
                   help="the tuned file (one rule file) or folder (several); default: the spec's 'tuned'")
    p.add_argument("--workers", type=int, default=0, metavar="N", help="local worker processes")
    p.add_argument("--scheduler", metavar="ADDRESS", help="dask.distributed scheduler, tcp://HOST:PORT")
    p.add_argument("--seed", type=int, metavar="S", help="the optimiser's seed (overrides the spec's)")
    p.add_argument("--generations", type=int, metavar="N", help="override the spec's generation count")
    p.add_argument("--checkpoint", metavar="FILE", help="save the optimiser's state here every generation")
    p.add_argument("--resume", metavar="FILE", help="continue from a checkpoint (and keep saving to it)")
    p.add_argument("--report", metavar="REPORT.txt", help="write the report here as well as to stdout")
    p.add_argument("--plot", metavar="CONVERGENCE.png", help="convergence plot")
    p.add_argument("--no-validation", action="store_true", help="skip the held-out validation")


from ._common import EXIT_FINDINGS, EXIT_USAGE


def _error(msg: str) -> int:
    print(f"fuzzyc tune: {msg}", file=sys.stderr)
    return EXIT_USAGE


def _outputs(problem: Any, output: str | None) -> dict[str, Path] | str:
    files = problem.files
    if output:
        o = Path(output)
        if len(files) == 1 and not o.is_dir():
            return {files[0].key: o}
        if not o.is_dir():
            return f"-o {output}: several rule files need an existing folder"
        return {f.key: o / f.path.name.replace(".start", "") for f in files}
    missing = [f.path.name for f in files if f.tuned is None]
    if missing:
        return f"no output for {', '.join(missing)}: give -o or 'tuned =' in the spec"
    return {f.key: f.tuned for f in files}


def run(args: argparse.Namespace) -> int:
    from ..atomic import write_files, write_text
    from ..tune import objective, optimise, report
    from ..tune.spec import TuneSpecError, load_problem

    if args.workers < 0:
        return _error("--workers must be >= 0")
    for path, flag in ((args.report, "--report"), (args.plot, "--plot"), (args.checkpoint, "--checkpoint")):
        if path and not Path(path).parent.is_dir():
            return _error(f"{flag} {path}: folder {Path(path).parent} does not exist")
    if args.resume and not Path(args.resume).is_file():
        return _error(f"--resume {args.resume}: no such checkpoint")
    try:
        problem = load_problem(args.spec)
    except TuneSpecError as e:
        print(f"fuzzyc tune: {e}", file=sys.stderr)
        unreadable = bool(e.issues) and not e.issues[0].key
        return EXIT_USAGE if unreadable else EXIT_FINDINGS
    upd: dict[str, Any] = {}
    if args.seed is not None:
        if not 0 <= args.seed < 2**31:
            return _error("--seed must be in [0, 2**31)")
        upd["seed"] = args.seed
    if args.generations is not None:
        if args.generations < 1:
            return _error("--generations must be >= 1")
        upd["optimiser"] = problem.spec.optimiser.model_copy(update={"generations": args.generations})
    if upd:
        spec = problem.spec.model_copy(update=upd)
        problem = type(problem)(spec, problem.files, problem.params)
    outs = _outputs(problem, args.output)
    if isinstance(outs, str):
        return _error(outs)
    for p in outs.values():
        if not p.parent.is_dir():
            return _error(f"{p}: folder {p.parent} does not exist")

    ckpt = Path(args.resume or args.checkpoint) if (args.resume or args.checkpoint) else None
    if args.resume:
        try:
            state = optimise.load(Path(args.resume))
        except Exception as e:  # a foreign or truncated file: one message, no traceback
            return _error(f"--resume {args.resume}: cannot read the checkpoint ({e})")
    else:
        state = optimise.new_state(problem)
    gens = problem.spec.optimiser.generations
    n = len(problem.params)
    print(f"fuzzyc tune: {n} parameter(s), population {problem.spec.optimiser.popsize}, "
          f"{gens} generation(s), seed {problem.spec.seed}", file=sys.stderr)

    def progress(g: int, h: optimise.History) -> None:
        print(f"  generation {g}/{gens}: best {h.best[-1]:.6g} (so far {h.best_cost:.6g}, start "
              f"{h.start_cost:.6g}), median {h.median[-1]:.6g}, rejected {h.rejected[-1]}", file=sys.stderr)

    ev = objective.Evaluator(problem, args.workers, args.scheduler)
    interrupted = False
    try:
        try:
            state = optimise.optimise(problem, ev, state, ckpt, progress)
        except KeyboardInterrupt:
            interrupted = True
            print("fuzzyc tune: interrupted; writing the best so far", file=sys.stderr)
        h = state.history
        if h.best_x is None:
            return 130
        best = objective.realise(problem, h.best_x)
        if best.systems is None:  # cannot happen: only accepted candidates become the best
            return _error(f"the best candidate does not validate: {best.reason}")
        write_files({outs[f.key]: best.texts[f.key].encode("utf-8") for f in problem.files})
        lines = [f"tuned: {', '.join(str(outs[f.key]) for f in problem.files)}",
                 f"cost: start {h.start_cost:.6g} -> best {h.best_cost:.6g} after {len(h.best)} generation(s)"]
        if best.gains:
            lines.append("gains: " + ", ".join(f"{k} = {v:g}" for k, v in best.gains.items()))
        lines += ["parameters that moved most:", report.format_moved(report.moved(problem, h.best_x))]
        if not interrupted and not args.no_validation:
            lines.append(_validate(problem, ev, best))
        text = "\n".join(line for line in lines if line)
        print(text)
        if args.report:
            write_text(args.report, text + "\n")
        if args.plot:
            report.plot_convergence(h, Path(args.plot))
    finally:
        ev.close()
    return 130 if interrupted else 0


def _validate(problem: Any, ev: Any, best: Any) -> str:
    from ..sweep.results import summary
    from ..tune import objective, report
    from ..tune.spec import DataObjective, read_csv

    spec = problem.spec
    start = objective.realise(problem, problem.x0)
    if isinstance(spec.objective, DataObjective):
        key = problem.files[0].key
        name = spec.validation.csv or spec.objective.csv
        table = read_csv(spec.resolve_path(name), problem.files[0].system)
        label = name if spec.validation.csv else f"{name} (training rows: no validation csv given)"
        assert start.systems is not None and best.systems is not None  # the start was checked by the spec
        return report.format_data(objective.rms(start.systems[key], table), objective.rms(best.systems[key], table),
                                  label)
    if not spec.validation.sweep:
        return "validation: none given (add [validation] sweep = ...)"
    before, after = ev.sweep([start, best], spec.validation.sweep)
    for rows, lab in ((before, "cand0"), (after, "cand1")):
        for r in rows:
            r["controller"] = lab
    sb, sa = summary(before, ["cand0"])[0], summary(after, ["cand1"])[0]
    goals = report.format_goals({"before": report.goal_figures(before), "after": report.goal_figures(after)})
    return f"validation on {spec.validation.sweep} (held out):\n" + report.sweep_table(sb, sa) + "\n" + goals
