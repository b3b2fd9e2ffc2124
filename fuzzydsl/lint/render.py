"""Renderers: diagnostics → text, JSON, SARIF 2.1.0, GitHub Actions annotations.

Renderers know nothing about checks: they read ``Diagnostic`` fields, and SARIF's rule table comes
from the ``rules`` metadata the caller passes (``fuzzydsl.lint.all_checks()``).
"""

from __future__ import annotations

import json
from pathlib import Path, PurePath
from typing import Callable, Collection, Iterable, Mapping, Sequence
from urllib.parse import quote

from .diagnostic import Diagnostic
from .evaluate import fmt_point

SARIF_SCHEMA = "https://json.schemastore.org/sarif-2.1.0.json"
SARIF_LEVEL = {"error": "error", "warning": "warning", "info": "note"}
GITHUB_LEVEL = {"error": "error", "warning": "warning", "info": "notice"}


def _source_line(path: str | None, line: int, texts: dict[str, list[str] | None]) -> str | None:
    if not path:
        return None
    if path not in texts:
        try:
            texts[path] = Path(path).read_text(encoding="utf-8-sig").splitlines()
        except (OSError, UnicodeDecodeError):
            texts[path] = None
    lines = texts[path]
    if lines is None or not 1 <= line <= len(lines):
        return None
    return lines[line - 1]


def _key(d: Diagnostic) -> tuple[object, ...]:
    return (d.path, d.span.line, d.span.column, d.code)


def text(diagnostics: Sequence[Diagnostic], *, sources: Mapping[str, str] | None = None,
         summary: bool = True, fixable: Collection[tuple[object, ...]] = (), fixed: int = 0,
         **_: object) -> str:
    """``path:line:col: CODE severity: message`` (``CODE [*]`` when ``fuzzyc lint --fix`` can
    fix it), the source line with a caret, then the witness, related places and the fix; a
    closing count."""
    texts: dict[str, list[str] | None] = {k: v.splitlines() for k, v in (sources or {}).items()}
    out: list[str] = []
    n_fixable = 0
    for d in diagnostics:
        where = f"{d.path or '<string>'}:{d.span.line}:{d.span.column}"
        mark = ""
        if _key(d) in fixable:
            mark, n_fixable = " [*]", n_fixable + 1
        out.append(f"{where}: {d.code}{mark} {d.severity}: {d.message}")
        src = _source_line(d.path, d.span.line, texts)
        if src is not None:
            shown = src.expandtabs(1)
            width = d.span.end_column - d.span.column if d.span.end_line == d.span.line else 1
            width = max(1, min(width, len(shown) - d.span.column + 1))
            out.append(f"    {shown}")
            out.append("    " + " " * (d.span.column - 1) + "^" * width)
        if d.witness:
            out.append(f"    = witness: {fmt_point(d.witness)}")
        for r in d.related:
            out.append(f"    = note: {r.message} at {d.path or '<string>'}:{r.span.line}:{r.span.column}")
        if d.fix:
            out.append(f"    = help: {d.fix}")
    if summary:
        counts = {s: sum(1 for d in diagnostics if d.severity == s)
                  for s in ("error", "warning", "info")}
        if diagnostics:
            parts = [f"{n} {s}{'s' if n != 1 else ''}" for s, n in counts.items() if n]
            out.append(f"Found {len(diagnostics)} problem{'s' if len(diagnostics) != 1 else ''} "
                       f"({', '.join(parts)}).")
        else:
            out.append("All checks passed.")
        if fixed:
            out.append(f"Fixed {_plural(fixed, 'finding')}.")
        if n_fixable:
            out.append(f"[*] {_plural(n_fixable, 'finding')} fixable with `fuzzyc lint --fix`.")
    return "\n".join(out) + "\n"


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'s' if n != 1 else ''}"


def as_json(diagnostics: Sequence[Diagnostic], *, fixable: Collection[tuple[object, ...]] = (),
            **_: object) -> str:
    """A list of ``Diagnostic.to_dict()`` objects, each with ``fixable``."""
    return json.dumps([{**d.to_dict(), "fixable": _key(d) in fixable} for d in diagnostics],
                      indent=2, ensure_ascii=False) + "\n"


def statistics(diagnostics: Sequence[Diagnostic], *, fixable: Collection[tuple[object, ...]] = (),
               fmt: str = "text") -> str:
    """One line per rule code, most frequent first (as ``ruff check --statistics``):
    ``count  CODE  [*]  name``; ``fmt="json"`` gives a list of objects."""
    rows: dict[str, dict[str, object]] = {}
    for d in diagnostics:
        row = rows.setdefault(d.code, {"code": d.code, "name": d.name, "count": 0,
                                       "fixable": False, "severity": d.severity})
        row["count"] = int(row["count"]) + 1  # type: ignore[call-overload]
        row["fixable"] = bool(row["fixable"]) or _key(d) in fixable
    ordered = sorted(rows.values(), key=lambda r: (-int(r["count"]), str(r["code"])))  # type: ignore[call-overload]
    if fmt == "json":
        return json.dumps(ordered, indent=2) + "\n"
    width = max((len(str(r["count"])) for r in ordered), default=1)
    return "".join(f"{r['count']:>{width}}\t{r['code']}\t{'[*]' if r['fixable'] else '   '}\t"
                   f"{r['name']}\n" for r in ordered)


def _uri(path: str | None) -> str:
    p = PurePath(path or "<string>")
    return quote(p.as_posix(), safe="/:._-~")


def sarif(diagnostics: Sequence[Diagnostic], *, rules: Iterable[object] = (),
          tool_version: str = "0", **_: object) -> str:
    """A SARIF 2.1.0 log with one run; ``rules`` are objects with code, name, severity, summary,
    body (``fuzzydsl.lint.Check``)."""
    table = list(rules)
    index = {r.code: i for i, r in enumerate(table)}  # type: ignore[attr-defined]
    driver: dict[str, object] = {
        "name": "fuzzyc",
        "version": tool_version,
        "informationUri": "https://github.com/fuzzydsl/fuzzydsl/blob/main/docs/lint-rules.md",
        "rules": [{
            "id": r.code,  # type: ignore[attr-defined]
            "name": r.name,  # type: ignore[attr-defined]
            "shortDescription": {"text": r.summary},  # type: ignore[attr-defined]
            "fullDescription": {"text": r.body or r.summary},  # type: ignore[attr-defined]
            "help": {"text": r.body or r.summary,  # type: ignore[attr-defined]
                     "markdown": r.body or r.summary},  # type: ignore[attr-defined]
            "defaultConfiguration": {"level": SARIF_LEVEL[r.severity]},  # type: ignore[attr-defined]
        } for r in table],
    }
    results = []
    for d in diagnostics:
        region = {"startLine": d.span.line, "startColumn": d.span.column,
                  "endLine": d.span.end_line, "endColumn": d.span.end_column}
        result: dict[str, object] = {
            "ruleId": d.code,
            "level": SARIF_LEVEL[d.severity],
            "message": {"text": d.message + (f" (fix: {d.fix})" if d.fix else "")},
            "locations": [{"physicalLocation": {"artifactLocation": {"uri": _uri(d.path)},
                                                "region": region}}],
        }
        if d.code in index:
            result["ruleIndex"] = index[d.code]
        if d.related:
            result["relatedLocations"] = [{
                "id": i,
                "message": {"text": r.message},
                "physicalLocation": {"artifactLocation": {"uri": _uri(d.path)},
                                     "region": {"startLine": r.span.line,
                                                "startColumn": r.span.column,
                                                "endLine": r.span.end_line,
                                                "endColumn": r.span.end_column}},
            } for i, r in enumerate(d.related)]
        props: dict[str, object] = {}
        if d.witness is not None:
            props["witness"] = dict(d.witness)
        if d.fix:
            props["fix"] = d.fix
        if props:
            result["properties"] = props
        results.append(result)
    log = {"$schema": SARIF_SCHEMA, "version": "2.1.0",
           "runs": [{"tool": {"driver": driver}, "columnKind": "unicodeCodePoints",
                     "results": results}]}
    return json.dumps(log, indent=2, ensure_ascii=False) + "\n"


def _escape_data(s: str) -> str:
    return s.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def _escape_property(s: str) -> str:
    return _escape_data(s).replace(":", "%3A").replace(",", "%2C")


def github(diagnostics: Sequence[Diagnostic], **_: object) -> str:
    """GitHub Actions workflow commands: ``::error file=...,line=...,col=...::message``."""
    out = []
    for d in diagnostics:
        props = [f"file={_escape_property(d.path or '<string>')}", f"line={d.span.line}",
                 f"col={d.span.column}"]
        if d.span.end_line == d.span.line:
            props += [f"endLine={d.span.end_line}", f"endColumn={d.span.end_column}"]
        props.append(f"title={_escape_property(f'{d.code} {d.name}'.strip())}")
        msg = d.message
        if d.witness:
            msg += f" (witness: {fmt_point(d.witness)})"
        out.append(f"::{GITHUB_LEVEL[d.severity]} {','.join(props)}::{_escape_data(msg)}")
    return "\n".join(out) + ("\n" if out else "")


RENDERERS: dict[str, Callable[..., str]] = {"text": text, "json": as_json, "sarif": sarif,
                                             "github": github}
