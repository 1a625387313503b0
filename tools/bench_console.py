"""The console's speed: page times on a store of 10,000 sessions, and the delay
from a DSR change to the live view in a real browser.

Pages: a store is generated (``--sessions`` sessions, default 10,000, of
``--patients`` patients, each a stored Barthel with its items and a review in
one of ten), then Today, a session's Results, a patient's page, the Sessions
list and Compare (one patient's administrations) are each asked for
``--rounds`` times through the app in this process (Starlette's TestClient:
routing, the store's queries, the templates; no network). Median and p95.
The goal: under 200 ms each.

Live view: the console serves on 127.0.0.1 (uvicorn), chromium (Playwright)
opens the live page of a simulated Barthel run at ``--speed``, and the page
records, for every server-sent event, the time from the DSR change set that
made it (its wall-clock stamp, taken in the session's thread) to the page
having drawn it. p50, p95, p99 and max over all events. The goal: p99 under 250 ms.

    .venv/bin/python tools/bench_console.py [--sessions 10000] [--rounds 30] [--speed 20] [--md FILE]
"""

from __future__ import annotations

import argparse
import re
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _bench_common import machine_info  # noqa: E402

from clarc.session import accounts  # noqa: E402
from clarc.session.store import BARTHEL_SCORES, Store  # noqa: E402

PASSWORD = "bench password"


def make_store(db: Path, sessions: int, patients: int) -> None:
    with Store(db) as store:
        accounts.add_clinician(store, "C01", "Dr. Bench", PASSWORD)
        with store.transaction():
            for p in range(patients):
                store.ensure_patient(f"P{p:05d}", f"Patient {p}")
            for k in range(sessions):
                items = {}
                for j, (item, scores) in enumerate(BARTHEL_SCORES.items()):
                    score = scores[(k + j) % len(scores)]
                    items[item] = {"status": "answered", "option": scores.index(score) + 1, "score": score,
                                   "by": "voice", "tries": 1, "who": "patient", "heard": "option"}
                sid = store.save_results(None, {
                    "protocol": "barthel", "patient": f"P{k % patients:05d}", "lang": "en",
                    "status": "done", "items": items, "max_total": 100, "clinician": "C01",
                    "started": f"2026-{1 + k % 12:02d}-{1 + k % 28:02d}T10:00:00"})
                if k % 10 == 0:
                    store.review(sid, "feeding", 0, clinician="C01", note="bench")


def timed(client, path: str, rounds: int) -> tuple[float, float]:
    r = client.get(path)
    assert r.status_code == 200, (path, r.status_code, r.text[:200])
    times = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        r = client.get(path)
        times.append((time.perf_counter() - t0) * 1000)
        assert r.status_code == 200
    times.sort()
    return statistics.median(times), times[min(len(times) - 1, int(0.95 * len(times)))]


def bench_pages(folder: Path, sessions: int, patients: int, rounds: int) -> list[tuple[str, float, float]]:
    from starlette.testclient import TestClient

    from clarc.web.app import create_app

    db = folder / "cga.db"
    t0 = time.perf_counter()
    make_store(db, sessions, patients)
    print(f"store of {sessions} sessions made in {time.perf_counter() - t0:.1f} s ({db.stat().st_size / 1e6:.1f} MB)")
    client = TestClient(create_app(db, runs=folder / "runs"))
    page = client.get("/login")
    token = re.search(r'name="csrf_token" value="([^"]+)"', page.text).group(1)
    client.post("/login", data={"username": "C01", "password": PASSWORD, "csrf_token": token})
    with Store(db) as store:
        mid = sessions // 2
        same = [r["id"] for r in store.query("SELECT id FROM sessions WHERE patient = ? ORDER BY id", ("P00007",))]
    pages = [("Today", "/today"), ("Results", f"/sessions/{mid}"), ("Patient", "/patients/P00007"),
             ("Sessions (page 100)", "/sessions?page=100"),
             (f"Compare ({len(same)} sessions)", "/compare?" + "&".join(f"s={i}" for i in same))]
    return [(name, *timed(client, path, rounds)) for name, path in pages]


def bench_live(folder: Path, speed: float) -> dict[str, float] | None:
    chromium = shutil.which("chromium")
    if chromium is None:
        print("no chromium: the live-view delay is not measured", file=sys.stderr)
        return None
    from playwright.sync_api import sync_playwright

    from tests.web.console_fixtures import LiveServer

    db = folder / "live.db"
    with Store(db) as store:
        accounts.add_clinician(store, "C01", "Dr. Bench", PASSWORD)
        store.ensure_patient("P1", "Ana")
    server = LiveServer(db, folder / "live-runs")
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=chromium, args=["--no-sandbox", "--disable-gpu"])
            ctx = browser.new_context(base_url=server.url)
            page = ctx.new_page()
            page.goto("/login")
            page.fill("input[name=username]", "C01")
            page.fill("input[name=password]", PASSWORD)
            page.click("button[type=submit]")
            page.wait_for_url("**/today")
            page.goto("/start")
            page.select_option("select[name=patient]", "P1")
            page.fill("input[name=speed]", str(speed))
            page.click("button.primary")
            page.wait_for_url(re.compile(r".*/live/\d+$"))
            from playwright.sync_api import expect
            expect(page.locator("#status")).to_have_text(re.compile("done|interrupted|failed"), timeout=300_000)
            delays = sorted(page.evaluate("window.clarcDelays"))
            browser.close()
    finally:
        server.close()
    q = lambda f: delays[min(len(delays) - 1, int(f * len(delays)))]  # noqa: E731
    return {"events": len(delays), "p50": q(0.5), "p95": q(0.95), "p99": q(0.99), "max": delays[-1]}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sessions", type=int, default=10_000)
    ap.add_argument("--patients", type=int, default=1_000)
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument("--speed", type=float, default=20.0)
    ap.add_argument("--md", default=None, help="also write the tables as markdown here")
    args = ap.parse_args(argv)
    m = machine_info()
    lines = [f"Console benchmark, {time.strftime('%Y-%m-%d')}, {m['cpu_model']} ({m['cpu_count']} cores), "
             f"Python {m.get('python', '')}", "",
             f"| page ({args.sessions:,} sessions) | median ms | p95 ms |", "|---|---:|---:|"]
    with tempfile.TemporaryDirectory() as tmp:
        for name, med, p95 in bench_pages(Path(tmp), args.sessions, args.patients, args.rounds):
            lines.append(f"| {name} | {med:.1f} | {p95:.1f} |")
        live = bench_live(Path(tmp), args.speed)
    if live:
        lines += ["", f"| live view (speed {args.speed:g}, {live['events']} events) | p50 ms | p95 ms | p99 ms | max ms |",
                  "|---|---:|---:|---:|---:|",
                  f"| DSR change → drawn in chromium | {live['p50']:.0f} | {live['p95']:.0f} | {live['p99']:.0f} | "
                  f"{live['max']:.0f} |"]
    text = "\n".join(lines)
    print(text)
    if args.md:
        Path(args.md).write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
