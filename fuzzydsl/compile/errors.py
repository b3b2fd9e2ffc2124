"""Errors of the compilers: user errors that render on one line, never as a traceback."""

from __future__ import annotations

from ..errors import FuzzyError, FuzzyValueError, Span


class CompileError(FuzzyValueError):
    """A compile that cannot be done as asked: ``path: message`` (or ``fuzzyc compile: message``
    when no file is involved, e.g. a malformed flag)."""

    def headline(self) -> str:
        where = self.path or "fuzzyc compile"
        return f"{where}: {self.message}" + (f" ({self.hint})" if self.hint else "")

    def render(self) -> str:
        return self.headline()


class SourceCompileError(CompileError):
    """A compile refused because of one place of the source: ``path:line:col: message``, the
    line and a caret, like every error about a .fz file."""

    headline = FuzzyError.headline
    render = FuzzyError.render


def located(system: object, message: str, span: Span | None = None,
            hint: str | None = None) -> SourceCompileError:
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
    return SourceCompileError(message, span or getattr(system, "name_span", None), path=path,
                              text=text, hint=hint)
