"""The console's FastAPI application: one page, its static files, plotly.js from the installed
plotly package, and a small JSON API over :class:`~aquachat.web.session.ConsoleSession`.

Answers: 200/202 with JSON; 400 a request the console cannot use (bad upload, unknown model,
bad fault), 403 a cross-origin request, 404 unknown path, 409 an action that does not fit the
session's state, 411/413/415 a body without length, too long, or not JSON, 421 a Host header the
console does not serve, 422 a body that does not match its model; each ``{"error": reason}``
(422 adds ``"fields"``). A genuine bug is logged with its trace and answered with a 500 whose
body names no code (``{"error": "internal error ..."}``).
"""

from __future__ import annotations

import logging
from collections.abc import Awaitable, Callable
from importlib import resources
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

from fastapi import Depends, FastAPI, Request, Response
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, JSONResponse
from fastapi.staticfiles import StaticFiles
from starlette.exceptions import HTTPException as StarletteHTTPException

from aquachat import __version__
from aquachat.web.requests import (
    APPROACH_CHOICES,
    MAX_UPLOAD_CHARS,
    DecisionRequest,
    PlanRequest,
    ScenarioPick,
    ScenarioUpload,
    SimulateRequest,
)
from aquachat.web.session import (
    ConsoleConflict,
    ConsoleInputError,
    ConsoleSession,
    ConsoleSettings,
    SessionStore,
)

__all__ = ["COOKIE", "LOOPBACK_HOSTS", "MAX_BODY_BYTES", "create_app", "plotly_js_path"]

log = logging.getLogger("aquachat.web")

COOKIE = "aquachat_console"
"""Name of the session cookie (random token, HttpOnly, SameSite=Strict)."""

MAX_BODY_BYTES: int = 4 * MAX_UPLOAD_CHARS + 4096
"""Largest request body read, bytes (an upload of the largest text, UTF-8, in JSON)."""

LOOPBACK_HOSTS: tuple[str, ...] = ("127.0.0.1", "localhost", "::1")
"""Host names the console answers to when bound to loopback (DNS-rebinding guard)."""

STATIC_DIR = Path(str(resources.files("aquachat.web").joinpath("static")))

SECURITY_HEADERS: dict[str, str] = {
    "Content-Security-Policy": ("default-src 'self'; script-src 'self'; style-src 'self' "
                                "'unsafe-inline'; img-src 'self' data: blob:; "
                                "connect-src 'self'; object-src 'none'; base-uri 'none'; "
                                "frame-ancestors 'none'; form-action 'none'"),
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",
    "X-Frame-Options": "DENY",
    "Cache-Control": "no-store",
}
"""Headers on every answer: no inline or foreign scripts, no framing, nothing cached."""


def plotly_js_path() -> Path:
    """plotly.js as shipped inside the installed ``plotly`` Python package (served offline)."""
    import plotly

    path = Path(plotly.__file__).parent / "package_data" / "plotly.min.js"
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: the installed plotly package has no "
                                "bundled plotly.js")
    return path


def _error(status: int, message: str, **extra: Any) -> JSONResponse:
    return JSONResponse({"error": message, **extra}, status_code=status)


def _host_name(host_header: str) -> str:
    """The host of a ``Host`` header, port and IPv6 brackets removed."""
    if host_header.startswith("["):
        return host_header[1:].partition("]")[0]
    return host_header.rpartition(":")[0] if host_header.count(":") == 1 else host_header


def _refusal(request: Request, allowed_hosts: tuple[str, ...] | None) -> JSONResponse | None:
    """Why a request is refused before it reaches a route, None when it may go on."""
    host = request.headers.get("host", "")
    if allowed_hosts is not None and _host_name(host) not in allowed_hosts:
        return _error(421, f"host {host!r} is not served here (the console answers to "
                      f"{', '.join(allowed_hosts)})")
    if request.method not in ("POST", "PUT", "PATCH", "DELETE"):
        return None
    origin = request.headers.get("origin")
    if origin and origin != "null" and urlsplit(origin).netloc != host:
        return _error(403, f"cross-origin request from {origin!r} refused")
    if request.headers.get("sec-fetch-site") not in (None, "same-origin", "none"):
        return _error(403, "cross-site request refused")
    length = request.headers.get("content-length")
    if length is None:
        return _error(411, "a request body needs a Content-Length")
    if not length.isdigit() or int(length) > MAX_BODY_BYTES:
        return _error(413, f"request body of {length} bytes is over the limit of "
                      f"{MAX_BODY_BYTES} bytes (scenario files up to {MAX_UPLOAD_CHARS} "
                      "characters)")
    ctype = request.headers.get("content-type", "").split(";")[0].strip().lower()
    if ctype != "application/json":
        return _error(415, f"content type {ctype or '(none)'!r}: send JSON "
                      "(application/json)")
    return None


def _field_errors(err: RequestValidationError) -> list[dict[str, str]]:
    out = []
    for e in err.errors():
        if e.get("type") == "json_invalid":
            out.append({"field": "(body)", "message": f"not valid JSON ({e.get('msg')})"})
            continue
        loc = ".".join(str(p) for p in e.get("loc", ()) if p != "body") or "(body)"
        out.append({"field": loc, "message": str(e.get("msg", "invalid"))})
    return out


def _install_handlers(app: FastAPI) -> None:
    @app.exception_handler(RequestValidationError)
    async def invalid_request(_: Request, err: RequestValidationError) -> JSONResponse:
        fields = _field_errors(err)
        reason = "; ".join(f"{f['field']}: {f['message']}" for f in fields)
        return _error(422, f"malformed request: {reason}", fields=fields)

    @app.exception_handler(ConsoleInputError)
    async def bad_input(_: Request, err: ConsoleInputError) -> JSONResponse:
        return _error(400, str(err))

    @app.exception_handler(ConsoleConflict)
    async def conflict(_: Request, err: ConsoleConflict) -> JSONResponse:
        return _error(409, str(err))

    @app.exception_handler(StarletteHTTPException)
    async def http_error(_: Request, err: StarletteHTTPException) -> JSONResponse:
        return _error(err.status_code, str(err.detail))

    @app.exception_handler(Exception)
    async def bug(request: Request, err: Exception) -> JSONResponse:
        log.error("internal error on %s %s", request.method, request.url.path,
                  exc_info=(type(err), err, err.__traceback__))
        return _error(500, "internal error; the console's log has the details")


def create_app(settings: ConsoleSettings | None = None, *,
               allowed_hosts: tuple[str, ...] | None = LOOPBACK_HOSTS) -> FastAPI:
    """The console application.

    Parameters
    ----------
    settings : ConsoleSettings, optional
        World, model and run folder of new sessions.
    allowed_hosts : tuple of str or None
        Host names answered (``Host`` header; None: any, for a bind beyond loopback).
    """
    settings = settings or ConsoleSettings()
    store = SessionStore(settings)
    app = FastAPI(title="aquachat console", version=__version__, docs_url=None,
                  redoc_url=None, openapi_url=None)
    app.state.store = store
    _install_handlers(app)

    @app.middleware("http")
    async def guard(request: Request,
                    call_next: Callable[[Request], Awaitable[Response]]) -> Response:
        refused = _refusal(request, allowed_hosts)
        response = refused if refused is not None else await call_next(request)
        for name, value in SECURITY_HEADERS.items():
            response.headers.setdefault(name, value)
        return response

    def session(request: Request, response: Response) -> ConsoleSession:
        found = store.get(request.cookies.get(COOKIE))
        if found is None:
            found = store.create()
            response.set_cookie(COOKIE, found.id, httponly=True, samesite="strict")
        return found

    Session = Depends(session)  # noqa: N806 - a FastAPI dependency marker

    @app.get("/", include_in_schema=False)
    def index(s: ConsoleSession = Session) -> FileResponse:
        response = FileResponse(STATIC_DIR / "index.html", media_type="text/html")
        response.set_cookie(COOKIE, s.id, httponly=True, samesite="strict")
        return response

    @app.get("/vendor/plotly.min.js", include_in_schema=False)
    def plotly_js() -> FileResponse:
        return FileResponse(plotly_js_path(), media_type="text/javascript",
                            headers={"Cache-Control": "max-age=86400"})

    app.mount("/static", StaticFiles(directory=STATIC_DIR), name="static")
    _add_api_routes(app, settings, Session)
    return app


def _add_api_routes(app: FastAPI, settings: ConsoleSettings, Session: Any) -> None:  # noqa: N803
    from aquachat.world.registry import KNOWN_SCENARIO_IDS, builtin_scenario

    @app.get("/api/options")
    def options() -> dict[str, Any]:
        return {
            "version": __version__,
            "approaches": list(APPROACH_CHOICES),
            "models": [{"spec": m.spec, "label": m.label} for m in settings.model_choices],
            "default_llm": settings.llm,
            "scenarios": [{"id": i, "title": builtin_scenario(i).title}
                          for i in KNOWN_SCENARIO_IDS],
            "max_upload_chars": MAX_UPLOAD_CHARS,
        }

    @app.get("/api/session")
    def state(since: int = -1, s: ConsoleSession = Session) -> dict[str, Any]:
        if since == s.version:
            return {"version": s.version, "unchanged": True}
        return s.snapshot()

    @app.post("/api/scenario")
    def pick(body: ScenarioPick, s: ConsoleSession = Session) -> dict[str, Any]:
        s.pick_scenario(body.id)
        return s.snapshot()

    @app.post("/api/scenario/upload")
    def upload(body: ScenarioUpload, s: ConsoleSession = Session) -> dict[str, Any]:
        s.upload_scenario(body)
        return s.snapshot()

    @app.post("/api/plan", status_code=202)
    def plan(body: PlanRequest, s: ConsoleSession = Session) -> dict[str, Any]:
        s.start_plan(body)
        return {"started": True, "version": s.version}

    @app.post("/api/decision")
    def decision(body: DecisionRequest, s: ConsoleSession = Session) -> dict[str, Any]:
        s.decide(body)
        return s.snapshot()

    @app.post("/api/stop")
    def stop(s: ConsoleSession = Session) -> dict[str, Any]:
        s.stop()
        return s.snapshot()

    @app.post("/api/simulate", status_code=202)
    def simulate(body: SimulateRequest, s: ConsoleSession = Session) -> dict[str, Any]:
        s.start_simulation(body)
        return {"started": True, "version": s.version}

    @app.get("/api/download/plan.json")
    def plan_json(s: ConsoleSession = Session) -> JSONResponse:
        return JSONResponse(s.plan_document(), headers={
            "Content-Disposition": 'attachment; filename="plan.json"'})

    @app.get("/api/download/run.zip")
    def run_zip(s: ConsoleSession = Session) -> Response:
        data, name = s.run_zip()
        return Response(data, media_type="application/zip", headers={
            "Content-Disposition": f'attachment; filename="{name}"'})

    @app.get("/api/figures/{name}")
    def figure(name: str, download: bool = False, s: ConsoleSession = Session) -> FileResponse:
        path = s.figure_path(name)
        media = "image/png" if name.endswith(".png") else "text/html"
        headers = {"Content-Disposition": f'attachment; filename="{name}"'} if download else {}
        if name.endswith(".html"):  # the offline plotly page embeds its own script
            headers["Content-Security-Policy"] = ("default-src 'none'; script-src "
                                                  "'unsafe-inline' 'unsafe-eval'; style-src "
                                                  "'unsafe-inline'; img-src data: blob:")
        return FileResponse(path, media_type=media, headers=headers)
