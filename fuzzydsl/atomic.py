"""Atomic output for every command: a failed or interrupted write leaves the old file untouched.

Each file is written in full to a temporary file in the target's own folder (so the final
``os.replace`` is a rename within one file system, atomic on POSIX), flushed and fsync'ed, then
moved over the target, and the folder is fsync'ed so the rename itself survives a power cut.
New files get the usual ``0o666 & ~umask`` mode (``mkstemp`` alone would leave them ``0600``);
``keep_mode`` keeps an existing file's mode instead (``fuzzyc fmt``). Failures are
``FuzzyFileError``s naming the target, never a traceback.

Temporary files are named ``.<target>.<host>-<pid>.<random><suffix>``. A run that is killed
(SIGKILL, power cut) before its renames leaves them behind; the next write of the same target
removes those whose process is gone (same host, no such pid), so they never pile up, and never
touches a live writer's. Several files written together (``write_files``, e.g. a C header and its
source) are all complete before the first rename, but the renames are separate steps: a kill
between them can pair a new file with an old one, which is why the C writer stamps both halves
with one hash that the source checks at compile time (``fuzzydsl.compile.pair``).
"""

from __future__ import annotations

import os
import re
import socket
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator, Mapping

from .errors import FuzzyFileError

#: Tests only: ``stage:seconds`` makes a write stop at that stage ("written": every temporary
#: complete, nothing renamed; "renamed": after the first rename), announce it on stderr and
#: sleep, so that a test can SIGKILL a real process there.
PAUSE_ENV = "FUZZYDSL_TEST_WRITE_PAUSE"

_HOST = re.sub(r"[^A-Za-z0-9]", "", socket.gethostname())[:24] or "host"


def _folder(target: Path) -> Path:
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise FuzzyFileError(f"output directory {str(folder)!r} does not exist", path=str(target))
    return folder


def _mode(target: Path, keep_mode: bool) -> int:
    if keep_mode:
        try:
            return target.stat().st_mode & 0o7777
        except OSError:
            pass
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def _unlink(tmp: str) -> None:
    try:
        os.unlink(tmp)
    except OSError:
        pass


def _prefix(target: Path) -> str:
    return f".{target.name}.{_HOST}-{os.getpid()}."


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # e.g. EPERM: it exists, under another user
        return True
    return True


def remove_stale(target: Path) -> list[Path]:
    """Delete the temporaries that a killed earlier write of ``target`` on this host left in its
    folder (their process no longer exists); returns what was removed."""
    pattern = re.compile(rf"\.{re.escape(target.name)}\.{_HOST}-(\d+)\.[a-z0-9_]+(\.[A-Za-z0-9]+)?\Z")
    folder = target.parent if str(target.parent) else Path(".")
    removed: list[Path] = []
    try:
        names = os.listdir(folder)
    except OSError:
        return removed
    for name in names:
        m = pattern.match(name)
        if m and int(m.group(1)) != os.getpid() and not _alive(int(m.group(1))):
            _unlink(str(folder / name))
            removed.append(folder / name)
    return removed


def _fsync_folder(folder: Path) -> None:
    """Make the renames in ``folder`` durable (not possible on every platform: skipped there)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _fsync_path(path: str) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _pause(stage: str) -> None:
    spec = os.environ.get(PAUSE_ENV, "")
    if spec.partition(":")[0] == stage:
        print(f"fuzzydsl: paused at {stage}", file=sys.stderr, flush=True)
        time.sleep(float(spec.partition(":")[2] or 60))


@contextmanager
def replacing(target: str | os.PathLike[str], *, suffix: str = ".tmp",
              keep_mode: bool = False) -> Iterator[Path]:
    """A temporary path next to ``target`` for a writer that needs a file name (matplotlib's
    ``savefig``); when the block ends normally it is fsync'ed and renamed over ``target``, else
    removed."""
    path = Path(target)
    folder = _folder(path)
    remove_stale(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=_prefix(path), suffix=suffix, dir=folder)
    except OSError as exc:
        raise FuzzyFileError(f"cannot write: {exc.strerror or exc}", path=str(path)) from None
    os.close(fd)
    try:
        yield Path(tmp)
        _fsync_path(tmp)  # the writer closed the file; its bytes must be on disk before the rename
        os.chmod(tmp, _mode(path, keep_mode))
        _pause("written")
        os.replace(tmp, path)
        _fsync_folder(folder)
    except OSError as exc:
        _unlink(tmp)
        raise FuzzyFileError(f"cannot write: {exc.strerror or exc}", path=str(path)) from None
    except BaseException:
        _unlink(tmp)
        raise


def write_files(files: Mapping[Path, bytes], *, keep_mode: bool = False) -> None:
    """Write several files, each atomically: every temporary is complete (and fsync'ed) before
    the first rename, so a failure while writing leaves every target as it was."""
    temps: list[tuple[str, Path]] = []
    current = next(iter(files), Path("."))
    try:
        for target in files:
            remove_stale(target)
        for target, data in files.items():
            current = target
            fd, tmp = tempfile.mkstemp(prefix=_prefix(target), suffix=".tmp",
                                       dir=_folder(target))
            temps.append((tmp, target))
            with os.fdopen(fd, "wb") as f:
                f.write(data)
                f.flush()
                os.fsync(f.fileno())
            os.chmod(tmp, _mode(target, keep_mode))
        _pause("written")
        for k, (tmp, target) in enumerate(temps):
            current = target
            os.replace(tmp, target)
            if k == 0:
                _pause("renamed")
        for folder in {_folder(t) for t in files}:
            _fsync_folder(folder)
        temps = []
    except OSError as exc:
        raise FuzzyFileError(f"cannot write: {exc.strerror or exc}", path=str(current)) from None
    finally:
        for tmp, _ in temps:
            _unlink(tmp)


def write_bytes(path: str | os.PathLike[str], data: bytes, *, keep_mode: bool = False) -> None:
    """Write ``data`` to ``path`` atomically."""
    write_files({Path(path): data}, keep_mode=keep_mode)


def write_text(path: str | os.PathLike[str], text: str, *, keep_mode: bool = False) -> None:
    """Write ``text`` as UTF-8 to ``path`` atomically, line endings as they are."""
    write_bytes(path, text.encode("utf-8"), keep_mode=keep_mode)
