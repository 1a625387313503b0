"""A running session's DSR, seen from other processes over Zenoh on 127.0.0.1:
``clarc run --share KEY`` and ``clarc dsr watch / snapshot``."""

from __future__ import annotations

import json
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from clarc.dist import transport as keys
from clarc.dist.zenoh_transport import ZenohTransport
from clarc.dsr.changes import ChangeSet
from clarc.dsr.graph import DSRGraph
from clarc.dsr.journal import read_records, replay
from clarc.dsr.snapshot import load_snapshot

pytestmark = pytest.mark.slow
CLARC = [sys.executable, "-m", "clarc.cli"]


def free_endpoint() -> str:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return f"tcp/127.0.0.1:{s.getsockname()[1]}"


def start_session(tmp_path: Path, key: str, endpoint: str, speed: str = "12") -> subprocess.Popen:
    proc = subprocess.Popen(CLARC + ["run", "--scenario", "cooperative", "--share", key, "--listen", endpoint,
                                     "--speed", speed, "--out", str(tmp_path / "run"), "--db", "none",
                                     "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stderr is not None
    line = proc.stderr.readline()  # the announcement comes before the session starts
    assert f"--connect {endpoint}" in line, line
    return proc


def test_a_late_watcher_ends_with_the_graph_of_the_journal(tmp_path):
    endpoint = free_endpoint()
    session = start_session(tmp_path, "late", endpoint)
    try:
        time.sleep(1.5)  # the session is under way: the watcher joins late
        watch = subprocess.run(CLARC + ["dsr", "watch", "--session", "late", "--connect", endpoint,
                                        "--seconds", "60"], capture_output=True, text=True, timeout=90)
        snap = subprocess.run(CLARC + ["dsr", "snapshot", "--session", "late", "--connect", endpoint,
                                       "-o", str(tmp_path / "x.yaml")], capture_output=True, text=True, timeout=30)
    finally:
        session.wait(timeout=90)
    assert session.returncode == 0, session.stderr.read() if session.stderr else ""
    assert watch.returncode == 0, watch.stderr
    lines = watch.stdout.splitlines()
    g = DSRGraph()
    for line in lines:
        g.apply(ChangeSet.from_dict(json.loads(line)).ops)
    final = replay(tmp_path / "run" / "journal.jsonl")
    assert len(lines) > 10 and g.to_snapshot() == final.to_snapshot()
    # The session (and its endpoint) was gone when the snapshot was asked for: one line says so.
    assert snap.returncode == 2 and "cannot reach" in snap.stderr and "Traceback" not in snap.stderr


def test_a_snapshot_of_a_running_session_and_refusals(tmp_path):
    endpoint = free_endpoint()
    session = start_session(tmp_path, "live", endpoint)
    try:
        time.sleep(1.0)
        out = tmp_path / "live.yaml"
        snap = subprocess.run(CLARC + ["dsr", "snapshot", "--session", "live", "--connect", endpoint,
                                       "-o", str(out)], capture_output=True, text=True, timeout=30)
        assert snap.returncode == 0, snap.stderr
        nodes = load_snapshot(out).nodes
        assert {"robot", "person", "test", "feeding"} <= set(nodes)
        wrong = subprocess.run(CLARC + ["dsr", "watch", "--session", "nosuch", "--connect", endpoint,
                                        "--timeout", "1"], capture_output=True, text=True, timeout=30)
        assert wrong.returncode == 2 and "no session 'nosuch' runs" in wrong.stderr
        # Another process writing into the session: refused, the session goes on unchanged.
        with ZenohTransport(listen=[], connect=[endpoint]) as evil:
            time.sleep(0.3)
            evil.publish(keys.changesets("live", "evil"), b"\x00 not a change set")
            evil.publish(keys.changesets("live", "evil"), json.dumps(
                {"v": 1, "kind": "changeset", "session": "live", "agent": "evil", "seq": 1}).encode())
            time.sleep(0.3)
    finally:
        session.wait(timeout=120)
    assert session.returncode == 0
    agents = {r.get("agent") for _, r in read_records(tmp_path / "run" / "journal.jsonl")}
    assert "evil" not in agents
    unreachable = subprocess.run(CLARC + ["dsr", "watch", "--session", "live", "--connect", free_endpoint(),
                                          "--timeout", "1"], capture_output=True, text=True, timeout=30)
    assert unreachable.returncode == 2 and "cannot reach" in unreachable.stderr
    assert "Traceback" not in unreachable.stderr


def test_a_bad_session_key_is_refused_before_anything_starts(tmp_path, capsys):
    from clarc.cli import main
    out = tmp_path / "run"
    assert main(["run", "--share", "bad key/*", "--out", str(out), "--db", "none", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "--share: the session key 'bad key/*' must be" in err and "internal error" not in err
    assert not out.exists()
