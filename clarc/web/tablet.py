"""``/tablet/ROBOT``: the patient's answer tablet as a web page.

The page shows what the robot's tablet shows (:class:`hal.webtablet.WebTablet`):
the question, its options as big buttons, one a row, in the session's
language, large and high-contrast for an older patient; or a canvas to
draw on. A press is the tablet device's event, exactly as a touch on the
real tablet (:meth:`~hal.webtablet.WebTablet.press`).

No clinician logs in on the patient's tablet: it is paired with the robot
by the code the console shows for the session. A right code sets an
HttpOnly, SameSite=Strict cookie holding a random token that the server
maps to that robot and that code (the code itself never goes in a cookie),
so a new session (a new code) needs a new pairing. Wrong codes are refused
with 403; after :data:`FREE_TRIES` wrong ones from a client, every further
try waits, longer each time (429). Presses carry the pairing's CSRF token
(``X-CSRF-Token``, or a form's ``csrf_token``); the pairing form's own is a
double-submit cookie.

Routes (:func:`routes`): ``GET /tablet/{robot}`` (the form or the page),
``POST /tablet/{robot}/pair``, ``GET /tablet/{robot}/state?since=VERSION``
(JSON, long-polled up to :data:`POLL_S`), ``POST /tablet/{robot}/press``
(``option``, and ``version``: the screen the patient saw) and ``POST
/tablet/{robot}/draw`` (``strokes``). The page's script and style are
``/static/tablet.js`` and ``/static/tablet.css`` (the console's static
files); nothing is inline, so a ``script-src 'self'`` policy holds.
"""

from __future__ import annotations

import hmac
import json
import re
import secrets
import threading
import time
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from jinja2 import Environment, FileSystemLoader, select_autoescape
from starlette.concurrency import run_in_threadpool
from starlette.datastructures import FormData
from starlette.requests import ClientDisconnect, Request
from starlette.responses import HTMLResponse, JSONResponse, RedirectResponse, Response
from starlette.routing import NoMatchFound, Route

from hal.webtablet import PressRefused, WebTablet

__all__ = ["COOKIE", "FREE_TRIES", "POLL_S", "Pairings", "TabletSlot", "Throttle", "routes"]

HERE = Path(__file__).parent
COOKIE = "clarc_tablet"  # the pairing's token, scoped to /tablet/ROBOT
FORM_COOKIE = "clarc_tablet_form"  # the pairing form's double-submit CSRF token
POLL_S = 20.0
"""The longest a state request waits for the screen to change (seconds)."""
FREE_TRIES = 3
"""Wrong codes a client may type for a robot before each further try waits."""
MAX_WAIT_S = 300.0
MAX_POLLS = 4
"""Long polls that may wait at once for one robot (each holds a worker thread); more are answered at once."""
MAX_PRESS_BYTES = 4096
MAX_DRAW_BYTES = 1 << 20  # a drawing's JSON: thinned to hal.drawing.MAX_POINTS points anyway
ROBOT_ID = re.compile(r"[A-Za-z0-9_.-]{1,64}")
HEADERS = {  # as the console's (clarc.web.app), for the page served alone
    "content-security-policy": "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' data:; "
                               "object-src 'none'; frame-ancestors 'none'; base-uri 'none'; form-action 'self'",
    "x-content-type-options": "nosniff",
    "referrer-policy": "same-origin",
    "cache-control": "no-store",
}

TEXTS: dict[str, dict[str, str]] = {
    "en": {"title": "CLARC tablet", "waiting": "Waiting for the robot…",
           "pair_title": "Connect this tablet", "pair_help": "Type the code shown on the clinician's console.",
           "code": "Code", "connect": "Connect", "wrong": "That code is not right. Try again.",
           "wait": "Too many wrong codes. Wait {seconds} seconds and try again.",
           "reload": "The page was too old. Type the code again.",
           "pressed": "You pressed:", "moved": "The robot has moved on: look at the screen again.",
           "done": "Done", "again": "Start again", "sent": "Your drawing was handed in.",
           "offline": "No connection to the robot. Trying again…", "over": "The test is over. Thank you!",
           "none": "This robot is not running a test with this tablet now."},
    "es": {"title": "Tableta de CLARC", "waiting": "Esperando al robot…",
           "pair_title": "Conectar esta tableta", "pair_help": "Escriba el código que aparece en la consola del clínico.",
           "code": "Código", "connect": "Conectar", "wrong": "Ese código no es correcto. Inténtelo de nuevo.",
           "wait": "Demasiados códigos incorrectos. Espere {seconds} segundos y vuelva a intentarlo.",
           "reload": "La página era antigua. Escriba el código otra vez.",
           "pressed": "Ha pulsado:", "moved": "El robot ha pasado a otra cosa: mire la pantalla de nuevo.",
           "done": "Hecho", "again": "Empezar de nuevo", "sent": "Su dibujo se ha entregado.",
           "offline": "Sin conexión con el robot. Reintentando…", "over": "La prueba ha terminado. ¡Gracias!",
           "none": "Este robot no está haciendo ahora una prueba con esta tableta."},
    "fr": {"title": "Tablette de CLARC", "waiting": "En attente du robot…",
           "pair_title": "Connecter cette tablette", "pair_help": "Saisissez le code affiché sur la console du clinicien.",
           "code": "Code", "connect": "Connecter", "wrong": "Ce code n'est pas le bon. Réessayez.",
           "wait": "Trop de codes erronés. Attendez {seconds} secondes puis réessayez.",
           "reload": "La page était trop ancienne. Saisissez le code à nouveau.",
           "pressed": "Vous avez appuyé sur :", "moved": "Le robot est passé à autre chose : regardez l'écran à nouveau.",
           "done": "Terminé", "again": "Recommencer", "sent": "Votre dessin a été remis.",
           "offline": "Pas de connexion avec le robot. Nouvelle tentative…", "over": "Le test est terminé. Merci !",
           "none": "Ce robot ne fait pas de test avec cette tablette en ce moment."},
}
"""The page's own words, per language (the question and options are the robot's)."""


@dataclass
class TabletSlot:
    """The web tablet a robot's session shows, as the console's runner gives it.

    Attributes:
        device: the session's tablet device.
        code: the pairing code the console shows for the session.
        lang: the session's language (the page's words and ``<html lang>``).
    """

    device: WebTablet
    code: str
    lang: str


Lookup = Callable[[str], TabletSlot | None]
"""A robot's id -> its session's web tablet, or None when it runs no session with one."""


@dataclass
class _Pairing:
    robot: str
    code: str
    csrf: str = field(default_factory=lambda: secrets.token_urlsafe(32))


class Pairings:
    """The browsers paired with a robot's tablet, by token, in memory (a restart unpairs them).

    A pairing holds for its robot's session: one made with another code (an earlier
    session's) is no pairing. At most :attr:`limit` are kept, the oldest dropped first.
    """

    limit = 256

    def __init__(self) -> None:
        self._by_token: OrderedDict[str, _Pairing] = OrderedDict()
        self._lock = threading.Lock()

    def open(self, robot: str, code: str) -> str:
        """Pair a browser with ``robot``'s session of pairing code ``code``; its token."""
        token = secrets.token_urlsafe(32)
        with self._lock:
            self._by_token[token] = _Pairing(robot, code)
            while len(self._by_token) > self.limit:
                self._by_token.popitem(last=False)
        return token

    def paired(self, robot: str, code: str) -> bool:
        """Whether some browser is paired with ``robot``'s session of code ``code``."""
        with self._lock:
            return any(p.robot == robot and _same(p.code, code) for p in self._by_token.values())

    def get(self, token: str | None, robot: str, code: str) -> _Pairing | None:
        """The pairing of ``token`` if it is for ``robot``'s session of code ``code``."""
        if not token:
            return None
        with self._lock:
            p = self._by_token.get(token)
            if p is not None and p.robot == robot and not _same(p.code, code):
                del self._by_token[token]  # a session that is over: the token is dead
                return None
        return p if p is not None and p.robot == robot else None


class Throttle:
    """Wrong pairing codes, per key (robot and client): after :data:`FREE_TRIES` of them,
    each further try must wait, 5 s doubling to :data:`MAX_WAIT_S`; a right code forgets them.

    Args:
        clock: seconds, monotonic (tests give their own).
    """

    limit = 1024  # keys kept, the oldest dropped first

    def __init__(self, clock: Callable[[], float] = time.monotonic) -> None:
        self._clock = clock
        self._wrong: OrderedDict[tuple[str, str], tuple[int, float]] = OrderedDict()  # n, until
        self._lock = threading.Lock()

    def wait(self, key: tuple[str, str]) -> float:
        """Seconds ``key`` must still wait before it may try a code (0: it may now)."""
        with self._lock:
            _, until = self._wrong.get(key, (0, 0.0))
        return max(0.0, until - self._clock())

    def failed(self, key: tuple[str, str]) -> float:
        """A wrong code from ``key``; the seconds its next try must wait."""
        with self._lock:
            n, _ = self._wrong.pop(key, (0, 0.0))
            n += 1
            delay = 0.0 if n < FREE_TRIES else min(MAX_WAIT_S, 5.0 * 2 ** (n - FREE_TRIES))
            self._wrong[key] = (n, self._clock() + delay)
            while len(self._wrong) > self.limit:
                self._wrong.popitem(last=False)
        return delay

    def succeeded(self, key: tuple[str, str]) -> None:
        with self._lock:
            self._wrong.pop(key, None)


def routes(lookup: Lookup, *, poll_s: float = POLL_S, throttle: Throttle | None = None,
           pairings: Pairings | None = None) -> list[Route]:
    """The tablet's routes, over ``lookup`` (a robot's id -> its session's web tablet).

    Args:
        poll_s: the longest a state request waits for a change.
        throttle: counts wrong codes (default: a new one).
        pairings: the paired browsers (default: a new store).
    """
    tablets = _Tablets(lookup, poll_s, throttle or Throttle(), pairings or Pairings())
    return [
        Route("/tablet/{robot}", tablets.page, methods=["GET"], name="tablet"),
        Route("/tablet/{robot}/pair", tablets.pair, methods=["POST"], name="tablet_pair"),
        Route("/tablet/{robot}/state", tablets.state, methods=["GET"], name="tablet_state"),
        Route("/tablet/{robot}/press", tablets.press, methods=["POST"], name="tablet_press"),
        Route("/tablet/{robot}/draw", tablets.draw, methods=["POST"], name="tablet_draw"),
    ]


class _Tablets:
    """The endpoints, sharing the lookup, the pairings and the throttle."""

    def __init__(self, lookup: Lookup, poll_s: float, throttle: Throttle, pairings: Pairings) -> None:
        self.lookup = lookup
        self.poll_s = float(poll_s)
        self.throttle = throttle
        self.pairings = pairings
        self.env = Environment(loader=FileSystemLoader(HERE / "templates"),
                               autoescape=select_autoescape(default=True), trim_blocks=True, lstrip_blocks=True)
        self._polls: dict[str, int] = {}
        self._polls_lock = threading.Lock()

    # -- pages -------------------------------------------------------------------

    async def page(self, request: Request) -> Response:
        robot, slot = self._slot(request)
        if slot is None:
            return self._render(request, "none", robot, "en", status=404)
        pairing = self._paired(request, robot, slot)
        if pairing is None:
            return self._pair_form(request, robot, slot)
        return self._render(request, "tablet", robot, slot.lang, csrf=pairing.csrf,
                            state=self._state_of(slot, slot.device.state()))

    async def pair(self, request: Request) -> Response:
        robot, slot = self._slot(request)
        if slot is None:
            return self._render(request, "none", robot, "en", status=404)
        key = (robot, request.client.host if request.client else "")
        form = await _form(request, MAX_PRESS_BYTES)
        if form is None:
            return self._pair_form(request, robot, slot, "reload", status=400)
        if not _same(form.get("csrf_token"), request.cookies.get(FORM_COOKIE)):
            return self._pair_form(request, robot, slot, "reload", status=403)
        wait = self.throttle.wait(key)
        if wait > 0:
            response = self._pair_form(request, robot, slot, "wait", status=429, seconds=wait)
            response.headers["retry-after"] = str(int(wait + 0.999))
            return response
        code = str(form.get("code") or "").strip()[:64]
        if not _same(code, slot.code):
            delay = self.throttle.failed(key)
            return self._pair_form(request, robot, slot, "wait" if delay else "wrong", status=403, seconds=delay)
        self.throttle.succeeded(key)
        token = self.pairings.open(robot, slot.code)
        response = RedirectResponse(self._base(request, robot), status_code=303)
        _cookie(request, response, COOKIE, token, self._base(request, robot))
        response.delete_cookie(FORM_COOKIE, path=self._base(request, robot), httponly=True, samesite="strict")
        return response

    # -- the page's calls ------------------------------------------------------------

    async def state(self, request: Request) -> Response:
        robot, slot = self._slot(request)
        if slot is None:
            return _json({"error": "this robot is running no test with a web tablet now"}, 404)
        if self._paired(request, robot, slot) is None:
            return _json({"error": "this browser is not paired with the robot: reload the page"}, 401)
        raw = request.query_params.get("since") or ""
        since = _number(raw)
        if raw and since is None:
            return _json({"error": f"since is the version of the state the page has, not {raw[:20]!r}"}, 400)
        device = slot.device
        if since is None or since != device.version or not self._may_wait(robot):
            return _json(self._state_of(slot, device.state()))
        try:
            now = await run_in_threadpool(device.wait_change, since, self.poll_s)
        finally:
            self._waited(robot)
        return _json(self._state_of(slot, now))

    async def press(self, request: Request) -> Response:
        return await self._act(request, MAX_PRESS_BYTES, self._press)

    async def draw(self, request: Request) -> Response:
        return await self._act(request, MAX_DRAW_BYTES, self._draw)

    def _press(self, slot: TabletSlot, data: dict[str, Any]) -> Response:
        option, version = _number(data.get("option")), _number(data.get("version"))
        if option is None or (data.get("version") not in (None, "") and version is None):
            return _json({"error": "a press gives the option number (and the version of the screen)"}, 400)
        labels = slot.device.state()["options"]
        try:
            slot.device.press(option, version)
        except PressRefused as e:
            return _json({"error": str(e)}, 409)
        label = labels[option - 1] if 0 < option <= len(labels) else ""
        return _json({"pressed": option, "label": label})

    def _draw(self, slot: TabletSlot, data: dict[str, Any]) -> Response:
        strokes, version = data.get("strokes"), _number(data.get("version"))
        if not isinstance(strokes, list) or (data.get("version") is not None and version is None):
            return _json({"error": "a drawing gives its strokes, lists of [x, y] points (and the version)"}, 400)
        try:
            slot.device.draw(strokes, version)
        except PressRefused as e:
            return _json({"error": str(e)}, 409)
        except (TypeError, ValueError) as e:
            return _json({"error": str(e)[:200]}, 400)
        return _json({"drawn": len(strokes)})

    async def _act(self, request: Request, limit: int,
                   act: Callable[[TabletSlot, dict[str, Any]], Response]) -> Response:
        """A press or a drawing: a paired browser, its CSRF token, a body of at most ``limit`` bytes."""
        robot, slot = self._slot(request)
        if slot is None:
            return _json({"error": "this robot is running no test with a web tablet now"}, 404)
        pairing = self._paired(request, robot, slot)
        if pairing is None:
            return _json({"error": "this browser is not paired with the robot: reload the page"}, 401)
        data = await _body(request, limit)
        if isinstance(data, Response):
            return data
        sent = request.headers.get("x-csrf-token") or data.get("csrf_token")
        if not _same(sent if isinstance(sent, str) else None, pairing.csrf):
            return _json({"error": "missing or wrong CSRF token: reload the page"}, 403)
        return act(slot, data)

    # -- helpers -----------------------------------------------------------------------

    def _slot(self, request: Request) -> tuple[str, TabletSlot | None]:
        robot = str(request.path_params["robot"])
        if not ROBOT_ID.fullmatch(robot):
            return robot[:64], None
        return robot, self.lookup(robot)

    def _paired(self, request: Request, robot: str, slot: TabletSlot) -> _Pairing | None:
        return self.pairings.get(request.cookies.get(COOKIE), robot, slot.code)

    def _may_wait(self, robot: str) -> bool:
        with self._polls_lock:
            if self._polls.get(robot, 0) >= MAX_POLLS:
                return False
            self._polls[robot] = self._polls.get(robot, 0) + 1
            return True

    def _waited(self, robot: str) -> None:
        with self._polls_lock:
            self._polls[robot] -= 1
            if not self._polls[robot]:
                del self._polls[robot]

    @staticmethod
    def _state_of(slot: TabletSlot, state: dict[str, Any]) -> dict[str, Any]:
        return {**state, "lang": state.get("lang") or slot.lang}

    @staticmethod
    def _base(request: Request, robot: str) -> str:
        """The page's path (the cookies' scope): under the app's root path, if any."""
        return str(request.url_for("tablet", robot=robot).path)

    def _pair_form(self, request: Request, robot: str, slot: TabletSlot, message: str = "",
                   status: int = 200, seconds: float = 0.0) -> Response:
        token = request.cookies.get(FORM_COOKIE) or secrets.token_urlsafe(24)
        response = self._render(request, "pair", robot, slot.lang, status=status, csrf=token,
                                message=message, seconds=int(seconds + 0.999))
        _cookie(request, response, FORM_COOKIE, token, self._base(request, robot))
        return response

    def _render(self, request: Request, mode: str, robot: str, lang: str, *, status: int = 200,
                **context: Any) -> Response:
        lang = lang if lang in TEXTS else "en"
        html = self.env.get_template("tablet.html").render(
            mode=mode, robot=robot, lang=lang, t=TEXTS[lang], base=self._base(request, robot)
            if ROBOT_ID.fullmatch(robot) else "", static=_static(request), **context)
        return HTMLResponse(html, status_code=status, headers=HEADERS)


def _static(request: Request) -> Callable[[str], str]:
    """The URL of one of the console's static files (``/static/NAME`` when the app has no
    route named ``static``)."""
    def url(name: str) -> str:
        try:
            return str(request.url_for("static", path=name).path)
        except NoMatchFound:
            return f"{request.scope.get('root_path', '')}/static/{name}"
    return url


def _cookie(request: Request, response: Response, name: str, value: str, path: str) -> None:
    response.set_cookie(name, value, httponly=True, samesite="strict", path=path,
                        secure=request.url.scheme == "https")


def _json(data: dict[str, Any], status: int = 200) -> JSONResponse:
    return JSONResponse(data, status_code=status, headers=HEADERS)


def _same(a: str | None, b: str | None) -> bool:
    return bool(a) and bool(b) and hmac.compare_digest(str(a).encode(), str(b).encode())


def _number(value: Any) -> int | None:
    """An int from JSON or a form field; None for anything else (a bool, a float, text)."""
    if isinstance(value, bool):
        return None
    if isinstance(value, int):
        return value
    if isinstance(value, str) and re.fullmatch(r"-?\d{1,9}", value.strip()):
        return int(value.strip())
    return None


async def _form(request: Request, limit: int) -> dict[str, str] | None:
    """A form's fields; None when the body is no form, has no length, or is longer than ``limit``."""
    length = request.headers.get("content-length", "")
    if not request.headers.get("content-type", "").startswith(
            ("application/x-www-form-urlencoded", "multipart/form-data")) \
            or not length.isdigit() or int(length) > limit:
        return None
    try:
        form: FormData = await request.form(max_files=0, max_fields=10, max_part_size=limit)
    except Exception:  # a malformed body (multipart's errors, a disconnect): no form, no traceback
        return None
    return {k: v for k, v in form.items() if isinstance(v, str)}


async def _body(request: Request, limit: int) -> dict[str, Any] | Response:
    """A press's or a drawing's fields, from JSON or a form; a 4xx response when there are none."""
    kind = request.headers.get("content-type", "")
    length = request.headers.get("content-length", "")
    if length.isdigit() and int(length) > limit:
        return _json({"error": f"the request is larger than {limit} bytes"}, 413)
    if kind.startswith(("application/x-www-form-urlencoded", "multipart/form-data")):
        form = await _form(request, limit)
        return form if form is not None else _json({"error": "a malformed form"}, 400)
    body = bytearray()
    try:
        async for chunk in request.stream():
            body += chunk
            if len(body) > limit:
                return _json({"error": f"the request is larger than {limit} bytes"}, 413)
    except ClientDisconnect:
        return _json({"error": "the request was cut"}, 400)
    try:
        data = json.loads(body.decode("utf-8")) if body else {}
    except (UnicodeDecodeError, ValueError, RecursionError):
        return _json({"error": "the body is neither JSON nor a form"}, 400)
    if not isinstance(data, dict):
        return _json({"error": "the body is a JSON object: {\"option\": N, \"version\": V}"}, 400)
    return data
