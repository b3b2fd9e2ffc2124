"""Reading a lookup table's ``.npz`` file defensively: ``read_table(path)``.

A table file may come from anywhere (copied onto a robot, cut short by a full disk, edited by
hand), so nothing in it is trusted before it is checked against the file itself:

- the archive is opened with ``zipfile``; a damaged archive, a missing or unreadable member, a
  bad CRC are each one ``FuzzyFileError`` (``path: reason``);
- every ``.npy`` header is parsed on its own (``numpy.lib.format``), its dtype must be a plain
  number, boolean or (``meta`` only) text type, and the byte count its shape claims must equal the
  member's size, which must fit in the archive: a stored member holds at most the file's size,
  a deflated one at most ``DEFLATE_RATIO`` times what it occupies (deflate cannot do better).
  The data are then read in chunks, so memory grows only with bytes that really arrive: a header
  claiming 10¹² elements costs nothing;
- the arrays must agree with each other and with ``meta`` (a JSON object: format, version, the
  input and output names): one size per input, at least two nodes each, finite ranges with
  low < high, nodes strictly increasing from low to high, finite values, one entry per output in
  every per-output array.

Only what ``LookupTable`` needs is returned; members this version does not know are ignored, so a
newer writer may add some.
"""

from __future__ import annotations

import json
import math
import os
import struct
import warnings
import zipfile
import zlib
from pathlib import Path
from typing import IO, Any, Mapping

import numpy as np

from ..errors import FuzzyFileError

FORMAT = "fuzzydsl-lut"
FORMAT_VERSION = 2  # what the multilinear tables write
READ_VERSION = 3  # the newest this reader knows (3: firing tables, fuzzydsl.compile.lut_firing)
DEFLATE_RATIO = 1032  # deflate's largest possible expansion: no member may claim more
CHUNK = 1 << 20

PER_INPUT = ("low", "high", "size", "clamp")
PER_OUTPUT = ("out_low", "out_high", "fallback", "max_error", "measured_max", "rms_error")
REQUIRED = ("meta", "values") + PER_INPUT + PER_OUTPUT
OPTIONAL = ("nodes", "flip")  # version 1 files have uniform axes and no nodes; flip: firing

# numpy dtype kinds each member may have: b boolean, i/u integers, f floats, U text
KINDS = {"values": "iuf", "nodes": "iuf", "low": "iuf", "high": "iuf", "size": "iu",
         "clamp": "b", "flip": "b", "meta": "U", **{k: "iuf" for k in PER_OUTPUT}}


class _Bad(Exception):
    """Why the file is not a table; becomes ``FuzzyFileError``."""


def read_table(path: str | Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """The checked arrays (``nodes`` only if present) and ``meta`` of a table file, or a
    ``FuzzyFileError`` naming the file and, in one line, what is wrong with it."""
    p = str(path)
    try:
        f = open(p, "rb")
    except FileNotFoundError:
        raise FuzzyFileError("no such file", path=p) from None
    except IsADirectoryError:
        raise FuzzyFileError("is a directory, not a lookup table", path=p) from None
    except PermissionError:
        raise FuzzyFileError("permission denied", path=p) from None
    except OSError as exc:
        raise FuzzyFileError(f"cannot read: {exc.strerror or exc}", path=p) from None
    try:
        with f, zipfile.ZipFile(f) as z:
            size = os.fstat(f.fileno()).st_size
            meta = _meta(_members(z, size, ("meta",))["meta"])  # the version decides the rest
            arrays = _members(z, size, REQUIRED[1:] + OPTIONAL)
    except _Bad as exc:
        raise FuzzyFileError(f"not a fuzzydsl lookup table: {exc}", path=p) from None
    except (zipfile.BadZipFile, zipfile.LargeZipFile, zlib.error, struct.error, EOFError, OSError,
            NotImplementedError, RuntimeError, ValueError, UnicodeDecodeError) as exc:
        # OSError here is a seek outside a cut-short file, not a failing disk
        raise FuzzyFileError(f"not a fuzzydsl lookup table (damaged .npz archive: {_why(exc)})",
                             path=p) from None
    try:
        _consistent(arrays, meta)
    except _Bad as exc:
        raise FuzzyFileError(f"not a fuzzydsl lookup table: {exc}", path=p) from None
    return arrays, meta


def _why(exc: BaseException) -> str:
    if isinstance(exc, OSError) and exc.strerror:
        return exc.strerror.lower()
    text = str(exc).strip().rstrip(".") or type(exc).__name__
    return " ".join(text.split())[:200]


# --- the archive ---------------------------------------------------------------------------------


def _members(z: zipfile.ZipFile, file_size: int, keys: tuple[str, ...]) -> dict[str, np.ndarray]:
    infos = {i.filename: i for i in z.infolist()}
    out: dict[str, np.ndarray] = {}
    for key in keys:
        info = infos.get(f"{key}.npy")
        if info is None:
            if key in OPTIONAL:
                continue
            raise _Bad(f"no '{key}' array")
        out[key] = _member(z, info, key, file_size)
    return out


def _member(z: zipfile.ZipFile, info: zipfile.ZipInfo, key: str, file_size: int) -> np.ndarray:
    if info.compress_size > file_size:
        raise _Bad(f"'{key}' claims {info.compress_size} bytes in a file of {file_size}")
    if info.compress_type == zipfile.ZIP_STORED and info.file_size != info.compress_size:
        raise _Bad(f"'{key}' claims {info.file_size} bytes but stores {info.compress_size}")
    if info.file_size > DEFLATE_RATIO * info.compress_size + 64:
        raise _Bad(f"'{key}' claims {info.file_size} bytes, more than its "
                   f"{info.compress_size} compressed bytes can hold")
    with z.open(info) as f:
        dtype, shape, fortran, header = _header(f, key)
        count = math.prod(shape)
        nbytes = count * dtype.itemsize
        if header + nbytes != info.file_size:
            raise _Bad(f"'{key}' claims shape {shape} of {dtype} ({nbytes} bytes) but holds "
                       f"{max(0, info.file_size - header)} bytes")
        data = _read(f, nbytes, key)
    return np.frombuffer(data, dtype=dtype, count=count).reshape(
        shape, order="F" if fortran else "C")


def _header(f: IO[bytes], key: str) -> tuple[np.dtype, tuple[int, ...], bool, int]:
    """The dtype, shape, order and header length of a ``.npy`` stream positioned at its start."""
    fmt = np.lib.format
    try:
        version = fmt.read_magic(f)
        with warnings.catch_warnings():  # numpy's "created on Python 2" advice: not for users
            warnings.simplefilter("ignore")
            if version == (1, 0):
                shape, fortran, dtype = fmt.read_array_header_1_0(f)
            elif version == (2, 0):
                shape, fortran, dtype = fmt.read_array_header_2_0(f)
            else:
                raise ValueError(f".npy version {version[0]}.{version[1]}")
    except (zlib.error, zipfile.BadZipFile, OSError):
        raise  # damage to the archive, not to the header: reported as such
    except Exception as exc:  # noqa: BLE001 - numpy parses the header with tokenize and
        # literal_eval, whose failures (TokenError, SyntaxError, MemoryError, ...) are not
        # documented as a set; any of them means the header is not one
        raise _Bad(f"'{key}' has no valid .npy header ({_why(exc)})") from None
    dtype = np.dtype(dtype)
    if dtype.hasobject or dtype.names is not None or dtype.subdtype is not None \
            or dtype.kind not in KINDS[key]:
        raise _Bad(f"'{key}' has data type {dtype}")
    if not all(isinstance(n, int) and n >= 0 for n in shape):
        raise _Bad(f"'{key}' has shape {shape}")
    version_len = {(1, 0): 2, (2, 0): 4}[version]
    return dtype, tuple(shape), bool(fortran), f.tell() if f.seekable() else 8 + version_len


def _read(f: IO[bytes], nbytes: int, key: str) -> bytearray:
    """Exactly ``nbytes``, read in chunks (memory follows what arrives, not what is claimed)."""
    data = bytearray()
    while len(data) < nbytes:
        chunk = f.read(min(CHUNK, nbytes - len(data)))
        if not chunk:
            raise _Bad(f"'{key}' is cut short ({len(data)} of {nbytes} bytes)")
        data += chunk
    return data


# --- the contents --------------------------------------------------------------------------------


def _meta(raw: np.ndarray) -> dict[str, Any]:
    if raw.shape != ():
        raise _Bad(f"'meta' is not one JSON text (shape {raw.shape})")
    try:
        meta = json.loads(str(raw[()]))
    except (ValueError, RecursionError) as exc:
        raise _Bad(f"'meta' is not JSON ({_why(exc)})") from None
    if not isinstance(meta, dict):
        raise _Bad(f"'meta' is a JSON {type(meta).__name__}, not an object")
    if meta.get("format") != FORMAT:
        raise _Bad(f"format is {meta.get('format')!r}, not {FORMAT!r}")
    version = meta.get("format_version")
    if isinstance(version, bool) or not isinstance(version, int) or version < 1:
        raise _Bad(f"format_version is {version!r}, not a version number")
    if version > READ_VERSION:
        raise _Bad(f"format_version {version} is newer than this fuzzydsl understands "
                   f"({READ_VERSION})")
    if meta.get("form", "output") not in ("output", "firing"):
        raise _Bad(f"meta 'form' is {meta.get('form')!r}, not 'output' or 'firing'")
    if meta.get("form") == "firing":
        n = meta.get("n_rules")
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise _Bad(f"meta 'n_rules' is {n!r}, not a rule count")
    for key in ("system", "source"):
        if key in meta and meta[key] is not None and not isinstance(meta[key], str):
            raise _Bad(f"meta '{key}' is not text")
    for what in ("inputs", "outputs"):
        items = meta.get(what)
        if not isinstance(items, list):
            raise _Bad(f"meta '{what}' is not a list")
        names = []
        for v in items:
            if not isinstance(v, dict) or not isinstance(v.get("name"), str) or not v["name"]:
                raise _Bad(f"meta '{what}' has an entry without a name: {str(v)[:60]}")
            if v.get("unit") is not None and not isinstance(v["unit"], str):
                raise _Bad(f"meta: the unit of '{v['name']}' is not text")
            for pos in ("line", "column"):
                n = v.get(pos, 1)
                if isinstance(n, bool) or not isinstance(n, int) or n < 1:
                    raise _Bad(f"meta: the {pos} of '{v['name']}' is {n!r}")
            names.append(v["name"])
        if len(set(names)) != len(names):
            raise _Bad(f"meta '{what}' names a variable twice")
    if not meta["outputs"]:
        raise _Bad("meta lists no outputs")
    return meta


def _consistent(a: dict[str, np.ndarray], meta: dict[str, Any]) -> None:
    d, m = len(meta["inputs"]), len(meta["outputs"])
    for key in PER_INPUT:
        if a[key].shape != (d,):
            raise _Bad(f"'{key}' has shape {a[key].shape}; the table has {d} inputs")
    for key in PER_OUTPUT:
        if a[key].shape != (m,):
            raise _Bad(f"'{key}' has shape {a[key].shape}; the table has {m} outputs")
    size = tuple(int(n) for n in a["size"])
    if any(n < 2 for n in size):
        raise _Bad(f"'size' is {size}: every input needs at least 2 nodes")
    last, what = ((int(meta["n_rules"]), "rules") if meta.get("form") == "firing"
                  else (m, "outputs"))
    if a["values"].shape != size + (last,):
        raise _Bad(f"'values' has shape {a['values'].shape}, not grid {size} x {last} {what}")
    for key in ("values", "low", "high", "out_low", "out_high", "fallback"):
        if not np.all(np.isfinite(a[key])):
            raise _Bad(f"'{key}' holds a value that is not finite")
    for key in ("max_error", "measured_max", "rms_error"):
        if not np.all(a[key] >= 0):  # nan fails too
            raise _Bad(f"'{key}' holds a value that is negative or not a number")
    for lo, hi, what in ((a["low"], a["high"], "input"), (a["out_low"], a["out_high"], "output")):
        if not np.all(lo < hi):
            raise _Bad(f"an {what} range has low >= high")
    low, high = a["low"].astype(np.float64), a["high"].astype(np.float64)
    if not np.all(np.isfinite(high - low)):
        raise _Bad("an input range is wider than a float can hold")
    if "nodes" in a:
        nodes = a["nodes"].astype(np.float64)
        if nodes.shape != (sum(size),):
            raise _Bad(f"'nodes' holds {nodes.size} values; the grid needs {sum(size)}")
        start = 0
        for i, n in enumerate(size):
            axis = nodes[start:start + n]
            start += n
            if not (axis[0] == low[i] and axis[-1] == high[i] and np.all(np.diff(axis) > 0)):
                raise _Bad(f"'nodes' of input '{meta['inputs'][i]['name']}' do not increase "
                           "strictly from its low to its high end")


def npz_bytes(arrays: Mapping[str, np.ndarray]) -> bytes:
    """What ``numpy.savez`` writes, with a fixed timestamp on every member: savez stamps the zip
    entries with the current time, so two compiles of one file would differ byte for byte."""
    import io
    import zipfile

    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_STORED) as z:
        for name, a in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            with z.open(info, "w", force_zip64=True) as f:
                np.lib.format.write_array(f, np.asanyarray(a), allow_pickle=False)
    return buf.getvalue()
