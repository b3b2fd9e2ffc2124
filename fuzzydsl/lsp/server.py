"""The pygls wiring: LSP requests in, answers from ``analysis`` and ``complete`` out.

Diagnostics are published on open at once and, while the user types, after a pause
(``debounce`` seconds, 0.3 by default): each change cancels the pending run. Parsing and linting
run in a worker thread so a large rule base never blocks hover or completion; those answer from
a parse of the current text (no lint), cached per document version.
"""

from __future__ import annotations

import asyncio
import functools
import logging
from typing import Any, Callable

from lsprotocol import types as T
from pygls.exceptions import JsonRpcException, JsonRpcInternalError, JsonRpcInvalidParams
from pygls.lsp.server import LanguageServer
from pygls.protocol import LanguageServerProtocol
from pygls.uris import to_fs_path

from .. import __version__
from ..errors import FuzzyError
from ..model import System
from ..lint.fixes import Fix
from .analysis import Analysis, Occurrence, analyse, declarations
from .complete import complete

log = logging.getLogger(__name__)

SEVERITY = {"error": T.DiagnosticSeverity.Error, "warning": T.DiagnosticSeverity.Warning,
            "info": T.DiagnosticSeverity.Information}
KIND = {"variable": T.CompletionItemKind.Variable, "term": T.CompletionItemKind.EnumMember,
        "keyword": T.CompletionItemKind.Keyword, "hedge": T.CompletionItemKind.Operator,
        "shape": T.CompletionItemKind.Function, "value": T.CompletionItemKind.Value,
        "function": T.CompletionItemKind.Function, "constant": T.CompletionItemKind.Constant}


_ANSWERED = object()  # a request already answered with an error while it was being read


class FzProtocol(LanguageServerProtocol):
    """pygls, except that a request whose params do not fit its method gets the JSON-RPC error
    "invalid params" (pygls logs it and never answers, so the client waits forever)."""

    def structure_message(self, data: Any) -> Any:
        try:
            return super().structure_message(data)
        except JsonRpcException as exc:
            if not (isinstance(data, dict) and "id" in data and "method" in data):
                raise  # a notification or a response: nobody to answer
            error = JsonRpcInvalidParams(f"invalid params for {data['method']}") \
                if isinstance(exc, JsonRpcInvalidParams) else JsonRpcInternalError(
                    f"cannot read the request {data['method']}")
            self._send_response(data["id"], error=error.to_response_error())
            return _ANSWERED

    def handle_message(self, message: Any) -> None:
        if message is _ANSWERED:
            return
        super().handle_message(message)


def guarded(handler: Callable[..., Any]) -> Callable[..., Any]:
    """A handler whose unexpected failure is answered with one line ("internal error: ..."),
    never with the traceback pygls would put in the response (200 KB for a RecursionError);
    the traceback goes to the server's log."""

    @functools.wraps(handler)
    def run(*args: Any, **kwargs: Any) -> Any:
        try:
            return handler(*args, **kwargs)
        except JsonRpcException:
            raise
        except Exception as exc:
            log.exception("fuzzyc-lsp: %s failed", handler.__name__)
            raise JsonRpcInternalError(f"internal error in {handler.__name__}: "
                                       f"{type(exc).__name__}: {str(exc)[:200]}") from None

    return run


class FzServer(LanguageServer):
    def __init__(self, debounce: float = 0.3) -> None:
        super().__init__("fuzzyc-lsp", __version__,
                         text_document_sync_kind=T.TextDocumentSyncKind.Incremental,
                         protocol_cls=FzProtocol)
        self.debounce = debounce
        self.linted: dict[str, Analysis] = {}  # uri → the last full analysis (with lint)
        self.parsed: dict[str, tuple[int | None, Analysis]] = {}  # uri → (version, parse only)
        self.last_good: dict[str, System] = {}  # uri → the last model that parsed (completion)
        self.pending: dict[str, asyncio.Task[None]] = {}

    # -- documents --

    def path_of(self, uri: str) -> str | None:
        try:
            return to_fs_path(uri)
        except Exception:
            return None

    def current(self, uri: str) -> Analysis:
        """A parse of the document as it is now (cached per version)."""
        doc = self.workspace.get_text_document(uri)
        cached = self.parsed.get(uri)
        if cached is not None and cached[0] == doc.version and cached[1].text == doc.source:
            return cached[1]
        linted = self.linted.get(uri)
        a = linted if linted is not None and linted.text == doc.source else \
            analyse(doc.source, self.path_of(uri), lint=False)
        self.parsed[uri] = (doc.version, a)
        if a.system is not None:
            self.last_good[uri] = a.system
        return a

    def schedule(self, uri: str, delay: float) -> None:
        old = self.pending.pop(uri, None)
        if old is not None:
            old.cancel()
        self.pending[uri] = asyncio.get_running_loop().create_task(self._publish_later(uri, delay))

    async def _publish_later(self, uri: str, delay: float) -> None:
        try:
            if delay > 0:
                await asyncio.sleep(delay)
            doc = self.workspace.get_text_document(uri)
            text, version = doc.source, doc.version
            loop = asyncio.get_running_loop()
            a = await loop.run_in_executor(None, analyse, text, self.path_of(uri))
        except asyncio.CancelledError:
            return
        except Exception:  # analyse reports its own failures; this is a last resort
            log.exception("fuzzyc-lsp: analysing %s failed", uri)
            return
        doc = self.workspace.get_text_document(uri)
        if doc.source != text:
            return  # changed while we worked: the next run publishes
        self.linted[uri] = a
        if a.system is not None:
            self.last_good[uri] = a.system
        self.text_document_publish_diagnostics(T.PublishDiagnosticsParams(
            uri=uri, version=version, diagnostics=[self.diagnostic(a, f) for f in a.findings]))

    # -- conversions --

    @staticmethod
    def range(a: Analysis, start: int, end: int) -> T.Range:
        (l1, c1), (l2, c2) = a.lines.position(start), a.lines.position(end)
        return T.Range(start=T.Position(line=l1, character=c1), end=T.Position(line=l2, character=c2))

    def diagnostic(self, a: Analysis, f: Any) -> T.Diagnostic:
        return T.Diagnostic(range=self.range(a, f.start, f.end), message=f.message,
                            severity=SEVERITY.get(f.severity, T.DiagnosticSeverity.Error),
                            code=f.code, source=f.source)

    def offset(self, a: Analysis, pos: T.Position) -> int:
        return a.lines.offset(pos.line, pos.character)

    def occurrence(self, uri: str, pos: T.Position) -> tuple[Analysis, Occurrence | None]:
        a = self.current(uri)
        return a, a.at(self.offset(a, pos)) if a.system is not None else None

    def edit(self, uri: str, a: Analysis, fix: Fix) -> T.WorkspaceEdit:
        return T.WorkspaceEdit(changes={uri: [
            T.TextEdit(range=self.range(a, e.start, e.end), new_text=e.text) for e in fix.edits]})


def build_server(debounce: float = 0.3) -> FzServer:
    server = FzServer(debounce)

    @server.feature(T.TEXT_DOCUMENT_DID_OPEN)
    async def did_open(ls: FzServer, params: T.DidOpenTextDocumentParams) -> None:
        ls.schedule(params.text_document.uri, 0)

    @server.feature(T.TEXT_DOCUMENT_DID_CHANGE)
    async def did_change(ls: FzServer, params: T.DidChangeTextDocumentParams) -> None:
        ls.schedule(params.text_document.uri, ls.debounce)

    @server.feature(T.TEXT_DOCUMENT_DID_SAVE)
    async def did_save(ls: FzServer, params: T.DidSaveTextDocumentParams) -> None:
        ls.schedule(params.text_document.uri, 0)

    @server.feature(T.TEXT_DOCUMENT_DID_CLOSE)
    def did_close(ls: FzServer, params: T.DidCloseTextDocumentParams) -> None:
        uri = params.text_document.uri
        task = ls.pending.pop(uri, None)
        if task is not None:
            task.cancel()
        for cache in (ls.linted, ls.parsed, ls.last_good):
            cache.pop(uri, None)
        ls.text_document_publish_diagnostics(T.PublishDiagnosticsParams(uri=uri, diagnostics=[]))

    @server.feature(T.TEXT_DOCUMENT_HOVER)
    @guarded
    def hover(ls: FzServer, params: T.HoverParams) -> T.Hover | None:
        a, occ = ls.occurrence(params.text_document.uri, params.position)
        if occ is None:
            return None
        return T.Hover(contents=T.MarkupContent(kind=T.MarkupKind.Markdown, value=a.hover(occ)),
                       range=ls.range(a, occ.start, occ.end))

    @server.feature(T.TEXT_DOCUMENT_COMPLETION,
                    T.CompletionOptions(trigger_characters=[" ", "/", "("]))
    @guarded
    def completion(ls: FzServer, params: T.CompletionParams) -> T.CompletionList:
        uri = params.text_document.uri
        a = ls.current(uri)
        before = a.text[:ls.offset(a, params.position)]
        system = a.system or ls.last_good.get(uri) or declarations(a.text)
        items = complete(before, system)
        return T.CompletionList(is_incomplete=False, items=[
            T.CompletionItem(label=i.label, kind=KIND.get(i.kind), detail=i.detail or None)
            for i in items])

    @server.feature(T.TEXT_DOCUMENT_DEFINITION)
    @guarded
    def definition(ls: FzServer, params: T.DefinitionParams) -> T.Location | None:
        a, occ = ls.occurrence(params.text_document.uri, params.position)
        target = a.definition(occ) if occ is not None else None
        if target is None:
            return None
        return T.Location(uri=params.text_document.uri, range=ls.range(a, target.start, target.end))

    @server.feature(T.TEXT_DOCUMENT_REFERENCES)
    @guarded
    def references(ls: FzServer, params: T.ReferenceParams) -> list[T.Location]:
        a, occ = ls.occurrence(params.text_document.uri, params.position)
        if occ is None:
            return []
        return [T.Location(uri=params.text_document.uri, range=ls.range(a, o.start, o.end))
                for o in a.references(occ, params.context.include_declaration)]

    @server.feature(T.TEXT_DOCUMENT_PREPARE_RENAME)
    @guarded
    def prepare_rename(ls: FzServer, params: T.PrepareRenameParams) -> T.PrepareRenamePlaceholder | None:
        a, occ = ls.occurrence(params.text_document.uri, params.position)
        if occ is None:
            return None
        return T.PrepareRenamePlaceholder(range=ls.range(a, occ.start, occ.end),
                                          placeholder=occ.term if occ.term else occ.variable)

    @server.feature(T.TEXT_DOCUMENT_RENAME)
    @guarded
    def rename(ls: FzServer, params: T.RenameParams) -> T.WorkspaceEdit | None:
        a, occ = ls.occurrence(params.text_document.uri, params.position)
        if occ is None:
            if a.system is None:
                raise JsonRpcInvalidParams("the file does not parse; fix it before renaming")
            return None
        try:
            edits = a.rename(occ, params.new_name)
        except ValueError as exc:
            raise JsonRpcInvalidParams(str(exc)) from None
        return ls.edit(params.text_document.uri, a, Fix("rename", tuple(edits)))

    @server.feature(T.TEXT_DOCUMENT_FORMATTING)
    @guarded
    def formatting(ls: FzServer, params: T.DocumentFormattingParams) -> list[T.TextEdit] | None:
        from ..fmt import format_text

        a = ls.current(params.text_document.uri)
        try:
            new = format_text(a.text, a.path)
        except FuzzyError as err:
            ls.window_show_message(T.ShowMessageParams(
                type=T.MessageType.Warning, message=f"fuzzyc fmt: {err.headline()}"))
            return None
        if new == a.text:
            return []
        return [T.TextEdit(range=ls.range(a, 0, len(a.text)), new_text=new)]

    @server.feature(T.TEXT_DOCUMENT_CODE_ACTION,
                    T.CodeActionOptions(code_action_kinds=[T.CodeActionKind.QuickFix]))
    @guarded
    def code_action(ls: FzServer, params: T.CodeActionParams) -> list[T.CodeAction]:
        uri = params.text_document.uri
        doc = ls.workspace.get_text_document(uri)
        a = ls.linted.get(uri)
        if a is None or a.text != doc.source:
            a = analyse(doc.source, ls.path_of(uri))
            ls.linted[uri] = a
        lo, hi = ls.offset(a, params.range.start), ls.offset(a, params.range.end)
        actions = []
        for f in a.findings:
            if f.end < lo or f.start > hi:
                continue
            for fix in f.fixes:
                actions.append(T.CodeAction(
                    title=fix.title, kind=T.CodeActionKind.QuickFix,
                    diagnostics=[ls.diagnostic(a, f)], edit=ls.edit(uri, a, fix),
                    is_preferred=not fix.title.startswith("Mark as deliberate")))
        return actions

    @server.feature(T.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
    @guarded
    def document_symbol(ls: FzServer, params: T.DocumentSymbolParams) -> list[T.DocumentSymbol]:
        a = ls.current(params.text_document.uri)
        if a.system is None:
            return []
        out = []
        for v in a.system.inputs + a.system.outputs:
            start, end = a.lines.span_offsets(v.span)
            ns, ne = a.lines.span_offsets(v.name_span)
            children = []
            for t in v.terms:
                ts, te = a.lines.span_offsets(t.name_span)
                children.append(T.DocumentSymbol(
                    name=t.name, kind=T.SymbolKind.EnumMember, detail=t.shape,
                    range=ls.range(a, ts, te), selection_range=ls.range(a, ts, te)))
            out.append(T.DocumentSymbol(
                name=v.name, kind=T.SymbolKind.Variable, detail=v.kind,
                range=ls.range(a, start, end), selection_range=ls.range(a, ns, ne),
                children=children))
        return out

    return server


def main(debounce: float = 0.3) -> None:
    build_server(debounce).start_io()
