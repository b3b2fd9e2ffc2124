"""``load_lut`` on files that are not tables: one line ``path: reason``, and no allocation of
what a header claims before the claim is checked against the file (issue 11, item 9). Real
tables, stored or deflated, still load and evaluate exactly as the table that was saved."""

from __future__ import annotations

import io
import json
import sys
import tracemalloc
import zipfile
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

import file_mutate  # noqa: E402

from fuzzydsl.compile.lut import compile_lut, load_lut  # noqa: E402
from fuzzydsl.errors import FuzzyFileError  # noqa: E402
from fuzzydsl.loading import loads  # noqa: E402

SYSTEM = loads("""
system t {
}
input x [0, 1] { lo = triangle(0, 0, 1) hi = triangle(0, 1, 1) }
input y [-2, 2] { n = ramp(1, -1) p = ramp(-1, 1) }
output z [0, 10] { a = triangle(0, 0, 5) b = triangle(5, 10, 10) }
rules {
    if x is lo and y is n then z is a
    if x is hi or y is p then z is b
}
""")


@pytest.fixture(scope="module")
def table():
    return compile_lut(SYSTEM, grid=7)


def members(table) -> dict[str, np.ndarray]:
    with np.load(io.BytesIO(table.to_bytes()), allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def refused(path: Path, *words: str) -> str:
    with pytest.raises(FuzzyFileError) as info:
        load_lut(path)
    line = info.value.render()
    assert line.startswith(f"{path}: ") and "\n" not in line, line
    for w in words:
        assert w in line, line
    return line


def test_meta_that_is_a_list(tmp_path: Path, table) -> None:  # was AttributeError
    arrays = members(table)
    arrays["meta"] = np.array("[1, 2]")
    np.savez(tmp_path / "t.npz", **arrays)
    refused(tmp_path / "t.npz", "meta", "list")


@pytest.mark.parametrize("shape", [(10**12,), (10**6, 10**6), (2**62,)])
def test_a_header_claiming_a_huge_array_costs_nothing(tmp_path: Path, table, shape) -> None:
    # was MemoryError (or an 8 TB allocation attempt)
    with zipfile.ZipFile(io.BytesIO(table.to_bytes())) as z:
        files = {n: z.read(n) for n in z.namelist()}
    files["values.npy"] = file_mutate._npy_header("<f8", shape) + b"\0" * 64
    with zipfile.ZipFile(tmp_path / "t.npz", "w") as z:
        for n, b in files.items():
            z.writestr(n, b)
    tracemalloc.start()
    refused(tmp_path / "t.npz", "values", "claims")
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 8 * 2**20, peak


def test_cut_short_and_damaged_archives(tmp_path: Path, table) -> None:  # was BadZipFile
    data = table.to_bytes()
    for n, cut in enumerate([0, 10, len(data) // 2, len(data) - 1]):
        (tmp_path / f"c{n}.npz").write_bytes(data[:cut])
        refused(tmp_path / f"c{n}.npz", "not a fuzzydsl lookup table")
    flipped = bytearray(data)
    flipped[len(data) // 3] ^= 0xFF
    (tmp_path / "f.npz").write_bytes(bytes(flipped))
    try:
        load_lut(tmp_path / "f.npz")  # a flipped value byte may still be a valid table
    except FuzzyFileError as err:
        assert "\n" not in err.render()


def test_arrays_that_disagree_with_meta_or_each_other(tmp_path: Path, table) -> None:
    cases = {
        "low": lambda a: np.array([0.0]),
        "size": lambda a: np.array([7, 1]),
        "nodes": lambda a: a[::-1].copy(),
        "values": lambda a: np.full(a.shape, np.nan),
        "clamp": lambda a: a.astype(np.float64),
        "high": lambda a: np.array([0.0, -5.0]),
    }
    for key, change in cases.items():
        arrays = members(table)
        arrays[key] = change(arrays[key])
        np.savez(tmp_path / f"{key}.npz", **arrays)
        refused(tmp_path / f"{key}.npz", f"'{key}'" if key not in ("high",) else "range")


def test_tables_load_as_saved_stored_or_deflated(tmp_path: Path, table) -> None:
    table.save(tmp_path / "plain.npz")
    np.savez_compressed(tmp_path / "packed.npz", **members(table))
    rng = np.random.default_rng(3)
    x = {"x": rng.uniform(-0.5, 1.5, 500), "y": rng.uniform(-3, 3, 500)}
    expected = table.evaluate(x)["z"]
    for name in ("plain.npz", "packed.npz"):
        back = load_lut(tmp_path / name)
        np.testing.assert_array_equal(back.evaluate(x)["z"], expected)
        assert back.meta == json.loads(json.dumps(table.meta)) and back.size == table.size
