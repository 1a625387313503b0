"""What the console's tests share: a store with a clinician and finished sessions,
a logged-in client, and a live server on 127.0.0.1 for the browser."""

from __future__ import annotations

import re
import socket
import threading
import time
from pathlib import Path
from typing import Any

from starlette.testclient import TestClient

from clarc.session import accounts
from clarc.session.engine import SessionConfig, SessionEngine
from clarc.session.scenario import default_scenario
from clarc.session.store import Store
from clarc.web.app import create_app

PASSWORD = "correct horse battery"
HOSTILE = "<script>alert('x')</script>"


def make_store(folder: Path, sessions: int = 2) -> Path:
    """A store with clinician C01 (and a disabled C02) and ``sessions`` finished Barthels of
    patient P1, whose name holds markup; the first has a spoken text with markup too."""
    db = folder / "cga.db"
    with Store(db) as store:
        accounts.add_clinician(store, "C01", "Dr. Vega", PASSWORD)
        accounts.add_clinician(store, "C02", "Dr. Gone", PASSWORD)
        accounts.disable(store, "C02")
        store.ensure_patient("P1", f"Ana {HOSTILE}")
    for k in range(sessions):
        scenario = default_scenario("barthel")
        scenario.patient = {"id": "P1", "name": f"Ana {HOSTILE}"}
        SessionEngine(SessionConfig(scenario=scenario, out=folder / f"run{k}", db=db, seed=k + 1)).run()
    with Store(db) as store:
        sid = store.sessions()[0]["id"]
        store._db.execute("UPDATE sessions SET results_json = json_set(results_json, '$.items.feeding.heard', ?) "
                          "WHERE id = ?", (HOSTILE, sid))
        store._db.commit()
        store.notify(sid, "C01", f"message with {HOSTILE}", "2026-12-18T10:00:00")
    return db


def login(client: TestClient, user: str = "C01", password: str = PASSWORD) -> Any:
    page = client.get("/login")
    token = re.search(r'name="csrf_token" value="([^"]+)"', page.text).group(1)
    return client.post("/login", data={"username": user, "password": password, "csrf_token": token},
                       follow_redirects=False)


def csrf(client: TestClient) -> str:
    return re.search(r'name="csrf-token" content="([^"]+)"', client.get("/today").text).group(1)


def client_for(db: Path, runs: Path) -> TestClient:
    return TestClient(create_app(db, runs=runs), raise_server_exceptions=False)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class LiveServer:
    """The console under uvicorn on 127.0.0.1 and a free port, in a thread; stopped by close()."""

    def __init__(self, db: Path, runs: Path) -> None:
        import uvicorn

        self.port = free_port()
        self.app = create_app(db, runs=runs)
        self.server = uvicorn.Server(uvicorn.Config(self.app, host="127.0.0.1", port=self.port,
                                                    log_level="warning", access_log=False))
        self.thread = threading.Thread(target=self.server.run, daemon=True)
        self.thread.start()
        deadline = time.monotonic() + 20
        while not self.server.started:
            if time.monotonic() > deadline or not self.thread.is_alive():
                raise RuntimeError("the console did not start")
            time.sleep(0.05)
        self.url = f"http://127.0.0.1:{self.port}"

    def close(self) -> None:
        self.app.state.console.stop_all(wait=60)
        self.server.should_exit = True
        self.thread.join(15)
