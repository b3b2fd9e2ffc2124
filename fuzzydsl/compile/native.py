"""Evaluate a rule base through its generated C: compiled once, cached, called in batches.

``NativeKernel(system)`` generates the C of ``fuzzyc compile --target c`` (exact mode, double),
compiles it with the system C compiler (``$CC``, else ``cc``) into a shared library in the user
cache (``$XDG_CACHE_HOME/fuzzydsl/native``, else ``~/.cache/fuzzydsl/native``) named by the
hash of the C source and the compiler, and calls ``fz_<sys>_eval_batch`` through ctypes: one
call per batch, the inputs as an (n, n_inputs) array of doubles, which is exactly an array of
``fz_<sys>_in`` structs (all members double, so no padding). It registers itself as the ``"c"``
backend of the engine: ``Engine(system, backend="c")`` (or ``system.compile("c")``) reads and
checks the inputs first (names, numbers, NaN, ranges, clamping), so a bad input gives the
engine's error, then hands the checked points to the kernel. Where no C compiler exists,
:class:`NativeUnavailable` says so.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..engine import Engine, register_backend
from ..evaluation import Evaluation, Inputs
from ..model import System
from .errors import CompileError

Array = NDArray[Any]


class NativeUnavailable(CompileError):
    """No C compiler, or it failed on the generated source."""


def cache_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "fuzzydsl" / "native"


def _compiler() -> str:
    cc = os.environ.get("CC") or "cc"
    path = shutil.which(cc)
    if path is None:
        raise NativeUnavailable(f"no C compiler found ({cc!r} is not on PATH; set CC): the native "
                                "backend compiles the generated C; use the lut or engine backend "
                                "instead")
    return path


def build_library(system: System) -> tuple[Path, str]:
    """(shared library, C system name), compiling only when the cache has no library for this
    source."""
    # imported here, not at the top: `import fuzzydsl` registers this backend, and should not load
    # the C generator and jinja2 for that (a downward import, no circle: c.py never imports this)
    from .c import generate_c

    files: dict[str, str] = generate_c(system, float_type="double", mode="exact")
    c_name = next(n for n in files if n.endswith(".c"))
    h_name = next(n for n in files if n.endswith(".h"))
    c_text, h_text = files[c_name], files[h_name]
    sys_cname = Path(c_name).stem
    cc = _compiler()
    flags = ["-std=c99", "-O2", "-fPIC", "-shared"]
    key = hashlib.sha256("\0".join([cc, *flags, c_text, h_text]).encode("utf-8")).hexdigest()[:24]
    folder = cache_dir() / key
    lib = folder / f"lib{sys_cname}.so"
    if lib.exists():
        return lib, sys_cname
    folder.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=folder) as tmp:
        t = Path(tmp)
        (t / c_name).write_text(c_text, encoding="utf-8")
        (t / h_name).write_text(h_text, encoding="utf-8")
        out = t / lib.name
        cmd = [cc, *flags, "-o", str(out), str(t / c_name), "-lm"]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            raise NativeUnavailable(f"the C compiler failed on the generated source of "
                                    f"{system.name!r}: {(r.stderr or r.stdout).strip()[:2000]}")
        os.replace(out, lib)  # atomic: a concurrent builder sees the whole library or none
    return lib, sys_cname


class NativeKernel:
    """The compiled ``fz_<sys>_eval_batch``: checked points X (n_inputs, N) → (N, n_outputs)."""

    def __init__(self, system: System) -> None:
        lib_path, cname = build_library(system)
        self._lib = ctypes.CDLL(str(lib_path))
        self._batch = getattr(self._lib, f"fz_{cname}_eval_batch")
        self._batch.restype = None
        self._batch.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_long]
        self.n_outputs = len(system.outputs)

    def __call__(self, X: Array) -> Array:
        n = X.shape[1]
        xin = np.ascontiguousarray(X.T, dtype=np.float64)  # (n, n_in): fz_<sys>_in[n]
        out = np.empty((n, self.n_outputs), dtype=np.float64)
        if n:
            self._batch(xin.ctypes.data, out.ctypes.data, n)
        return out


register_backend("c", NativeKernel)


class NativeSystem:
    """``evaluate(inputs) -> {output: value}`` by the compiled C, checked by the engine's reader
    (``Engine(system, backend="c")``, kept for the simulator's controllers)."""

    def __init__(self, system: System) -> None:
        self.system = system
        self.engine = Engine(system, backend="c")
        self.input_names = self.engine.input_names
        self.output_names = self.engine.output_names

    def evaluate(self, inputs: Inputs) -> Evaluation:
        return self.engine.evaluate(inputs)
