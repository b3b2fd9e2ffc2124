"""Without matplotlib, pygls and Pygments the core works, and the commands that need one of them
say in one line which extra to install (no traceback, no "internal error")."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PI = ROOT / "rules" / "fuzzy_pi.fz"
# a meta-path hook that makes the optional modules unimportable, then the CLI
BLOCKED = """
import sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in ("matplotlib", "pygls", "pygments"):
            raise ImportError(f"No module named {name!r} (blocked by the test)")
        return None
sys.meta_path.insert(0, Block())
from fuzzydsl.cli import main
code = main(sys.argv[1:])
assert not [m for m in sys.modules if m.split(".")[0] in ("matplotlib", "pygls", "pygments")]
sys.exit(code)
"""


def fuzzyc(tmp: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", BLOCKED, *args], cwd=tmp, capture_output=True,
                          text=True, timeout=300)


@pytest.mark.parametrize("args", [
    ("check", str(PI)),
    ("lint", str(PI)),
    ("fmt", "--check", str(PI)),
    ("eval", str(PI), "e=0.3", "ed=-0.1", "--firing"),
    ("compile", str(PI), "--target", "c", "-o", "c"),
    ("compile", str(PI), "--target", "lut", "-o", "t.npz", "--grid", "e=11,ed=11"),
    ("convert", str(PI), "pi.fcl"),
    ("simulate", "target_3500_2000_phi0", "--controller", "best"),
], ids=lambda a: " ".join(a[:2]))
def test_the_core_needs_no_extra(tmp_path: Path, args: tuple[str, ...]) -> None:
    done = fuzzyc(tmp_path, *args)
    assert done.returncode == 0, done.stderr


@pytest.mark.parametrize("args, extra", [
    (("plot", str(PI), "-o", "x.png"), "plot"),
    (("simulate", "target_3500_2000_phi0", "--plot", "x.png"), "plot"),
    (("reproduce", "table2", "--plot", "x.png", "--no-progress"), "plot"),
    (("lsp",), "lsp"),
], ids=lambda a: a[0] if isinstance(a, tuple) else a)
def test_a_command_that_needs_an_extra_names_it(tmp_path: Path, args: tuple[str, ...],
                                                extra: str) -> None:
    done = fuzzyc(tmp_path, *args)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and f"pip install 'fuzzydsl[{extra}]'" in lines[0], done.stderr
    assert "Traceback" not in done.stderr and "internal error" not in done.stderr
    assert not (tmp_path / "x.png").exists()


def test_the_lexer_module_names_its_extra(tmp_path: Path) -> None:
    code = BLOCKED.split("from fuzzydsl.cli")[0] + (
        "try:\n    import fuzzydsl.highlight\nexcept ImportError as e:\n    print(e)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert "pip install 'fuzzydsl[highlight]'" in done.stdout, done.stdout + done.stderr
