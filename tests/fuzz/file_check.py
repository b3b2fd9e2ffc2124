"""The file fuzzer's oracle: what every reader must do with any file, however damaged.

- ``.fis``/``.fcl``/``.fll``: read the file (``read_text``), import it, print the result as
  ``.fz``, read that back. Each step either succeeds or (reading and importing only) raises a
  located ``FuzzyError``: its path is the file's, its line lies in the file, the rendered error
  shows that line and a caret under a column of it. Printing and reading back never fail, and
  the ``.fz`` read back means what the import meant (``interop_semantics.meaning``). A share of
  the cases also runs ``fuzzyc convert IN OUT.fz`` in-process: exit 0, 1 or 2, never "internal
  error", and the output exists only after exit 0 and then loads.
- ``.npz``: ``load_lut`` either returns a table that evaluates at its box's centre and corners
  to finite numbers, or raises a ``FuzzyFileError`` that renders as one
  line ``path: reason``.

``check_*`` return ``None`` when all is well, else a ``Failure`` whose ``signature`` (the reader,
the exception type and the innermost fuzzydsl frame) groups failures with one cause.
"""

from __future__ import annotations

import contextlib
import io
import sys
import traceback
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "interop"))

from interop_semantics import meaning  # noqa: E402

from fuzzydsl.compile.lut import load_lut  # noqa: E402
from fuzzydsl.errors import shown_line, split_lines  # noqa: E402
from fuzzydsl.errors import FuzzyError, FuzzyFileError  # noqa: E402
from fuzzydsl.interop.formats import FORMATS  # noqa: E402
from fuzzydsl.loading import loads  # noqa: E402
from fuzzydsl.parser import read_text  # noqa: E402
from fuzzydsl.printer import to_fz  # noqa: E402


@dataclass
class Failure:
    reader: str  # fis, fcl, fll, npz, convert-fis, ...
    stage: str  # read, import, print, reread, meaning, located, cli, load, evaluate
    kind: str  # exception type, or what was wrong
    where: str  # innermost fuzzydsl frame, or a short description
    detail: str

    @property
    def signature(self) -> tuple[str, str, str, str]:
        return (self.reader, self.stage, self.kind, self.where)


def _where(exc: BaseException) -> str:
    frames = [f for f in traceback.extract_tb(exc.__traceback__) if "fuzzydsl" in f.filename]
    if not frames:
        return "?"
    f = frames[-1]
    return f"{Path(f.filename).name}:{f.lineno}:{f.name}"


def _crash(reader: str, stage: str, exc: BaseException) -> Failure:
    return Failure(reader, stage, type(exc).__name__, _where(exc),
                   "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))[-4000:])


def _meaning(system: object) -> tuple:
    """``meaning`` with the rules as a multiset: printing regroups them into tables, and no
    aggregation depends on their order."""
    m = meaning(system)  # ..., rules, rule blocks
    return m[:-2] + (tuple(sorted(m[-2], key=repr)), m[-1])


def source_lines(text: str) -> list[str]:
    """The lines the way an error's rendering counts them."""
    return split_lines(text)


def located_problem(err: FuzzyError, path: str, text: str | None) -> str | None:
    """Why ``err`` is not a located error about ``path`` (None when it is)."""
    rendered = err.render()
    if "Traceback" in rendered:
        return "traceback in the message"
    if isinstance(err, FuzzyFileError) or text is None:
        if err.path != path:
            return f"path {err.path!r}"
        if "\n" in rendered or not rendered.startswith(f"{path}: "):
            return "a file error is one line 'path: reason'"
        return None
    if err.path != path:
        return f"path {err.path!r}"
    if not rendered.startswith(f"{path}:{err.line}:{err.column}: "):
        return "headline is not path:line:col: message"
    lines = source_lines(text)
    if not 1 <= err.line <= max(1, len(lines)):
        return f"line {err.line} outside the file's {len(lines)} lines"
    if err.text is not None and err.text != text:
        return "the error carries another text than the file's"
    src = lines[err.line - 1] if lines else ""
    if not 1 <= err.column <= len(src) + 1:
        return f"column {err.column} outside line {err.line} (length {len(src)})"
    shown = rendered.split("\n")
    if src.strip():
        if len(shown) != 3 or shown[1] != "    " + shown_line(src):
            return "the source line is not shown under the headline"
        caret = shown[2][4:]
        if not caret.strip() or set(caret.strip()) != {"^"} or caret.index("^") != err.column - 1:
            return "the caret is not under the column"
    return None


def check_text(fmt: str, path: Path, data: bytes, *, cli: bool = False) -> Failure | None:
    """The import oracle for one ``.fis``/``.fcl``/``.fll`` file (written to ``path``)."""
    path.write_bytes(data)
    p = str(path)
    text: str | None = None
    try:
        text = read_text(p)
        imported = FORMATS["." + fmt].load(text, p)
    except FuzzyError as err:
        problem = located_problem(err, p, err.text if err.text is not None else text)
        if problem:
            return Failure(fmt, "located", type(err).__name__, problem.split(" ")[0],
                           f"{problem}\n{err.render()}")
        return _cli(fmt, path) if cli else None
    except Exception as exc:  # noqa: BLE001 - the very thing the fuzzer looks for
        return _crash(fmt, "import", exc)
    try:
        fz = to_fz(imported.system, regroup_tables=True)
    except Exception as exc:  # noqa: BLE001
        return _crash(fmt, "print", exc)
    try:
        back = loads(fz, str(path.with_suffix(".fz")))
    except Exception as exc:  # noqa: BLE001
        return _crash(fmt, "reread", exc)
    try:
        same = _meaning(back) == _meaning(imported.system)
    except Exception as exc:  # noqa: BLE001
        return _crash(fmt, "meaning", exc)
    if not same:
        return Failure(fmt, "meaning", "Mismatch", "to_fz", fz[:2000])
    return _cli(fmt, path) if cli else None


def _cli(fmt: str, path: Path) -> Failure | None:
    from fuzzydsl.cli import main

    out = path.with_name(path.stem + "_out.fz")
    out.unlink(missing_ok=True)
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            rc = main(["convert", str(path), str(out), "--allow-lossy"])
        except SystemExit as exc:
            rc = exc.code if isinstance(exc.code, int) else 2
    message = err.getvalue()
    if rc not in (0, 1, 2) or "internal error" in message or "Traceback" in message:
        return Failure(f"convert-{fmt}", "cli", f"rc{rc}", message.split(":")[-2:-1][0].strip()
                       if "internal error" in message else "?", message[-3000:])
    if (rc == 0) != out.exists():
        return Failure(f"convert-{fmt}", "cli", "output", f"rc{rc}", message[-3000:])
    if rc == 0:
        try:
            loads(out.read_text(encoding="utf-8"), str(out))
        except Exception as exc:  # noqa: BLE001
            return _crash(f"convert-{fmt}", "reread", exc)
    return None


def check_npz(path: Path, data: bytes) -> Failure | None:
    """The ``load_lut`` oracle for one ``.npz`` file (written to ``path``)."""
    path.write_bytes(data)
    p = str(path)
    try:
        table = load_lut(p)
    except FuzzyFileError as err:
        problem = located_problem(err, p, None)
        if problem:
            return Failure("npz", "located", type(err).__name__, problem, err.render())
        return None
    except Exception as exc:  # noqa: BLE001
        return _crash("npz", "load", exc)
    try:
        lo, hi = np.asarray(table.low, float), np.asarray(table.high, float)
        points = [(lo + hi) / 2, lo, hi]
        for x in points:
            out = table.evaluate({n: float(v) for n, v in zip(table.input_names, x)})
            for k, name in enumerate(table.output_names):
                y = out[name]
                if not np.isfinite(y):  # (a Sugeno output may leave its range: not checked)
                    return Failure("npz", "evaluate", "NotFinite", name, f"{name} = {y!r}")
        batch = table.evaluate({n: np.array([a, b]) for n, a, b in zip(table.input_names, lo, hi)})
        if set(batch) != set(table.output_names):
            return Failure("npz", "evaluate", "Outputs", "?", repr(sorted(batch)))
    except FuzzyError:
        return None  # a table that loads may still refuse an input it was told to refuse
    except Exception as exc:  # noqa: BLE001
        return _crash("npz", "evaluate", exc)
    return None
