"""Who is logged in to the console, and the checks every request passes.

A login is a random token in an HttpOnly, SameSite=Strict cookie; the
server keeps what it stands for (the clinician, the CSRF token, when it
expires) in memory, so a restart logs everybody out and a stolen store file
holds no live session. Every state-changing request carries the session's
CSRF token (a form's hidden ``csrf_token`` or the ``X-CSRF-Token`` header)
or is refused with 403; the login form's own token is a double-submit
cookie. A page asked for without a login redirects to ``/login``; an API
call gets 401.
"""

from __future__ import annotations

import asyncio
import contextlib
import hmac
import inspect
import secrets
import threading
import time
from dataclasses import dataclass, field
from functools import wraps
from typing import Any, AsyncIterator, Awaitable, Callable
from urllib.parse import quote

from starlette.concurrency import run_in_threadpool
from starlette.requests import Request
from starlette.responses import JSONResponse, RedirectResponse, Response

COOKIE = "clarc_session"
LOGIN_COOKIE = "clarc_login"
IDLE_S = 8 * 3600.0  # a login lasts a working day without use
UNSAFE = frozenset({"POST", "PUT", "PATCH", "DELETE"})


@dataclass
class Login:
    clinician: str
    name: str
    csrf: str = field(default_factory=lambda: secrets.token_urlsafe(32))
    seen: float = field(default_factory=time.monotonic)


class Logins:
    """The live logins, by token."""

    def __init__(self) -> None:
        self._by_token: dict[str, Login] = {}
        self._lock = threading.Lock()

    def open(self, clinician: str, name: str) -> str:
        token = secrets.token_urlsafe(32)
        with self._lock:
            self._by_token[token] = Login(clinician, name)
        return token

    def get(self, token: str | None) -> Login | None:
        if not token:
            return None
        with self._lock:
            login = self._by_token.get(token)
            if login is None:
                return None
            now = time.monotonic()
            if now - login.seen > IDLE_S:
                del self._by_token[token]
                return None
            login.seen = now
            return login

    def close(self, token: str | None) -> None:
        with self._lock:
            self._by_token.pop(token or "", None)

    def close_all(self, clinician: str) -> None:
        with self._lock:
            for t in [t for t, v in self._by_token.items() if v.clinician == clinician]:
                del self._by_token[t]


class KeyedLocks:
    """An asyncio lock per key (a username), dropped when nobody holds or waits for it."""

    def __init__(self) -> None:
        self._locks: dict[str, tuple[asyncio.Lock, int]] = {}

    @contextlib.asynccontextmanager
    async def hold(self, key: str) -> AsyncIterator[None]:
        lock, users = self._locks.get(key, (asyncio.Lock(), 0))
        self._locks[key] = (lock, users + 1)
        try:
            async with lock:
                yield
        finally:
            lock, users = self._locks[key]
            if users <= 1:
                del self._locks[key]
            else:
                self._locks[key] = (lock, users - 1)


def same(a: str | None, b: str | None) -> bool:
    return bool(a) and bool(b) and hmac.compare_digest(str(a), str(b))


def set_cookie(response: Response, name: str, value: str, *, path: str = "/", max_age: int | None = None) -> None:
    response.set_cookie(name, value, httponly=True, samesite="strict", path=path, max_age=max_age)


def is_api(request: Request) -> bool:
    return request.url.path.startswith("/api/")


def denied(request: Request) -> Response:
    if is_api(request):
        return JSONResponse({"error": "log in first"}, status_code=401)
    target = request.url.path + (f"?{request.url.query}" if request.url.query else "")
    return RedirectResponse(f"/login?next={quote(target, safe='')}", status_code=303)


Endpoint = Callable[[Request], Any]


def logged_in(active: Callable[[Request, str], bool]) -> Callable[[Endpoint], Callable[[Request], Awaitable[Any]]]:
    """The decorator of every console endpoint: a live login whose clinician is still
    ``active`` (not disabled since), and the CSRF token on every unsafe method. The
    form (read once, here) is ``request.state.form``; the login ``request.state.login``.
    A plain ``def`` endpoint runs in the thread pool (it talks to SQLite)."""
    def wrap(fn: Endpoint) -> Callable[[Request], Awaitable[Any]]:
        @wraps(fn)
        async def endpoint(request: Request) -> Any:
            logins: Logins = request.app.state.logins
            token = request.cookies.get(COOKIE)
            login = logins.get(token)
            if login is None or not await run_in_threadpool(active, request, login.clinician):
                if login is not None:
                    logins.close_all(login.clinician)
                return denied(request)
            request.state.login = login
            request.state.form = {}
            if request.method in UNSAFE:
                if request.headers.get("content-type", "").startswith(
                        ("application/x-www-form-urlencoded", "multipart/form-data")):
                    form = await request.form(max_files=0, max_fields=50)
                    request.state.form = {k: v for k, v in form.items() if isinstance(v, str)}
                sent = request.headers.get("x-csrf-token") or request.state.form.get("csrf_token")
                if not same(sent, login.csrf):
                    message = "missing or wrong CSRF token: reload the page and try again"
                    return JSONResponse({"error": message}, status_code=403) if is_api(request) else \
                        Response(message, status_code=403, media_type="text/plain")
            if inspect.iscoroutinefunction(fn):
                return await fn(request)
            return await run_in_threadpool(fn, request)
        return endpoint
    return wrap
