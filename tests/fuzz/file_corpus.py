"""The real files the file fuzzer mutates, by format: ``.fis``/``.fcl``/``.fll`` fixtures, what
our own exporters write for every rule file in ``rules/`` and ``tests/systems/``, pyfuzzylite's
example engines where ``tests/interop/fetch_fuzzylite_examples.sh`` unpacked them, and ``.npz``
tables compiled from the rule files on small grids."""

from __future__ import annotations

import functools
import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TEXT_FORMATS = ("fis", "fcl", "fll")


def _fuzzylite_examples() -> list[Path]:
    where = os.environ.get("FUZZYLITE_EXAMPLES") or str(ROOT / ".peers" / "fuzzylite-examples")
    return sorted(Path(where).rglob("*.fll")) if Path(where).is_dir() else []


def _rule_files() -> list[Path]:
    return sorted((ROOT / "rules").glob("*.fz")) + sorted((ROOT / "tests" / "systems").glob("*.fz"))


@functools.lru_cache(maxsize=None)
def text_seeds() -> dict[str, list[tuple[str, bytes]]]:
    """Per format, (name, bytes) of every seed file."""
    from fuzzydsl.errors import FuzzyError
    from fuzzydsl.interop.formats import FORMATS
    from fuzzydsl.loading import load

    seeds: dict[str, list[tuple[str, bytes]]] = {f: [] for f in TEXT_FORMATS}
    for p in sorted((ROOT / "tests" / "interop" / "fixtures").iterdir()):
        if p.suffix[1:] in seeds:
            seeds[p.suffix[1:]].append((p.name, p.read_bytes()))
    for p in _rule_files():
        system = load(p)
        for f in TEXT_FORMATS:
            try:
                text = FORMATS["." + f].dump(system).text
            except FuzzyError:  # what the format cannot say
                continue
            seeds[f].append((f"{p.stem}.{f}", text.encode("utf-8")))
    for p in _fuzzylite_examples():
        seeds["fll"].append((f"fuzzylite/{p.parent.name}/{p.name}", p.read_bytes()))
        try:  # and what our exporters make of the ones we import: more .fis/.fcl seeds
            system = FORMATS[".fll"].load(p.read_text(encoding="utf-8"), str(p)).system
        except FuzzyError:
            continue
        for f in ("fis", "fcl"):
            try:
                text = FORMATS["." + f].dump(system).text
            except FuzzyError:
                continue
            seeds[f].append((f"fuzzylite/{p.stem}.{f}", text.encode("utf-8")))
    return seeds


@functools.lru_cache(maxsize=None)
def npz_seeds() -> list[tuple[str, bytes]]:
    """(name, bytes) of lookup tables compiled from the rule files (small grids: fast, and a
    mutation then touches the structure rather than a sea of values)."""
    from fuzzydsl.compile.lut import compile_lut
    from fuzzydsl.loading import load
    from fuzzydsl.type2.fou import is_type2

    out = []
    for p in _rule_files()[:8]:
        system = load(p)
        if is_type2(system):
            continue  # an interval type-2 system has no lookup table (the engine refuses it)
        grid = 5 if len(system.inputs) > 2 else 9
        out.append((f"{p.stem}.npz", compile_lut(system, grid=grid).to_bytes()))
    return out
