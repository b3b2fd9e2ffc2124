"""Where compiled output comes from: the compiler's version and the source file's hash, stamped
into tables, C headers and fixed-point files."""

from __future__ import annotations

import hashlib
from pathlib import Path

from ..model import System
from ..version import __version__


def compiler_version() -> str:
    return f"fuzzyc {__version__}"


def source_hash(system: System) -> str | None:
    """sha256 of the source file's bytes (None for a system that was not loaded from a file)."""
    if not system.path:
        return None
    try:
        return hashlib.sha256(Path(system.path).read_bytes()).hexdigest()
    except OSError:
        return None
