"""Optional dependencies: which extra of ``pip install fuzzydsl[...]`` brings which module.

The core (check, lint, fmt, eval, compile, convert, simulate, reproduce, demo) needs lark,
pydantic, numpy and jinja2 only. Plots need matplotlib (``[plot]``), the language server pygls
(``[lsp]``), the Pygments lexer Pygments (``[highlight]``); ``[all]`` has the three. A command
that needs a missing one stops with one line that says which extra to install.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from .errors import FuzzyFileError

#: top-level module → (extra, what it is for)
EXTRAS = {
    "matplotlib": ("plot", "plotting"),
    "pygls": ("lsp", "the language server"),
    "pygments": ("highlight", "the Pygments lexer"),
}


class MissingExtraError(FuzzyFileError):
    """An optional dependency is not installed (exit 2, like an unreadable input)."""

    def headline(self) -> str:
        return f"fuzzyc: {self.message}"


def missing_message(module: str, what: str | None = None) -> str:
    """``what`` (default: what the module is for) needs ``module``: which extra to install."""
    top = module.split(".")[0]
    extra, purpose = EXTRAS[top]
    return (f"{what or purpose} needs {top}, which is not installed: "
            f"pip install 'fuzzydsl[{extra}]' (or 'fuzzydsl[all]')")


def require(module: str, what: str | None = None) -> ModuleType:
    """``import module``, or a MissingExtraError naming the extra to install."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise MissingExtraError(missing_message(module, what)) from None
