"""Errors of the compilers: user errors that render on one line, never as a traceback."""

from __future__ import annotations

from ..errors import FuzzyValueError


class CompileError(FuzzyValueError):
    """A compile that cannot be done as asked: ``path: message`` (or ``fuzzyc compile: message``
    when no file is involved, e.g. a malformed flag)."""

    def headline(self) -> str:
        where = self.path or "fuzzyc compile"
        return f"{where}: {self.message}" + (f" ({self.hint})" if self.hint else "")

    def render(self) -> str:
        return self.headline()


def located(system: object, message: str, span: object = None, hint: str | None = None) -> FuzzyValueError:
    """A refusal about one place of a system's source: ``path:line:col: message``, the line and
    a caret (the text is re-read from the system's file when it has one)."""
    path = getattr(system, "path", None)
    text = None
    if path:
        try:
            from ..parser import read_text

            text = read_text(path)
        except Exception:  # noqa: BLE001 - the caret is a courtesy; the message stands alone
            text = None
    return FuzzyValueError(message, span or getattr(system, "name_span", None), path=path,
                           text=text, hint=hint)
