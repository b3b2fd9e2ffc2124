"""The Starlette app: the page, its static files and the JSON endpoints (module docstring of
``fuzzydsl.serve``). Every endpoint takes the editor's text in a JSON body; only ``/api/file``
and ``/api/save`` touch the disk, and only through ``files.Workspace``."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Awaitable, Callable, Iterable
from urllib.parse import quote

from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, Response
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from . import drive, views
from .files import MAX_BYTES, ServeFileError, Workspace

STATIC = Path(__file__).parent / "static"
Handler = Callable[[Request], Awaitable[Response]]


def _error(message: str, status: int) -> JSONResponse:
    return JSONResponse({"error": message}, status_code=status)


async def _body(request: Request) -> dict[str, Any]:
    raw = await request.body()
    if len(raw) > MAX_BYTES + 64 * 1024:
        raise ServeFileError(f"the request is {len(raw)} bytes, over the 5 MB limit", 413)
    try:
        import json

        body = json.loads(raw or b"{}")
    except ValueError:
        raise ServeFileError("the request body is not JSON", 400) from None
    if not isinstance(body, dict):
        raise ServeFileError("the request body must be a JSON object", 400)
    text = body.get("text")
    if text is not None and not isinstance(text, str):
        raise ServeFileError("'text' must be a string", 400)
    if text is not None and len(text.encode("utf-8")) > MAX_BYTES:
        raise ServeFileError("the text is over the 5 MB limit", 413)
    return body


def _guarded(fn: Handler) -> Handler:
    """Refusals and view errors as ``{"error": ...}`` with their status, never a traceback."""

    async def handler(request: Request) -> Response:
        try:
            return await fn(request)
        except (ServeFileError, views.ViewError) as err:
            return _error(err.message, err.status)
        except (TypeError, ValueError) as exc:  # a malformed field (n="x", inputs=[...])
            return _error(f"bad request: {exc}", 400)

    return handler


def _warm(ws: Workspace) -> None:
    """Analyse the file the page opens first before serving, so the first load is quick."""
    names = ws.names()
    if not names:
        return
    try:
        loaded = ws.read(names[0])
    except ServeFileError:
        return  # the page reports it when it asks
    views.warm(loaded.text, str(ws.path(names[0])))


def create_app(target: str | Path, *, warm: bool = True,
               scenarios: Iterable[str | Path] = ()) -> Starlette:
    """The app serving ``target`` (a ``.fz`` file or a folder of them) and, for the drive panel,
    the scenario files in that folder and in ``scenarios`` (files or folders)."""
    ws = Workspace(target, scenarios)
    if warm:
        _warm(ws)

    def path_of(body: dict[str, Any]) -> str | None:
        """The served path for lint configuration and messages; the page's name is only
        looked up in the served list, never opened as given."""
        name = body.get("name")
        if name is None:
            return None
        return str(ws.path(str(name)))

    async def index(request: Request) -> Response:
        return FileResponse(STATIC / "index.html")

    async def list_files(request: Request) -> Response:
        return JSONResponse({"files": ws.names()})

    async def get_file(request: Request) -> Response:
        loaded = ws.read(request.query_params.get("name", ""))
        return JSONResponse({"name": loaded.name, "text": loaded.text, "version": loaded.version})

    async def analyse(request: Request) -> Response:
        body = await _body(request)
        return JSONResponse(await run_in_threadpool(views.analyse, body.get("text", ""),
                                                    path_of(body)))

    async def curves(request: Request) -> Response:
        body = await _body(request)
        return JSONResponse(await run_in_threadpool(views.curves, body.get("text", ""),
                                                    path_of(body)))

    async def surface(request: Request) -> Response:
        body = await _body(request)
        return JSONResponse(await run_in_threadpool(
            views.surface, body.get("text", ""), path_of(body), str(body.get("x")),
            str(body.get("y")), str(body.get("output")), body.get("fixed") or {},
            int(body.get("n", 41))))

    async def probe(request: Request) -> Response:
        body = await _body(request)
        return JSONResponse(await run_in_threadpool(views.probe, body.get("text", ""),
                                                    path_of(body), body.get("inputs") or {}))

    async def view(request: Request) -> Response:
        body = await _body(request)
        surface_of = body.get("surface")
        if surface_of is not None and not isinstance(surface_of, dict):
            raise ServeFileError("'surface' must be an object {x, y, output, n}", 400)
        return JSONResponse(await run_in_threadpool(views.view, body.get("text", ""),
                                                    path_of(body), body.get("inputs") or {},
                                                    surface_of))

    async def format_(request: Request) -> Response:
        body = await _body(request)
        text = await run_in_threadpool(views.format_text, body.get("text", ""), path_of(body))
        return JSONResponse({"text": text})

    async def save(request: Request) -> Response:
        body = await _body(request)
        name, text = body.get("name"), body.get("text")
        if not isinstance(text, str):
            raise ServeFileError("'text' is required", 400)
        if not isinstance(name, str):
            raise ServeFileError("'name' is required", 400)
        path = str(ws.path(name))
        if not body.get("force"):
            loaded, error = views._load(text, path)
            if loaded is None:
                return JSONResponse({"error": "the text does not parse; not saved (save with "
                                     "force to write it anyway)", "detail": error,
                                     "needs_force": True}, status_code=422)
        saved = ws.save(name, text, str(body.get("version", "")))
        return JSONResponse({"name": saved.name, "version": saved.version})

    async def compile_(request: Request) -> Response:
        body = await _body(request)
        data, filename, recorded = await run_in_threadpool(
            views.compile_download, body.get("text", ""), path_of(body),
            str(body.get("target", "")))
        media = "application/zip" if filename.endswith(".zip") else "application/octet-stream"
        return Response(data, media_type=media, headers={
            "Content-Disposition": f'attachment; filename="{filename}"',
            # headers are latin-1: the summary (with ≤, ±) travels percent-encoded
            "X-Fuzzyc-Recorded-Error": quote(" ".join(recorded.split()))})

    async def list_scenarios(request: Request) -> Response:
        return JSONResponse({"scenarios": drive.scenarios(), "files": sorted(ws.scenarios())})

    async def drive_(request: Request) -> Response:
        body = await _body(request)
        controller = body.get("controller") or None
        file = body.get("file")
        scenario_file = None if file is None else ws.scenario_path(file)
        return JSONResponse(await run_in_threadpool(
            drive.drive, body.get("text", ""), path_of(body), str(body.get("scenario", "")),
            None if controller is None else str(controller), scenario_file))

    routes = [
        Route("/", index),
        Route("/api/files", _guarded(list_files)),
        Route("/api/file", _guarded(get_file)),
        Route("/api/analyse", _guarded(analyse), methods=["POST"]),
        Route("/api/curves", _guarded(curves), methods=["POST"]),
        Route("/api/surface", _guarded(surface), methods=["POST"]),
        Route("/api/probe", _guarded(probe), methods=["POST"]),
        Route("/api/view", _guarded(view), methods=["POST"]),
        Route("/api/format", _guarded(format_), methods=["POST"]),
        Route("/api/save", _guarded(save), methods=["POST"]),
        Route("/api/compile", _guarded(compile_), methods=["POST"]),
        Route("/api/scenarios", _guarded(list_scenarios)),
        Route("/api/drive", _guarded(drive_), methods=["POST"]),
        Mount("/static", StaticFiles(directory=STATIC), name="static"),
    ]
    return Starlette(routes=routes)
