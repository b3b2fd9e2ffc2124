"""Which rules run, with which ε, and what the source says to suppress.

Configuration lives in the nearest ``pyproject.toml`` (searched upwards from each linted file)::

    [tool.fuzzyc]               # or [tool.fuzzyc.lint]; keys in the latter win
    select = ["ALL"]            # codes or prefixes: "FZ2", "FZ21", "FZ211"; default ALL
    ignore = ["FZ306"]
    epsilon = 0.5               # ε of the coverage checks
    per-file-ignores = { "rules/legacy/*.fz" = ["FZ210"] }   # globs relative to pyproject.toml
    extend-select = ["FZ3"]     # added to select (as --extend-select)
    exclude = ["legacy/"]       # skipped when a folder is searched, besides the defaults

An unknown key is an error at its line (a misspelt ``ignroe`` would otherwise silence nothing).

A code is enabled by the most specific matching entry of ``select``/``ignore`` (ties: ignore
wins), as in ruff. FZ1xx (the parser's errors) cannot be switched off.

In the ``.fz`` source, ``# noqa: FZ211 <reason>`` suppresses the listed codes for diagnostics
whose span starts on that line (a bare ``# noqa`` suppresses every code there), and
``# fuzzyc: noqa: FZ210 <reason>`` anywhere in a file suppresses the codes for the whole file.
A ``noqa`` code that names no rule is reported (FZ105) instead of silencing nothing.
"""

from __future__ import annotations

import fnmatch
import re
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Iterable

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from ..errors import FuzzyError, did_you_mean
from .diagnostic import Diagnostic
from .registry import load_all

CODE = re.compile(r"^(ALL|FZ\d{0,3})$")


class ConfigError(FuzzyError):
    """A bad ``[tool.fuzzyc]`` entry or ``--select``/``--ignore`` value (a usage error)."""

    kind = "config"

    def headline(self) -> str:
        if self.text is not None:  # located in the pyproject.toml: path:line:col
            return super().headline()
        return f"{self.path}: {self.message}" if self.path else self.message

    def render(self) -> str:
        return super().render() if self.text is not None else self.headline()


def check_codes(codes: Iterable[str], where: str, path: str | None = None) -> tuple[str, ...]:
    known = load_all()
    out = []
    for raw in codes:
        code = str(raw).strip().upper()
        if not code:
            continue
        if not CODE.match(code) or (code != "ALL" and not any(k.startswith(code) for k in known)):
            raise ConfigError(f"{where}: unknown rule code or prefix '{raw}' (codes are FZ101 ... "
                              f"FZ505; see fuzzyc lint --explain CODE)", path=path)
        out.append(code)
    return tuple(out)


@dataclass(frozen=True)
class LintConfig:
    select: tuple[str, ...] = ("ALL",)
    ignore: tuple[str, ...] = ()
    epsilon: float = 0.5
    per_file_ignores: tuple[tuple[str, tuple[str, ...]], ...] = ()
    exclude: tuple[str, ...] = ()  # globs skipped when searching folders (sources.py)
    root: Path | None = None  # the directory of the pyproject.toml it came from
    source: str | None = None  # that file, for messages

    def enabled(self, code: str, path: str | None = None) -> bool:
        if code.startswith("FZ1"):
            return True
        ignore = self.ignore + self.file_ignores(path)
        best_sel = max((len(p) if p != "ALL" else 0 for p in self.select
                        if p == "ALL" or code.startswith(p)), default=-1)
        best_ign = max((len(p) if p != "ALL" else 0 for p in ignore
                        if p == "ALL" or code.startswith(p)), default=-1)
        return best_sel >= 0 and best_sel > best_ign

    def file_ignores(self, path: str | None) -> tuple[str, ...]:
        if not path or not self.per_file_ignores:
            return ()
        p = Path(path).resolve()
        rel = p.as_posix()
        if self.root is not None:
            try:
                rel = p.relative_to(self.root.resolve()).as_posix()
            except ValueError:
                pass
        out: list[str] = []
        for pattern, codes in self.per_file_ignores:
            if fnmatch.fnmatch(rel, pattern) or fnmatch.fnmatch(p.name, pattern):
                out.extend(codes)
        return tuple(out)

    def with_options(self, select: Iterable[str] | None = None, ignore: Iterable[str] | None = None,
                     epsilon: float | None = None, extend_select: Iterable[str] | None = None
                     ) -> "LintConfig":
        """Command-line options over the file's: --select replaces, --extend-select and --ignore
        add."""
        cfg = self
        if select:
            cfg = replace(cfg, select=check_codes(select, "--select"))
        if extend_select:
            cfg = replace(cfg, select=cfg.select + check_codes(extend_select, "--extend-select"))
        if ignore:
            cfg = replace(cfg, ignore=cfg.ignore + check_codes(ignore, "--ignore"))
        if epsilon is not None:
            cfg = replace(cfg, epsilon=_epsilon(epsilon, "--epsilon"))
        return cfg


def _epsilon(value: Any, where: str, path: str | None = None) -> float:
    try:
        eps = float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{where}: epsilon must be a number, got {value!r}", path=path) from None
    if not 0.0 < eps <= 1.0:
        raise ConfigError(f"{where}: epsilon must lie in (0, 1], got {eps:g}", path=path)
    return eps


def find_pyproject(start: Path) -> Path | None:
    here = start.resolve()
    if here.is_file() or not here.exists():
        here = here.parent
    for d in (here, *here.parents):
        candidate = d / "pyproject.toml"
        if candidate.is_file():
            return candidate
    return None


_cache: dict[Path, LintConfig] = {}


def config_for(path: str | Path) -> LintConfig:
    """The configuration of the nearest pyproject.toml above ``path`` (defaults without one)."""
    pyproject = find_pyproject(Path(path))
    if pyproject is None:
        return LintConfig()
    key = pyproject.resolve()
    if key not in _cache:
        _cache[key] = read_pyproject(pyproject)
    return _cache[key]


def read_pyproject(pyproject: Path) -> LintConfig:
    where = str(pyproject)
    try:
        source = pyproject.read_text(encoding="utf-8")
        data = tomllib.loads(source)
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ConfigError(f"cannot read the configuration: {exc}", path=where) from None
    table = data.get("tool", {}).get("fuzzyc", {})
    if not isinstance(table, dict):
        return LintConfig(root=pyproject.parent, source=where)
    lint = table.get("lint", {})
    for section, keys in (("tool.fuzzyc", table), ("tool.fuzzyc.lint", lint)):
        for key in keys if isinstance(keys, dict) else ():
            if key.replace("_", "-") not in KNOWN_KEYS and not (key == "lint" and
                                                                section == "tool.fuzzyc"):
                raise _unknown_key(source, where, section, key)
    merged = {k: v for k, v in table.items() if not isinstance(v, dict) or k == "per-file-ignores"}
    if isinstance(lint, dict):
        merged.update(lint)
    cfg = LintConfig(root=pyproject.parent, source=where)
    for key, value in merged.items():
        name = key.replace("_", "-")
        if name in ("select", "ignore", "extend-select"):
            codes = [value] if isinstance(value, str) else list(value)
            checked = check_codes(codes, f"[tool.fuzzyc] {name}", where)
            if name == "extend-select":
                cfg = replace(cfg, select=cfg.select + checked)
            else:
                cfg = (replace(cfg, select=checked) if name == "select"
                       else replace(cfg, ignore=checked))
        elif name == "exclude":
            globs = [value] if isinstance(value, str) else value
            if not isinstance(globs, list) or not all(isinstance(g, str) for g in globs):
                raise ConfigError("[tool.fuzzyc] exclude must be a list of globs", path=where)
            cfg = replace(cfg, exclude=tuple(globs))
        elif name == "epsilon":
            cfg = replace(cfg, epsilon=_epsilon(value, "[tool.fuzzyc] epsilon", where))
        elif name == "per-file-ignores":
            if not isinstance(value, dict):
                raise ConfigError("[tool.fuzzyc] per-file-ignores must be a table of glob = [codes]",
                                  path=where)
            pfi = tuple((str(glob), check_codes([codes] if isinstance(codes, str) else codes,
                                                 f"[tool.fuzzyc] per-file-ignores '{glob}'", where))
                        for glob, codes in value.items())
            cfg = replace(cfg, per_file_ignores=pfi)
    return cfg


KNOWN_KEYS = ("select", "extend-select", "ignore", "epsilon", "per-file-ignores", "exclude")


def _unknown_key(source: str, where: str, section: str, key: str) -> ConfigError:
    """An unknown key, located at its line in the pyproject.toml (the first ``key =`` after the
    section's header; the section header when it is written as a dotted key)."""
    from ..errors import Span

    lines = source.splitlines()
    header = re.compile(r"^\s*\[\s*" + re.escape(section).replace(r"\.", r"\s*\.\s*") + r"\s*\]")
    start = next((n for n, line in enumerate(lines) if header.match(line)), 0)
    pattern = re.compile(r"^\s*[\"']?(" + re.escape(key) + r")[\"']?\s*=")
    span = None
    for n in range(start, len(lines)):
        m = pattern.match(lines[n])
        if m:
            span = Span(n + 1, m.start(1) + 1, n + 1, m.end(1) + 1)
            break
    hint = did_you_mean(key.replace("_", "-"), KNOWN_KEYS)
    return ConfigError(f"[{section}]: unknown key '{key}'; known keys are "
                       f"{', '.join(KNOWN_KEYS)}", span, path=where,
                       text=source if span is not None else None, hint=hint)


# --- suppression comments -------------------------------------------------------------------

_CODES = r"(?P<codes>FZ\d{1,3}(?:\s*[,\s]\s*FZ\d{1,3})*)"
FILE_NOQA = re.compile(r"#\s*fuzzyc:\s*noqa\b(?::\s*" + _CODES + ")?", re.IGNORECASE)
LINE_NOQA = re.compile(r"#(?:[^#]*?)\bnoqa\b(?::\s*" + _CODES + ")?", re.IGNORECASE)
ALL = frozenset({"ALL"})


@dataclass(frozen=True)
class Suppressions:
    file: frozenset[str] = frozenset()
    lines: dict[int, frozenset[str]] = field(default_factory=dict)
    #: codes that name no rule: (line, column, end column, code), 1-based, for FZ105
    unknown: tuple[tuple[int, int, int, str], ...] = ()

    def suppresses(self, d: Diagnostic) -> bool:
        if d.code.startswith("FZ1"):
            return False
        for codes in (self.file, self.lines.get(d.span.line, frozenset())):
            if "ALL" in codes or any(d.code.startswith(c) for c in codes):
                return True
        return False


def _codes(m: re.Match[str]) -> frozenset[str]:
    text = m.group("codes")
    if not text:
        return ALL
    return frozenset(c.upper() for c in re.findall(r"FZ\d{1,3}", text, re.IGNORECASE))


def suppressions(text: str | None) -> Suppressions:
    """The ``noqa`` comments of a source text. A comment is whatever follows ``#`` on a line (the
    language has no strings that could contain one, apart from the system's doc string)."""
    if not text:
        return Suppressions()
    file: set[str] = set()
    lines: dict[int, frozenset[str]] = {}
    unknown: list[tuple[int, int, int, str]] = []
    known = load_all()
    for n, line in enumerate(text.splitlines(), start=1):
        if "#" not in line or "noqa" not in line.lower():
            continue
        at = _comment_start(line)
        comment = line[at:]
        fm = FILE_NOQA.search(comment)
        m = fm or LINE_NOQA.search(comment)
        if m is None:
            continue
        if m.group("codes"):
            base = at + m.start("codes")
            for c in re.finditer(r"FZ\d{1,3}", m.group("codes"), re.IGNORECASE):
                if not any(k.startswith(c.group().upper()) for k in known):
                    unknown.append((n, base + c.start() + 1, base + c.end() + 1, c.group()))
        if fm:
            file |= _codes(fm)
        else:
            lines[n] = lines.get(n, frozenset()) | _codes(m)
    return Suppressions(frozenset(file), lines, tuple(unknown))


def _comment_start(line: str) -> int:
    in_string = False
    for i, ch in enumerate(line):
        if ch == '"':
            in_string = not in_string
        elif ch == "#" and not in_string:
            return i
    return len(line)
