"""Chain files as text: ``fuzzyc fmt`` and the chain printer on random chains (sections in
random keyword case, imports, statements in random order, comments sprinkled into the chain
block). The formatted text loads to the same chain, keeps every comment, and formatting it
again changes nothing; the printer's text loads back to an equal chain. A single-system file is
formatted exactly as before (fmt.format_text)."""

from __future__ import annotations

import random
import subprocess
import sys
from pathlib import Path

import pytest

from fuzzydsl import chain
from fuzzydsl.chain.fmt import format_chain_text
from fuzzydsl.chain.printer import to_fz
from fuzzydsl.fmt import comments_of, format_text

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
from tests.chain.random_chains import random_chain  # noqa: E402


def _commented(text: str, seed: int) -> str:
    rng = random.Random(seed)
    head, body = text.rsplit("chain c {\n", 1)
    lines = body.splitlines()
    out = []
    for line in lines:
        if rng.random() < 0.3:
            out.append("  # a note above")
        out.append("   " + line.strip() + ("   # at the end" if rng.random() < 0.3 else ""))
    return head + "chain  c  {  # the chain\n" + "\n".join(out) + "\n"


@pytest.mark.parametrize("seed", range(15))
def test_fmt_and_printer_round_trip(seed: int, tmp_path: Path) -> None:
    rc = random_chain(3000 + seed)
    rc.text = _commented(rc.text, seed)
    path = str(rc.write(tmp_path))
    before = chain.loads(rc.text, path, validate=False)
    out = format_chain_text(rc.text, path)
    assert chain.loads(out, path, validate=False) == before
    assert comments_of(out) == comments_of(rc.text)
    assert format_chain_text(out, path) == out
    printed = to_fz(before)
    assert chain.loads(printed, path, validate=False) == before


def test_fuzzyc_fmt_formats_a_chain_and_leaves_systems_as_before(tmp_path: Path) -> None:
    rc = random_chain(4242)
    path = rc.write(tmp_path)
    single = tmp_path / "one.fz"
    text = rc.members[0][1]
    single.write_text(text, encoding="utf-8")
    r = subprocess.run([sys.executable, "-m", "fuzzydsl.cli", "fmt", str(path), str(single)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert path.read_text(encoding="utf-8") == format_chain_text(rc.text, str(path))
    assert single.read_text(encoding="utf-8") == format_text(text, str(single))
    r = subprocess.run([sys.executable, "-m", "fuzzydsl.cli", "fmt", "--check", str(path)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


@pytest.mark.parametrize("name", ["avoid_nav.fz", "two_tuners.fz"])
def test_the_example_chains_are_formatted(name: str) -> None:
    path = ROOT / "examples" / "chains" / name  # one with sections, one of imports only
    text = path.read_text(encoding="utf-8")
    assert format_chain_text(text, str(path)) == text
