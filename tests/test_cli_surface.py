"""One command set (issue 13, items 7, 8): the exit-code rule, -o, --json, NAME=VALUE lists,
folders, fmt --diff, plurals, progress on a terminal only, the fmt pre-commit hook."""

from __future__ import annotations

import csv
import io
import json
import os
import pty
import subprocess
import sys
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fuzzydsl
from fuzzydsl.cli import build_parser, main
from fuzzydsl.commands._common import gather_lists, name_values

ROOT = Path(__file__).resolve().parents[1]
PI = ROOT / "rules" / "fuzzy_pi.fz"
SCENARIO = next((ROOT / "examples" / "scenarios").glob("*.toml"))
BROKEN = "system s {\n}\ninput e [-1, 1 {\n}\n"  # a parse error at 3:16
ONE_INPUT = """system heater {
}
input t [0, 40] unit degC {
    cold warm hot = partition(triangle)
}
output p [0, 100] unit percent default 50 {
    low mid high = partition(triangle)
}
rules {
    if t is cold then p is high
    if t is warm then p is mid
    if t is hot then p is low
}
"""


def run(*argv: object) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        try:
            status = main([str(a) for a in argv])
        except SystemExit as exc:  # argparse's usage errors
            status = int(exc.code or 0)
    return status, out.getvalue(), err.getvalue()


# --- 7: one exit-code rule -----------------------------------------------------------------------


def _cases(tmp: Path) -> dict[str, dict[str, list[object] | None]]:
    """Per command: argv for a parse error (a bad file), a missing file, a bad flag."""
    bad = tmp / "bad.fz"
    bad.write_text(BROKEN)
    bad_toml = tmp / "bad.toml"
    bad_toml.write_text('[target]\nx = 1000.0\ny = "a"\nphi = 0.0\n')
    nope = tmp / "nope.fz"
    out = tmp / "out"
    return {
        "check": {"bad": [bad], "missing": [nope], "flag": ["--nope", PI]},
        "lint": {"bad": [bad], "missing": [nope], "flag": ["--nope", PI]},
        "fmt": {"bad": ["--check", bad], "missing": [nope], "flag": ["--nope", PI]},
        "eval": {"bad": [bad, "e=0"], "missing": [nope, "e=0"], "flag": [PI, "--nope"]},
        "compile": {"bad": [bad, "--target", "lut", "-o", f"{out}.npz"],
                    "missing": [nope, "--target", "lut", "-o", f"{out}.npz"],
                    "flag": [PI, "--target", "lut", "-o", f"{out}.npz", "--nope"]},
        "convert": {"bad": [bad, f"{out}.fis"], "missing": [nope, f"{out}.fis"],
                    "flag": [PI, f"{out}.fis", "--nope"]},
        "plot": {"bad": [bad, "-o", f"{out}.png"], "missing": [nope, "-o", f"{out}.png"],
                 "flag": [PI, "-o", f"{out}.png", "--nope"]},
        "simulate": {"bad": [bad_toml], "missing": [tmp / "nope.toml"],
                     "flag": [SCENARIO, "--nope"]},
        "reproduce": {"bad": None, "missing": ["table2", "--scenarios", tmp / "none",
                                               "--no-progress"],
                      "flag": ["table2", "--nope"]},
        "lsp": {"bad": None, "missing": None, "flag": ["--nope"]},
        "demo": {"bad": None, "missing": None, "flag": ["--nope"]},
        "sweep": {"bad": [bad_toml], "missing": [tmp / "nope.toml"], "flag": [bad_toml, "--nope"]},
        "tune": {"bad": [bad_toml], "missing": [tmp / "nope.toml"], "flag": [bad_toml, "--nope"]},
        # serve opens a broken file on purpose (it is an editor): no "bad" case
        "serve": {"bad": None, "missing": [nope, "--no-browser"], "flag": ["--nope"]},
    }


def test_every_command_follows_the_one_exit_code_rule(tmp_path: Path) -> None:
    cases = _cases(tmp_path)
    _, found, _ = build_parser()
    assert set(found) == set(cases), "a new command needs its row here"
    expected = {"bad": 1, "missing": 2, "flag": 2}
    for command, rows in cases.items():
        for what, argv in rows.items():
            if argv is None:  # the command reads no .fz file
                continue
            status, out, err = run(command, *argv)
            assert status == expected[what], (command, what, status, err)
            assert "Traceback" not in err
            if what == "flag":
                assert "unrecognized arguments: --nope" in err
    assert not list(tmp_path.glob("out*")), "a failed command wrote output"


def test_parse_errors_print_place_line_and_caret_in_every_file_command(tmp_path: Path) -> None:
    cases = _cases(tmp_path)
    for command in ("check", "eval", "compile", "convert", "plot", "fmt"):
        _, _, err = run(command, *cases[command]["bad"])  # type: ignore[misc]
        assert f"{tmp_path / 'bad.fz'}:3:16:" in err and "^" in err, (command, err)


def test_the_rule_is_documented_in_help_and_readme() -> None:
    parser, _, subparsers = build_parser()
    text = parser.format_help()
    assert "exit status (every command):" in text
    for line in ("0  clean", "1  findings", "2  usage error"):
        assert line in text
    assert all("exit status (every command):" in p.format_help() for p in subparsers.values())
    readme = (ROOT / "README.md").read_text()
    assert "exit-status rule" in readme and "**2** a usage error" in readme


# --- 8: flags ------------------------------------------------------------------------------------


def _options(parser: object) -> dict[str, object]:
    return {s: a for a in parser._actions for s in a.option_strings}  # type: ignore[attr-defined]


def test_dash_o_is_the_output_path_everywhere_and_json_is_everywhere() -> None:
    _, _, subparsers = build_parser()
    for name, p in subparsers.items():
        opts = _options(p)
        if "-o" in opts:
            assert opts["-o"] is opts.get("--output"), name  # type: ignore[comparison-overlap]
            assert opts["-o"].dest == "output", name  # type: ignore[attr-defined]
    for name in ("check", "lint", "compile", "convert", "fmt", "eval", "simulate", "reproduce"):
        assert "--json" in _options(subparsers[name]), name
    assert "-o" in _options(subparsers["plot"]) and "--variables" in _options(subparsers["plot"])
    lint = _options(subparsers["lint"])
    assert lint["--output-format"] is lint["--format"]


def test_check_json_and_folders(tmp_path: Path) -> None:
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "a.fz").write_text(ONE_INPUT)
    (tmp_path / "b.fz").write_text(BROKEN)
    status, out, _ = run("check", "--json", tmp_path)
    assert status == 1
    doc = {Path(d["path"]).name: d for d in json.loads(out)}
    assert doc["a.fz"]["ok"] and doc["a.fz"]["inputs"] == ["t"] and doc["a.fz"]["rules"] == 3
    assert not doc["b.fz"]["ok"] and doc["b.fz"]["error"]["line"] == 3
    status, out, _ = run("check", tmp_path / "sub")
    assert status == 0 and "a.fz: system heater" in out


def test_eval_csv_json_is_the_csv_as_json(tmp_path: Path) -> None:
    rng = np.random.default_rng(7)
    pts = [(float(a), float(b)) for a, b in rng.uniform(-1, 1, size=(20, 2))]
    table = tmp_path / "in.csv"
    table.write_text("e,ed\n" + "".join(f"{a!r},{b!r}\n" for a, b in pts))
    status, out_csv, _ = run("eval", PI, "--csv", table, "--keep-inputs")
    status2, out_json, _ = run("eval", PI, "--csv", table, "--keep-inputs", "--json")
    assert status == status2 == 0
    rows = json.loads(out_json)
    csv_rows = list(csv.DictReader(io.StringIO(out_csv)))
    assert len(rows) == len(csv_rows) == 20
    system = fuzzydsl.load(PI)
    batch = system.evaluate({"e": np.array([a for a, _ in pts]), "ed": np.array([b for _, b in pts])})
    for k, (row, crow, (a, b)) in enumerate(zip(rows, csv_rows, pts)):
        assert row["e"] == a and row["ed"] == b
        assert {name: float(v) for name, v in crow.items()} == row
        assert row["dKp"] == batch["dKp"][k] and row["dKi"] == batch["dKi"][k]
        scalar = system.evaluate({"e": a, "ed": b})  # one point: the same up to rounding
        assert row["dKp"] == pytest.approx(scalar["dKp"], abs=1e-12)


NAMES = st.from_regex(r"[a-z][a-z0-9_]{0,5}", fullmatch=True)
VALUES = st.floats(-10, 10, allow_nan=False).map(lambda v: f"{v:g}")


@settings(max_examples=80, deadline=None)
@given(st.dictionaries(NAMES, VALUES, min_size=1, max_size=5), st.data())
def test_name_value_lists_have_one_meaning_in_every_spelling(pairs: dict[str, str],
                                                             data: st.DataObject) -> None:
    items = [f"{k}={v}" for k, v in pairs.items()]
    spellings = [
        ["--point", ",".join(items)],
        ["--point", *items],
        [w for it in items for w in ("--point", it)],
    ]
    cut = data.draw(st.integers(1, len(items)))
    spellings.append(["--point", ",".join(items[:cut]), *items[cut:]])
    for words in spellings:
        rewritten = gather_lists([*words, "FILE.fz", "-o", "x.png"], ["--point"])
        assert rewritten[-3:] == ["FILE.fz", "-o", "x.png"]  # the positional is not swallowed
        values = [rewritten[i + 1] for i, w in enumerate(rewritten) if w == "--point"]
        assert name_values(values, "--point") == pairs


def test_plot_point_does_not_swallow_the_file(tmp_path: Path) -> None:
    out = tmp_path / "p.svg"
    status, stdout, err = run("plot", "--point", "e=0.3", "ed=0", PI, "-o", out, "--kind", "rules")
    assert status == 0, err
    assert "At the point e = 0.3, ed = 0" in out.read_text()


def test_the_same_points_in_every_command_spelling() -> None:
    a = run("eval", PI, "e=0.3", "ed=-0.1", "--json")
    b = run("eval", PI, "e=0.3,ed=-0.1", "--json")
    assert a == b and a[0] == 0


def test_fmt_diff_exits_0_unless_check(tmp_path: Path) -> None:
    f = tmp_path / "a.fz"
    f.write_text(ONE_INPUT.replace("    cold", "  cold"))
    assert run("fmt", "--diff", f)[0] == 0
    assert run("fmt", "--diff", "--check", f)[0] == 1
    status, out, _ = run("fmt", "--json", f)
    assert status == 0 and json.loads(out) == [{"path": str(f), "changed": True, "error": None}]
    assert f.read_text().startswith("system heater")  # --json changed nothing
    assert "  cold" in f.read_text()


def test_counts_are_singular_for_one() -> None:
    s = fuzzydsl.loads(ONE_INPUT).summary()
    assert "1 input (t), 1 output (p), 3 rules" in s
    one_rule = ONE_INPUT.replace("    if t is warm then p is mid\n    if t is hot then p is low\n", "")
    assert "1 rule" in fuzzydsl.loads(one_rule).summary()
    assert "1 rules" not in fuzzydsl.loads(one_rule).summary()


def test_compile_and_convert_json(tmp_path: Path) -> None:
    status, out, _ = run("compile", PI, "--target", "lut", "-o", tmp_path / "t.npz",
                         "--grid", "e=21", "ed=15", "--json")
    doc = json.loads(out)
    assert status == 0 and doc["grid"] == {"e": 21, "ed": 15}
    table = fuzzydsl.load_lut(tmp_path / "t.npz")
    assert list(doc["max_error"].values()) == [float(e) for e in table.max_error]
    status, out, _ = run("convert", PI, tmp_path / "x.fll", "--json")
    doc = json.loads(out)
    assert status == 0 and doc["written"] and (tmp_path / "x.fll").exists()


# --- 10: progress on a terminal only -------------------------------------------------------------


def _fuzzyc(args: list[str], tty: bool) -> tuple[int, str, bytes]:
    env = {**os.environ, "COLUMNS": "100"}
    env.pop("FUZZYC_NO_PROGRESS", None)
    cmd = [sys.executable, "-m", "fuzzydsl.cli", *args]
    if not tty:
        r = subprocess.run(cmd, capture_output=True, env=env, cwd=ROOT)
        return r.returncode, r.stdout.decode(), r.stderr
    master, slave = pty.openpty()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=slave, env=env, cwd=ROOT)
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 4096)
        except OSError:  # the child closed its end
            break
        if not data:
            break
        chunks.append(data)
    out = proc.stdout.read().decode() if proc.stdout else ""
    proc.wait()
    os.close(master)
    return proc.returncode, out, b"".join(chunks)


def test_progress_shows_on_a_terminal_and_stays_quiet_when_piped(tmp_path: Path) -> None:
    args = ["compile", str(PI), "--target", "lut", "-o", str(tmp_path / "t.npz"),
            "--max-error", "2%"]
    status, out, err = _fuzzyc(args, tty=True)
    assert status == 0 and "wrote" in out
    assert b"sampling the lookup table of fuzzy_pi" in err and b"refining: fuzzy_pi: grid" in err
    assert b"\r" in err  # redrawn in place
    status, out_piped, err_piped = _fuzzyc(args, tty=False)
    assert status == 0 and err_piped == b"" and out_piped == out


def test_progress_helper_draws_only_when_enabled() -> None:
    from fuzzydsl.progress import Progress

    buf = io.StringIO()  # not a terminal
    p = Progress(buf)
    p.step(1, 3, "x")
    with p.stage("work"):
        p.note("n")
    assert buf.getvalue() == ""
    p = Progress(buf, enabled=True)
    p.step(1, 2, "first")
    p.step(2, 2, "second")
    assert "[############............] 1/2 first" in buf.getvalue()
    assert buf.getvalue().endswith("\r")  # cleared at the end


# --- 9: the fmt pre-commit hook, without the heavy dependencies ----------------------------------


def test_fmt_hook_beside_the_lint_hook_and_core_commands_skip_matplotlib() -> None:
    hooks: dict[str, dict[str, str]] = {}
    for line in (ROOT / ".pre-commit-hooks.yaml").read_text().splitlines():
        if line.startswith("- id:"):
            current = hooks.setdefault(line.split(":", 1)[1].strip(), {})
        elif line.startswith("  ") and ":" in line and hooks:
            key, value = line.strip().split(":", 1)
            current[key] = value.strip()
    assert hooks["fuzzyc-fmt"]["entry"] == "fuzzyc fmt" and "fuzzyc-lint" in hooks
    assert hooks["fuzzyc-fmt"]["language"] == "python"  # installs the core package, no extras
    code = ("import sys\n"
            "class Block:\n"
            "    def find_spec(self, name, path=None, target=None):\n"
            "        if name.split('.')[0] in ('matplotlib', 'pygls', 'pygments'):\n"
            "            raise ImportError('blocked: ' + name)\n"
            "sys.meta_path.insert(0, Block())\n"
            "from fuzzydsl.cli import main\n"
            "codes = [main(['fmt', '--check', 'rules/']), main(['lint', 'rules/']),\n"
            "         main(['check', '-q', 'rules/'])]\n"
            "sys.exit(max(codes))\n")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
