"""Which files a folder holds for check/lint/fmt (fuzzydsl/sources.py), against git itself: for
random trees and .gitignore files, the .fz files found are exactly those git does not ignore
(``git ls-files --others --exclude-standard``), less the default excludes."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzzydsl.sources import DEFAULT_EXCLUDES, find_sources

pytestmark = pytest.mark.skipif(shutil.which("git") is None, reason="needs git")

DIRS = ["", "a/", "a/b/", "c/", "c/deep/", "build/", "x/.venv/", "keep/"]
FILES = ["top.fz", "one.fz", "two.tmp.fz", "keep.fz", "notes.txt"]
PATTERNS = ["*.tmp.fz", "a/", "/top.fz", "b/", "deep/", "**/deep/", "c/*.fz", "!c/one.fz",
            "!keep.fz", "*.fz", "one.fz", "a/b/*.fz", "#comment", ""]


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(files=st.sets(st.tuples(st.sampled_from(DIRS), st.sampled_from(FILES)), min_size=1,
                     max_size=14),
       root_ignore=st.lists(st.sampled_from(PATTERNS), max_size=4),
       sub_ignore=st.lists(st.sampled_from(PATTERNS), max_size=3),
       sub=st.sampled_from(["a/", "c/", "keep/"]))
def test_found_files_are_what_git_does_not_ignore(tmp_path_factory: pytest.TempPathFactory,
                                                  files: set[tuple[str, str]],
                                                  root_ignore: list[str], sub_ignore: list[str],
                                                  sub: str) -> None:
    root = tmp_path_factory.mktemp("tree")
    for d, name in files:
        p = root / d / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text("x\n")
    (root / ".gitignore").write_text("\n".join(root_ignore) + "\n")
    if (root / sub).is_dir():
        (root / sub / ".gitignore").write_text("\n".join(sub_ignore) + "\n")
    subprocess.run(["git", "init", "-q", str(root)], check=True)
    listed = subprocess.run(["git", "ls-files", "--others", "--exclude-standard"], cwd=root,
                            check=True, capture_output=True, text=True).stdout.split()
    expected = sorted(f for f in listed if f.endswith(".fz")
                      and not set(Path(f).parts[:-1]) & set(DEFAULT_EXCLUDES))
    found = sorted(Path(f).relative_to(root).as_posix() for f in find_sources([root]))
    assert found == expected
