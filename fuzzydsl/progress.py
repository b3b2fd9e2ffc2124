"""Progress on a terminal for work that can take more than a couple of seconds.

Everything goes to stderr, and only when stderr is a terminal: piped or redirected output (CI
logs, ``2> log``) stays exactly as it was. ``FUZZYC_NO_PROGRESS=1`` turns it off on a terminal.

    progress = Progress()                       # stderr, if it is a TTY
    with progress.stage("generating C"):        # "generating C …" then "generating C: 3.1 s"
        ...
    progress.step(3, 10, "fuzzy_pi")            # [#######.............] 3/10 fuzzy_pi
    progress.note("grid e=151 x ed=151 ...")    # one transient status line

Lines are redrawn in place with ``\\r`` and cleared when the work ends, so what remains on the
screen is the command's own output.
"""

from __future__ import annotations

import os
import sys
import time
from contextlib import contextmanager
from typing import Iterator, TextIO

WIDTH = 24  # characters of the bar


def on_terminal(stream: TextIO) -> bool:
    if os.environ.get("FUZZYC_NO_PROGRESS"):
        return False
    isatty = getattr(stream, "isatty", None)
    try:
        return bool(isatty and isatty())
    except ValueError:  # a closed stream
        return False


class Progress:
    """Transient status lines on ``stream`` (default stderr), drawn only on a terminal."""

    def __init__(self, stream: TextIO | None = None, *, enabled: bool | None = None) -> None:
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = on_terminal(self.stream) if enabled is None else enabled
        self._shown = 0  # characters of the line on screen now

    def _draw(self, text: str) -> None:
        if not self.enabled:
            return
        cols = _columns() - 1
        text = text[:cols]
        self.stream.write("\r" + text + " " * max(0, self._shown - len(text)))
        self.stream.flush()
        self._shown = len(text)

    def clear(self) -> None:
        if self.enabled and self._shown:
            self.stream.write("\r" + " " * self._shown + "\r")
            self.stream.flush()
        self._shown = 0

    def note(self, text: str) -> None:
        """Replace the status line with ``text``."""
        self._draw(text)

    def step(self, done: int, total: int, label: str = "") -> None:
        """A bar: ``done`` of ``total`` items; cleared when ``done == total``."""
        full = int(WIDTH * done / total) if total else WIDTH
        self._draw(f"[{'#' * full}{'.' * (WIDTH - full)}] {done}/{total} {label}")
        if total and done >= total:
            self.clear()

    @contextmanager
    def stage(self, label: str) -> Iterator["Progress"]:
        """``label …`` while the block runs; cleared afterwards (the elapsed time is shown
        only if the block took more than a second)."""
        start = time.perf_counter()
        self._draw(f"{label} …")
        try:
            yield self
        finally:
            elapsed = time.perf_counter() - start
            self.clear()
            if self.enabled and elapsed > 1.0:
                self.stream.write(f"{label}: {elapsed:.1f} s\n")
                self.stream.flush()


def _columns() -> int:
    """The terminal's width ($COLUMNS first, as shutil does; 80 when it says nothing)."""
    try:
        return max(20, int(os.environ["COLUMNS"]))
    except (KeyError, ValueError):
        pass
    try:
        cols = os.get_terminal_size(sys.stderr.fileno()).columns
    except (OSError, ValueError, AttributeError):
        cols = 0
    return max(20, cols) if cols else 80
