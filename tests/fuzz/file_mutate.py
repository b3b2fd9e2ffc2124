"""Mutations of real files for the file fuzzer: bytes, tokens, lines, numbers, truncation,
encodings (text formats), and archive-, member- and header-level damage (``.npz`` tables).

Every mutator takes a ``random.Random`` and the file's bytes and returns new bytes, so a run is
reproducible from its seed. ``mutate_text`` / ``mutate_npz`` apply one to four of them.
"""

from __future__ import annotations

import io
import json
import random
import re
import struct
import zipfile
from typing import Callable

import numpy as np

# Numbers a reader must survive: overflow to inf, signed zero, nan, huge and tiny magnitudes,
# integers past every machine width, and spellings float() accepts but a file should not hold.
EXTREMES = ["1e309", "-1e309", "1e308", "-1e308", "-0", "-0.0", "0", "nan", "NaN", "inf",
            "-inf", "Infinity", "1e-320", "5e-324", "1e16", "9007199254740993",
            "99999999999999999999999999", "-99999999999999999999999999", "4294967296",
            "1e400", "0x10", "1_000", "٣", "１", "1e", "", "-", ".", "1.5", "-2", "1000000000",
            "2147483648", "-1", "2", "3", "0.5", "1e-300", "1" * 400, "7" * 5000]

# Tokens of the three formats, to splice in where a number or word was.
WORDS = ["[System]", "[Input1]", "[Output1]", "[Rules]", "Name=", "Type='sugeno'",
         "Type='mamdani'", "NumInputs=", "NumOutputs=", "NumMFs=", "MF1=", "Range=",
         "'trimf'", "'gaussmf'", "'constant'", "'linear'", "'trapmf'", ":", ",", "(", ")", "[",
         "]", "'", "=", ";", "FUNCTION_BLOCK", "END_FUNCTION_BLOCK", "VAR_INPUT", "VAR_OUTPUT",
         "END_VAR", "FUZZIFY", "END_FUZZIFY", "DEFUZZIFY", "END_DEFUZZIFY", "RULEBLOCK",
         "END_RULEBLOCK", "TERM", ":=", "RULE", "IF", "THEN", "IS", "AND", "OR", "NOT", "WITH",
         "METHOD", "COG", "RANGE", "DEFAULT", "REAL", "Engine:", "InputVariable:",
         "OutputVariable:", "RuleBlock:", "term:", "range:", "rule:", "if", "then", "is", "and",
         "or", "with", "very", "not", "any", "Triangle", "Constant", "Linear", "Discrete",
         "Rectangle", "Centroid", "WeightedAverage", "default:", "enabled:", "true", "false",
         "lock-range:", "conjunction:", "Minimum", "Maximum", "AlgebraicProduct", "#", "%",
         "\x00", "é", "\u2028", "\x0c", "\x85", "\t", "\r", "\n", "\\", '"', "\ufeff"]

_TOKEN = re.compile(rb"[A-Za-z_][A-Za-z0-9_.-]*|[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|\S")
_NUMBER = re.compile(rb"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")

Mutator = Callable[[random.Random, bytes], bytes]


def _at(rng: random.Random, data: bytes) -> int:
    return rng.randrange(len(data) + 1)


def flip_byte(rng: random.Random, data: bytes) -> bytes:
    if not data:
        return bytes([rng.randrange(256)])
    i = rng.randrange(len(data))
    return data[:i] + bytes([data[i] ^ (1 << rng.randrange(8))]) + data[i + 1:]


def random_bytes(rng: random.Random, data: bytes) -> bytes:
    i = _at(rng, data)
    junk = bytes(rng.randrange(256) for _ in range(rng.randint(1, 8)))
    return data[:i] + junk + data[i + rng.randint(0, 8):]


def delete_span(rng: random.Random, data: bytes) -> bytes:
    i = _at(rng, data)
    return data[:i] + data[i + rng.randint(1, 40):]


def duplicate_span(rng: random.Random, data: bytes) -> bytes:
    i = _at(rng, data)
    j = min(len(data), i + rng.randint(1, 60))
    return data[:j] + data[i:j] + data[j:]


def truncate(rng: random.Random, data: bytes) -> bytes:
    return data[:_at(rng, data)]


def _tokens(data: bytes) -> list[re.Match[bytes]]:
    return list(_TOKEN.finditer(data))


def replace_number(rng: random.Random, data: bytes) -> bytes:
    nums = list(_NUMBER.finditer(data))
    if not nums:
        return random_bytes(rng, data)
    m = rng.choice(nums)
    return data[:m.start()] + rng.choice(EXTREMES).encode() + data[m.end():]


def replace_token(rng: random.Random, data: bytes) -> bytes:
    toks = _tokens(data)
    if not toks:
        return random_bytes(rng, data)
    m = rng.choice(toks)
    new = rng.choice(WORDS + EXTREMES + [t.group().decode("latin-1") for t in toks[:200]])
    return data[:m.start()] + new.encode("utf-8") + data[m.end():]


def swap_tokens(rng: random.Random, data: bytes) -> bytes:
    toks = _tokens(data)
    if len(toks) < 2:
        return data
    a, b = sorted(rng.sample(toks, 2), key=lambda m: m.start())
    return (data[:a.start()] + b.group() + data[a.end():b.start()] + a.group()
            + data[b.end():])


def insert_word(rng: random.Random, data: bytes) -> bytes:
    i = _at(rng, data)
    return data[:i] + rng.choice(WORDS).encode("utf-8") + data[i:]


def _lines(data: bytes) -> list[bytes]:
    return data.splitlines(keepends=True)


def delete_line(rng: random.Random, data: bytes) -> bytes:
    lines = _lines(data)
    if not lines:
        return data
    del lines[rng.randrange(len(lines))]
    return b"".join(lines)


def duplicate_line(rng: random.Random, data: bytes) -> bytes:
    lines = _lines(data)
    if not lines:
        return data
    i = rng.randrange(len(lines))
    lines.insert(rng.randrange(len(lines) + 1), lines[i])
    return b"".join(lines)


def swap_lines(rng: random.Random, data: bytes) -> bytes:
    lines = _lines(data)
    if len(lines) < 2:
        return data
    i, j = rng.sample(range(len(lines)), 2)
    lines[i], lines[j] = lines[j], lines[i]
    return b"".join(lines)


def repeat_line(rng: random.Random, data: bytes) -> bytes:
    """Many copies of one line: many MFs, rules, sections."""
    lines = _lines(data)
    if not lines:
        return data
    i = rng.randrange(len(lines))
    return b"".join(lines[:i] + [lines[i]] * rng.choice([2, 50, 300]) + lines[i:])


def line_endings(rng: random.Random, data: bytes) -> bytes:
    ending = rng.choice([b"\r", b"\r\n", "\u2028".encode(), "\x85".encode(), b"\x0c", b"\x0b",
                         b"\n\n"])
    return b"\n".join(data.split(b"\n")).replace(b"\n", ending)


def reencode(rng: random.Random, data: bytes) -> bytes:
    text = data.decode("utf-8", errors="replace")
    choice = rng.randrange(5)
    if choice == 0:
        return "\ufeff".encode() + data
    if choice == 1:
        return text.encode("utf-16")
    if choice == 2:
        return text.replace("e", "é").encode("latin-1", errors="replace")
    if choice == 3:
        return data.replace(b" ", b"\x00", 1)
    return text.encode("utf-8", errors="replace").replace(b"a", "\u0430".encode(), 3)


def case_swap(rng: random.Random, data: bytes) -> bytes:
    toks = [m for m in _tokens(data) if m.group().isalpha()]
    if not toks:
        return data
    m = rng.choice(toks)
    return data[:m.start()] + m.group().swapcase() + data[m.end():]


TEXT_MUTATORS: list[Mutator] = [
    flip_byte, random_bytes, delete_span, duplicate_span, truncate, replace_number,
    replace_number, replace_number, replace_token, replace_token, swap_tokens, insert_word,
    delete_line, duplicate_line, swap_lines, repeat_line, line_endings, reencode, case_swap]


def mutate_text(rng: random.Random, data: bytes) -> bytes:
    for _ in range(rng.choice([1, 1, 1, 2, 2, 3, 4])):
        data = rng.choice(TEXT_MUTATORS)(rng, data)
    return data


# --- .npz tables ---------------------------------------------------------------------------------


def _members(data: bytes) -> dict[str, np.ndarray]:
    with np.load(io.BytesIO(data), allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def _savez(arrays: dict[str, object]) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, **arrays)  # type: ignore[arg-type]
    return buf.getvalue()


_BAD_ARRAYS: list[Callable[[random.Random, np.ndarray], object]] = [
    lambda r, a: np.array([]),
    lambda r, a: np.array(np.nan),
    lambda r, a: np.full(a.shape, np.nan) if a.dtype.kind == "f" else a,
    lambda r, a: np.full(a.shape, np.inf) if a.dtype.kind == "f" else a,
    lambda r, a: -a if a.dtype.kind in "fi" else a,
    lambda r, a: a[::-1].copy(),
    lambda r, a: a.astype(np.float32) if a.dtype.kind == "f" else a,
    lambda r, a: a.astype(np.int8) if a.dtype.kind in "fi" else a,
    lambda r, a: a.astype(str),
    lambda r, a: a.astype(np.complex128) if a.dtype.kind in "fi" else a,
    lambda r, a: a.reshape(-1),
    lambda r, a: a[..., None],
    lambda r, a: np.concatenate([a.reshape(-1), a.reshape(-1)]),
    lambda r, a: a.reshape(-1)[:-1] if a.size else a,
    lambda r, a: np.zeros((0,) + a.shape[1:], a.dtype),
    lambda r, a: np.array([10**12] * max(1, a.size), dtype=np.int64),
    lambda r, a: np.array([-1] * max(1, a.size), dtype=np.int64),
    lambda r, a: np.zeros((2,) * 6),
    lambda r, a: np.array(["x"]),
    lambda r, a: np.array([True, False]),
    lambda r, a: np.zeros(3, dtype=[("a", "<f8"), ("b", "<i4")]),
    lambda r, a: np.datetime64("2020-01-01"),
]

_BAD_META = ["[]", "[1, 2]", "null", "1", '"text"', "{", "", "{}", '{"format": "fuzzydsl-lut"}',
             "\x00", "NaN", '{"format": "fuzzydsl-lut", "format_version": "x"}']


def _bad_meta(rng: random.Random, meta: str) -> str:
    if rng.random() < 0.4:
        return rng.choice(_BAD_META)
    obj = json.loads(meta)

    def walk(x: object) -> object:
        if isinstance(x, dict) and x and rng.random() < 0.6:
            k = rng.choice(list(x))
            choice = rng.randrange(4)
            if choice == 0:
                del x[k]
            elif choice == 1:
                x[k] = rng.choice([None, [], {}, "", 1e308, -1, True, "x" * 3, 10**30, [1]])
            else:
                x[k] = walk(x[k])
            return x
        if isinstance(x, list) and x:
            choice = rng.randrange(4)
            if choice == 0:
                x.pop(rng.randrange(len(x)))
            elif choice == 1:
                x.append(rng.choice([None, {}, {"name": 3}, x[0]]))
            else:
                i = rng.randrange(len(x))
                x[i] = walk(x[i])
            return x
        return rng.choice([None, [], {}, "", 0, -1, 1e308, 10**30, "a\x00b", True])

    return json.dumps(walk(obj))


def npz_member(rng: random.Random, data: bytes) -> bytes:
    """Rebuild the archive with one member removed, replaced, retyped or added."""
    arrays: dict[str, object] = dict(_members(data))
    key = rng.choice(list(arrays) + ["extra"])
    choice = rng.randrange(5)
    if key == "meta" and choice < 3:
        arrays["meta"] = np.array(_bad_meta(rng, str(arrays["meta"])))
    elif choice == 0 and key in arrays:
        del arrays[key]
    elif key in arrays:
        arrays[key] = rng.choice(_BAD_ARRAYS)(rng, np.asarray(arrays[key]))
    else:
        arrays[key] = np.zeros(3)
    return _savez(arrays)


def _npy_header(dtype: str, shape: tuple[int, ...], fortran: bool = False) -> bytes:
    """A version 1.0 .npy header claiming ``shape`` (with no data behind it, or too little)."""
    header = repr({"descr": dtype, "fortran_order": fortran, "shape": shape}).encode("latin-1")
    pad = 64 - (10 + len(header) + 1) % 64
    header += b" " * pad + b"\n"
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header


def npz_header(rng: random.Random, data: bytes) -> bytes:
    """One member's .npy header replaced by one that lies: a huge or negative shape, an object
    or odd dtype, a mangled dictionary; the data behind it as it was, cut, or gone."""
    with zipfile.ZipFile(io.BytesIO(data)) as z:
        members = {n: z.read(n) for n in z.namelist()}
    name = rng.choice(list(members))
    body = members[name]
    claims = [("<f8", (10**12,)), ("<f8", (10**6, 10**6)), ("<f8", (2**62,)), ("<f8", (-1,)),
              ("<f8", (3, 3, 3, 3, 3, 3, 3, 3, 3, 3)), ("|O", (3,)), ("<U1000000000", (1,)),
              ("<f8", ()), ("<c16", (2,)), ("<f8", (4,)), ("|b1", (3,)), ("<i8", (2**40,))]
    dtype, shape = rng.choice(claims)
    header = _npy_header(dtype, shape, rng.random() < 0.2)
    if rng.random() < 0.3:
        header = header.replace(b"'shape'", rng.choice([b"'shap'", b"'shape': 1, 'x'", b"!!"]))
    offset = 10 + struct.unpack("<H", body[8:10])[0] if body.startswith(b"\x93NUMPY") else 0
    rest = body[offset:]
    rest = rng.choice([rest, rest[:len(rest) // 2], b""])
    members[name] = header + rest
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=rng.choice([zipfile.ZIP_STORED,
                                                           zipfile.ZIP_DEFLATED])) as z:
        for n, b in members.items():
            z.writestr(n, b)
    return buf.getvalue()


def npz_zip(rng: random.Random, data: bytes) -> bytes:
    """Damage at the zip level: central directory, local headers, sizes, CRCs."""
    choice = rng.randrange(5)
    if choice == 0:
        i = data.rfind(b"PK\x05\x06")  # end of central directory
        if i >= 0:
            j = i + rng.randrange(22)
            return data[:j] + bytes([rng.randrange(256)]) + data[j + 1:]
    if choice == 1:
        starts = [m.start() for m in re.finditer(b"PK\x01\x02|PK\x03\x04", data)]
        if starts:
            i = rng.choice(starts) + rng.randrange(30)
            return data[:i] + bytes([rng.randrange(256)]) * 4 + data[i + 4:]
    if choice == 2:
        return data + bytes(rng.randrange(256) for _ in range(rng.randint(1, 50)))
    if choice == 3:
        return b"PK\x03\x04" + data[4:rng.randrange(4, len(data))]
    return flip_byte(rng, data)


NPZ_MUTATORS: list[Mutator] = [flip_byte, truncate, random_bytes, delete_span, npz_member,
                               npz_member, npz_member, npz_header, npz_header, npz_zip]


def mutate_npz(rng: random.Random, data: bytes) -> bytes:
    for _ in range(rng.choice([1, 1, 1, 2])):
        try:
            data = rng.choice(NPZ_MUTATORS)(rng, data)
        except Exception:  # an archive already broken by an earlier step: damage its bytes
            data = flip_byte(rng, data)
    return data
