"""The console over HTTP (Starlette's TestClient): access, CSRF, hostile input, the
pages' content, reviews, and Pause / Resume / Stop acting on the DSR."""

from __future__ import annotations

import json
import re
import sqlite3
import time
from pathlib import Path

import pytest

from clarc.session import accounts
from clarc.session.store import Store
from tests.web.console_fixtures import HOSTILE, PASSWORD, client_for, csrf, login, make_store


@pytest.fixture(scope="module")
def db(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return make_store(tmp_path_factory.mktemp("console"))


@pytest.fixture
def client(db: Path, tmp_path: Path):
    c = client_for(db, tmp_path / "runs")
    assert login(c).status_code == 303
    yield c
    c.app.state.console.stop_all(wait=60)


def _routes(app) -> list[tuple[str, str]]:
    out = []
    for r in app.routes:
        path = getattr(r, "path", "")
        if path.startswith(("/static", "/login", "/tablet")) or path == "/":
            continue
        sample = re.sub(r"\{sid:id\}|\{nid:id\}", "1", path)
        sample = re.sub(r"\{[a-z]+(:str)?\}", "x", sample)
        for m in sorted(getattr(r, "methods", None) or {"GET"}):
            if m != "HEAD":
                out.append((m, sample))
    return out


def test_every_route_but_login_and_assets_needs_a_login(db, tmp_path):
    c = client_for(db, tmp_path / "runs")
    routes = _routes(c.app)
    assert len(routes) >= 20
    for method, path in routes:
        r = c.request(method, path, follow_redirects=False)
        if path.startswith("/api/"):
            assert r.status_code == 401 and r.json()["error"], (method, path)
        else:
            assert r.status_code == 303 and r.headers["location"].startswith("/login?next="), (method, path)
    assert c.get("/static/console.css").status_code == 200
    assert c.get("/login").status_code == 200


def test_every_state_changing_request_needs_the_csrf_token(client):
    for method, path in _routes(client.app):
        if method != "POST":
            continue
        for token in ({}, {"csrf_token": "wrong"}):
            r = client.post(path, data={"patient": "P1", **token}, follow_redirects=False)
            assert r.status_code == 403, (path, token, r.status_code)
        r = client.post(path, headers={"x-csrf-token": "wrong"}, follow_redirects=False)
        assert r.status_code == 403, path
    with Store(client.app.state.db) as store:  # nothing was written by the refused requests
        assert not store.query("SELECT * FROM sessions WHERE status = 'scheduled'")


def test_a_login_needs_its_csrf_token_and_the_right_password(db, tmp_path):
    c = client_for(db, tmp_path / "runs")
    assert c.post("/login", data={"username": "C01", "password": PASSWORD}).status_code == 403
    r = login(c, password="wrong password")
    assert r.status_code == 401 and "Wrong username or password" in r.text
    assert login(c, user="nobody").status_code == 401
    with Store(db) as store:
        assert accounts.failures(store, "C01") >= 1
        assert any(a["action"] == "login failed" for a in accounts.audit_log(store))
    r = login(c)
    assert r.status_code == 303
    cookie = r.headers["set-cookie"]
    assert "HttpOnly" in cookie and "SameSite=strict" in cookie.replace("Strict", "strict")


def test_repeated_failures_are_slowed():
    assert [accounts.failure_delay(n) for n in (0, 2, 3, 4, 5, 9)] == [0, 0, 1, 2, 4, 8]


def test_a_disabled_clinician_cannot_log_in_and_is_logged_out(db, tmp_path):
    c = client_for(db, tmp_path / "runs")
    assert login(c, user="C02").status_code == 401
    with Store(db) as store:
        accounts.add_clinician(store, "C03", "Dr. Soon Gone", PASSWORD)
    assert login(c, user="C03").status_code == 303
    assert c.get("/today").status_code == 200
    with Store(db) as store:
        accounts.disable(store, "C03")
    r = c.get("/today", follow_redirects=False)
    assert r.status_code == 303 and r.headers["location"].startswith("/login")


def test_markup_in_names_spoken_text_and_messages_is_inert_everywhere(client):
    with Store(client.app.state.db) as store:
        sid = store.sessions()[0]["id"]
        other = store.sessions()[1]["id"]
    pages = ["/today", "/sessions", f"/sessions/{sid}", "/patients/P1", f"/compare?s={sid}&s={other}",
             "/notifications", "/audit", "/start"]
    for page in pages:
        r = client.get(page)
        assert r.status_code == 200, page
        assert HOSTILE not in r.text and "<script>alert" not in r.text, page
        assert "script-src 'self'" in r.headers["content-security-policy"]
    assert "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt;" in client.get(f"/sessions/{sid}").text


def test_sql_looking_input_is_data(client):
    token = csrf(client)
    r = client.post("/schedule", data={"patient": "P1'; DROP TABLE sessions;--", "protocol": "barthel",
                                       "csrf_token": token}, follow_redirects=False)
    assert r.status_code == 400 and "patient id" in r.text
    r = client.post("/schedule", data={"patient": "P77", "name": "Robert'); DROP TABLE patients;--",
                                       "protocol": "barthel", "lang": "en", "room": "room1",
                                       "csrf_token": token}, follow_redirects=False)
    assert r.status_code == 303
    assert "Robert&#39;); DROP TABLE patients;--" in client.get("/today?q=Robert").text
    r = client.get("/today", params={"q": "' OR 1=1 --"})
    assert r.status_code == 200 and "No patient matches" in r.text
    with Store(client.app.state.db) as store:
        assert store.query("SELECT COUNT(*) AS n FROM patients")[0]["n"] >= 2


def test_a_review_keeps_the_robots_score_and_a_bad_score_writes_nothing(client):
    with Store(client.app.state.db) as store:
        sid = [s for s in store.sessions() if s["status"] == "done"][-1]["id"]
        robot = store.session(sid)["items"]["feeding"]["score"]
    new = 0 if robot != 0 else 5
    token = csrf(client)
    bad = client.post(f"/sessions/{sid}/review", data={"item": "feeding", "score": "7", "reason": "x",
                                                       "csrf_token": token}, follow_redirects=False)
    assert bad.status_code == 400 and "not a possible score" in bad.text and "Traceback" not in bad.text
    assert client.post(f"/sessions/{sid}/review", data={"item": "feeding", "score": str(new), "reason": "",
                                                        "csrf_token": token}).status_code == 400
    r = client.post(f"/sessions/{sid}/review", data={"item": "feeding", "score": str(new),
                                                     "reason": "watched her eat", "csrf_token": token})
    assert r.status_code == 200
    with Store(client.app.state.db) as store:
        s = store.session(sid)
        assert s["items"]["feeding"]["score"] == robot and s["items"]["feeding"]["final_score"] == new
        assert [x["note"] for x in s["items"]["feeding"]["reviews"]] == ["watched her eat"]
        assert any(a["action"] == "reviewed" and a["session"] == sid for a in accounts.audit_log(store))
    row = re.search(r'id="item-feeding".*?</tr>', r.text, re.S).group(0)
    assert f'class="robot">{robot}<' in row and f'class="final">{new}' in row


def test_unknown_ids_and_bad_requests_are_messages_not_tracebacks(client):
    for path, status in [("/sessions/999999", 404), ("/patients/nobody", 404), ("/api/live/999999", 404),
                         ("/compare?s=1", 400), ("/compare?s=1&s=abc", 400), ("/sessions/1/audio/..%2Fcga.db", 404),
                         ("/api/sessions/1/dsr?t=nan", 400), ("/nowhere", 404)]:
        r = client.get(path)
        assert r.status_code == status, (path, r.status_code)
        assert "Traceback" not in r.text and "File \"" not in r.text
    token = csrf(client)
    r = client.post("/start", data={"patient": "P1", "protocol": "nope", "csrf_token": token})
    assert r.status_code == 400 and "no protocol" in r.text


def test_a_store_from_a_newer_clarc_is_refused_with_a_message(tmp_path):
    db = tmp_path / "new.db"
    with sqlite3.connect(db) as con:
        con.execute("PRAGMA user_version = 99")
    c = client_for(db, tmp_path / "runs")
    r = c.get("/login")  # the login page needs no store
    assert r.status_code == 200
    page = c.get("/login")
    token = re.search(r'name="csrf_token" value="([^"]+)"', page.text).group(1)
    r = c.post("/login", data={"username": "C01", "password": PASSWORD, "csrf_token": token})
    assert r.status_code == 409 and "newer than this clarc knows" in r.text and "Traceback" not in r.text


def _wait(client, sid, until, timeout=60.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        v = client.get(f"/api/live/{sid}").json()
        if until(v):
            return v
        time.sleep(0.1)
    raise AssertionError(f"session {sid}: {v}")


def test_pause_resume_and_stop_are_the_clinicians_edits_of_the_dsr(client):
    token = csrf(client)
    r = client.post("/start", data={"patient": "P1", "protocol": "barthel", "lang": "en", "room": "room9",
                                    "tablet": "sim", "speed": "20", "csrf_token": token}, follow_redirects=False)
    assert r.status_code == 303
    sid = int(r.headers["location"].rsplit("/", 1)[1])
    again = client.post("/start", data={"patient": "P1", "protocol": "barthel", "room": "room9",
                                        "csrf_token": token})
    assert again.status_code == 409 and "is running session" in again.text
    _wait(client, sid, lambda v: v["status"] == "running" and v["time"] > 5)
    h = {"x-csrf-token": token}
    assert client.post(f"/api/live/{sid}/pause", data={"reason": "a phone call"}, headers=h).json()["ok"]
    v = _wait(client, sid, lambda v: v["paused"])
    done = v["done"]
    time.sleep(1.5)  # 30 s of session time: nothing is asked while paused
    assert client.get(f"/api/live/{sid}").json()["done"] == done
    client.post(f"/api/live/{sid}/resume", headers=h)
    _wait(client, sid, lambda v: not v["paused"] and v["done"] > done)
    client.post(f"/api/live/{sid}/stop", data={"reason": "the patient is tired"}, headers=h)
    v = _wait(client, sid, lambda v: v["status"] not in ("starting", "running"))
    assert v["status"] == "interrupted"
    run = client.app.state.console.runs[sid]
    res = json.loads((run.out / "results.json").read_text())
    assert "the patient is tired" in (res.get("reason") or "")
    edits = [json.loads(line) for line in (run.out / "journal.jsonl").open()
             if '"agent": "clinician"' in line]
    attrs = [op["attrs"] for e in edits for op in e["ops"]]
    assert [a.get("paused") or a.get("acknowledged") or a.get("stopped") for a in attrs] == [True, True, True]
    with Store(client.app.state.db) as store:
        actions = [a["action"] for a in accounts.audit_log(store) if a["session"] == sid]
        assert {"started", "pause", "resume", "stop"} <= set(actions)


def test_guesses_sent_at_once_are_paced_as_guesses_in_a_row(db, tmp_path):
    import concurrent.futures

    c = client_for(db, tmp_path / "runs").__enter__()  # one event loop for all, as under uvicorn
    page = c.get("/login")
    token = re.search(r'name="csrf_token" value="([^"]+)"', page.text).group(1)
    with Store(db) as store:
        accounts.add_clinician(store, "C09", "Dr. Target", PASSWORD)

    def guess(k: int) -> float:
        t0 = time.monotonic()
        r = c.post("/login", data={"username": "C09", "password": f"guess {k}", "csrf_token": token})
        assert r.status_code == 401
        return time.monotonic() - t0
    t0 = time.monotonic()
    with concurrent.futures.ThreadPoolExecutor(4) as pool:
        list(pool.map(guess, range(4)))
    assert time.monotonic() - t0 >= 1.0  # the fourth waited for the three before it: 1 s
    c.__exit__(None, None, None)
    with Store(db) as store:
        assert accounts.failures(store, "C09") == 4


def test_ids_too_big_or_not_ascii_digits_are_not_found_not_errors(client):
    for path in ["/sessions/99999999999999999999/report", "/api/sessions/99999999999999999999/dsr",
                 "/sessions/99999999999999999999", "/sessions/1²"]:
        assert client.get(path).status_code == 404, path
    assert client.get("/sessions?page=99999999999999999999999").status_code == 200
    for path in ["/start?session=²", "/compare?s=²&s=1"]:
        r = client.get(path)
        assert r.status_code in (400, 404) and "internal error" not in r.text, path
    r = client.post("/notifications/99999999999999999999/read", data={"csrf_token": csrf(client)})
    assert r.status_code == 404


def test_the_report_keeps_its_sandbox_and_another_host_is_refused(client):
    with Store(client.app.state.db) as store:
        sid = [s for s in store.sessions() if s["status"] == "done"][0]["id"]
    policy = client.get(f"/sessions/{sid}/report").headers["content-security-policy"]
    assert policy.startswith("sandbox") and "script-src" not in policy
    assert client.get("/today", headers={"host": "evil.example"}).status_code == 400


def test_an_incomplete_session_says_so_and_is_signed_off_only_with_a_note(client, db, tmp_path):
    from clarc.session.engine import SessionConfig, SessionEngine
    from clarc.session.scenario import load_scenario

    scenario = load_scenario("long_absence")
    scenario.patient = {"id": "P1", "name": "Ana"}
    SessionEngine(SessionConfig(scenario=scenario, out=tmp_path / "absent", db=db)).run()
    with Store(db) as store:
        sid = store.sessions()[-1]["id"]
        assert store.session(sid)["status"] == "interrupted"
    page = client.get(f"/sessions/{sid}").text
    assert 'id="reason"' in page and "did not come back" in page and "clarc run --resume" in page
    scenario = load_scenario("two_skipped_calls_clinician")
    scenario.patient = {"id": "P1", "name": "Ana"}
    SessionEngine(SessionConfig(scenario=scenario, out=tmp_path / "skipped", db=db)).run()
    with Store(db) as store:
        sid = store.sessions()[-1]["id"]
    page = client.get(f"/sessions/{sid}").text
    assert 'id="band-note"' in page and "not interpreted" in page
    token = csrf(client)
    r = client.post(f"/sessions/{sid}/signoff", data={"note": "", "csrf_token": token})
    assert r.status_code == 409 and "say in the note why" in r.text
    r = client.post(f"/sessions/{sid}/signoff", data={"note": "patient left; retest next week", "csrf_token": token})
    assert r.status_code == 200 and "Signed off by Dr. Vega" in r.text  # the console never renames a clinician


def test_a_booked_test_starts_only_as_it_was_booked(client):
    token = csrf(client)
    client.post("/schedule", data={"patient": "P55", "name": "Booked", "protocol": "barthel", "lang": "en",
                                   "room": "room5", "csrf_token": token})
    with Store(client.app.state.db) as store:
        sid = store.query("SELECT id FROM sessions WHERE patient = 'P55'")[0]["id"]
    r = client.post("/start", data={"session": str(sid), "patient": "P1", "protocol": "mmse", "room": "room5",
                                    "csrf_token": token})
    assert r.status_code == 400 and "booked as barthel for P55" in r.text
    with Store(client.app.state.db) as store:
        assert store.session(sid)["status"] == "scheduled"
    assert not any(a["action"] == "started" and a["session"] == sid
                   for a in accounts.audit_log(Store(client.app.state.db)))


@pytest.mark.slow  # a distributed session: one agent process per agent
def test_distributed_the_clinicians_pause_reaches_the_agents_processes(client):
    token = csrf(client)
    r = client.post("/start", data={"patient": "P1", "protocol": "barthel", "room": "room8", "mode": "distributed",
                                    "speed": "100", "csrf_token": token}, follow_redirects=False)
    sid = int(r.headers["location"].rsplit("/", 1)[1])
    h = {"x-csrf-token": token}
    _wait(client, sid, lambda v: v["status"] == "running" and v["done"] >= 1, timeout=120)
    client.post(f"/api/live/{sid}/pause", headers=h)
    v = _wait(client, sid, lambda v: v["paused"], timeout=60)
    time.sleep(1.0)  # 100 s of session time: PELEA, in its own process, asks nothing more
    assert client.get(f"/api/live/{sid}").json()["done"] <= v["done"] + 1
    client.post(f"/api/live/{sid}/stop", data={"reason": "end of the check"}, headers=h)
    v = _wait(client, sid, lambda v: v["status"] not in ("starting", "running"), timeout=120)
    assert v["status"] == "interrupted" and v["done"] < v["items"]
