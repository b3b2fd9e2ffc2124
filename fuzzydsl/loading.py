"""Validated loading: read a file, parse or import it by its extension, then validate.

``.fz`` text is parsed (``fuzzydsl.parser``); MATLAB ``.fis``, IEC 61131-7 ``.fcl`` and fuzzylite
``.fll`` files are imported (``fuzzydsl.interop``), as ``fuzzyc convert`` does. Either way the
model then passes the linter's load-time validation (``fuzzydsl.lint.validate``: a contradiction
or a term outside its range is an error; its other findings are attached as
``system.diagnostics``). This is the one place that joins reading a file, the parser, the
formats and the linter; the parser imports none of them.

What an importer could carry over only approximately (another defuzzification grid, another
no-rule value) is kept in ``Imported.losses`` by ``load_imported``; ``load`` turns the ones that
change numbers into one ``FuzzyImportWarning`` each.

    >>> import fuzzydsl
    >>> fuzzydsl.load("tests/interop/fixtures/heater.fis").summary()   # doctest: +SKIP
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Iterable

from .errors import FuzzyError, FuzzyFileError
from .interop.common import LOST, Imported, Loss
from .model import System
from .parser import parse, read_text

# The linter and the registry of formats (which imports every reader and writer) are imported
# where they are used: ``import fuzzydsl`` (and so ``import fuzzydsl.parser``) stays as light as
# the parser. Neither imports this module, so these deferred imports close no circle
# (tests/test_architecture.py counts them as edges all the same).

__all__ = ["FuzzyImportWarning", "load", "loads", "load_imported", "loads_imported", "validated"]


class FuzzyImportWarning(UserWarning):
    """A foreign file was read, but the imported system computes different numbers somewhere
    (the message says what and where); ``fuzzyc convert`` calls this a loss."""


def _known() -> str:
    from .interop.formats import FORMATS

    return ", ".join(FORMATS)


def validated(system: System, text: str | None = None) -> System:
    """``system`` with the linter's load-time validation applied (``fuzzydsl.lint.validated``)."""
    from .lint import validated as lint_validated

    return lint_validated(system, text)


def loads(text: str, path: str | None = None, *, validate: bool = True,
          format: str | None = None) -> System:
    """Text → System. ``format`` (``fz``, ``fis``, ``fcl``, ``fll``) defaults to the one of
    ``path``'s extension, else ``fz``. ``validate=False`` stops after the structural checks (the
    linter itself loads that way)."""
    imported = loads_imported(text, path, format=format)
    system = imported.system
    _warn(imported.losses, path)
    if not validate:
        return system
    return validated(system, text if _format_name(path, format) == "fz" else None)


def load(path: str | Path, *, validate: bool = True) -> System:
    """Read a ``.fz``, ``.fis``, ``.fcl`` or ``.fll`` file (by its extension) and validate it."""
    return loads(read_text(path), str(path), validate=validate)


def load_imported(path: str | Path) -> Imported:
    """The system of any known format with the losses of its import (none for ``.fz``),
    validated; for commands that print the losses themselves instead of warning."""
    text = read_text(path)
    imported = loads_imported(text, str(path))
    fz = _format_name(str(path), None) == "fz"
    imported.system = validated(imported.system, text if fz else None)
    return imported


def _format_name(path: str | None, format: str | None) -> str:
    from .interop.formats import FORMATS, format_of

    if format is not None:
        ext = format if format.startswith(".") else "." + format
        if ext.lower() not in FORMATS:
            raise FuzzyFileError(f"unknown format {format!r}; one of {_known()}", path=path)
        return FORMATS[ext.lower()].name
    if path is None or not Path(path).suffix:
        return "fz"
    fmt = format_of(path)
    if fmt is None:
        # an unknown extension: read it as .fz (the language's own text), as before
        return "fz"
    return fmt.name


def loads_imported(text: str, path: str | None = None, *, format: str | None = None
                   ) -> Imported:
    """Parse or import ``text`` without the linter's validation; the ``Imported`` (system and
    losses) of ``fuzzydsl.interop.formats``."""
    from .interop.formats import FORMATS

    name = _format_name(path, format)
    if name == "fz":
        return Imported(parse(text, path))
    fmt = next(f for f in FORMATS.values() if f.name == name)
    try:
        return fmt.load(text, path)
    except FuzzyError as err:
        raise err.located(path, text) from None


def _warn(losses: Iterable[Loss], path: str | None) -> None:
    for loss in losses:
        if loss.severity == LOST:
            warnings.warn(loss.render(path), FuzzyImportWarning, stacklevel=3)
