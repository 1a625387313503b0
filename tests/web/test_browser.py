"""The console in a real browser: Debian's chromium, driven by Playwright, against
the server on 127.0.0.1 and a free port (started and stopped here).

Screenshots of each page go to $CLARC_SCREENSHOTS when it is set (the README's
come from there: ``CLARC_SCREENSHOTS=docs/screenshots ./dev test tests/web``).
"""

from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

import pytest
from playwright.sync_api import expect

from tests.web.console_fixtures import HOSTILE, PASSWORD, LiveServer, make_store

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = [pytest.mark.slow, pytest.mark.skipif(CHROMIUM is None, reason="no chromium here: "
                                                   "./dev setup installs it with apt (as root)")]


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory):
    folder = tmp_path_factory.mktemp("browser")
    live = LiveServer(make_store(folder), folder / "runs")
    yield live
    live.close()


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox", "--disable-gpu"])
        yield b
        b.close()


@pytest.fixture
def page(browser, server):
    context = browser.new_context(base_url=server.url, viewport={"width": 1280, "height": 900})
    p = context.new_page()
    p.set_default_timeout(30_000)
    dialogs: list[str] = []
    p.on("dialog", lambda d: (dialogs.append(d.message), d.dismiss()))  # an alert() would be an injection
    errors: list[str] = []
    p.on("pageerror", lambda e: errors.append(str(e)))
    p.dialogs, p.errors = dialogs, errors
    yield p
    assert not dialogs, f"a script ran: {dialogs}"
    assert not errors, f"JavaScript errors: {errors}"
    context.close()


def shot(page, name: str) -> None:
    folder = os.environ.get("CLARC_SCREENSHOTS")
    if folder:
        Path(folder).mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(Path(folder) / f"{name}.png"), full_page=True)


def log_in(page) -> None:
    page.goto("/today")
    assert page.url.endswith("/login?next=%2Ftoday")
    shot(page, "login")
    page.fill("input[name=username]", "C01")
    page.fill("input[name=password]", PASSWORD)
    page.click("button[type=submit]")
    page.wait_for_url("**/today")


def test_a_clinician_starts_a_session_watches_it_reviews_and_compares(page, server):
    log_in(page)
    assert page.locator("text=Ana <script>").count() >= 1  # shown as text, not run
    shot(page, "today")
    page.goto("/start")
    page.select_option("select[name=patient]", "P1")
    page.select_option("select[name=protocol]", "barthel")
    page.fill("input[name=speed]", "40")
    shot(page, "start")
    page.click("button.primary")
    page.wait_for_url(re.compile(r".*/live/\d+$"))
    sid = int(page.url.rsplit("/", 1)[1])
    page.locator("#transcript li").nth(3).wait_for()
    expect(page.locator("#frame")).to_have_attribute("src", re.compile(r"frame\.jpg"))
    shot(page, "live")
    expect(page.locator("#status")).to_have_text("done", timeout=90_000)
    assert page.locator("#count").inner_text() == "10 of 10 items"
    assert page.locator("#transcript li").count() > 20
    page.click("#results")
    page.wait_for_url(f"**/sessions/{sid}")
    robot = page.locator("#item-feeding td.robot").inner_text()
    new = "0" if robot != "0" else "5"
    row = page.locator("#item-feeding")
    row.locator("select[name=score]").select_option(new)
    row.locator("input[name=reason]").fill("she needs her food cut")
    row.locator("button").click()
    page.wait_for_url(f"**/sessions/{sid}*")
    assert page.locator("#item-feeding td.robot").inner_text() == robot  # the robot's score is kept
    assert page.locator("#item-feeding td.final").inner_text().startswith(new)
    assert "she needs her food cut" in page.locator("#item-feeding td.final").inner_text()
    shot(page, "results")
    page.goto("/patients/P1")
    boxes = page.locator("input[name=s]")
    assert boxes.count() >= 3
    boxes.nth(0).check()
    boxes.nth(1).check()
    page.click("text=Compare the ticked sessions")
    page.wait_for_url("**/compare?*")
    assert page.locator("table.compare tr").count() == 12  # head, 10 items, total
    assert page.locator("svg.trend circle").count() == 2
    shot(page, "compare")
    page.goto(f"/sessions/{sid}/dsr")
    page.wait_for_selector("svg circle, svg rect", timeout=20_000)
    shot(page, "dsr")
    page.goto("/notifications")
    expect(page.locator("#badge")).to_be_visible()
    assert HOSTILE in page.locator("table").inner_text()  # the message's markup is text
    shot(page, "notifications")
    page.click("header .logout button")
    page.wait_for_url("**/login")
    page.goto("/today")
    assert "/login" in page.url


def test_a_person_takes_a_whole_test_on_the_web_tablet(page, server, browser):
    log_in(page)
    page.goto("/start")
    page.select_option("select[name=patient]", "P1")
    page.select_option("select[name=tablet]", "web")
    page.select_option("select[name=room]", "room1")
    page.fill("input[name=speed]", "30")
    page.click("button.primary")
    page.wait_for_url(re.compile(r".*/live/\d+$"))
    code = page.locator("#code").inner_text()
    sid = int(page.url.rsplit("/", 1)[1])
    tablet_ctx = browser.new_context(base_url=server.url, viewport={"width": 1024, "height": 768})
    tablet = tablet_ctx.new_page()
    tablet.set_default_timeout(30_000)
    try:
        tablet.goto("/tablet/room1")
        tablet.fill("input[name=code]", "000000" if code != "000000" else "111111")
        tablet.click("button[type=submit]")
        expect(tablet.locator("p.message")).to_be_visible()  # a wrong code is refused
        tablet.goto("/tablet/room1")
        tablet.fill("input[name=code]", code)
        tablet.click("button[type=submit]")
        pressed = 0
        while pressed < 10:
            button = tablet.locator("button.option").last
            button.wait_for(state="visible", timeout=60_000)
            if pressed == 0:
                shot(tablet, "tablet")
            text = tablet.locator("#text").inner_text()
            button.click()
            expect(tablet.locator("#text")).not_to_have_text(text, timeout=60_000)
            pressed += 1
        expect(page.locator("#status")).to_have_text("done", timeout=90_000)
    finally:
        tablet_ctx.close()
    page.goto(f"/sessions/{sid}")
    bys = page.locator("table.items tr td:nth-child(4)").all_inner_texts()
    assert len(bys) == 10 and set(bys) == {"tablet"}
