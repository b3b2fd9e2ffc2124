"""The documentation tells the truth: the tutorial's blocks run as written and print what the page
shows, the site's pages exist, and the API reference names modules that import. (The site itself
is built with ``mkdocs build --strict`` in ``.ci/run``.)"""

from __future__ import annotations

import importlib
import io
import os
import re
import shlex
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest

from fuzzydsl.cli import main

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
BLOCK = re.compile(r"(?:<!-- (?P<marker>file: (?P<file>\S+)|run) -->\n)?```(?P<lang>\w*)\n"
                   r"(?P<body>.*?)\n```", re.S)


def blocks(page: Path) -> list[tuple[str, str | None, bool, str]]:
    """(language, file name, run marker, body) of each fenced block, in order."""
    return [(m["lang"], m["file"], m["marker"] == "run", m["body"])
            for m in BLOCK.finditer(page.read_text(encoding="utf-8"))]


def fuzzyc(argv: list[str]) -> tuple[int, str]:
    out = io.StringIO()
    with redirect_stdout(out), redirect_stderr(out):
        try:
            status = main(argv)
        except SystemExit as exc:
            status = int(exc.code or 0)
    return status, out.getvalue()


def console(body: str) -> list[tuple[str, list[str]]]:
    steps: list[tuple[str, list[str]]] = []
    for line in body.splitlines():
        if line.startswith("$ "):
            steps.append((line[2:], []))
        elif steps:
            steps[-1][1].append(line)
    return steps


def test_the_tutorial_runs_as_written(tmp_path: Path) -> None:
    page = DOCS / "tutorial.md"
    found = blocks(page)
    kinds = {lang for lang, *_ in found}
    assert {"fz", "console", "python"} <= kinds
    old = os.getcwd()
    os.chdir(tmp_path)
    try:
        ran = 0
        for lang, name, run, body in found:
            if lang == "fz":
                assert name, "every .fz block of the tutorial names its file"
                Path(name).write_text(body + "\n", encoding="utf-8")
            elif lang == "console":
                for command, expected in console(body):
                    words = shlex.split(command)
                    assert words[0] == "fuzzyc", command
                    status, out = fuzzyc(words[1:])
                    lines = [line.rstrip() for line in out.splitlines()]
                    for want in expected:
                        assert want.rstrip() in lines, f"{command!r} did not print {want!r}:\n{out}"
                    # what the page shows failing is a lint finding; everything else succeeds
                    assert status in (0, 1), (command, status, out)
                    ran += 1
            elif lang == "python":
                assert run, "python blocks of the tutorial are marked <!-- run -->"
                exec(compile(body, str(page), "exec"), {})
                ran += 1
        assert ran >= 10
    finally:
        os.chdir(old)


def test_the_last_rule_base_of_the_tutorial_is_clean(tmp_path: Path) -> None:
    last = [body for lang, _, _, body in blocks(DOCS / "tutorial.md") if lang == "fz"][-1]
    f = tmp_path / "heater.fz"
    f.write_text(last + "\n")
    assert fuzzyc(["lint", str(f)])[0] == 0
    assert fuzzyc(["fmt", "--check", str(f)])[0] == 0


def test_every_page_of_the_site_exists_and_the_api_modules_import() -> None:
    config = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    pages = re.findall(r":\s*(\S+\.md)\s*$", config, re.M)
    assert {"index.md", "language.md", "lint-rules.md", "tutorial.md", "architecture.md",
            "api.md", "commands.md"} <= set(pages)
    for page in pages:
        assert (DOCS / page).is_file(), page
    modules = re.findall(r"^::: (\S+)", (DOCS / "api.md").read_text(), re.M)
    assert "fuzzydsl" in modules and len(modules) >= 6
    for name in modules:  # a module, or an object in one
        parts = name.split(".")
        for k in range(len(parts), 0, -1):
            try:
                obj = importlib.import_module(".".join(parts[:k]))
            except ModuleNotFoundError:
                continue
            for attr in parts[k:]:
                obj = getattr(obj, attr)
            break
        else:
            pytest.fail(f"{name} does not import")


@pytest.mark.parametrize("name", ["CHANGELOG.md", "CONTRIBUTING.md"])
def test_changelog_and_contributing_exist(name: str) -> None:
    text = (ROOT / name).read_text(encoding="utf-8")
    assert text.startswith("# ") and len(text) > 400


def test_language_page_states_what_the_issue_asked() -> None:
    text = (DOCS / "language.md").read_text(encoding="utf-8")
    assert "required" in text and "out_of_range error {" in text and "shoulders = false" in text
    assert "case-sensitive" in text
    for snippet in re.findall(r"```fz\n(.*?)\n```", text, re.S):  # complete examples parse
        import fuzzydsl
        from fuzzydsl import chain

        if chain.is_chain_text(snippet):  # a chain: its imports relative to docs/
            chain.loads(snippet, str(DOCS / "language.md"))
            continue
        fuzzydsl.loads(snippet)


def test_the_commands_page_covers_every_command_and_the_exit_rule() -> None:
    from fuzzydsl.cli import build_parser

    text = (DOCS / "commands.md").read_text(encoding="utf-8")
    headings = re.findall(r"^## (.*)$", text, re.M)
    _, found, _ = build_parser()
    for name in found:
        assert any(f"fuzzyc {name}" in h for h in headings), name
    rows = dict(re.findall(r"^\| ([012]) \| (.*) \|$", text, re.M))
    assert rows["0"].startswith("clean") and rows["1"].startswith("findings")
    assert rows["2"].startswith("a usage error")
