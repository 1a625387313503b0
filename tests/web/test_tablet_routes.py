"""/tablet/ROBOT: pairing, the state, presses as the tablet's events, and a whole Barthel
session answered by a person on the web tablet."""

from __future__ import annotations

import re
import threading
import time
import warnings
from pathlib import Path
from typing import Any, Callable

import pytest
from starlette.applications import Starlette
from starlette.routing import Mount
from starlette.staticfiles import StaticFiles

with warnings.catch_warnings():  # starlette 1.x asks for httpx2; httpx still works
    warnings.simplefilter("ignore")
    from starlette.testclient import TestClient

from clarc.session.engine import SessionConfig, SessionEngine
from clarc.web.tablet import COOKIE, FREE_TRIES, HERE, TabletSlot, Throttle, routes
from hal import profile as hal_profile
from hal.base import Event
from hal.clock import VirtualClock
from hal.webtablet import WebTablet

CODE = "482913"
OPTIONS = ["I cannot eat on my own", "I need help", "I eat on my own"]


class Rig:
    """A web tablet on a virtual clock, served alone (with the console's static files)."""

    def __init__(self, lang: str = "en", **options: Any) -> None:
        self.clock = VirtualClock()
        self.events: list[Event] = []
        self.device = WebTablet(clock=self.clock, emit=self.events.append)
        self.slot: TabletSlot | None = TabletSlot(self.device, CODE, lang)
        self.now = [0.0]
        options.setdefault("throttle", Throttle(clock=lambda: self.now[0]))
        app = Starlette(routes=[*routes(lambda robot: self.slot if robot == "r1" else None,
                                        poll_s=0.05, **options),
                                Mount("/static", StaticFiles(directory=HERE / "static"), name="static")])
        self.client = TestClient(app, raise_server_exceptions=True)

    def form_token(self, html: str) -> str:
        return re.search(r'name="csrf_token" value="([^"]+)"', html).group(1)

    def pair(self, code: str = CODE) -> Any:
        token = self.form_token(self.client.get("/tablet/r1").text)
        return self.client.post("/tablet/r1/pair", data={"code": code, "csrf_token": token},
                                follow_redirects=False)

    def paired(self) -> str:
        """Pair; the page's CSRF token for presses."""
        assert self.pair().status_code == 303
        page = self.client.get("/tablet/r1")
        return re.search(r'data-csrf="([^"]+)"', page.text).group(1)

    def touches(self) -> list[str]:
        return [str(e) for e in self.events if e.name in ("touched", "ignored_touch")]


def test_an_unpaired_browser_gets_the_pairing_form_in_the_sessions_language() -> None:
    rig = Rig(lang="es")
    page = rig.client.get("/tablet/r1")
    assert page.status_code == 200
    assert '<html lang="es">' in page.text and "Conectar esta tableta" in page.text
    assert re.search(r'<input id="code" name="code"[^>]*inputmode="numeric"', page.text)
    assert rig.form_token(page.text)
    assert "<script" not in page.text  # the form needs no script
    assert "script-src 'self'" in page.headers["content-security-policy"]
    cookie = page.headers["set-cookie"]
    assert "HttpOnly" in cookie and "SameSite=strict" in cookie and "Path=/tablet/r1" in cookie


def test_a_wrong_code_is_refused_and_a_few_slow_the_next_tries() -> None:
    rig = Rig()
    for _ in range(FREE_TRIES - 1):
        wrong = rig.pair("000000")
        assert wrong.status_code == 403 and "That code is not right" in wrong.text
        assert f"{COOKIE}=" not in wrong.headers.get("set-cookie", "")
    third = rig.pair("111111")
    assert third.status_code == 403 and "Wait 5 seconds" in third.text
    held = rig.pair(CODE)  # even the right code waits its turn
    assert held.status_code == 429 and held.headers["retry-after"] == "5"
    rig.now[0] += 5.0
    assert rig.pair(CODE).status_code == 303  # and then pairs, forgetting the wrong ones


def test_the_pairing_form_needs_its_csrf_token_and_a_form() -> None:
    rig = Rig()
    rig.client.get("/tablet/r1")
    assert rig.client.post("/tablet/r1/pair", data={"code": CODE, "csrf_token": "forged"}).status_code == 403
    assert rig.client.post("/tablet/r1/pair", content=b"\xff\x00", headers={
        "content-type": "multipart/form-data; boundary=x"}).status_code == 400  # no traceback


def test_the_right_code_pairs_with_a_cookie_that_is_not_the_code() -> None:
    rig = Rig()
    assert rig.client.get("/tablet/r1/state").status_code == 401
    done = rig.pair()
    assert done.status_code == 303 and done.headers["location"] == "/tablet/r1"
    cookie = next(c for c in done.headers.get_list("set-cookie") if c.startswith(COOKIE + "="))
    assert "HttpOnly" in cookie and "SameSite=strict" in cookie and "Path=/tablet/r1" in cookie
    assert CODE not in cookie
    rig.device.show("", OPTIONS)
    state = rig.client.get("/tablet/r1/state").json()
    assert (state["version"], state["options"], state["lang"]) == (1, OPTIONS, "en")
    rig.slot = TabletSlot(rig.device, "777777", "en")  # a new session: a new code, pair again
    assert rig.client.get("/tablet/r1/state").status_code == 401
    assert "Connect this tablet" in rig.client.get("/tablet/r1").text


def test_the_state_long_polls_until_the_robot_shows_something() -> None:
    rig = Rig()
    rig.paired()
    t0 = time.perf_counter()
    assert rig.client.get("/tablet/r1/state?since=0").json()["version"] == 0  # timed out (poll_s)
    assert time.perf_counter() - t0 >= 0.04
    threading.Timer(0.02, lambda: rig.device.show("", OPTIONS)).start()
    assert rig.client.get("/tablet/r1/state?since=0").json()["options"] == OPTIONS
    assert rig.client.get("/tablet/r1/state?since=x").status_code == 400


def test_a_press_needs_the_csrf_token() -> None:
    rig = Rig()
    csrf = rig.paired()
    rig.device.show("", OPTIONS)
    assert rig.client.post("/tablet/r1/press", json={"option": 1}).status_code == 403
    assert rig.client.post("/tablet/r1/press", json={"option": 1},
                           headers={"X-CSRF-Token": "forged"}).status_code == 403
    rig.clock.advance(1.0)
    assert rig.touches() == []
    assert rig.client.post("/tablet/r1/press", data={"option": "2", "csrf_token": csrf}).status_code == 200
    rig.clock.advance(1.0)
    assert rig.touches() == ["tablet.touched(option=2)"]


def test_a_press_of_a_shown_option_is_the_devices_event() -> None:
    rig = Rig()
    csrf = rig.paired()
    rig.clock.set(42.0)
    rig.device.show("", OPTIONS)
    pressed = rig.client.post("/tablet/r1/press", json={"option": 3, "version": 1}, headers={"X-CSRF-Token": csrf})
    assert pressed.json() == {"pressed": 3, "label": "I eat on my own"}
    rig.clock.advance(0.0)
    assert rig.touches() == ["tablet.touched(option=3)"]
    assert [e.time for e in rig.events if e.name == "touched"] == [42.0]


def test_a_press_not_on_the_screen_is_a_409_with_a_reason() -> None:
    rig = Rig()
    csrf = rig.paired()
    press: Callable[..., Any] = lambda **body: rig.client.post(  # noqa: E731
        "/tablet/r1/press", json=body, headers={"X-CSRF-Token": csrf})
    nothing = press(option=1)
    assert nothing.status_code == 409 and "nothing is shown" in nothing.json()["error"]
    rig.device.show("", OPTIONS)
    assert "not on the tablet" in press(option=9).json()["error"]
    rig.device.show("", ["Yes", "No"])  # the page still showed version 1
    assert "changed the screen" in press(option=1, version=1).json()["error"]
    assert press(option="one").status_code == 400 and press(option=True).status_code == 400
    assert rig.client.post("/tablet/r1/press", content=b"[1]", headers={
        "X-CSRF-Token": csrf, "content-type": "application/json"}).status_code == 400
    rig.clock.advance(1.0)
    assert rig.touches() == []


def test_a_question_holding_script_is_escaped_in_the_page() -> None:
    rig = Rig()
    rig.paired()
    rig.device.show("<script>alert('x')</script>", ["<img src=x onerror=alert(1)>", "No"], title="<b>T</b>")
    page = rig.client.get("/tablet/r1").text
    assert "<script>alert" not in page and "<img src=x" not in page and "<b>T</b>" not in page
    assert "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt;" in page and "&lt;img src=x" in page
    assert re.findall(r"<script[^>]*>", page) == ['<script src="/static/tablet.js" defer>']
    assert re.search(r"<[^<>]*\son[a-z]+\s*=", page) is None  # no inline event handler
    assert rig.client.get("/static/tablet.js").status_code == 200


def test_the_page_shows_big_buttons_and_waits_when_nothing_is_shown() -> None:
    rig = Rig(lang="fr")
    rig.paired()
    waiting = rig.client.get("/tablet/r1").text
    assert '<html lang="fr">' in waiting and "En attente du robot" in waiting
    rig.device.show("", OPTIONS)
    page = rig.client.get("/tablet/r1").text
    assert page.count('class="option"') == 3 and 'data-option="3"' in page
    css = (HERE / "static" / "tablet.css").read_text()
    assert re.search(r"html \{ font-size: (\d+)px", css) and int(re.search(r"html \{ font-size: (\d+)px",
                                                                           css).group(1)) >= 32
    assert int(re.search(r"min-height: (\d+)px", css).group(1)) >= 80
    js = (HERE / "static" / "tablet.js").read_text()
    assert "innerHTML" not in js and "X-CSRF-Token" in js


def test_a_robot_with_no_web_tablet_session_is_a_404_not_a_form() -> None:
    rig = Rig()
    assert rig.client.get("/tablet/r2").status_code == 404
    assert rig.client.get("/tablet/r2/state").status_code == 404
    assert rig.client.get("/tablet/bad;id").status_code == 404
    assert rig.client.post("/tablet/r2/press", json={"option": 1}).status_code == 404


def test_a_drawing_on_the_canvas_is_the_drawn_event() -> None:
    rig = Rig()
    csrf = rig.paired()
    rig.device.show("Write a sentence", canvas=True)
    done = rig.client.post("/tablet/r1/draw", json={"strokes": [[[1, 2], [3, 4]]], "version": 1},
                           headers={"X-CSRF-Token": csrf})
    assert done.status_code == 200
    rig.clock.advance(0.0)
    assert [e.args for e in rig.events if e.name == "drawn"] == [{"strokes": [[[1.0, 2.0], [3.0, 4.0]]]}]
    bad = rig.client.post("/tablet/r1/draw", json={"strokes": [["x"]]}, headers={"X-CSRF-Token": csrf})
    assert bad.status_code == 400


# -- a whole session, answered on the web tablet ------------------------------------------


def run_web_session(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, *, speed: float,
                    again_after: float | None, **config: Any) -> tuple[dict[str, Any], int]:
    """A Barthel session on the ``web`` profile in a thread; this thread is the patient, on the
    page's routes: it presses option 1 when the buttons light up, and (``again_after``) again
    when the robot has not moved on that many seconds of session time later. The results, and
    the presses made."""
    opened: list[hal_profile.Devices] = []
    real_open = hal_profile.open_devices

    def spy(*args: Any, **kwargs: Any) -> hal_profile.Devices:
        opened.append(real_open(*args, **kwargs))
        return opened[-1]
    monkeypatch.setattr(hal_profile, "open_devices", spy)
    outcome: list[Any] = []
    failed: list[BaseException] = []

    def session() -> None:
        try:
            outcome.append(SessionEngine(SessionConfig(hal="web", db=None, out=tmp_path / "s", speed=speed,
                                                       **config)).run())
        except BaseException as e:  # handed to the test
            failed.append(e)
    runner = threading.Thread(target=session, daemon=True)
    runner.start()
    deadline = time.monotonic() + 30
    while not opened and runner.is_alive() and time.monotonic() < deadline:
        time.sleep(0.005)
    assert opened, failed
    device = opened[0]["tablet"]
    assert isinstance(device, WebTablet)
    slot = TabletSlot(device, CODE, "en")
    app = Starlette(routes=routes(lambda robot: slot if robot == "room1" else None, poll_s=0.02))
    with TestClient(app) as client:
        token = re.search(r'name="csrf_token" value="([^"]+)"', client.get("/tablet/room1").text).group(1)
        client.post("/tablet/room1/pair", data={"code": CODE, "csrf_token": token})
        csrf = re.search(r'data-csrf="([^"]+)"', client.get("/tablet/room1").text).group(1)
        version, pressed_at, presses = -1, None, 0
        while runner.is_alive() and time.monotonic() < deadline:
            state = client.get(f"/tablet/room1/state?since={version}").json()
            fresh = state["version"] != version
            version = state["version"]
            due = fresh or (again_after is not None and pressed_at is not None
                            and device.clock.now() - pressed_at >= again_after)
            if state["options"] and due:
                r = client.post("/tablet/room1/press", json={"option": 1, "version": version},
                                headers={"X-CSRF-Token": csrf})
                assert r.status_code in (200, 409), r.text  # 409: the robot moved on meanwhile
                pressed_at, presses = device.clock.now(), presses + 1
    runner.join(10)
    assert not failed, failed
    assert outcome, "the session did not end in time"
    return outcome[0].results, presses


def test_a_person_takes_a_barthel_on_the_web_tablet(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    results, presses = run_web_session(tmp_path, monkeypatch, speed=60, again_after=2.0)
    assert results["status"] == "done"
    assert {k: (i["status"], i["by"], i["option"]) for k, i in results["items"].items()} == \
        {k: ("answered", "tablet", 1) for k in results["items"]}
    assert len(results["items"]) == 10 and presses >= 10


def test_a_press_while_the_robot_reads_the_options_answers(tmp_path: Path,
                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    # One press per question, as soon as the buttons light up; the first item is enough.
    results, _ = run_web_session(tmp_path, monkeypatch, speed=200, again_after=None, max_duration=40.0)
    first = results["items"]["feeding"]
    assert (first["status"], first["by"], first["tries"]) == ("answered", "tablet", 1)
