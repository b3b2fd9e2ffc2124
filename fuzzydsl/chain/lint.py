"""``fuzzyc lint`` on a chain file: each system (the sections with the system linter, the
imported files too unless they are linted on their own) and the connections (FZ6xx,
``fuzzydsl/lint/chain/``). A chain that does not load (an unknown name, a cycle) is one FZ1xx
diagnostic, as a system that does not parse."""

from __future__ import annotations

from pathlib import Path
from typing import Collection

from ..errors import FuzzyError
from ..lint import lint
from ..lint.chain import fz601_range_not_covered, fz602_input_ranges_differ, fz603_unused_output
from ..lint.config import LintConfig, config_for, suppressions
from ..lint.diagnostic import Diagnostic, from_error
from ..parser import read_text
from .load import loads
from .model import Chain

__all__ = ["lint_chain", "lint_chain_file", "lint_chain_text"]

RULES = (fz601_range_not_covered, fz602_input_ranges_differ, fz603_unused_output)


def lint_chain(chain: Chain, *, config: LintConfig | None = None, text: str | None = None,
               skip: Collection[str] = ()) -> list[Diagnostic]:
    """The findings of every member (imported files in ``skip`` left out: they are linted on
    their own) and of the connections, ``noqa`` comments of the chain file applied."""
    cfg = config or LintConfig()
    found: list[Diagnostic] = []
    for m in chain.members:
        if m.imported is None:
            found.extend(lint(m.system, config=cfg, text=text))
        elif not _same_file(m.imported.resolved, skip):
            found.extend(lint(m.system, config=config_for(m.imported.resolved)))
    quiet = suppressions(text)
    for rule in RULES:
        for d in rule.find(chain):
            if cfg.enabled(d.code, chain.path) and not quiet.suppresses(d):
                found.append(d)
    # each section's lint reads the whole file's noqa comments: an unknown code (FZ105) once
    unique = {d.sort_key(): d for d in found}
    return sorted(unique.values(), key=Diagnostic.sort_key)


def _same_file(path: str, others: Collection[str]) -> bool:
    target = Path(path).resolve()
    return any(Path(o).resolve() == target for o in others)


def lint_chain_text(text: str, path: str | None = None, *, config: LintConfig | None = None,
                    skip: Collection[str] = ()) -> list[Diagnostic]:
    try:
        chain = loads(text, path, validate=False)
    except FuzzyError as err:
        return [from_error(err.located(path, text))]
    return lint_chain(chain, config=config, text=text, skip=skip)


def lint_chain_file(path: str, *, config: LintConfig | None = None,
                    skip: Collection[str] = ()) -> list[Diagnostic]:
    try:
        text = read_text(path)
    except FuzzyError as err:
        return [from_error(err.located(path, None))]
    return lint_chain_text(text, path, config=config if config is not None else config_for(path),
                           skip=skip)
