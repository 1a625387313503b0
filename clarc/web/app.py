"""The console's web application: Starlette, Jinja2 templates, a little plain JavaScript.

Starlette (not FastAPI): the console is server-rendered pages and a few
JSON and server-sent-event endpoints; it needs routing, forms, cookies,
static files and templates, not FastAPI's schema layer. Every asset is
served from ``clarc/web/static`` (no CDN: a hospital network may be closed).

``create_app(db, runs=...)`` builds it; ``clarc serve`` runs it with uvicorn.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import secrets
from pathlib import Path
from typing import Any, AsyncIterator, Sequence
from urllib.parse import urlsplit

from jinja2 import Environment, FileSystemLoader, select_autoescape
from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.convertors import Convertor, register_url_convertor
from starlette.exceptions import HTTPException
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.requests import Request
from starlette.responses import JSONResponse, RedirectResponse, Response
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles
from starlette.templating import Jinja2Templates
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from clarc.errors import ClarcError, UsageError
from clarc.session import accounts
from clarc.session.store import Store, StoreError, UnknownSessionError
from clarc.web import auth, pages, tablet
from clarc.web.runner import Console, ConsoleError

log = logging.getLogger("clarc.console")
FREE_PER_ADDRESS = 7  # failed logins from one address (any username) before its tries are paced too
HERE = Path(__file__).parent
HEADERS = [  # every response: no framing, no sniffing, scripts and styles only from here
    (b"content-security-policy", b"default-src 'self'; script-src 'self'; style-src 'self'; "
                                 b"img-src 'self' data:; media-src 'self'; object-src 'none'; "
                                 b"frame-ancestors 'none'; base-uri 'none'; form-action 'self'"),
    (b"x-content-type-options", b"nosniff"),
    (b"x-frame-options", b"DENY"),
    (b"referrer-policy", b"same-origin"),
]


class SecurityHeaders:
    """Adds :data:`HEADERS` to every response, and ``Cache-Control: no-store`` to all but
    the static files (patient data must not stay in a shared computer's cache)."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        static = scope["path"].startswith("/static/")

        async def send_with(message: Message) -> None:
            if message["type"] == "http.response.start":
                headers = list(message.get("headers", []))
                have = {k.lower() for k, _ in headers}
                headers += [h for h in HEADERS if h[0] not in have]  # a route's own policy (the report's) stays
                if not static:
                    headers.append((b"cache-control", b"no-store"))
                message["headers"] = headers
            await send(message)
        await self.app(scope, receive, send_with)


def templates() -> Jinja2Templates:
    env = Environment(loader=FileSystemLoader(HERE / "templates"), autoescape=select_autoescape(default=True),
                      trim_blocks=True, lstrip_blocks=True)
    env.filters["clock"] = lambda s: "" if s is None else f"{int(s) // 60:02d}:{int(s) % 60:02d}"
    env.filters["when"] = lambda iso: "" if not iso else str(iso).replace("T", " ")[:16]
    return Jinja2Templates(env=env)


class IdConvertor(Convertor[int]):
    """``{sid:id}``: a store id, a whole number SQLite can hold (longer is no route: 404)."""

    regex = "[0-9]{1,18}"

    def convert(self, value: str) -> int:
        return int(value)

    def to_string(self, value: int) -> str:
        return str(int(value))


register_url_convertor("id", IdConvertor())


def create_app(db: Path, *, runs: Path = Path("runs/console"),
               hosts: Sequence[str] = ("127.0.0.1", "localhost", "testserver")) -> Starlette:
    """The console over the store ``db``; sessions it starts write under ``runs``. Requests
    naming another host than ``hosts`` are refused (DNS rebinding); ``("*",)`` allows any."""
    db = Path(db)

    def active(request: Request, clinician: str) -> bool:
        with Store(db) as store:
            return accounts.is_active(store, clinician)

    guard = auth.logged_in(active)
    pairings = tablet.Pairings()
    console = Console(db, runs, paired=pairings.paired)
    routes = [
        Route("/", lambda r: RedirectResponse("/today", status_code=303)),
        Route("/login", login_page, methods=["GET"]),
        Route("/login", login, methods=["POST"]),
        Route("/logout", guard(logout), methods=["POST"]),
        *pages.routes(guard),
        Mount("/static", StaticFiles(directory=HERE / "static"), name="static"),
    ]
    routes[-1:-1] = tablet.routes(lambda robot: pages.tablet_slot(console, robot), pairings=pairings)
    @contextlib.asynccontextmanager
    async def lifespan(app: Starlette) -> AsyncIterator[None]:
        yield
        # The server stops: the sessions it runs end as interrupted (resumable), not cut mid-write.
        await run_in_threadpool(console.stop_all, 30.0)

    app = Starlette(routes=routes, middleware=[], lifespan=lifespan, exception_handlers={
        HTTPException: http_error, ClarcError: clarc_error, Exception: server_error})
    app.state.db = db
    app.state.logins = auth.Logins()
    app.state.login_locks = auth.KeyedLocks()
    app.state.console = console
    app.state.templates = templates()
    app.add_middleware(SecurityHeaders)
    app.add_middleware(TrustedHostMiddleware, allowed_hosts=list(hosts))
    return app


# ----------------------------------------------------------------- login ---


def _next(target: str | None) -> str:
    """Only a path of this site: never another host (``//evil``, ``https://...``)."""
    if not target or not target.startswith("/") or target.startswith("//") or "\\" in target:
        return "/today"
    parts = urlsplit(target)
    return "/today" if parts.scheme or parts.netloc else target


async def login_page(request: Request, message: str = "", status: int = 200, username: str = "") -> Response:
    token = request.cookies.get(auth.LOGIN_COOKIE) or secrets.token_urlsafe(24)
    response = request.app.state.templates.TemplateResponse(
        request, "login.html", {"csrf_token": token, "message": message, "username": username,
                                "next": _next(request.query_params.get("next"))}, status_code=status)
    auth.set_cookie(response, auth.LOGIN_COOKIE, token, path="/login")
    return response


async def login(request: Request) -> Response:
    form = await request.form(max_files=0, max_fields=10)
    fields = {k: v for k, v in form.items() if isinstance(v, str)}
    if not auth.same(fields.get("csrf_token"), request.cookies.get(auth.LOGIN_COOKIE)):
        return Response("missing or wrong CSRF token: reload the login page", status_code=403,
                        media_type="text/plain")
    username, password = fields.get("username", "").strip()[:100], fields.get("password", "")[:1000]
    address = request.client.host if request.client else ""
    db = request.app.state.db

    def attempts() -> int:
        with Store(db) as store:
            return max(accounts.failures(store, username),
                       accounts.failures_from(store, address) - FREE_PER_ADDRESS)

    def attempt() -> dict[str, Any] | None:
        with Store(db) as store:
            return accounts.authenticate(store, username, password, address)

    # One attempt at a time per username: parallel guesses queue, and each sees the failures
    # before it (so twenty at once are paced as twenty in a row).
    async with request.app.state.login_locks.hold(username.lower()):
        failed = await run_in_threadpool(attempts)
        delay = accounts.failure_delay(failed)
        if delay:
            log.warning("login for %r from %s: %d failures, answering in %g s", username, address, failed, delay)
            await asyncio.sleep(delay)
        who = await run_in_threadpool(attempt) if username and password else None
    if who is None:
        log.warning("failed login for %r from %s", username, address)
        return await login_page(request, "Wrong username or password, or the account is disabled.", 401, username)
    token = request.app.state.logins.open(who["id"], who["name"] or who["id"])
    response = RedirectResponse(_next(fields.get("next")), status_code=303)
    auth.set_cookie(response, auth.COOKIE, token)
    response.delete_cookie(auth.LOGIN_COOKIE, path="/login")
    return response


def logout(request: Request) -> Response:
    login = request.state.login
    request.app.state.logins.close(request.cookies.get(auth.COOKIE))
    with Store(request.app.state.db) as store:
        accounts.audit(store, login.clinician, "logout")
    response = RedirectResponse("/login", status_code=303)
    response.delete_cookie(auth.COOKIE, path="/")
    return response


# ---------------------------------------------------------------- errors ---


def _error(request: Request, status: int, message: str) -> Response:
    if auth.is_api(request) or "application/json" in request.headers.get("accept", ""):
        return JSONResponse({"error": message}, status_code=status)
    try:
        return request.app.state.templates.TemplateResponse(
            request, "error.html", {"status": status, "message": message,
                                    "login": getattr(request.state, "login", None)}, status_code=status)
    except Exception:  # the template itself failed: still no stack trace
        return Response(f"{status}: {message}", status_code=status, media_type="text/plain")


async def http_error(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, HTTPException)
    return _error(request, exc.status_code, str(exc.detail) if exc.status_code != 404 else "no such page")


async def clarc_error(request: Request, exc: Exception) -> Response:
    if isinstance(exc, UnknownSessionError):
        status = 404
    elif isinstance(exc, ConsoleError):
        status = 409
    elif isinstance(exc, StoreError) and "locked" in str(exc):
        status = 503
    elif isinstance(exc, (UsageError, ValueError)):
        status = 400
    else:
        status = 400 if not isinstance(exc, StoreError) else 409
    text = str(exc)
    if isinstance(exc, StoreError) and "locked" in text:
        text = "the results store is busy (locked by another program): try again in a moment"
    return _error(request, status, text)


async def server_error(request: Request, exc: Exception) -> Response:
    log.exception("internal error on %s %s", request.method, request.url.path)
    return _error(request, 500, "internal error: it is in the console's log")
