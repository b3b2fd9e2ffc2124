"""Import pyfuzzylite's example engines (.fll) and match their recorded outputs (.fld).

    python tests/interop/fuzzylite_examples.py [EXAMPLES_DIR]

EXAMPLES_DIR is ``fuzzylite/examples`` of an unpacked pyfuzzylite 8.0.6 wheel. Without an
argument: $FUZZYLITE_EXAMPLES, else ``.peers/fuzzylite-examples`` (made by
``tests/interop/fetch_fuzzylite_examples.sh``, which unpacks the wheel without installing it: it
pins numpy < 2), else the examples inside the peers venv (``peers/setup.sh``). The examples are
GPL/proprietary-licensed and so are not committed.

Each engine is imported with fuzzydsl's importer and evaluated by fuzzydsl's engine on the .fld
inputs, twice: with the imported model as it stands (exact centroids where fuzzylite used its
default resolution, else MATLAB-style sampling) and on fuzzylite's own midpoint grid
(``Engine(system, grid="midpoint")``), which is how fuzzylite samples. Where the .fld records
nan (no rule fired) fuzzydsl returns the output's default or the middle of the range and flags
the point as a fallback: such a point matches when the fallback flag is set.

The report prints, per engine: imported or why not, rows, and the worst error relative to the
output's range on both grids.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from fuzzydsl.engine import Engine  # noqa: E402
from fuzzydsl.errors import FuzzyError  # noqa: E402
from fuzzydsl.interop.fll import loads  # noqa: E402



def examples_dir() -> Path | None:
    """Where pyfuzzylite's examples are on this machine, if anywhere (see the module doc)."""
    import os

    candidates = [os.environ.get("FUZZYLITE_EXAMPLES"), ROOT / ".peers" / "fuzzylite-examples",
                  *sorted((ROOT / ".peers" / "venv").glob("lib/python*/site-packages/fuzzylite/examples"))]
    for c in candidates:
        if c and any(Path(c).rglob("*.fll")):
            return Path(c)
    return None

# Of the output's range. As imported, an exact centroid is compared with fuzzylite's midpoint sum
# on 1000 cells (they differ by O(h²) ≈ 1e-6); on fuzzylite's own grid only the .fld's 9 printed
# decimals separate the two.
TOLERANCE = 1e-5
TOLERANCE_MIDPOINT = 1e-7


# Differences that are the example's, not ours.
KNOWN = {
    "discrete.fll": "the .fll prints the Discrete points to 3 decimals (0.007 for 0.00666); the "
                    ".fld was computed from the full-precision engine in discrete.py",
}


@dataclass
class Result:
    name: str
    imported: bool
    why: str = ""
    rows: int = 0
    error: float = float("nan")  # worst |ours - fld| / range, imported semantics
    error_midpoint: float = float("nan")  # the same on fuzzylite's midpoint grid
    nan_mismatch: int = 0  # rows where exactly one side says "no rule fired"
    lost: tuple[str, ...] = ()

    @property
    def matches(self) -> bool:
        return self.imported and self.nan_mismatch == 0 and self.error <= TOLERANCE

    @property
    def matches_midpoint(self) -> bool:
        return self.imported and self.nan_mismatch == 0 and self.error_midpoint <= TOLERANCE_MIDPOINT


def read_fld(path: Path) -> tuple[list[str], np.ndarray]:
    lines = [l for l in path.read_text().splitlines() if l.strip() and not l.startswith("#")]
    header = lines[0].split()
    data = np.array([[float(v) for v in l.split()] for l in lines[1:]])
    return header, data.reshape(-1, len(header))


def check(fll: Path, max_rows: int | None = None) -> Result:
    name = str(fll)
    try:
        imported = loads(fll.read_text(), str(fll))
    except FuzzyError as err:
        return Result(name, False, err.message)
    system = imported.system
    fld = fll.with_suffix(".fld")
    if not fld.exists():
        return Result(name, True, "no .fld")
    header, data = read_fld(fld)
    if max_rows:
        data = data[:max_rows]
    # .fld columns are the original names; the importer may have renamed (reported as NOTEs)
    ins = [v.name for v in system.inputs]
    outs = [v.name for v in system.outputs]
    if len(header) != len(ins) + len(outs):
        return Result(name, True, f".fld has {len(header)} columns, engine {len(ins) + len(outs)}")
    points = {n: data[:, i] for i, n in enumerate(ins)}
    res = Result(name, True, rows=len(data),
                 lost=tuple(l.message for l in imported.losses if l.severity == "lost"))
    errors = []
    sampled = {system.resolution_of(o) for o in system.outputs if not o.is_sugeno}
    fuzzylite_res = next((r for r in sampled if isinstance(r, int)), 1000)
    for grid in ("linspace", "midpoint"):
        engine = (Engine(system) if grid == "linspace"
                  else Engine(system, resolution=fuzzylite_res, grid="midpoint"))
        got = engine.evaluate(points, firing=True)
        worst = 0.0
        for j, out in enumerate(system.outputs):
            want = data[:, len(ins) + j]
            mine = np.asarray(got[out.name], dtype=float)
            fell = np.asarray(got.fallback[out.name], dtype=bool)
            nan = np.isnan(want)
            if grid == "linspace":
                res.nan_mismatch += int(np.sum(nan != fell))
            ok = ~nan & ~fell
            if ok.any():
                worst = max(worst, float(np.max(np.abs(mine[ok] - want[ok]))) / (out.high - out.low))
        errors.append(worst)
    res.error, res.error_midpoint = errors
    return res


def main(argv: list[str]) -> int:
    found = Path(argv[1]) if len(argv) > 1 else examples_dir()
    if found is None:
        print("no pyfuzzylite examples found: run tests/interop/fetch_fuzzylite_examples.sh",
              file=sys.stderr)
        return 2
    base = found
    files = sorted(base.rglob("*.fll"))
    results = [check(f) for f in files]
    w = max(len(str(r.name)) for r in results) if results else 10
    for r in results:
        rel = str(Path(r.name).relative_to(base))
        if not r.imported:
            print(f"{rel:<{w}}  refused: {r.why}")
        elif r.why:
            print(f"{rel:<{w}}  imported; {r.why}")
        else:
            print(f"{rel:<{w}}  {r.rows:5d} rows  error {r.error:.1e} (midpoint grid "
                  f"{r.error_midpoint:.1e})  nan mismatches {r.nan_mismatch}  "
                  f"{'MATCH' if r.matches else 'match on midpoint grid' if r.matches_midpoint else 'DIFFER'}"
                  + (f"  ({KNOWN[Path(r.name).name]})" if Path(r.name).name in KNOWN and not r.matches_midpoint else ""))
    n = len(results)
    imported = sum(r.imported for r in results)
    with_fld = [r for r in results if r.imported and not r.why]
    print(f"\n{n} engines: {imported} import, {n - imported} refused; of {len(with_fld)} with "
          f".fld data, {sum(r.matches for r in with_fld)} match as imported and "
          f"{sum(r.matches_midpoint for r in with_fld)} on fuzzylite's midpoint grid "
          f"(tolerances {TOLERANCE:g} and {TOLERANCE_MIDPOINT:g} of the output range)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
