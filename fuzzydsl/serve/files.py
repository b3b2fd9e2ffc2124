"""The files the server may touch: the one ``.fz`` file it was started with, or the ``.fz``
files directly in the folder it was given; and, read only, the scenario files (``.toml``) in
that folder or given with ``--scenarios``. The page names a file by the name this module lists;
a name that is not in the list (``../x``, an absolute path, a symlink leading out) is refused,
so no path that comes from the page is ever opened."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

from ..atomic import write_text

MAX_BYTES = 5 * 1024 * 1024  # a rule base is kilobytes; this stops a paste or a log by mistake


class ServeFileError(Exception):
    """A file request the server refuses; ``status`` is the HTTP status to answer with."""

    def __init__(self, message: str, status: int) -> None:
        super().__init__(message)
        self.message = message
        self.status = status


@dataclass(frozen=True)
class Loaded:
    name: str
    text: str
    version: str  # sha256 of the bytes on disk: a save must name the version it started from


def version_of(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def decode(data: bytes, name: str) -> str:
    """The text of a file's bytes, or a ``ServeFileError`` for a binary or oversized file."""
    if len(data) > MAX_BYTES:
        raise ServeFileError(f"{name}: {len(data)} bytes is over the 5 MB limit", 413)
    if b"\x00" in data:
        raise ServeFileError(f"{name}: a binary file, not .fz text", 415)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ServeFileError(f"{name}: not UTF-8 text (byte {exc.start}); a binary file?",
                             415) from None


class Workspace:
    """The served file or folder."""

    def __init__(self, target: str | Path, scenarios: Iterable[str | Path] = ()) -> None:
        path = Path(target).resolve()
        if not path.exists():
            raise ServeFileError(f"{target}: no such file or directory", 404)
        self.root = path if path.is_dir() else path.parent
        self.single = None if path.is_dir() else path
        # where scenario files come from: the served folder, then each --scenarios file/folder
        self.scenario_sources = [] if self.single is not None else [self.root]
        for given in scenarios:
            source = Path(given).resolve()
            if not source.exists():
                raise ServeFileError(f"{given}: no such file or directory", 404)
            self.scenario_sources.append(source)

    def scenarios(self) -> dict[str, Path]:
        """The scenario files by the name the page shows (a file name; the first of equal
        names wins)."""
        found: dict[str, Path] = {}
        for source in self.scenario_sources:
            if source.is_file():
                found.setdefault(source.name, source)
                continue
            for p in sorted(source.glob("*.toml")):
                try:
                    p.resolve().relative_to(source)
                except ValueError:
                    continue  # a symlink leading out of the folder given
                if p.is_file():
                    found.setdefault(p.name, p)
        return found

    def scenario_path(self, name: str) -> Path:
        """The path of a listed scenario file; anything else is refused (403)."""
        path = self.scenarios().get(name) if isinstance(name, str) else None
        if path is None:
            raise ServeFileError(f"{name!r} is not a scenario file this server serves", 403)
        return path

    def names(self) -> list[str]:
        if self.single is not None:
            return [self.single.name]
        return sorted(p.name for p in self.root.glob("*.fz") if self._inside(p))

    def _inside(self, p: Path) -> bool:
        try:
            p.resolve().relative_to(self.root)
        except ValueError:
            return False
        return p.is_file()

    def path(self, name: str) -> Path:
        """The path of a listed name; anything else is refused (403)."""
        if not isinstance(name, str) or name not in self.names():
            if self.single is not None and isinstance(name, str) and name == self.single.name:
                return self.single  # listed even while deleted, so the page hears "deleted"
            raise ServeFileError(f"{name!r} is not a file this server serves", 403)
        return self.root / name

    def _read_bytes(self, name: str) -> bytes:
        path = self.path(name)
        try:
            return path.read_bytes()
        except FileNotFoundError:
            raise ServeFileError(f"{name}: the file was deleted on disk", 410) from None
        except OSError as exc:
            raise ServeFileError(f"{name}: cannot read: {exc.strerror or exc}", 500) from None

    def read(self, name: str) -> Loaded:
        data = self._read_bytes(name)
        return Loaded(name, decode(data, name), version_of(data))

    def save(self, name: str, text: str, version: str) -> Loaded:
        """Write ``text`` atomically if the file on disk is still ``version``; a file changed
        (or deleted) since it was loaded is left alone and the save refused (409)."""
        path = self.path(name)
        data = text.encode("utf-8")
        if len(data) > MAX_BYTES:
            raise ServeFileError(f"{name}: {len(data)} bytes is over the 5 MB limit", 413)
        try:
            current = version_of(path.read_bytes())
        except FileNotFoundError:
            current = None
        if current != version:
            what = "deleted" if current is None else "changed"
            raise ServeFileError(f"{name}: {what} on disk since it was loaded; not saved "
                                 "(reload the file to edit the version on disk)", 409)
        write_text(path, text, keep_mode=True)
        return Loaded(name, text, version_of(data))
