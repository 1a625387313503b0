"""`clarc clinicians` and `clarc serve` from the command line."""

from __future__ import annotations

import http.client
import sqlite3
import subprocess
import sys
import time
from pathlib import Path
from urllib.parse import urlsplit

from clarc.cli import main
from clarc.session import accounts
from clarc.session.store import Store


def test_clinicians_add_list_and_disable(tmp_path: Path, capsys) -> None:
    db, pw = tmp_path / "cga.db", tmp_path / "pw.txt"
    pw.write_text("a good long password\nignored second line\n")
    assert main(["clinicians", "add", "C01", "--name", "Dr. Vega", "--password-file", str(pw), "--db", str(db)]) == 0
    with Store(db) as store:
        assert accounts.authenticate(store, "C01", "a good long password")["name"] == "Dr. Vega"
    assert main(["clinicians", "add", "C01", "--name", "Again", "--password-file", str(pw), "--db", str(db)]) == 2
    assert "has an account already" in capsys.readouterr().err
    short = tmp_path / "short.txt"
    short.write_text("abc\n")
    assert main(["clinicians", "add", "C02", "--name", "X", "--password-file", str(short), "--db", str(db)]) == 2
    assert "at least 8 characters" in capsys.readouterr().err
    assert main(["clinicians", "add", "C'; --", "--name", "X", "--password-file", str(pw), "--db", str(db)]) == 2
    assert "a clinician id" in capsys.readouterr().err
    assert main(["clinicians", "add", "C03", "--name", "X", "--password-file", str(tmp_path / "none"),
                 "--db", str(db)]) == 2
    assert "cannot read it" in capsys.readouterr().err
    assert main(["clinicians", "disable", "C01", "--db", str(db)]) == 0
    assert main(["clinicians", "list", "--db", str(db)]) == 0
    out = capsys.readouterr().out
    assert "C01" in out and "disabled" in out and "C02" not in out
    with Store(db) as store:
        assert accounts.authenticate(store, "C01", "a good long password") is None
        assert {"account added", "account disabled"} <= {a["action"] for a in accounts.audit_log(store)}


def test_clinicians_add_without_a_terminal_asks_for_a_file(tmp_path: Path, capsys, monkeypatch) -> None:
    monkeypatch.setattr(sys, "stdin", open("/dev/null"))
    assert main(["clinicians", "add", "C01", "--name", "X", "--db", str(tmp_path / "cga.db")]) == 2
    assert "--password-file" in capsys.readouterr().err


def test_serve_refuses_a_store_it_cannot_use(tmp_path: Path, capsys) -> None:
    assert main(["serve", "--db", str(tmp_path / "no" / "such" / "cga.db")]) == 2
    assert "no folder" in capsys.readouterr().err
    assert not (tmp_path / "no").exists()
    newer = tmp_path / "newer.db"
    with sqlite3.connect(newer) as con:
        con.execute("PRAGMA user_version = 99")
    assert main(["serve", "--db", str(newer)]) == 2
    assert "newer than this clarc knows" in capsys.readouterr().err


def test_serve_listens_on_loopback_and_asks_for_a_login(tmp_path: Path) -> None:
    proc = subprocess.Popen([sys.executable, "-m", "clarc", "serve", "--db", str(tmp_path / "cga.db"), "--port", "0",
                             "--runs", str(tmp_path / "runs")], stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    try:
        url = None
        deadline = time.monotonic() + 30
        while url is None and time.monotonic() < deadline:
            line = proc.stderr.readline()
            if "clarc console on" in line:
                url = line.split()[3]
        assert url is not None and url.startswith("http://127.0.0.1:"), "the console did not say where it listens"
        where = urlsplit(url)
        con = http.client.HTTPConnection(where.hostname, where.port, timeout=10)
        con.request("GET", "/today")
        r = con.getresponse()
        assert r.status == 303 and r.getheader("location").startswith("/login")
        r.read()
        con.request("GET", "/api/notifications")
        assert con.getresponse().status == 401
        con.close()
    finally:
        proc.terminate()
        proc.wait(15)
