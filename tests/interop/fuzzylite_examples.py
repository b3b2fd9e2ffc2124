"""Import pyfuzzylite's example engines (.fll) and match their recorded outputs (.fld).

    python tests/interop/fuzzylite_examples.py [EXAMPLES_DIR] [--no-c]

EXAMPLES_DIR is ``fuzzylite/examples`` of an unpacked pyfuzzylite 8.0.6 wheel. Without an
argument: $FUZZYLITE_EXAMPLES, else ``.peers/fuzzylite-examples`` (made by
``tests/interop/fetch_fuzzylite_examples.sh``, which unpacks the wheel without installing it: it
pins numpy < 2), else the examples inside the peers venv (``peers/setup.sh``). The examples are
GPL/proprietary-licensed and so are not committed.

Each engine is imported with fuzzydsl's importer (which keeps fuzzylite's sampling: ``sampling =
midpoint`` at its resolution) and evaluated on the .fld inputs, in the .fld's order (a time
series: a ``lock_previous`` output holds its value from row to row, as fuzzylite's did), by the
reference engine and by the generated C (``Engine(system, backend="c")``, double precision).
A match is every output within ``TOLERANCE`` (1e-6) of the output's range of the .fld value;
where the .fld records nan (no rule fired) ours must be a fallback there, and only there.

Where the .fld does not match and the peers venv exists, the same points are evaluated by
pyfuzzylite on the same .fll: some .fll files print their numbers rounded (discrete.fll's points
to 3 decimals; the .fld came from the full-precision engine), and then pyfuzzylite on the .fll is
the reference (``source = "pyfuzzylite"``).

The report prints, per engine: imported or why not, rows, the worst error relative to the range
in the engine and in C (or why C refuses), and the totals.
"""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from fuzzydsl.engine import Engine  # noqa: E402
from fuzzydsl.errors import FuzzyError  # noqa: E402
from fuzzydsl.interop.fll import loads  # noqa: E402

TOLERANCE = 1e-6  # of the output's range
PEER_PYTHON = ROOT / ".peers" / "venv" / "bin" / "python"


def examples_dir() -> Path | None:
    """Where pyfuzzylite's examples are on this machine, if anywhere (see the module doc)."""
    import os

    candidates = [os.environ.get("FUZZYLITE_EXAMPLES"), ROOT / ".peers" / "fuzzylite-examples",
                  *sorted((ROOT / ".peers" / "venv").glob("lib/python*/site-packages/fuzzylite/examples"))]
    for c in candidates:
        if c and any(Path(c).rglob("*.fll")):
            return Path(c)
    return None


@dataclass
class Result:
    name: str
    imported: bool
    why: str = ""  # why not imported, or why there is nothing to compare
    rows: int = 0
    error: float = float("nan")  # worst |engine - reference| / range
    nan_mismatch: int = 0  # rows where exactly one side says "no rule fired"
    source: str = ".fld"  # what the engine was compared with: the .fld, or pyfuzzylite
    c_error: float = float("nan")  # the same for the generated C
    c_why: str = ""  # why the C was not compared (the C backend's refusal)
    lost: tuple[str, ...] = field(default=())

    @property
    def matches(self) -> bool:
        return self.imported and not self.why and self.nan_mismatch == 0 \
            and self.error <= TOLERANCE

    @property
    def c_matches(self) -> bool:
        return self.matches and not self.c_why and self.c_error <= TOLERANCE


def read_fld(path: Path) -> tuple[list[str], np.ndarray]:
    lines = [l for l in path.read_text().splitlines() if l.strip() and not l.startswith("#")]
    header = lines[0].split()
    data = np.array([[float(v) for v in l.split()] for l in lines[1:]])
    return header, data.reshape(-1, len(header))


def peer_outputs(fll_text: str, points: dict[str, list[float]]) -> dict[str, list[float]] | None:
    """pyfuzzylite's outputs on the points, in order (tests/fuzz/peer_eval.py), or None without
    the peers venv."""
    if not PEER_PYTHON.exists():
        return None
    job = [{"key": "x", "fll": fll_text, "points": points, "sequence": True}]
    r = subprocess.run([str(PEER_PYTHON), str(ROOT / "tests" / "fuzz" / "peer_eval.py"), "--serve"],
                       input=json.dumps(job) + "\n", capture_output=True, text=True)
    if r.returncode != 0 or not r.stdout.strip():
        return None
    out = json.loads(r.stdout.splitlines()[0])["x"]
    if "error" in out:
        return None
    return {k: [np.nan if v is None else v for v in vals] for k, vals in out["outputs"].items()}


def _compare(system: object, got: object, want: np.ndarray, fallback: bool
             ) -> tuple[float, int]:
    worst, mism = 0.0, 0
    for j, out in enumerate(system.outputs):  # type: ignore[attr-defined]
        mine = np.asarray(got[out.name], dtype=float)  # type: ignore[index]
        nan = np.isnan(want[:, j])
        if fallback:
            fell = np.asarray(got.fallback[out.name], dtype=bool)  # type: ignore[attr-defined]
            mism += int(np.sum(nan & ~fell))
            # a held (lock_previous) or default value where fuzzylite found nothing is no mismatch
            if not out.lock_previous:
                mism += int(np.sum(~nan & fell))
        # an infinite recorded value is fuzzylite's Tsukamoto inverse of a sigmoid at degree 0
        # or 1; fuzzydsl takes the universe's end there (engine/tsukamoto.py), so those points
        # are no measure of the error
        ok = np.isfinite(want[:, j])
        if ok.any():
            worst = max(worst, float(np.max(np.abs(mine[ok] - want[ok, j]))) / (out.high - out.low))
    return worst, mism


def check(fll: Path, max_rows: int | None = None, with_c: bool = True) -> Result:
    name = str(fll)
    text = fll.read_text()
    try:
        imported = loads(text, str(fll))
    except FuzzyError as err:
        return Result(name, False, err.message)
    system = imported.system
    fld = fll.with_suffix(".fld")
    if not fld.exists():
        return Result(name, True, "no .fld")
    header, data = read_fld(fld)
    if max_rows:
        data = data[:max_rows]
    ins = [v.name for v in system.inputs]
    n_in = len(ins)
    if len(header) != n_in + len(system.outputs):
        return Result(name, True, f".fld has {len(header)} columns, engine "
                      f"{n_in + len(system.outputs)}")
    points = {n: data[:, i] for i, n in enumerate(ins)}
    res = Result(name, True, rows=len(data),
                 lost=tuple(l.message for l in imported.losses if l.severity == "lost"))
    engine = Engine(system)
    got = engine.evaluate(points, firing=True, state=engine.new_state())
    want = data[:, n_in:]
    res.error, res.nan_mismatch = _compare(system, got, want, True)
    if not res.matches:
        theirs = peer_outputs(text, {n: [float(v) for v in points[n]] for n in ins})
        if theirs is not None:
            # the .fld's own columns, in the .fll's output order (raw names: header order)
            peer = np.column_stack([theirs[h] for h in header[n_in:]])
            err, mism = _compare(system, got, peer, True)
            if mism == 0 and err <= TOLERANCE:
                res.error, res.nan_mismatch, res.source = err, mism, "pyfuzzylite"
                want = peer
    if with_c:
        try:
            c = Engine(system, backend="c")
        except FuzzyError as err:
            res.c_why = err.message
        else:
            got_c = c.evaluate(points)
            res.c_error, _ = _compare(system, got_c, np.where(np.isnan(want), np.nan, want),
                                      False)
            # where no rule fired the C gives the fallback: compare it with the engine's
            fell = [np.asarray(got.fallback[o.name]) for o in system.outputs]
            for o, f in zip(system.outputs, fell):
                if f.any():
                    d = np.max(np.abs(np.asarray(got_c[o.name])[f] - np.asarray(got[o.name])[f]))
                    res.c_error = max(res.c_error, float(d) / (o.high - o.low))
    return res


def main(argv: list[str]) -> int:
    args = [a for a in argv[1:] if not a.startswith("--")]
    with_c = "--no-c" not in argv
    found = Path(args[0]) if args else examples_dir()
    if found is None:
        print("no pyfuzzylite examples found: run tests/interop/fetch_fuzzylite_examples.sh",
              file=sys.stderr)
        return 2
    files = sorted(found.rglob("*.fll"))
    results = [check(f, with_c=with_c) for f in files]
    w = max((len(str(Path(r.name).relative_to(found))) for r in results), default=10)
    for r in results:
        rel = str(Path(r.name).relative_to(found))
        if not r.imported:
            print(f"{rel:<{w}}  refused: {r.why}")
        elif r.why:
            print(f"{rel:<{w}}  imported; {r.why}")
        else:
            c = (f"C {r.c_error:.1e}" if not r.c_why else f"C refused: {r.c_why[:70]}") \
                if with_c else ""
            print(f"{rel:<{w}}  {r.rows:5d} rows  engine {r.error:.1e} vs {r.source}  "
                  f"nan mismatches {r.nan_mismatch}  {'MATCH' if r.matches else 'DIFFER'}  {c}")
    n = len(results)
    imported = sum(r.imported for r in results)
    print(f"\n{n} engines: {imported} import, {n - imported} refused; "
          f"{sum(r.matches for r in results)} match to {TOLERANCE:g} of the range in the engine"
          + (f", {sum(r.c_matches for r in results)} also in generated C" if with_c else "")
          + f" ({sum(r.matches and r.source != '.fld' for r in results)} against pyfuzzylite "
          "where the .fll rounds)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
