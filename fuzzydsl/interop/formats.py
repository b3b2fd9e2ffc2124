"""The file formats ``fuzzyc convert`` and ``fuzzydsl.load`` know, keyed by extension.

Each format has a reader (foreign text → ``Imported``: the model and what did not carry over)
and a writer (model → ``Exported``: the text and what did not carry over); the results and the
losses are ``common.py``'s. A foreign file's model is checked as a .fz file is (finite numbers,
text a .fz string can carry, the linter's model-invalidating findings), so that what ``fuzzyc
convert`` writes reads back.

To add a format: a package with a reader (``loads``) and a writer (``dumps``), then one
``Format(...)`` line in ``FORMATS``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Protocol

from ..errors import FuzzyError
from ..lint import validate, validated
from ..model import System
from ..parser import parse
from ..printer import to_fz
from . import fcl, fis, fll
from .common import Exported, Imported, require_finite, require_text


@dataclass(frozen=True)
class Format:
    name: str
    extension: str
    load: Callable[[str, str | None], Imported]
    dump: Callable[[System], Exported]
    description: str


def _fz_load(text: str, path: str | None) -> Imported:
    """A .fz file as ``fuzzydsl.loads`` reads it: parsed, then validated by the linter."""
    return Imported(validated(parse(text, path), text))


def _fz_dump(system: System) -> Exported:
    return Exported(to_fz(system, regroup_tables=True))


Reader = Callable[[str, "str | None"], Imported]


class FormatModule(Protocol):
    """A format's package (``interop/fis``, ...): its reader and its writer."""

    def loads(self, text: str, path: str | None = None) -> Imported: ...

    def dumps(self, system: System) -> Exported: ...


def _writer(module: FormatModule) -> Callable[[System], Exported]:
    """The module's ``dumps``, looked up when called (so a test may replace it)."""
    return lambda system: module.dumps(system)


def _checked(module: FormatModule) -> Reader:
    """The module's ``loads`` (looked up when called), its result is checked as the .fz reader checks a file, so that what ``fuzzyc
    convert`` writes reads back: every number finite (a .fz file cannot say inf or nan), text a
    .fz string can carry, and the linter's model-invalidating findings (a term outside its
    range, contradicting rules: ``lint.validate``). A refusal is located in the imported file."""

    def run(text: str, path: str | None) -> Imported:
        try:
            imported = module.loads(text, path)
            require_finite(imported.system)
            require_text(imported.system)
            validate(imported.system)
        except FuzzyError as err:
            raise err.located(path, text) from None
        return imported

    return run


FORMATS: dict[str, Format] = {
    f.extension: f
    for f in (
        Format("fz", ".fz", _fz_load, _fz_dump, "fuzzydsl"),
        Format("fis", ".fis", _checked(fis), _writer(fis), "MATLAB / Octave Fuzzy Logic Toolbox"),
        Format("fcl", ".fcl", _checked(fcl), _writer(fcl), "IEC 61131-7 Fuzzy Control Language"),
        Format("fll", ".fll", _checked(fll), _writer(fll), "fuzzylite FuzzyLite Language"),
    )
}


def format_of(path: str | Path) -> Format | None:
    return FORMATS.get(Path(path).suffix.lower())
