"""Which ``.fz`` files a command works on: ``fuzzyc check|lint|fmt PATH...``.

A file named on the command line is always taken. A folder is searched recursively for ``*.fz``
in sorted order, skipping what ruff and black skip: the default excludes (``.git``, ``.venv``,
``build``, ``dist``, ``node_modules``, ...), the ``--exclude`` patterns, and whatever a
``.gitignore`` ignores (the ``.gitignore`` files of the searched folders and of the folders above
them, up to the repository's root). Patterns are globs matched against a file's or folder's name
and against its path relative to the folder being searched (``legacy/*.fz``).
"""

from __future__ import annotations

import fnmatch
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Iterator

import pathspec

DEFAULT_EXCLUDES: tuple[str, ...] = (
    ".bzr", ".direnv", ".eggs", ".git", ".hg", ".mypy_cache", ".nox", ".pytest_cache",
    ".ruff_cache", ".svn", ".tox", ".venv", "__pycache__", "__pypackages__", "_build",
    "buck-out", "build", "dist", "node_modules", "site-packages", "venv",
)


@dataclass
class _Ignores:
    """The ``.gitignore`` specs that apply inside one folder, each with the folder it is in."""

    specs: list[tuple[Path, pathspec.GitIgnoreSpec]] = field(default_factory=list)

    def with_folder(self, folder: Path) -> "_Ignores":
        spec = _read_gitignore(folder)
        return _Ignores(self.specs + [(folder, spec)]) if spec is not None else self

    def ignores(self, path: Path, is_dir: bool) -> bool:
        # as git: the deepest .gitignore with a pattern that matches decides, so a subfolder's
        # "!keep.fz" re-includes what a parent's "*.fz" ignored (within a file, the last match)
        for base, spec in reversed(self.specs):
            try:
                rel = path.relative_to(base).as_posix()
            except ValueError:
                continue
            decision = spec.check_file(rel + "/" if is_dir else rel).include
            if decision is not None:
                return decision
        return False


def _read_gitignore(folder: Path) -> pathspec.GitIgnoreSpec | None:
    try:
        lines = (folder / ".gitignore").read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError):
        return None
    return pathspec.GitIgnoreSpec.from_lines(lines)


def _above(folder: Path) -> _Ignores:
    """The .gitignore files of the folders above ``folder``, up to the repository root."""
    chain: list[Path] = []
    for d in folder.parents:
        chain.append(d)
        if (d / ".git").exists():
            break
    else:
        chain = []  # not in a repository: folders above are none of git's business
    ignores = _Ignores()
    for d in reversed(chain):
        ignores = ignores.with_folder(d)
    return ignores


def _excluded(rel: str, name: str, patterns: Iterable[str]) -> bool:
    return any(fnmatch.fnmatch(name, p) or fnmatch.fnmatch(rel, p) or
               fnmatch.fnmatch(rel, p.rstrip("/") + "/*") for p in patterns)


def find_sources(paths: Iterable[str | os.PathLike[str]], *, exclude: Iterable[str] = (),
                 default_excludes: bool = True, respect_gitignore: bool = True,
                 suffix: str = ".fz") -> list[str]:
    """The files to work on, in the order given (each folder's files sorted), without repeats."""
    patterns = tuple(exclude) + (DEFAULT_EXCLUDES if default_excludes else ())
    seen: set[str] = set()
    out: list[str] = []
    for p in paths:
        path = Path(p)
        found: Iterable[str] = (_walk(path, patterns, respect_gitignore, suffix)
                                if str(p) != "-" and path.is_dir() else [str(p)])
        for f in found:
            if f not in seen:
                seen.add(f)
                out.append(f)
    return out


def _walk(root: Path, patterns: tuple[str, ...], gitignore: bool, suffix: str) -> Iterator[str]:
    absroot = root.resolve()
    start = _above(absroot).with_folder(absroot) if gitignore else _Ignores()

    def visit(folder: Path, ignores: _Ignores) -> Iterator[str]:
        try:
            entries = sorted(os.scandir(folder), key=lambda e: e.name)
        except OSError:
            return
        for entry in entries:
            path = folder / entry.name
            is_dir = entry.is_dir()
            rel = path.relative_to(root).as_posix()
            if _excluded(rel, entry.name, patterns):
                continue
            absolute = absroot / rel
            if gitignore and ignores.ignores(absolute, is_dir):
                continue
            if is_dir:
                yield from visit(path, ignores.with_folder(absolute) if gitignore else ignores)
            elif entry.name.endswith(suffix) and entry.is_file():
                yield str(path)

    yield from visit(root, start)
