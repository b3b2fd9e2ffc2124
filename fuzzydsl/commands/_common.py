"""What every fuzzyc command shares: the exit-code rule, usage errors, ``NAME=VALUE`` lists, JSON.

Exit codes (the same for every command, as in ruff):

* 0 — clean: nothing found, everything written;
* 1 — findings (lint errors, files fmt would change, a lossy conversion refused, a run that did
  not reach its target) or a bad file (a ``.fz`` that does not parse or validate);
* 2 — a usage error (bad flag or argument) or input that cannot be read (missing file).

``NAME=VALUE`` lists have one syntax everywhere (``eval`` points, ``plot --at/--point``,
``compile --grid/--max-error``, ``simulate --param``): items separated by spaces or commas, and
a list flag may be repeated — ``--point e=0.3,ed=0``, ``--point e=0.3 ed=0`` and ``--point e=0.3
--point ed=0`` are the same. A word without ``=`` ends the list, so a file name after it is
never taken for a value.
"""

from __future__ import annotations

import json
import re
import sys
from typing import Any, Iterable, Sequence

from ..errors import FuzzyError

EXIT_CLEAN = 0
EXIT_FINDINGS = 1
EXIT_USAGE = 2

#: Error kinds that are the user's command line or unreadable input, not a bad file.
USAGE_KINDS = frozenset({"usage", "file", "config"})

EXIT_CODES_HELP = """\
exit status (every command):
  0  clean: nothing found, everything written
  1  findings (lint errors, files to reformat, a lossy conversion refused, a run that
     missed its target) or a bad file (a .fz that does not parse or validate)
  2  usage error (bad flag or argument) or unreadable input (missing file)
"""


class UsageError(FuzzyError):
    """A bad command-line argument: ``fuzzyc CMD: message``, one line, exit 2."""

    kind = "usage"

    def __init__(self, message: str, *, command: str = "", hint: str | None = None) -> None:
        super().__init__(message, hint=hint)
        self.command = command

    def headline(self) -> str:
        who = f"fuzzyc {self.command}" if self.command else "fuzzyc"
        return f"{who}: {self.message}" + (f" ({self.hint})" if self.hint else "")

    def render(self) -> str:
        return self.headline()


def exit_status(err: FuzzyError) -> int:
    """The exit code of a user error under the one rule above."""
    return EXIT_USAGE if err.kind in USAGE_KINDS else EXIT_FINDINGS


def plural(n: int, word: str, many: str | None = None) -> str:
    """``1 rule``, ``2 rules``, ``0 rules``."""
    return f"{n} {word if n == 1 else (many or word + 's')}"


# --- NAME=VALUE lists ----------------------------------------------------------------------------

PAIR = re.compile(r"[A-Za-z_][A-Za-z0-9_]*=")
# a comma splits items only where the next item starts (so JSON values like [1,2] stay whole)
_SPLIT = re.compile(r",(?=\s*[A-Za-z_][A-Za-z0-9_]*=)")


def gather_lists(words: Sequence[str], flags: Iterable[str]) -> list[str]:
    """Rewrite ``--flag a=1 b=2 FILE`` as ``--flag a=1 --flag b=2 FILE`` for the list flags, so
    that each flag takes exactly one word and a following positional is never swallowed."""
    flags = set(flags)
    out: list[str] = []
    current: str | None = None  # the list flag whose items are being read
    owed = False  # the word after the flag is its own argument, whatever it looks like
    for word in words:
        if owed:
            out.append(word)
            owed = False
            continue
        if current is not None and PAIR.match(word):
            out += [current, word]
            continue
        current = None
        name = word.split("=", 1)[0]
        if name in flags:
            current = name
            owed = "=" not in word  # --point=e=0.3 carries its first item
        out.append(word)
    return out


def split_items(items: Iterable[str]) -> list[str]:
    """The ``NAME=VALUE`` items of one or more words (commas between items)."""
    out: list[str] = []
    for word in items:
        out.extend(p.strip() for p in _SPLIT.split(word) if p.strip())
    return out


def name_values(items: Iterable[str], flag: str, *, command: str = "") -> dict[str, str]:
    """``["e=0.3,ed=0", "d=1"]`` → ``{"e": "0.3", "ed": "0", "d": "1"}``; usage errors for items
    without ``=`` and for names given twice."""
    out: dict[str, str] = {}
    for item in split_items(items):
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
            raise UsageError(f"{flag}: expected name=value, got '{item}'", command=command)
        if name in out:
            raise UsageError(f"{flag}: '{name}' is given twice", command=command)
        out[name] = value.strip()
    return out


# --- JSON ----------------------------------------------------------------------------------------


def print_json(doc: Any, stream: Any = None) -> None:
    """One JSON document on stdout (indented, UTF-8 as is, a final newline)."""
    out = stream if stream is not None else sys.stdout
    out.write(json.dumps(doc, indent=2, ensure_ascii=False) + "\n")


def error_json(err: FuzzyError) -> dict[str, Any]:
    """A user error as JSON: where, what kind, what."""
    return {"path": err.path, "line": err.span.line, "column": err.span.column,
            "end_line": err.span.end_line, "end_column": err.span.end_column,
            "kind": err.kind, "message": err.message, "hint": err.hint}
