"""TOML spec files of any kind (sweep specs, tuning specs): read, parsed and validated with the
scenario files' located errors (``path:line:col: key: message``, the line, a caret), the message
naming the kind of file."""

from __future__ import annotations

import re
import sys
from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from .scenario_errors import ScenarioError, ScenarioIssue, _issues

if sys.version_info >= (3, 11):
    import tomllib
else:  # the tomli backport, a dependency on 3.10
    import tomli as tomllib

Model = TypeVar("Model", bound=BaseModel)


class SpecFileError(ScenarioError):
    """A user error in a spec file; subclasses name their ``kind`` ("sweep spec", ...)."""

    kind = "spec"

    def __init__(self, source: str, issues: list[ScenarioIssue], text: str | None = None) -> None:
        super().__init__(source, issues, text)
        self.args = (str(self.args[0]).replace("invalid scenario", f"invalid {self.kind}", 1)
                     .replace("cannot read scenario", f"cannot read {self.kind}", 1),)

    def __str__(self) -> str:
        return str(self.args[0])


def read_spec_text(path: str | Path, error: type[SpecFileError]) -> tuple[str, Path]:
    """The file's text and folder (relative paths in it are relative to its folder)."""
    p = Path(path)
    try:
        return p.read_text(encoding="utf-8"), p.parent
    except OSError as e:
        raise error(str(p), [ScenarioIssue("", e.strerror or str(e))]) from None


def validated(model: type[Model], text: str, source: str, error: type[SpecFileError]) -> Model:
    """``text`` parsed as TOML and validated as ``model``; every problem located in ``text``."""
    try:
        data: dict[str, Any] = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        m, c = re.search(r"line (\d+)", str(e)), re.search(r"column (\d+)", str(e))
        raise error(source, [ScenarioIssue("<toml>", str(e), int(m.group(1)) if m else None,
                                           int(c.group(1)) if c else None)], text) from None
    try:
        return model.model_validate(data)
    except ValidationError as e:
        raise error(source, _issues(e, data, text, tag="kind"), text) from None
