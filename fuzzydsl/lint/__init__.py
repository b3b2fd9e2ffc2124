"""fuzzyc lint: prove a rule base covers its inputs and that its rules agree.

    >>> from fuzzydsl import load
    >>> from fuzzydsl.lint import lint
    >>> lint(load("rules/fuzzy_pi.fz"))
    []

Every check is a module of its family package (``coverage/`` FZ2xx, ``partition/`` FZ3xx,
``consistency/`` FZ4xx, ``usage/`` FZ5xx; the parser's errors are FZ1xx, see ``syntax/``),
registered by code with its documentation; all of them return ``Diagnostic``s
(``diagnostic.py``), which ``render.py`` prints as text, JSON, SARIF or GitHub annotations.
``docs/lint-rules.md`` is generated from the rules' docstrings (``python -m fuzzydsl.lint.docs``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Iterable, Iterator

from ..errors import FuzzyError, FuzzyValueError, Span
from ..model import Findings, System
from ..parser import parse as parse_model, read_text
from .config import ConfigError, LintConfig, config_for, suppressions
from .context import Context
from .diagnostic import Diagnostic, Related, from_error
from .registry import CHECKS, Check, all_checks, load_all

__all__ = ["lint", "validate", "parse", "lint_text", "lint_file", "lint_paths", "discover", "Diagnostic",
           "Related", "LintConfig", "ConfigError", "Check", "CHECKS", "all_checks", "INVALIDATING"]

load_all()

#: Codes whose findings make a model invalid: ``validate`` raises for them.
INVALIDATING = tuple(c.code for c in CHECKS.values() if c.invalidates)


def lint(system: System, *, config: LintConfig | None = None, text: str | None = None
         ) -> list[Diagnostic]:
    """Every enabled check's findings for ``system``, sorted by place, with the source's ``noqa``
    comments applied (``text`` is the source; read from ``system.path`` when not given)."""
    cfg = config or LintConfig()
    if text is None and system.path:
        try:
            text = Path(system.path).read_text(encoding="utf-8-sig")
        except OSError:
            text = None
    ctx = Context(system, epsilon=cfg.epsilon, checks=CHECKS)
    found: list[Diagnostic] = []
    for chk in CHECKS.values():
        if chk.func is None or not cfg.enabled(chk.code, system.path):
            continue
        found.extend(chk.func(ctx))
    quiet = suppressions(text)
    found = [d for d in found if not quiet.suppresses(d)]
    for line, col, end, code in quiet.unknown:
        found.append(Diagnostic("FZ105", "error", f"noqa names an unknown rule code '{code}'",
                                Span(line, col, line, end), system.path,
                                fix="use a code from fuzzyc lint's output or remove it",
                                name=CHECKS["FZ105"].name))
    return sorted(found, key=Diagnostic.sort_key)


def validate(system: System, *, text: str | None = None, config: LintConfig | None = None
             ) -> list[Diagnostic]:
    """The linter as part of validating a model.

    Raises ``FuzzyValueError`` (at the first finding's span, with ``.diagnostics`` listing all of
    them) when a check in ``INVALIDATING`` finds something — a term outside its range (FZ301), two
    contradicting rules (FZ401) — and returns the other findings (warnings, infos, and the errors
    a model can still be loaded with, such as completeness gaps). ``noqa`` comments in ``text``
    apply.
    """
    found = lint(system, config=config, text=text)
    fatal = [d for d in found if d.code in INVALIDATING and d.is_error]
    if fatal:
        first = fatal[0]
        more = f" (and {len(fatal) - 1} more)" if len(fatal) > 1 else ""
        err = FuzzyValueError(f"{first.message} [{first.code}]{more}", first.span,
                              path=system.path, text=text, hint=first.fix)
        err.diagnostics = fatal  # type: ignore[attr-defined]
        raise err
    return found


def validated(system: System, text: str | None = None) -> System:
    """``system`` with the load-time ``validate`` applied: raises, located in ``text``, on a
    model-invalidating finding; the other findings are attached as ``system.diagnostics``."""
    try:
        found = validate(system, text=text if text is not None else "")
    except FuzzyError as err:
        raise err.located(system.path, text) from None
    return system.model_copy(update={"diagnostics": Findings(found)})


def parse(text: str, path: str | None = None) -> System:
    """Text → System without the load-time ``validate`` (the linter reports those findings
    itself, as diagnostics, instead of stopping at the first)."""
    return parse_model(text, path)


def lint_text(text: str, path: str | None = None, *, config: LintConfig | None = None
              ) -> list[Diagnostic]:
    """Parse and lint one source text; a parse error is one FZ1xx diagnostic."""
    try:
        system = parse(text, path)
    except FuzzyError as err:
        return [from_error(err.located(path, text))]
    return lint(system, config=config, text=text)


def lint_file(path: str | Path, *, config: LintConfig | None = None) -> list[Diagnostic]:
    try:
        text = read_text(path)
    except FuzzyError as err:
        return [from_error(err.located(str(path), None))]
    cfg = config if config is not None else config_for(path)
    return lint_text(text, str(path), config=cfg)


def discover(paths: Iterable[str | Path], *, exclude: Iterable[str] = ()) -> Iterator[str]:
    """Files as given; folders recursively, their ``*.fz`` files in sorted order, skipping the
    default excludes, ``exclude`` and what ``.gitignore`` ignores (``fuzzydsl.sources``)."""
    from ..sources import find_sources

    yield from find_sources(paths, exclude=exclude)


def lint_paths(paths: Iterable[str | Path], *, config: LintConfig | None = None,
               select: Iterable[str] | None = None, ignore: Iterable[str] | None = None,
               epsilon: float | None = None, extend_select: Iterable[str] | None = None,
               exclude: Iterable[str] = ()) -> list[Diagnostic]:
    """Lint files and folders; each file uses its nearest pyproject.toml unless ``config`` is
    given, with ``select``/``extend_select``/``ignore``/``epsilon`` (the command line) on top.
    Folders skip ``exclude``, the configuration's ``exclude`` and the defaults."""
    out: list[Diagnostic] = []
    for f in lint_files(paths, config=config, exclude=exclude):
        base = config if config is not None else config_for(f)
        out.extend(lint_file(f, config=base.with_options(select, ignore, epsilon, extend_select)))
    return out


def lint_files(paths: Iterable[str | Path], *, config: LintConfig | None = None,
               exclude: Iterable[str] = ()) -> list[str]:
    """The files ``lint_paths`` lints: per given folder, the configuration's ``exclude`` (from
    the pyproject.toml above it) joins ``exclude``."""
    out: list[str] = []
    for p in paths:
        cfg = config if config is not None else (config_for(p) if Path(p).exists() else
                                                 LintConfig())
        out.extend(f for f in discover([p], exclude=tuple(exclude) + cfg.exclude)
                   if f not in out)
    return out
