"""Distributed sessions: ``clarc run --distributed`` (every agent a ``clarc agent``
process, the DSR replicated over Zenoh on 127.0.0.1, virtual time in lockstep)
gives the results of the same session in one process; an agent's process
killed with SIGKILL mid-session is restarted and no answer is lost."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from clarc.cli import main
from clarc.dsr.journal import read_records

pytestmark = pytest.mark.slow
CLARC = [sys.executable, "-m", "clarc"]
TIMING = {"started", "ended"}  # the wall clock's: the rest must be equal


def run(tmp_path: Path, name: str, *extra: str) -> dict:
    out = tmp_path / name
    proc = subprocess.run(CLARC + ["run", *extra, "--out", str(out), "--db", "none", "--json"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode in (0, 1), proc.stderr[-2000:]
    return {k: v for k, v in json.loads(proc.stdout).items() if k not in TIMING}


@pytest.mark.parametrize("scenario", ["cooperative", "touch_and_tablet", "leaves_then_returns",
                                      "mmse_cooperative", "get_up_and_go_frail"])
def test_a_distributed_session_ends_as_the_same_session_in_one_process(tmp_path: Path, scenario: str) -> None:
    one = run(tmp_path, "one", "--scenario", scenario)
    many = run(tmp_path, "many", "--scenario", scenario, "--distributed")
    assert many == one
    # Every agent was a process of its own, and said goodbye.
    logs = sorted(p.stem for p in (tmp_path / "many" / "agents").glob("*.log"))
    assert {"speech", "pelea", "panel", "person"} <= set(logs)


def agent_pid(agent: str, timeout: float = 60.0) -> int:
    """The pid of the running ``clarc agent AGENT`` (one session runs at a time here)."""
    wanted = ["clarc", "agent", agent, "--session"]
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:  # what ps shows, read from /proc (no procps needed)
        for proc in Path("/proc").iterdir():
            try:
                argv = (proc / "cmdline").read_bytes().decode(errors="replace").split("\0")
            except OSError:
                continue
            if any(argv[i:i + 4] == wanted for i in range(len(argv))):
                return int(proc.name)
        time.sleep(0.05)
    raise AssertionError(f"no process of agent {agent}")


def answered_items(journal: Path) -> int:
    try:
        return sum(1 for _, r in read_records(journal) if r.get("kind") == "firing"
                   and r.get("rule") == "record_answer" and r.get("phase") == "done")
    except (OSError, ValueError):
        return 0


@pytest.fixture(scope="module")
def cooperative(tmp_path_factory: pytest.TempPathFactory) -> dict:
    """The cooperative patient's session in one process: what the others must give."""
    return run(tmp_path_factory.mktemp("one"), "one", "--scenario", "cooperative")


@pytest.mark.parametrize("agent,after", [("speech", 2), ("pelea", 6)])
def test_an_agent_killed_mid_session_is_restarted_and_no_answer_is_lost(tmp_path: Path, agent: str,
                                                                        after: int, cooperative: dict) -> None:
    one = cooperative
    out = tmp_path / "many"
    # Slowed down (virtual time at most 20x the wall clock) to kill it while it works.
    proc = subprocess.Popen(CLARC + ["run", "--scenario", "cooperative", "--distributed", "--speed", "20",
                                     "--out", str(out), "--db", "none", "--json"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        pid = agent_pid(agent)
        deadline = time.monotonic() + 120
        while answered_items(out / "journal.jsonl") < after and time.monotonic() < deadline:
            time.sleep(0.02)
        os.kill(pid, signal.SIGKILL)
        stdout, stderr = proc.communicate(timeout=300)
    finally:
        proc.kill()
    assert proc.returncode == 0, stderr[-3000:]
    many = {k: v for k, v in json.loads(stdout).items() if k not in TIMING}
    assert many["status"] == "done"
    # Every answer is there, as the patient gave it (a cut try may be asked again).
    assert {k: (v["status"], v["option"], v["score"]) for k, v in many["items"].items()} == \
        {k: (v["status"], v["option"], v["score"]) for k, v in one["items"].items()}
    assert many["total"] == one["total"]
    restarts = [r for _, r in read_records(out / "journal.jsonl")
                if r.get("kind") == "agent" and r.get("event") == "restart"]
    assert [r["agent"] for r in restarts] == [agent]


def test_an_agent_started_by_hand_joins_a_session_waiting_for_it(tmp_path: Path, cooperative: dict) -> None:
    """``--remote pelea``: the session does not start PELEA, it waits for it (as it would for
    an agent on another machine); the agent started by hand joins, and the session is the same."""
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        endpoint = f"tcp/127.0.0.1:{s.getsockname()[1]}"
    session = subprocess.Popen(CLARC + ["run", "--scenario", "cooperative", "--distributed", "--remote", "pelea",
                                        "--share", "byhand", "--listen", endpoint, "--out", str(tmp_path / "s"),
                                        "--db", "none", "--json"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert session.stderr is not None
        told = [session.stderr.readline() for _ in range(2)]
        assert f"clarc agent pelea --session byhand --connect {endpoint}" in told[1], told
        agent = subprocess.run(CLARC + ["agent", "pelea", "--session", "byhand", "--connect", endpoint],
                               capture_output=True, text=True, timeout=300)
        stdout, stderr = session.communicate(timeout=300)
    finally:
        session.kill()
    assert agent.returncode == 0, agent.stderr[-2000:]
    assert session.returncode == 0, stderr[-2000:]
    assert {k: v for k, v in json.loads(stdout).items() if k not in TIMING} == cooperative
    assert not (tmp_path / "s" / "agents" / "pelea.log").exists()  # not started by the session


def test_an_agent_with_no_session_to_join_says_so(capsys: pytest.CaptureFixture[str]) -> None:
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    code = main(["agent", "speech", "--session", "nosuch", "--connect", f"tcp/127.0.0.1:{port}",
                 "--timeout", "1"])
    err = capsys.readouterr().err
    assert code == 2
    assert "cannot reach" in err and "Traceback" not in err


def test_an_agent_name_or_key_that_cannot_be_a_key_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["agent", "sp/eech", "--session", "k", "--connect", "tcp/127.0.0.1:1"]) == 2
    assert "must be 1-64 letters" in capsys.readouterr().err
    assert main(["agent", "speech", "--session", "k"]) == 2
    assert "--connect" in capsys.readouterr().err


def test_a_late_watcher_of_a_distributed_session_ends_with_the_journals_graph_and_peers_cannot_inject(
        tmp_path: Path, cooperative: dict) -> None:
    import socket

    from clarc.dist import control
    from clarc.dist import transport as keys
    from clarc.dist.zenoh_transport import ZenohTransport
    from clarc.dsr.changes import ChangeSet
    from clarc.dsr.graph import DSRGraph
    from clarc.dsr.journal import replay
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        endpoint = f"tcp/127.0.0.1:{s.getsockname()[1]}"
    out = tmp_path / "s"
    session = subprocess.Popen(CLARC + ["run", "--scenario", "cooperative", "--distributed", "--speed", "15",
                                        "--share", "dlate", "--listen", endpoint, "--out", str(out),
                                        "--db", "none", "--json"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        agent_pid("pelea")
        deadline = time.monotonic() + 120
        while answered_items(out / "journal.jsonl") < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        watch = subprocess.Popen(CLARC + ["dsr", "watch", "--session", "dlate", "--connect", endpoint,
                                          "--seconds", "120"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                 text=True)
        with ZenohTransport(listen=[], connect=[endpoint]) as evil:
            time.sleep(0.5)
            evil.publish(control.up_key("dlate", "speech"), b"\xff not a message")
            evil.publish(control.up_key("dlate", "speech"), control.encode(
                "rec", "speech", record={"kind": "session", "event": "end", "status": "finished"}))
            evil.publish(control.up_key("dlate", "intruder"), control.encode("hello", "intruder", running=True))
            evil.publish(keys.changesets("dlate", "intruder"), b"{\"wire\": 1}")
            time.sleep(0.3)
        stdout, stderr = session.communicate(timeout=300)
        wout, werr = watch.communicate(timeout=60)
    finally:
        session.kill()
    assert session.returncode == 0, stderr[-2000:]
    assert {k: v for k, v in json.loads(stdout).items() if k not in TIMING} == cooperative
    g = DSRGraph()
    lines = wout.splitlines()
    for line in lines:
        g.apply(ChangeSet.from_dict(json.loads(line)).ops)
    assert len(lines) > 10 and g.to_snapshot() == replay(out / "journal.jsonl").to_snapshot()
    records = [r for _, r in read_records(out / "journal.jsonl")]
    assert sum(r.get("kind") == "session" and r.get("event") == "end" for r in records) == 1
    assert "intruder" not in {r.get("agent") for r in records}


def test_a_remote_agent_that_is_not_one_is_refused_before_the_session_starts(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    assert main(["run", "--remote", "nosuch", "--out", str(out), "--db", "none", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "--remote nosuch: not an agent of this session" in err and "pelea" in err
    assert not (out / "journal.jsonl").exists()


def agent_processes() -> int:
    n = 0
    for proc in Path("/proc").iterdir():
        try:
            argv = (proc / "cmdline").read_bytes().decode(errors="replace").split("\0")
        except OSError:
            continue
        n += any(argv[i:i + 2] == ["clarc", "agent"] for i in range(len(argv)))
    return n


def test_a_killed_session_leaves_no_agent_behind_and_resumes_distributed(tmp_path: Path, cooperative: dict) -> None:
    out, db = tmp_path / "s", tmp_path / "cga.db"
    session = subprocess.Popen(CLARC + ["run", "--scenario", "cooperative", "--distributed", "--speed", "20",
                                        "--out", str(out), "--db", str(db), "--quiet"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while answered_items(out / "journal.jsonl") < 3 and time.monotonic() < deadline:
        time.sleep(0.05)
    assert agent_processes() >= 8
    session.send_signal(signal.SIGKILL)
    session.wait(timeout=30)
    deadline = time.monotonic() + 30  # each agent sees the session's liveliness go, and ends
    while agent_processes() and time.monotonic() < deadline:
        time.sleep(0.1)
    assert agent_processes() == 0
    resumed = subprocess.run(CLARC + ["run", "--resume", str(out), "--distributed", "--json"],
                             capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    results = json.loads(resumed.stdout)
    assert results["status"] == "done"
    assert {k: (v["status"], v["option"]) for k, v in results["items"].items()} == \
        {k: (v["status"], v["option"]) for k, v in cooperative["items"].items()}


def test_an_agent_killed_before_it_joined_is_started_again(tmp_path: Path, cooperative: dict) -> None:
    session = subprocess.Popen(CLARC + ["run", "--scenario", "cooperative", "--distributed",
                                        "--out", str(tmp_path / "s"), "--db", "none", "--json"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        os.kill(agent_pid("speech", timeout=60), signal.SIGKILL)  # while it imports
        stdout, stderr = session.communicate(timeout=300)
    finally:
        session.kill()
    assert session.returncode == 0, stderr[-2000:]
    assert {k: v for k, v in json.loads(stdout).items() if k not in TIMING} == cooperative
