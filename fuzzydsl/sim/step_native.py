"""The lockstep simulator's step in C (``step_kernel.c``): built once, cached, called by ctypes.

The C replays the numpy step of :mod:`~fuzzydsl.sim.batch` operation for operation, so the two
give the same floats (``tests/sim/test_step_kernel.py``); it only removes numpy's per-call cost,
which for a step of ~150 small array operations is most of the time. Built with the system C
compiler (``$CC``, else ``cc``, as :mod:`fuzzydsl.compile.native`) into the user cache, keyed by
the hash of the source and the flags; where there is no compiler, :func:`load` returns None and
the numpy step runs. ``FUZZYDSL_SIM_KERNEL=numpy`` forces the numpy step (``=c`` makes a missing
compiler an error).
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import subprocess
import tempfile
from pathlib import Path
from typing import Any

from ..compile.native import NativeUnavailable, _compiler, cache_dir

SOURCE = Path(__file__).with_name("step_kernel.c")
# -ffp-contract=off: no fused multiply-add (numpy rounds every product); no sin/cos builtins, so
# the compiler cannot merge a sin and a cos of one angle into sincos
FLAGS = ["-std=c99", "-O2", "-fPIC", "-shared", "-pthread", "-ffp-contract=off", "-fno-builtin-sin", "-fno-builtin-cos"]

_loaded: dict[str, ctypes.CDLL | None] = {}


def build() -> Path:
    """The shared library of ``step_kernel.c``, compiled if the cache has none for this source."""
    text = SOURCE.read_text(encoding="utf-8")
    cc = _compiler()
    key = hashlib.sha256("\0".join([cc, *FLAGS, text]).encode("utf-8")).hexdigest()[:24]
    folder = cache_dir() / "sim" / key
    lib = folder / "libfzsim.so"
    if lib.exists():
        return lib
    folder.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=folder) as tmp:
        src = Path(tmp) / SOURCE.name
        src.write_text(text, encoding="utf-8")
        out = Path(tmp) / lib.name
        r = subprocess.run([cc, *FLAGS, "-o", str(out), str(src), "-lm"], capture_output=True, text=True)
        if r.returncode != 0:
            raise NativeUnavailable(f"the C compiler failed on {SOURCE.name}: {(r.stderr or r.stdout).strip()[:2000]}")
        os.replace(out, lib)  # atomic: a concurrent builder sees the whole library or none
    return lib


def set_threads(lib: ctypes.CDLL) -> int:
    """Threads for the kernel's per-robot loops: ``FUZZYDSL_SIM_THREADS=N`` (a positive integer)
    gives up to N, each loop starting a thread only for a share of rows that outweighs it
    (``N,1``: one robot per thread allowed, for tests); unset: one. One is the default because on
    a shared machine a second thread waits for a core at every step (measured on the 2-core
    machine at load 4: 2.3 s wall on one thread, 4.5 s on two, for 1,000 obstacle runs). The
    results do not depend on it: robots are independent and each thread steps its own rows."""
    env = os.environ.get("FUZZYDSL_SIM_THREADS", "").strip()
    want, _, share = env.partition(",")
    t = int(want) if want.isdigit() and int(want) > 0 else 1
    lib.fz_sim_set_threads(t, int(share) if share.isdigit() and t > 1 else 0)
    return t


def load(required: bool = False) -> ctypes.CDLL | None:
    """The loaded kernel, or None where the numpy step should run (no compiler, or
    ``FUZZYDSL_SIM_KERNEL=numpy``). ``required`` (or ``FUZZYDSL_SIM_KERNEL=c``): raise
    :class:`NativeUnavailable` rather than return None."""
    mode = "c" if required else os.environ.get("FUZZYDSL_SIM_KERNEL", "auto")
    if mode == "numpy":
        return None
    if mode not in _loaded:
        try:
            lib: ctypes.CDLL | None = ctypes.CDLL(str(build()))
        except (NativeUnavailable, OSError):
            if mode == "c":
                raise
            lib = None
        if lib is not None:
            # (robots, step, pointers...): see the C signatures
            for name, head, pointers in (("fz_sim_start", 1, 8), ("fz_sim_sense", 2, 17), ("fz_sim_actuate", 2, 15)):
                fn = getattr(lib, name)
                fn.restype = None
                fn.argtypes = [ctypes.c_long] * head + [ctypes.c_void_p] * pointers
            L, P = ctypes.c_long, ctypes.c_void_p
            lib.fz_sim_wrap.restype = None
            lib.fz_sim_wrap.argtypes = [L, P, P]
            lib.fz_lut_eval.restype = None
            lib.fz_lut_eval.argtypes = [L, P, P, P]
            lib.fz_straight.restype = L
            D: Any = ctypes.c_double
            lib.fz_straight.argtypes = [L, D] + [P] * 29
            lib.fz_sim_set_threads.restype = None
            lib.fz_sim_set_threads.argtypes = [L, L]
            lib.fz_sim_hypot_le.restype = None
            lib.fz_sim_hypot_le.argtypes = [L, P, P, P, P]
            lib.fz_sim_run_straight.restype = L
            lib.fz_sim_run_straight.argtypes = [L, L, L] + [P] * 40
            lib.fz_ir_remember.restype = None
            lib.fz_ir_remember.argtypes = [L, L, D, D, D] + [P] * 10 + [L]
            lib.fz_ir_recall.restype = None
            lib.fz_ir_recall.argtypes = [L, L, D, D, D] + [P] * 9 + [L, P]
        _loaded[mode] = lib
    return _loaded[mode]
