"""fuzzyc lsp, spoken to over stdio by a real (minimal) JSON-RPC client, on the paper's rule files."""

from __future__ import annotations

import json
import os
import queue
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("pygls")

from fuzzydsl import loads  # noqa: E402
from fuzzydsl.fmt import format_text  # noqa: E402
from fuzzydsl.lsp.analysis import LineIndex  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
RULES = ROOT / "rules"


class Client:
    """Content-Length framed JSON-RPC over the server's stdin/stdout."""

    def __init__(self) -> None:
        env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "fuzzydsl.cli", "lsp", "--debounce", "0.05"], cwd=ROOT, env=env,
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        self.next_id = 0
        self.responses: dict[int, queue.Queue] = {}
        self.notifications: queue.Queue = queue.Queue()
        self.diagnostics: dict[str, list[dict]] = {}
        self.lock = threading.Lock()
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _send(self, message: dict) -> None:
        body = json.dumps(message).encode("utf-8")
        assert self.proc.stdin is not None
        self.proc.stdin.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
        self.proc.stdin.flush()

    def _read(self) -> None:
        out = self.proc.stdout
        assert out is not None
        while True:
            headers = {}
            while True:
                line = out.readline()
                if not line:
                    return
                line = line.strip()
                if not line:
                    break
                key, _, value = line.decode("ascii").partition(":")
                headers[key.strip().lower()] = value.strip()
            body = out.read(int(headers["content-length"]))
            msg = json.loads(body)
            if "id" in msg and "method" not in msg:
                self.responses.setdefault(msg["id"], queue.Queue()).put(msg)
            elif "id" in msg:  # a request from the server: accept it
                self._send({"jsonrpc": "2.0", "id": msg["id"], "result": None})
            else:
                if msg["method"] == "textDocument/publishDiagnostics":
                    with self.lock:
                        self.diagnostics[msg["params"]["uri"]] = msg["params"]["diagnostics"]
                self.notifications.put(msg)

    def request(self, method: str, params: Any, timeout: float = 20) -> Any:
        self.next_id += 1
        rid = self.next_id
        box = self.responses.setdefault(rid, queue.Queue())
        self._send({"jsonrpc": "2.0", "id": rid, "method": method, "params": params})
        msg = box.get(timeout=timeout)
        if "error" in msg:
            raise RuntimeError(msg["error"]["message"])
        return msg["result"]

    def notify(self, method: str, params: Any) -> None:
        self._send({"jsonrpc": "2.0", "method": method, "params": params})

    def wait_diagnostics(self, uri: str, check=lambda d: True, timeout: float = 20) -> list[dict]:
        deadline = time.time() + timeout
        while time.time() < deadline:
            with self.lock:
                d = self.diagnostics.get(uri)
            if d is not None and check(d):
                return d
            time.sleep(0.02)
        raise AssertionError(f"no matching diagnostics for {uri}: {self.diagnostics.get(uri)}")

    # -- documents --

    def open(self, name: str, text: str) -> str:
        uri = (ROOT / "tests" / f"_lsp_{name}").as_uri()  # never written: the text lives in the editor
        with self.lock:
            self.diagnostics.pop(uri, None)
        self.notify("textDocument/didOpen", {"textDocument": {
            "uri": uri, "languageId": "fz", "version": 1, "text": text}})
        return uri

    def change(self, uri: str, version: int, text: str) -> None:
        with self.lock:
            self.diagnostics.pop(uri, None)
        self.notify("textDocument/didChange", {"textDocument": {"uri": uri, "version": version},
                                               "contentChanges": [{"text": text}]})


@pytest.fixture(scope="module")
def client():
    c = Client()
    result = c.request("initialize", {"processId": os.getpid(), "rootUri": ROOT.as_uri(),
                                      "capabilities": {}})
    c.capabilities = result["capabilities"]
    c.server_info = result.get("serverInfo", {})
    c.notify("initialized", {})
    yield c
    if c.proc.poll() is None:
        c.proc.kill()
        c.proc.wait()


def pos(text: str, needle: str, nth: int = 0, into: int = 0) -> dict:
    """The LSP position of the nth occurrence of needle (+ into characters)."""
    at = -1
    for _ in range(nth + 1):
        at = text.index(needle, at + 1)
    line, col = LineIndex(text).position(at + into)
    return {"line": line, "character": col}


def line_of(text: str, needle: str) -> int:
    return text[: text.index(needle)].count("\n")


def apply(text: str, edits: list[dict]) -> str:
    idx = LineIndex(text)
    spans = []
    for e in edits:
        r = e["range"]
        spans.append((idx.offset(r["start"]["line"], r["start"]["character"]),
                      idx.offset(r["end"]["line"], r["end"]["character"]), e["newText"]))
    for start, end, new in sorted(spans, reverse=True):
        text = text[:start] + new + text[end:]
    return text


FUZZY_PI = (RULES / "fuzzy_pi.fz").read_text(encoding="utf-8")
AVOIDANCE = (RULES / "avoidance.fz").read_text(encoding="utf-8")
ANGULAR = (RULES / "angular_pi.fz").read_text(encoding="utf-8")


# --- the conversation -------------------------------------------------------------------------


def test_initialize_announces_the_features(client: Client) -> None:
    caps = client.capabilities
    for key in ("hoverProvider", "completionProvider", "definitionProvider", "referencesProvider",
                "renameProvider", "documentFormattingProvider", "codeActionProvider",
                "documentSymbolProvider"):
        assert caps.get(key), key
    assert client.server_info.get("name") == "fuzzyc-lsp"


def test_diagnostics_follow_the_text_while_typing(client: Client) -> None:
    uri = client.open("pi.fz", FUZZY_PI)
    assert client.wait_diagnostics(uri) == []  # Table 1 is complete and consistent
    row = "        NM      PB/NB   PB/NB   PM/NM   PS/NS   PS/NS   Z/Z     NS/Z\n"
    broken = FUZZY_PI.replace(row, "        NM      PB/NB   PB/\n", 1)  # typing, half-way
    client.change(uri, 2, broken)
    diags = client.wait_diagnostics(uri, lambda d: len(d) > 0)
    assert diags[0]["severity"] == 1 and "unexpected" in diags[0]["message"]
    assert diags[0]["range"]["start"]["line"] == line_of(broken, "        NM      PB/NB   PB/")
    client.change(uri, 3, FUZZY_PI)
    assert client.wait_diagnostics(uri) == []


def test_lint_findings_arrive_as_warnings_and_errors(client: Client) -> None:
    pytest.importorskip("fuzzydsl.lint")
    text = FUZZY_PI.replace("output dKp [-0.3, 0.3] default 0 {", "output dKp [-0.3, 0.3] {")
    uri = client.open("nodefault.fz", text)
    diags = client.wait_diagnostics(uri, lambda d: len(d) > 0)
    fz505 = [d for d in diags if d["code"] == "FZ505"]
    assert fz505 and fz505[0]["severity"] == 2
    assert fz505[0]["range"]["start"] == pos(text, "dKp [")


def test_hover_on_a_variable_and_on_terms(client: Client) -> None:
    uri = client.open("hover_pi.fz", FUZZY_PI)
    h = client.request("textDocument/hover", {"textDocument": {"uri": uri},
                                              "position": pos(FUZZY_PI, "table e \\ ed", into=6)})
    value = h["contents"]["value"]
    assert "**input** `e` [-1, 1]" in value and "`NB`, `NM`, `NS`, `Z`, `PS`, `PM`, `PB`" in value
    # PB of dKp in the first cell of row NB: the output's term, from its partition
    cell = pos(FUZZY_PI, "NB      PB/NB", into=8)
    value = client.request("textDocument/hover", {"textDocument": {"uri": uri},
                                                  "position": cell})["contents"]["value"]
    assert "**term** `PB` of output `dKp`" in value
    assert "`trapezoid(0.2, 0.3, 0.3, 0.3)`" in value and "partition(triangle)" in value
    uri2 = client.open("hover_av.fz", AVOIDANCE)
    at = pos(AVOIDANCE, "if IR1 is Close", into=10)
    value = client.request("textDocument/hover", {"textDocument": {"uri": uri2},
                                                  "position": at})["contents"]["value"]
    assert "**term** `Close` of input `IR1` V" in value
    assert "`trapezoid(0.9, 1.3, 3.1, 3.1)`" in value and "used " in value
    assert client.request("textDocument/hover", {"textDocument": {"uri": uri2},
                                                 "position": {"line": 0, "character": 3}}) is None


def _labels(result: Any) -> list[str]:
    items = result["items"] if isinstance(result, dict) else result
    return [i["label"] for i in items]


def test_completion_in_context(client: Client) -> None:
    head = AVOIDANCE[: AVOIDANCE.index("rules {")] + "rules {\n    "
    cases = [
        ("if ", {"IR1", "IR2", "IR3", "IR8", "IR9", "Vxob"}, {"is", "then"}),  # rules may test outputs
        ("if IR1 is ", {"Far", "Middle", "Close", "very", "not"}, {"IR2", "Zero"}),
        ("if IR1 is Far and ", {"IR2", "IR9"}, {"Far"}),
        ("if IR1 is Far then ", {"Vxob", "Vyob", "Omegaob"}, {"IR1"}),
        # a consequent's hedges modify the rule's degree ('any' is no consequent hedge)
        ("if IR1 is Far then Vyob is ", {"BackwardBig", "Zero", "ForwardBig", "very"},
         {"Far", "any"}),
        ("if IR1 is Far then Vxob is Zero, ", {"Vyob", "Omegaob"}, {"IR1"}),
    ]
    for i, (typed, want, unwanted) in enumerate(cases):
        text = head + typed + "\n}\n"
        uri = client.open(f"complete{i}.fz", text)
        line, col = LineIndex(text).position(len(head) + len(typed))
        got = set(_labels(client.request("textDocument/completion", {
            "textDocument": {"uri": uri}, "position": {"line": line, "character": col}})))
        assert want <= got, (typed, got)
        assert not (unwanted & got), (typed, got)


def test_completion_in_a_table_cell(client: Client) -> None:
    text = FUZZY_PI.replace("        PB      Z/Z     Z/Z     NM/PS", "        PB      Z/", 1)
    uri = client.open("complete_table.fz", text)
    typed = "        PB      Z/"
    got = _labels(client.request("textDocument/completion", {
        "textDocument": {"uri": uri}, "position": pos(text, typed, into=len(typed))}))
    assert {"NB", "Z", "PB", "-"} <= set(got)


def test_go_to_definition_from_rules_and_table_cells(client: Client) -> None:
    uri = client.open("def_av.fz", AVOIDANCE)
    loc = client.request("textDocument/definition", {
        "textDocument": {"uri": uri}, "position": pos(AVOIDANCE, "if IR1 is Close", into=11)})
    assert loc["range"]["start"] == pos(AVOIDANCE, "Close  = trapezoid")  # IR1's Close: the first
    uri2 = client.open("def_ang.fz", ANGULAR)
    # the KiW slot of a cell → KiW's partition line
    loc = client.request("textDocument/definition", {
        "textDocument": {"uri": uri2}, "position": pos(ANGULAR, "PB/NS", into=3)})
    kiw_line = line_of(ANGULAR, "output KiW") + 1
    assert loc["range"]["start"]["line"] == kiw_line
    # the 'when' term → d's partition
    loc = client.request("textDocument/definition", {
        "textDocument": {"uri": uri2}, "position": pos(ANGULAR, "when d is VB", into=10)})
    assert loc["range"]["start"] == pos(ANGULAR, "VS M VB", into=5)


def test_find_references(client: Client) -> None:
    uri = client.open("refs_av.fz", AVOIDANCE)
    refs = client.request("textDocument/references", {
        "textDocument": {"uri": uri}, "position": pos(AVOIDANCE, "if IR1 is Close", into=3),
        "context": {"includeDeclaration": True}})
    n_rules = AVOIDANCE.count("IR1 is")
    assert len(refs) == n_rules + 1


def test_rename_a_term_everywhere(client: Client) -> None:
    uri = client.open("rename_pi.fz", FUZZY_PI)
    at = pos(FUZZY_PI, "NB      PB/NB", into=8)  # PB of dKp in a cell
    prep = client.request("textDocument/prepareRename", {"textDocument": {"uri": uri}, "position": at})
    assert prep["placeholder"] == "PB"
    edit = client.request("textDocument/rename", {"textDocument": {"uri": uri}, "position": at,
                                                  "newName": "PosBig"})
    new = apply(FUZZY_PI, edit["changes"][uri])
    before, after = loads(FUZZY_PI), loads(new)
    assert after.output("dKp").term_names == ("NB", "NM", "NS", "Z", "PS", "PM", "PosBig")
    assert after.input("e").term_names == before.input("e").term_names  # other PBs untouched
    assert after.output("dKi").term_names == before.output("dKi").term_names
    old = sorted((r.cell.row, r.cell.column, c.term) for r in before.rules for c in r.consequents
                 if c.variable == "dKp")
    renamed = sorted((r.cell.row, r.cell.column, "PB" if c.term == "PosBig" else c.term)
                     for r in after.rules for c in r.consequents if c.variable == "dKp")
    assert old == renamed and any(c.term == "PosBig" for r in after.rules for c in r.consequents)


def test_rename_a_row_label_and_header_term(client: Client) -> None:
    uri = client.open("rename_e.fz", FUZZY_PI)
    at = pos(FUZZY_PI, "        Z       PM/NM", into=8)  # row label Z of e
    edit = client.request("textDocument/rename", {"textDocument": {"uri": uri}, "position": at,
                                                  "newName": "ZE"})
    after = loads(apply(FUZZY_PI, edit["changes"][uri]))
    assert after.input("e").term_names == ("NB", "NM", "NS", "ZE", "PS", "PM", "PB")
    assert after.input("ed").term_names[3] == "Z"
    assert {r.cell.row for r in after.rules} >= {"ZE"} and "Z" not in {r.cell.row for r in after.rules}


def test_rename_refuses_a_clash_or_a_keyword(client: Client) -> None:
    uri = client.open("rename_bad.fz", FUZZY_PI)
    at = pos(FUZZY_PI, "NB      PB/NB", into=8)
    for bad in ("NB", "then", "2x"):
        with pytest.raises(RuntimeError):
            client.request("textDocument/rename", {"textDocument": {"uri": uri}, "position": at,
                                                   "newName": bad})


def test_document_formatting_uses_fmt(client: Client) -> None:
    messy = "system s {and=min} # keep\ninput x [0,1] {lo=ramp(1,0)\nhi = ramp(0, 1)}\noutput y [0,1] default 0 {a=ramp(0,1)}\nrules { if x is lo then y is a }\n"
    uri = client.open("format.fz", messy)
    edits = client.request("textDocument/formatting", {"textDocument": {"uri": uri},
                                                       "options": {"tabSize": 4, "insertSpaces": True}})
    assert apply(messy, edits) == format_text(messy)
    uri2 = client.open("format_pi.fz", FUZZY_PI)
    assert client.request("textDocument/formatting", {"textDocument": {"uri": uri2},
                                                      "options": {"tabSize": 4, "insertSpaces": True}}) == []


def _actions(client: Client, uri: str, text: str, at: dict) -> list[dict]:
    return client.request("textDocument/codeAction", {
        "textDocument": {"uri": uri}, "range": {"start": at, "end": at},
        "context": {"diagnostics": []}})


def test_code_action_adds_a_default(client: Client) -> None:
    pytest.importorskip("fuzzydsl.lint")
    text = FUZZY_PI.replace("output dKi [-0.06, 0.06] default 0 {", "output dKi [-0.06, 0.06] {")
    uri = client.open("fix_default.fz", text)
    actions = _actions(client, uri, text, pos(text, "dKi [", into=1))
    fix = next(a for a in actions if a["title"].startswith("Add 'default"))
    assert fix["title"] == "Add 'default 0' to output 'dKi'" and fix["kind"] == "quickfix"
    fixed = apply(text, fix["edit"]["changes"][uri])
    assert "output dKi [-0.06, 0.06] default 0 {" in fixed and loads(fixed) == loads(FUZZY_PI)


def test_code_action_adds_a_missing_table_row_and_column(client: Client) -> None:
    pytest.importorskip("fuzzydsl.lint")
    row_z = "        Z       PM/NM   PM/NM   PS/NS   Z/Z     NS/PS   NM/PM   NM/PM\n"
    text = FUZZY_PI.replace(row_z, "")
    uri = client.open("fix_row.fz", text)
    diags = client.wait_diagnostics(uri, lambda d: any(x["code"] == "FZ212" for x in d))
    d = next(x for x in diags if x["code"] == "FZ212")
    actions = _actions(client, uri, text, d["range"]["start"])
    fix = next(a for a in actions if a["title"].startswith("Add the row"))
    fixed = loads(apply(text, fix["edit"]["changes"][uri]))
    rows = [r.term.value for r in fixed.tables[0].rows]
    assert rows[-1] == "Z" and all(c.empty for c in fixed.tables[0].rows[-1].cells)
    # a column: drop ed's Z from the header and every row
    lines = FUZZY_PI.splitlines(keepends=True)
    start = next(i for i, l in enumerate(lines) if l.startswith("                NB      NM"))
    for i in range(start, start + 8):
        parts = lines[i].rstrip("\n").split()
        del parts[3 if i == start else 4]
        lines[i] = "        " + "  ".join(parts) + "\n"
    text2 = "".join(lines)
    uri2 = client.open("fix_col.fz", text2)
    diags = client.wait_diagnostics(uri2, lambda d: any(x["code"] == "FZ212" for x in d))
    d = next(x for x in diags if x["code"] == "FZ212")
    fix = next(a for a in _actions(client, uri2, text2, d["range"]["start"])
               if a["title"].startswith("Add the column"))
    fixed = loads(apply(text2, fix["edit"]["changes"][uri2]))
    assert [h.value for h in fixed.tables[0].header][-1] == "Z"
    assert all(r.cells[-1].empty for r in fixed.tables[0].rows)


def test_code_action_completes_a_short_row_with_dashes(client: Client) -> None:
    text = FUZZY_PI.replace("Z/Z     NS/Z\n", "\n", 1)  # row NM loses its last two cells
    uri = client.open("fix_short.fz", text)
    diags = client.wait_diagnostics(uri, lambda d: len(d) > 0)
    assert "cells but the header has 7 columns" in diags[0]["message"]
    fix = next(a for a in _actions(client, uri, text, diags[0]["range"]["start"])
               if "missing cell" in a["title"])
    fixed = loads(apply(text, fix["edit"]["changes"][uri]))
    nm = next(r for r in fixed.tables[0].rows if r.term.value == "NM")
    assert [c.empty for c in nm.cells][-2:] == [True, True]


def _raw(client: Client, method: str, params: Any, timeout: float = 20) -> dict:
    """The whole response message (result or error) to one request."""
    client.next_id += 1
    rid = client.next_id
    box = client.responses.setdefault(rid, queue.Queue())
    client._send({"jsonrpc": "2.0", "id": rid, "method": method, "params": params})
    return box.get(timeout=timeout)


@pytest.mark.parametrize("params", [{}, {"textDocument": {"uri": 5}, "position": "x"},
                                    {"textDocument": {"uri": "file:///a.fz"},
                                     "position": {"line": -3, "character": 0}}])
def test_a_request_with_invalid_params_gets_an_invalid_params_error(client: Client,
                                                                    params: dict) -> None:
    msg = _raw(client, "textDocument/hover", params, timeout=10)
    assert msg["error"]["code"] == -32602 and "hover" in msg["error"]["message"]


def test_a_failing_handler_answers_one_line_not_a_traceback(client: Client) -> None:
    msg = _raw(client, "textDocument/documentSymbol",
               {"textDocument": {"uri": (ROOT / "tests" / "_lsp_never_opened.fz").as_uri()}})
    assert msg["error"]["code"] == -32603
    assert len(json.dumps(msg)) < 600 and "traceback" not in json.dumps(msg).lower()
    assert client.request("textDocument/documentSymbol", {"textDocument": {
        "uri": client.open("after_failure.fz", FUZZY_PI)}})  # the server still works


def test_500_chained_nots_publish_the_limit_and_requests_still_answer(client: Client) -> None:
    text = ("system s { }\ninput x [0, 1] { lo = triangle(0, 0, 1) }\n"
            "output y [0, 1] { a = triangle(0, 0, 1) }\n"
            "rules { if " + "not " * 500 + "x is lo then y is a }\n")
    uri = client.open("deep.fz", text)
    diags = client.wait_diagnostics(uri, lambda d: len(d) > 0)
    assert any("limit of 64" in d["message"] for d in diags)
    msg = _raw(client, "textDocument/hover", {"textDocument": {"uri": uri},
                                              "position": {"line": 0, "character": 2}})
    assert "error" not in msg and len(json.dumps(msg)) < 2000


@pytest.mark.parametrize("end", ["\r\n", "\r"])
def test_positions_are_the_same_whatever_the_line_ends(client: Client, end: str) -> None:
    broken = FUZZY_PI.replace("output dKp [-0.3, 0.3] default 0 {", "output dKp [-0.3, 0.3] {")
    broken = broken.replace("PB/NB", "PB/XX", 1)
    want = client.wait_diagnostics(client.open("lf.fz", broken), lambda d: len(d) > 0)
    got = client.wait_diagnostics(client.open("cr.fz", broken.replace("\n", end)),
                                  lambda d: len(d) > 0)
    assert [(d["range"], d["message"]) for d in got] == [(d["range"], d["message"]) for d in want]
    assert want[0]["range"]["start"]["line"] == line_of(broken, "PB/XX")


def test_shutdown_and_exit(client: Client) -> None:
    assert client.request("shutdown", None) is None
    client.notify("exit", None)
    assert client.proc.wait(timeout=10) == 0


# --- the same machinery in process (no LSP framing): the cases the conversation does not reach --


def test_rename_a_variable_across_rules_and_table_heads() -> None:
    from fuzzydsl.lsp.analysis import analyse

    a = analyse(ANGULAR, lint=False)
    occ = a.at(ANGULAR.index("when d is VS") + 5)
    assert occ is not None and occ.kind == "variable" and occ.variable == "d"
    edits = a.rename(occ, "dist")
    text = ANGULAR
    for e in sorted(edits, key=lambda e: e.start, reverse=True):
        text = text[:e.start] + e.text + text[e.end:]
    after = loads(text)
    assert [v.name for v in after.inputs] == ["e", "de", "dist"]
    assert all(t.when_variable.value == "dist" for t in after.tables)
    assert len(edits) == 4  # the declaration and three table heads
    with pytest.raises(ValueError):
        a.rename(occ, "e")


def test_without_the_linter_diagnostics_come_from_the_parser(monkeypatch: pytest.MonkeyPatch) -> None:
    from fuzzydsl.lsp import analysis

    monkeypatch.setattr(analysis, "_lint_module", lambda: None)
    a = analysis.analyse(FUZZY_PI.replace("output dKp [-0.3, 0.3] default 0 {", "output dKp [-0.3, 0.3] {"))
    assert a.findings == [] and not a.linted  # FZ505 is a lint finding: not without the linter
    bad = analysis.analyse("system s {\n and = \n}\n")
    assert len(bad.findings) == 1 and bad.findings[0].code == "syntax"


def test_completion_in_system_and_variable_blocks() -> None:
    from fuzzydsl.lsp.complete import complete

    labels = lambda text: [i.label for i in complete(text, None)]  # noqa: E731
    assert "aggregation" in labels("system s {\n    and = min\n    ")
    assert labels("system s {\n    defuzzifier = ")[:3] == ["centroid", "bisector", "mom"]
    assert "triangle" in labels("system s {}\ninput x [0, 1] {\n    lo = ")
    assert labels("system s {}\ninput x [0, 1] {\n    a b c = partition(") == [
        "triangle", "trapezoid", "gaussian", "cosine"]
    assert labels("") == ["system", "input", "output", "rules", "chain", "import"]
    assert labels("chain c {\n    input e -> a.x\n    ") == ["input", "output", "->"]
