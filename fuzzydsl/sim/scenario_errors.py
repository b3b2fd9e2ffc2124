"""Located errors of scenario (and sweep spec) files: ``path:line:col: key: message`` with the
line and a caret; the line of a dotted key is found by a light scan of the TOML text."""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from pydantic import BaseModel, ValidationError


@dataclass(frozen=True, slots=True)
class ScenarioIssue:
    """One problem: dotted key (e.g. ``obstacles[1].radius``), message, 1-based line or None."""

    key: str
    message: str
    line: int | None = None
    col: int | None = None


class ScenarioError(ValueError):
    """A user error in a scenario file.

    ``str()`` gives one ``file:line:col: key: message`` line per issue, followed by the source
    line and a caret under the key when the text is known.
    """

    def __init__(self, source: str, issues: list[ScenarioIssue], text: str | None = None) -> None:
        self.source = source
        self.issues = issues
        src_lines = (text if text is not None else _source_text(source)).splitlines()
        lines: list[str] = []
        for i in issues:
            if i.line and i.line <= len(src_lines):
                raw = src_lines[i.line - 1]
                col = i.col or _col_of(raw, i.key)
                lines.append(f"{source}:{i.line}:{col}: {i.key}: {i.message}")
                lines.append("    " + raw.rstrip())
                lines.append("    " + " " * (col - 1) + "^")
            elif i.line:
                lines.append(f"{source}:{i.line}:1: {i.key}: {i.message}")
            else:
                lines.append(f"{source}: {i.key}: {i.message}" if i.key else f"{source}: {i.message}")
        head = "cannot read scenario" if issues and not issues[0].key else "invalid scenario"
        super().__init__(head + "\n  " + "\n  ".join(lines))


def _col_of(line: str, key: str) -> int:
    """1-based column of the key's last name in ``line`` (of its value for a list item), else
    the first non-blank character."""
    name = re.sub(r"\[\d+\]$", "", key).rsplit(".", 1)[-1] if key else ""
    if name and not name.startswith("<"):
        m = re.search(r"(?<![A-Za-z0-9_])" + re.escape(name) + r"(?![A-Za-z0-9_])", line)
        if m:
            return m.start() + 1
    return len(line) - len(line.lstrip()) + 1


# Source texts by name, so controller-parameter errors found later can still cite lines.
_TEXTS: dict[str, str] = {}


def _source_text(source: str) -> str:
    return _TEXTS.get(source, "")




def remember_text(source: str, text: str) -> None:
    """Keep ``text`` as the text of ``source`` for later messages."""
    _TEXTS[source] = text


def _issues(err: ValidationError, data: dict[str, Any], text: str, prefix: tuple[Any, ...] = (),
            tag: str = "type", allowed: dict[tuple[str, ...], type[BaseModel]] | None = None,
            obstacle_models: tuple[type[BaseModel], type[BaseModel]] | None = None) -> list[ScenarioIssue]:
    out: list[ScenarioIssue] = []
    for e in err.errors(include_url=False):
        loc = _data_loc(data, prefix + tuple(e["loc"]))
        if e["type"] in ("union_tag_invalid", "union_tag_not_found"):
            loc += (tag,)  # the discriminator key itself is what is wrong
        key = _dotted(loc) or "<top level>"
        msg = e["msg"]
        if e["type"] == "extra_forbidden":
            parent = tuple(p for p in loc[:-1] if isinstance(p, str))
            model = (allowed or {}).get(parent)
            if model is None and parent == ("obstacles",) and obstacle_models is not None:
                model = obstacle_models[0] if _get(data, loc[:-1]).get("type") == "circle" else obstacle_models[1]
            msg = "unknown key"
            if model is not None:
                msg += f" (allowed: {', '.join(model.model_fields)})"
        elif e["type"] == "missing":
            msg = "required key is missing"
        elif "input" in e and e["type"] not in ("value_error", "union_tag_invalid"):
            msg += f" (got {e['input']!r})"
        out.append(ScenarioIssue(key, msg, _line_of(text, loc)))
    return out


def _get(data: Any, loc: tuple[Any, ...]) -> Any:
    for p in loc:
        data = data[p]
    return data


def _data_loc(data: Any, loc: tuple[Any, ...]) -> tuple[Any, ...]:
    """Drop pydantic's union tags ('circle', 'polygon') that are not keys of the data."""
    out: list[Any] = []
    node = data
    for i, p in enumerate(loc):
        if isinstance(node, dict) and p in node:
            node = node[p]
            out.append(p)
        elif isinstance(node, list) and isinstance(p, int) and 0 <= p < len(node):
            node = node[p]
            out.append(p)
        elif isinstance(node, dict) and isinstance(p, str) and i + 1 < len(loc):
            continue  # a union tag inserted by pydantic
        else:
            out.append(p)  # a missing key: keep it so the message names it
            node = None
    return tuple(out)


def _dotted(loc: tuple[Any, ...]) -> str:
    s = ""
    for p in loc:
        s += f"[{p}]" if isinstance(p, int) else (f".{p}" if s else str(p))
    return s


_HEADER = re.compile(r"^\s*(\[\[?)\s*([^\]]+?)\s*\]\]?")
_KEY = re.compile(r"^\s*([A-Za-z0-9_\-.\"' ]+?)\s*=")


def _line_of(text: str, loc: tuple[Any, ...]) -> int | None:
    """1-based line where ``loc`` (or its nearest present ancestor) is written, else None.

    A light scan, not a TOML parser: it tracks ``[table]``/``[[array]]`` headers and
    ``key =`` lines, which covers the files this project writes.
    """
    if not text:
        return None
    lines: dict[tuple[Any, ...], int] = {}
    table: tuple[Any, ...] = ()
    counts: dict[tuple[str, ...], int] = {}
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0]
        h = _HEADER.match(line)
        if h:
            parts = tuple(x.strip().strip("\"'") for x in h.group(2).split("."))
            if h.group(1) == "[[":
                i = counts.get(parts, 0)
                counts[parts] = i + 1
                table = parts + (i,)
            else:
                # [obstacles.x] style sub-tables of the last array element are not used here.
                table = parts
            lines.setdefault(table, n)
            continue
        k = _KEY.match(line)
        if k:
            parts = tuple(x.strip().strip("\"'") for x in k.group(1).split("."))
            lines.setdefault(table + parts, n)
    for end in range(len(loc), 0, -1):
        if loc[:end] in lines:
            return lines[loc[:end]]
    return None
