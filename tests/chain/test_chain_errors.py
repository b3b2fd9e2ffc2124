"""Every way a chain file can be wrong is one located error (path:line:col, the line, a caret)
at the statement that causes it, from the library and from fuzzyc check (exit 1, no traceback);
the cases are written by hand, the place is found in each text (the marked occurrence)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from fuzzydsl import chain
from fuzzydsl.errors import FuzzyError

A = """system a {}
input x [0, 1] unit m { lo hi = partition(triangle) }
output y [0, 1] unit m default 0 { lo hi = partition(triangle) }
rules { if x is lo then y is lo  if x is hi then y is hi }
"""
B = A.replace("system a", "system b")


def _with(chain_body: str, *systems: str, before: str = "") -> str:
    return before + "".join(systems or (A, B)) + "chain c {\n" + chain_body + "\n}\n"


# (name, text, the text at the error's place, its occurrence, a piece of the message)
CASES = [
    ("unknown system", _with("    input u -> a.x\n    a.y -> q.x\n    a.y -> output r"),
     "q", 0, "no system 'q'"),
    ("unknown variable", _with("    input u -> a.x\n    a.y -> b.xx\n    b.y -> output r"),
     "xx", 0, "has no input 'xx'"),
    ("output as target", _with("    input u -> a.x, b.x\n    a.y -> b.y\n    b.y -> output r"),
     "b.y", 0, "is an output, not an input"),
    ("input as source", _with("    input u -> a.x\n    a.x -> b.x\n    b.y -> output r"),
     "a.x", 1, "is an input, not an output"),
    ("fed twice", _with("    input u -> a.x, b.x\n    a.y -> b.x\n    b.y -> output r"),
     "b.x", 1, "fed twice"),
    ("fed by nothing", _with("    input u -> a.x\n    b.y -> output r"), "c {", 0,
     "b.x is fed by nothing"),
    ("no output", _with("    input u -> a.x, b.x"), "c {", 0, "has no output"),
    ("unit mismatch", _with("    input u -> a.x\n    a.y -> b.x\n    b.y -> output r",
                            A, B.replace("input x [0, 1] unit m", "input x [0, 1] unit s")),
     "b.x", 0, "unit mismatch: a.y is in m, b.x in s"),
    ("cycle", _with("    a.y -> b.x\n    b.y -> a.x\n    b.y -> output r"),
     "b.y -> a.x", 0, "cycle: a -> b -> a"),
    ("self loop", _with("    a.y -> a.x\n    a.y -> output r", A), "a.y -> a.x", 0,
     "cycle: a -> a"),
    ("two names", _with("    input u -> a.x, b.x\n    a.y -> output u"), "u\n}", 0,
     "'u' names two inputs or outputs"),
    ("two systems one name", _with("    input u -> a.x\n    a.y -> output r", A, A), "a {}", 1,
     "'a' names two systems"),
    ("missing import", _with("    input u -> a.x\n    a.y -> output r", A,
                             before='import "nope.fz" as n\n'), '"nope.fz"', 0,
     'cannot import "nope.fz": no such file'),
    ("variable before system", "input z [0, 1] { lo hi = partition(triangle) }\n" +
     _with("    input u -> a.x\n    a.y -> output r", A), "z", 0, "belongs to no system"),
    ("no chain block", 'import "a.fz" as q\n' + A, "import", 0, "no 'chain' block"),
    ("second chain", _with("    input u -> a.x\n    a.y -> output r", A) +
     "chain d {\n    input u -> a.x\n    a.y -> output r\n}\n", "chain d", 0,
     "a second 'chain' block"),
    ("syntax", _with("    input u -> a.x\n    a.y -> output\n", A), "}", -1, "unexpected '}'; expected a name"),
]


def _place(text: str, at: str, nth: int) -> tuple[int, int]:
    i = text.rindex(at) if nth < 0 else -1
    for _ in range(nth + 1):
        i = text.index(at, i + 1)
    before = text[:i]
    return before.count("\n") + 1, i - (before.rfind("\n") + 1) + 1


@pytest.mark.parametrize("name, text, at, nth, message", CASES, ids=[c[0] for c in CASES])
def test_located(name: str, text: str, at: str, nth: int, message: str, tmp_path: Path) -> None:
    path = tmp_path / "chain.fz"
    path.write_text(text, encoding="utf-8")
    (tmp_path / "a.fz").write_text(A, encoding="utf-8")
    with pytest.raises(FuzzyError) as info:
        chain.load(path)
    err = info.value
    assert message in err.message, err.render()
    assert err.path == str(path)
    assert (err.span.line, err.span.column) == _place(text, at, nth), err.render()
    r = subprocess.run([sys.executable, "-m", "fuzzydsl.cli", "check", str(path)],
                       capture_output=True, text=True)
    assert r.returncode == 1 and "Traceback" not in r.stderr
    first, line, caret = r.stderr.splitlines()[:3]
    assert first.startswith(f"{path}:{err.span.line}:{err.span.column}: ")
    assert caret.strip().startswith("^")


def test_an_error_in_an_imported_file_is_located_there(tmp_path: Path) -> None:
    (tmp_path / "a.fz").write_text(A.replace("lo hi = partition", "lo lo = partition"))
    path = tmp_path / "chain.fz"
    path.write_text('import "a.fz" as a\nchain c {\n    input u -> a.x\n    a.y -> output r\n}\n')
    with pytest.raises(FuzzyError) as info:
        chain.load(path)
    assert info.value.path == str(tmp_path / "a.fz") and info.value.span.line == 2


def test_importing_a_chain_is_refused_at_its_chain(tmp_path: Path) -> None:
    inner = _with("    input u -> a.x\n    a.y -> output r", A)
    (tmp_path / "inner.fz").write_text(inner)
    path = tmp_path / "chain.fz"
    path.write_text('import "inner.fz" as a\nchain c {\n    input u -> a.x\n    a.y -> output r\n}\n')
    with pytest.raises(FuzzyError) as info:
        chain.load(path)
    assert info.value.path == str(tmp_path / "inner.fz")
    assert "it is a chain, not one system" in info.value.message
