"""The check registry: one entry per rule code, filled by the ``@check`` decorator.

A rule is one module inside its family package (``coverage/``, ``partition/``, ...). The module's
docstring is the rule's documentation (what it does, why it matters, an example, the fix); its
first line is the summary. Families are imported by ``fuzzydsl.lint`` and every module in them is
imported in turn, so adding a rule means adding one file.
"""

from __future__ import annotations

import importlib
import pkgutil
import sys
from dataclasses import dataclass
from typing import Callable, Iterable, Iterator

from .context import Context
from .diagnostic import Diagnostic, Severity

CheckFn = Callable[[Context], Iterable[Diagnostic]]

FAMILIES = ("syntax", "coverage", "partition", "consistency", "usage", "chain")
FAMILY_TITLES = {
    "syntax": "FZ1xx: syntax, names and values (reported by the parser)",
    "coverage": "FZ2xx: coverage of the input space and rule-base completeness",
    "partition": "FZ3xx: membership partitions",
    "consistency": "FZ4xx: rule consistency",
    "usage": "FZ5xx: unused and missing parts",
    "chain": "FZ6xx: connections of chained systems",
}


@dataclass(frozen=True)
class Check:
    code: str
    name: str
    severity: Severity
    family: str
    doc: str
    func: CheckFn | None  # None for the FZ1xx codes, which the parser produces
    invalidates: bool = False  # an error that makes the model invalid (raised by validate())

    @property
    def summary(self) -> str:
        return self.doc.strip().splitlines()[0].strip() if self.doc.strip() else self.name

    @property
    def body(self) -> str:
        lines = self.doc.strip().splitlines()
        return "\n".join(lines[1:]).strip()


CHECKS: dict[str, Check] = {}


def check(code: str, name: str, severity: Severity, *, invalidates: bool = False
          ) -> Callable[[CheckFn], CheckFn]:
    """Register ``func`` as rule ``code``; its module's docstring is the rule's documentation."""

    def register(func: CheckFn) -> CheckFn:
        _add(code, name, severity, func.__module__, func, invalidates)
        return func

    return register


def declare(code: str, name: str, severity: Severity, module: str) -> None:
    """Register a code that no check produces (the parser's FZ1xx), for docs and SARIF."""
    _add(code, name, severity, module, None, False)


def _add(code: str, name: str, severity: Severity, module: str, func: CheckFn | None,
         invalidates: bool) -> None:
    if code in CHECKS and CHECKS[code].func is not func:
        raise RuntimeError(f"lint code {code} registered twice")
    mod = sys.modules[module]
    family = module.split(".")[-2]
    CHECKS[code] = Check(code, name, severity, family, mod.__doc__ or "", func, invalidates)


_loaded = False


def load_all() -> dict[str, Check]:
    """Import every rule module of every family (once) and return the registry, sorted by code."""
    global _loaded
    if not _loaded:
        for family in FAMILIES:
            pkg = importlib.import_module(f"{__package__}.{family}")
            for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda i: i.name):
                if not info.name.startswith("_"):
                    importlib.import_module(f"{pkg.__name__}.{info.name}")
        _loaded = True
        ordered = dict(sorted(CHECKS.items()))
        CHECKS.clear()
        CHECKS.update(ordered)
    return CHECKS


def all_checks() -> Iterator[Check]:
    yield from load_all().values()
