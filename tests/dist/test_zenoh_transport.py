"""ZenohTransport over real Zenoh on 127.0.0.1: two peers in this process, and a peer
process killed with SIGKILL. Every wait is bounded."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Callable, Iterator

import pytest

pytest.importorskip("zenoh", reason="the distributed DSR's transport needs eclipse-zenoh")

from clarc.dist.zenoh_transport import EndpointError, TransportError, ZenohTransport  # noqa: E402
from clarc.errors import ClarcError  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def wait_for(condition: Callable[[], bool], timeout: float = 3.0) -> bool:
    """``condition()`` polled until it holds or ``timeout`` seconds pass."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.01)
    return condition()


class Inbox:
    """What a callback received, thread-safe."""

    def __init__(self) -> None:
        self.items: list[tuple] = []
        self._lock = threading.Lock()

    def __call__(self, *item: object) -> None:
        with self._lock:
            self.items.append(item)

    def snapshot(self) -> list[tuple]:
        with self._lock:
            return list(self.items)


def until_subscribed(a: ZenohTransport, key: str, inbox: Inbox) -> None:
    """Publish probes on ``key`` until the subscriber behind ``inbox`` sees one (declarations
    travel asynchronously), then forget them."""
    for _ in range(300):
        a.publish(key, b"probe")
        if wait_for(lambda: bool(inbox.snapshot()), 0.01):
            break
    else:
        pytest.fail(f"no subscriber of {key} reached within 3 s")
    time.sleep(0.05)
    inbox.items.clear()


@pytest.fixture
def pair() -> Iterator[tuple[ZenohTransport, ZenohTransport]]:
    """Peer A listens on loopback; peer B connects to A's endpoint."""
    a = ZenohTransport()
    b = ZenohTransport(connect=[a.endpoint])
    yield a, b
    b.close()
    a.close()


# ------------------------------------------------------------------ config ---


def test_default_listens_on_loopback_only_without_multicast():
    with ZenohTransport() as t:
        assert t.endpoint is not None and t.endpoint.startswith("tcp/127.0.0.1:")
        assert int(t.endpoint.rsplit(":", 1)[1]) > 0
        assert json.loads(t.config.get_json("listen/endpoints")) == [t.endpoint]
        assert json.loads(t.config.get_json("connect/endpoints")) == []
        assert json.loads(t.config.get_json("scouting/multicast/enabled")) is False
        assert json.loads(t.config.get_json("scouting/gossip/multihop")) is False
        assert json.loads(t.config.get_json("mode")) == "peer"


def test_close_is_idempotent_and_a_closed_transport_says_so():
    t = ZenohTransport()
    t.close()
    t.close()
    with pytest.raises(TransportError, match="closed"):
        t.publish("clarc/s/cs/A", b"x")


@pytest.mark.parametrize("endpoint", ["bogus", "localhost:7447", "tcp/127.0.0.1", "tcp/127.0.0.1:99999"])
def test_a_malformed_endpoint_is_a_clear_error(endpoint):
    with pytest.raises(EndpointError, match="bad endpoint") as err:
        ZenohTransport(connect=[endpoint])
    assert isinstance(err.value, ClarcError) and isinstance(err.value, ValueError)


def test_an_unreachable_connect_endpoint_fails_within_the_bound():
    start = time.monotonic()
    with pytest.raises(TransportError) as err:
        ZenohTransport(connect=["tcp/10.0.0.9:7447"], connect_timeout=1.0)
    assert time.monotonic() - start < 4.0
    message = str(err.value)
    assert message.startswith("cannot reach tcp/10.0.0.9:7447: ")
    assert "check the address and that the session's process runs there" in message
    assert ".rs:" not in message  # no Rust source locations


def test_a_port_in_use_is_a_clear_error():
    with ZenohTransport() as a:
        with pytest.raises(TransportError, match=r"cannot listen on tcp/127\.0\.0\.1:\d+: .*in use"):
            ZenohTransport(listen=[a.endpoint])


# ------------------------------------------------------------- pub/sub ---


def test_publications_arrive_in_order_with_their_key(pair):
    a, b = pair
    inbox = Inbox()
    b.subscribe("clarc/s/cs/A", inbox)
    until_subscribed(a, "clarc/s/cs/A", inbox)
    for i in range(200):
        a.publish("clarc/s/cs/A", i.to_bytes(2, "big") + b"x" * 1000)
    assert wait_for(lambda: len(inbox.snapshot()) == 200)
    got = inbox.snapshot()
    assert {key for key, _ in got} == {"clarc/s/cs/A"}
    assert [int.from_bytes(p[:2], "big") for _, p in got] == list(range(200))
    assert all(isinstance(p, bytes) and len(p) == 1002 for _, p in got)


def test_wildcard_subscriptions(pair):
    a, b = pair
    one, many = Inbox(), Inbox()
    b.subscribe("clarc/s/cs/*", one)
    b.subscribe("clarc/**", many)
    until_subscribed(a, "clarc/s/cs/probe", one)
    many.items.clear()
    a.publish("clarc/s/cs/A", b"1")
    a.publish("clarc/s/cs/B", b"2")
    a.publish("clarc/s/other/A", b"3")
    a.publish("elsewhere/x", b"4")
    assert wait_for(lambda: len(many.snapshot()) == 3)
    time.sleep(0.1)
    assert one.snapshot() == [("clarc/s/cs/A", b"1"), ("clarc/s/cs/B", b"2")]
    assert many.snapshot() == [("clarc/s/cs/A", b"1"), ("clarc/s/cs/B", b"2"), ("clarc/s/other/A", b"3")]


def test_unsubscribe_stops_delivery_and_a_raising_callback_does_not_stop_the_others(pair, caplog):
    a, b = pair
    inbox = Inbox()

    def broken(key: str, payload: bytes) -> None:
        raise RuntimeError("callback bug")

    b.subscribe("clarc/s/cs/A", broken)
    unsubscribe = b.subscribe("clarc/s/cs/A", inbox)
    until_subscribed(a, "clarc/s/cs/A", inbox)
    a.publish("clarc/s/cs/A", b"1")
    assert wait_for(lambda: inbox.snapshot() == [("clarc/s/cs/A", b"1")])
    assert "raised; the transport goes on" in caplog.text
    unsubscribe()
    unsubscribe()
    a.publish("clarc/s/cs/A", b"2")
    time.sleep(0.2)
    assert inbox.snapshot() == [("clarc/s/cs/A", b"1")]


def test_peers_that_connect_to_one_peer_reach_each_other(pair):
    """Agents all connect to the session process; gossip lets them meet (Zenoh peers do not forward)."""
    a, b = pair
    with ZenohTransport(connect=[a.endpoint]) as c:
        inbox = Inbox()
        c.subscribe("clarc/s/cs/B", inbox)
        until_subscribed(b, "clarc/s/cs/B", inbox)
        b.publish("clarc/s/cs/B", b"from B")
        assert wait_for(lambda: inbox.snapshot() == [("clarc/s/cs/B", b"from B")])


# ------------------------------------------------------------- queries ---


def test_a_queryable_answers_a_query(pair):
    a, b = pair
    seen = Inbox()

    def snapshot(key: str, request: bytes) -> bytes:
        seen(key, request)
        return b"state after " + request

    a.serve("clarc/s/snapshot", snapshot)
    a.serve("clarc/s/history/A", lambda key, request: b"A's history")
    a.serve("clarc/s/history/B", lambda key, request: None)  # no reply
    assert wait_for(lambda: b.query("clarc/s/snapshot", b"7", timeout=0.5) == [b"state after 7"])
    assert seen.snapshot()[-1] == ("clarc/s/snapshot", b"7")
    start = time.monotonic()
    assert b.query("clarc/s/history/*", timeout=2.0) == [b"A's history"]
    assert time.monotonic() - start < 1.0  # returns when every queryable is done, not at the timeout
    assert b.query("clarc/s/nothing", timeout=0.3) == []


def test_a_queryable_on_a_wildcard_answers_on_the_key_asked_for(pair):
    a, b = pair  # every replica serves its whole history as clarc/KEY/history/*
    a.serve("clarc/s/history/*", lambda key, request: key.encode() + b" from " + request)
    assert wait_for(lambda: b.query("clarc/s/history/speech", b"3", timeout=0.5)
                    == [b"clarc/s/history/speech from 3"])


def test_every_queryable_replies_and_a_raising_handler_is_left_out(pair, caplog):
    a, b = pair
    a.serve("clarc/s/history/A", lambda key, request: b"from A")
    b.serve("clarc/s/history/B", lambda key, request: b"from B")
    a.serve("clarc/s/history/C", lambda key, request: 1 / 0)
    assert wait_for(lambda: sorted(b.query("clarc/s/history/*", timeout=0.5)) == [b"from A", b"from B"])
    assert "handler of clarc/s/history/C raised" in caplog.text


# ---------------------------------------------------------- liveliness ---


def test_a_token_appears_and_disappears_on_undeclare_and_on_close(pair):
    a, b = pair
    seen = Inbox()
    undeclare = a.declare_alive("clarc/s/alive/A")
    b.watch_alive("clarc/s/alive/*", seen)
    assert wait_for(lambda: seen.snapshot() == [("clarc/s/alive/A", True)])  # present before the watch
    undeclare()
    assert wait_for(lambda: seen.snapshot()[-1:] == [("clarc/s/alive/A", False)])
    a.declare_alive("clarc/s/alive/A2")
    assert wait_for(lambda: seen.snapshot()[-1:] == [("clarc/s/alive/A2", True)])
    a.close()
    assert wait_for(lambda: seen.snapshot()[-1:] == [("clarc/s/alive/A2", False)])


PEER = """
import sys, time
from clarc.dist.zenoh_transport import ZenohTransport
t = ZenohTransport(connect=[sys.argv[1]])
t.declare_alive("clarc/s/alive/speech")
print("ready", flush=True)
time.sleep(60)
"""


def test_a_killed_peer_process_is_seen_gone():
    with ZenohTransport() as watcher:
        seen = Inbox()
        watcher.watch_alive("clarc/s/alive/*", seen)
        env = dict(os.environ, PYTHONPATH=str(ROOT))
        peer = subprocess.Popen([sys.executable, "-c", PEER, watcher.endpoint], env=env,
                                stdout=subprocess.PIPE, text=True)
        try:
            assert peer.stdout is not None
            assert peer.stdout.readline().strip() == "ready"
            assert wait_for(lambda: ("clarc/s/alive/speech", True) in seen.snapshot(), 5.0)
            peer.send_signal(signal.SIGKILL)
            peer.wait(5)
            start = time.monotonic()
            assert wait_for(lambda: seen.snapshot()[-1:] == [("clarc/s/alive/speech", False)], 5.0)
            assert time.monotonic() - start < 5.0
        finally:
            peer.kill()
            peer.wait(5)
