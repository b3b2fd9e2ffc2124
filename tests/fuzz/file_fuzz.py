"""The mutated-file fuzzer: damaged ``.fis``/``.fcl``/``.fll``/``.npz`` files against every reader.

    python tests/fuzz/file_fuzz.py --count 100000 --seed 1 --out fuzz-failures/files

Case ``i`` of seed ``s`` picks a format (fis, fcl, fll, npz in turn), a seed file of that format
(``file_corpus``) and one to four mutations (``file_mutate``), all from ``Random(f"{s}:{i}")``,
so any case can be re-run alone (``--case i``). Each case goes through ``file_check``'s oracle;
3 % of the text cases also run ``fuzzyc convert`` in-process. ``--jobs N`` spreads the cases over N
processes (the counts do not depend on it). A failure is shrunk (lines, then
byte runs, keeping its signature) and written to ``OUT/<reader>-<stage>-<kind>-<n>.<ext>`` with a
``.txt`` beside it (case number, signature, traceback). The summary counts files and failures by
reader and signature; the exit status is 1 when anything failed.
"""

from __future__ import annotations

import argparse
import collections
import random
import sys
import tempfile
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import file_check  # noqa: E402
import file_corpus  # noqa: E402
import file_mutate  # noqa: E402

FORMATS = ("fis", "fcl", "fll", "npz")


def case(seed: int, i: int) -> tuple[str, str, bytes, bool]:
    """(format, seed file name, mutated bytes, run the CLI too) of case ``i``."""
    rng = random.Random(f"{seed}:{i}")
    fmt = FORMATS[i % len(FORMATS)]
    if fmt == "npz":
        name, data = rng.choice(file_corpus.npz_seeds())
        return fmt, name, file_mutate.mutate_npz(rng, data), False
    name, data = rng.choice(file_corpus.text_seeds()[fmt])
    return fmt, name, file_mutate.mutate_text(rng, data), rng.random() < 0.03


def run_one(fmt: str, data: bytes, folder: Path, cli: bool) -> file_check.Failure | None:
    path = folder / f"case.{fmt}"
    if fmt == "npz":
        return file_check.check_npz(path, data)
    return file_check.check_text(fmt, path, data, cli=cli)


def shrink(fmt: str, data: bytes, folder: Path, cli: bool, signature: tuple,
           budget: int = 300) -> bytes:
    """A smaller file with the same failure signature (line chunks, then byte chunks)."""
    tries = 0

    def still(candidate: bytes) -> bool:
        nonlocal tries
        tries += 1
        f = run_one(fmt, candidate, folder, cli)
        return f is not None and f.signature == signature

    for split in (lambda d: d.splitlines(keepends=True), lambda d: [bytes([b]) for b in d]):
        if fmt == "npz" and tries == 0:
            continue  # an archive has no lines
        parts = split(data)
        n = 2
        while len(parts) >= 2 and tries < budget:
            size = max(1, len(parts) // n)
            for start in range(0, len(parts), size):
                candidate = b"".join(parts[:start] + parts[start + size:])
                if tries >= budget:
                    break
                if still(candidate):
                    parts = parts[:start] + parts[start + size:]
                    n = max(n - 1, 2)
                    break
            else:
                if size == 1:
                    break
                n = min(len(parts), n * 2)
        data = b"".join(parts)
        if len(data) > 20000:  # byte-level shrinking of a large file costs too much
            break
    return data


def run_block(seed: int, cases: list[int]) -> tuple[collections.Counter[str],
                                                  list[tuple[int, file_check.Failure]]]:
    """The formats counted and the failures of some cases (one worker's share)."""
    warnings.simplefilter("ignore", RuntimeWarning)  # extreme numbers overflow inside numpy
    counts: collections.Counter[str] = collections.Counter()
    found = []
    shm = "/dev/shm" if Path("/dev/shm").is_dir() else None  # the cases are written and read
    with tempfile.TemporaryDirectory(dir=shm) as tmp:
        for i in cases:
            fmt, _, data, cli = case(seed, i)
            counts[fmt] += 1
            failure = run_one(fmt, data, Path(tmp), cli)
            if failure is not None:
                found.append((i, failure))
    return counts, found


def _blocks(seed: int, cases: list[int], jobs: int, size: int = 500):
    chunks = [cases[k:k + size] for k in range(0, len(cases), size)]
    if jobs <= 1:
        for chunk in chunks:
            yield run_block(seed, chunk)
        return
    import multiprocessing

    with multiprocessing.get_context("fork").Pool(jobs) as pool:
        yield from pool.imap(_run_block_args, [(seed, c) for c in chunks])


def _run_block_args(args: tuple[int, list[int]]):
    return run_block(*args)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--count", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", type=Path, default=None, help="folder for the failures")
    ap.add_argument("--case", type=int, default=None, help="run only this case")
    ap.add_argument("--jobs", type=int, default=1, help="worker processes")
    ap.add_argument("--no-shrink", action="store_true")
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore", RuntimeWarning)
    started = time.monotonic()
    counts: collections.Counter[str] = collections.Counter()
    failures: collections.Counter[tuple] = collections.Counter()
    first: dict[tuple, tuple[int, file_check.Failure]] = {}
    cases = [args.case] if args.case is not None else list(range(args.count))
    file_corpus.text_seeds(), file_corpus.npz_seeds()  # once, before any worker forks
    done = 0
    for block_counts, found in _blocks(args.seed, cases, args.jobs):
        counts.update(block_counts)
        for i, failure in found:
            failures[failure.signature] += 1
            first.setdefault(failure.signature, (i, failure))
        done += sum(block_counts.values())
        if done % 5000 == 0:
            print(f"  ... {done} files, {sum(failures.values())} failures, "
                  f"{time.monotonic() - started:.0f} s", file=sys.stderr, flush=True)
    elapsed = time.monotonic() - started
    if args.out is not None and first:
        _write_failures(args, first)
    if args.case is not None and first:
        print(next(iter(first.values()))[1].detail)
    total = sum(failures.values())
    print(f"{sum(counts.values())} files ({', '.join(f'{k} {v}' for k, v in sorted(counts.items()))}), "
          f"seed {args.seed}: {total} failures in {elapsed:.0f} s")
    by_reader: collections.Counter[str] = collections.Counter()
    for sig, n in failures.items():
        by_reader[sig[0]] += n
    for reader, n in sorted(by_reader.items()):
        print(f"  {reader}: {n}")
    for sig, n in failures.most_common():
        print(f"    {n:6d}  {' | '.join(sig)}")
    return 1 if total else 0


def _write_failures(args: argparse.Namespace, first: dict[tuple, tuple[int, file_check.Failure]]
                    ) -> None:
    """The first case of each signature, shrunk, with a note on how to re-run it."""
    args.out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for n, (signature, (i, failure)) in enumerate(sorted(first.items()), 1):
            fmt, name, data, cli = case(args.seed, i)
            small = data if args.no_shrink else shrink(fmt, data, Path(tmp), cli, signature)
            stem = "-".join(signature[:3]) + f"-{n}"
            (args.out / f"{stem}.{fmt}").write_bytes(small)
            (args.out / f"{stem}.txt").write_text(
                f"case {i} of seed {args.seed} (seed file {name}); re-run: python "
                f"tests/fuzz/file_fuzz.py --seed {args.seed} --case {i}\n"
                f"signature {signature}\n\n{failure.detail}\n", encoding="utf-8")


if __name__ == "__main__":
    sys.exit(main())
