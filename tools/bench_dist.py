"""The distributed DSR's costs, side by side in one run (a first part of issue 13's benchmark).

1. One way, a 1 KB payload from one process to another over loopback (raw
   Zenoh pub/sub, and :class:`~clarc.dist.zenoh_transport.ZenohTransport`),
   and a change set from one process's graph to another's (committed in A,
   published by A's replica, applied by B's replica to B's graph): the
   sender's wall clock in the message, the receiver's at delivery (one
   machine, one clock), a message every 2 ms (p50/p99).
2. Round trips: the same payload echoed back; a change set to another
   process whose agent answers with an edit of its own that comes back,
   against the same edit and answer on one graph in one process.
3. Change sets per second: process A commits a burst of change sets (one
   attribute update each) as fast as it can; the time until process B's
   replica has applied the last one.
4. Joining late: a replica that joins a session whose graph has 5,000 and
   50,000 nodes (the snapshot's transfer and merge), seconds.
5. Whole sessions in virtual time: ``clarc run --scenario S`` against
   ``clarc run --distributed --scenario S`` (nine processes), wall seconds
   (the median of ``--repeat`` runs of each, alternated), and the lockstep's
   turns and barriers (from the journal).

    .venv/bin/python tools/bench_dist.py [--rounds 2000] [--burst 5000] [--sizes 5000,50000]
                                         [--scenarios cooperative,leaves_then_returns]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from clarc.dist.replica import Replica  # noqa: E402
from clarc.dist.zenoh_transport import ZenohTransport  # noqa: E402
from clarc.dsr.graph import DSRGraph  # noqa: E402
from clarc.dsr.journal import read_records  # noqa: E402

PAYLOAD = b"x" * 1024


def pct(xs: list[float], q: float) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(q * len(xs)))]


# ---------------------------------------------------------------- children --

def raw_session(endpoint: str) -> Any:
    """A bare Zenoh peer connected to ``endpoint`` (the baseline: no clarc in between)."""
    import zenoh
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("connect/endpoints", f'["{endpoint}"]')
    return zenoh.open(conf)


def child_echo_raw(endpoint: str) -> None:
    s = raw_session(endpoint)
    pub = s.declare_publisher("bench/back")
    s.declare_subscriber("bench/there", lambda sample: pub.put(sample.payload.to_bytes()))
    print("ready", flush=True)
    sys.stdin.readline()


def child_echo_transport(endpoint: str) -> None:
    t = ZenohTransport(listen=[], connect=[endpoint])
    t.subscribe("bench/there", lambda key, payload: t.publish("bench/back", payload))
    print("ready", flush=True)
    sys.stdin.readline()


def child_replica(endpoint: str) -> None:
    t = ZenohTransport(listen=[], connect=[endpoint])
    g = DSRGraph(agent="b")
    lock = threading.Lock()

    def answer(cs) -> None:  # type: ignore[no-untyped-def]
        if cs.agent == "a":  # the other process's edit: answer it from this one
            n = g.get_node("probe")
            if n is not None:
                threading.Thread(target=reply, args=(n.attrs.get("i"),)).start()

    def reply(i: object) -> None:
        with lock:
            g.update_node("echo", i=i)
    g.subscribe(answer)
    Replica("bench", "b", g, t).join()
    print("ready", flush=True)
    sys.stdin.readline()


def child_count(endpoint: str) -> None:
    """Applies A's burst; says "got" when the last change set of it is applied."""
    t = ZenohTransport(listen=[], connect=[endpoint])
    g = DSRGraph(agent="b")
    total = int(sys.stdin.readline())

    def seen(cs) -> None:  # type: ignore[no-untyped-def]
        n = g.get_node("probe")
        if cs.agent == "a" and n is not None and n.attrs.get("i") == total - 1:
            print("got", flush=True)
    g.subscribe(seen)
    Replica("bench", "b", g, t).join()
    print("ready", flush=True)
    sys.stdin.readline()


def child_oneway(kind: str, endpoint: str) -> None:
    """Receives ``n`` messages (or change sets) stamped with the sender's wall clock;
    prints the one-way latencies (ms) as JSON. Same machine: one wall clock."""
    n = int(sys.stdin.readline())
    got: list[float] = []
    done = threading.Event()

    def seen(t: float) -> None:
        got.append((time.time() - t) * 1e3)
        if len(got) == n:
            done.set()
    if kind == "raw-oneway":
        s = raw_session(endpoint)
        s.declare_subscriber("bench/there", lambda sample: seen(float(sample.payload.to_bytes()[:20])))
    elif kind == "transport-oneway":
        t = ZenohTransport(listen=[], connect=[endpoint])
        t.subscribe("bench/there", lambda key, payload: seen(float(payload[:20])))
    else:
        t = ZenohTransport(listen=[], connect=[endpoint])
        g = DSRGraph(agent="b")

        def applied(cs) -> None:  # type: ignore[no-untyped-def]
            n = g.get_node("probe")
            if cs.agent == "a" and n is not None and n.attrs.get("i", -1) >= 0:
                seen(n.attrs["t"])
        g.subscribe(applied)
        Replica("bench", "b", g, t).join()
    print("ready", flush=True)
    done.wait(120)
    print(json.dumps(got[200:]), flush=True)  # the warm-up left out
    sys.stdin.readline()


# ------------------------------------------------------------------ parent --

def spawn(kind: str, endpoint: str, first: str | None = None) -> subprocess.Popen:
    p = subprocess.Popen([sys.executable, __file__, "--child", kind, endpoint], stdin=subprocess.PIPE,
                         stdout=subprocess.PIPE, text=True)
    assert p.stdin is not None and p.stdout is not None
    if first is not None:
        p.stdin.write(first + "\n")
        p.stdin.flush()
    assert p.stdout.readline().strip() == "ready"
    return p


def stop(child: subprocess.Popen) -> None:
    child.kill()  # a Zenoh session's threads can outlive the child's main; it holds nothing to save
    child.wait(timeout=10)


def round_trips(send, wait, rounds: int) -> list[float]:  # type: ignore[no-untyped-def]
    out = []
    for i in range(rounds + 200):
        t0 = time.perf_counter()
        send(i)
        wait(i)
        if i >= 200:  # warm-up left out
            out.append((time.perf_counter() - t0) * 1e3)
    return out


def bench_pubsub(kind: str, rounds: int) -> list[float]:
    a = ZenohTransport()
    got = threading.Event()
    a.subscribe("bench/back", lambda key, payload: got.set())
    child = spawn(kind, a.endpoint)
    time.sleep(0.5)

    def send(i: int) -> None:
        got.clear()
        a.publish("bench/there", PAYLOAD)

    def wait(i: int) -> None:
        if not got.wait(2.0):
            raise RuntimeError("no echo within 2 s")
    try:
        return round_trips(send, wait, rounds)
    finally:
        stop(child)
        a.close()


def bench_oneway(kind: str, rounds: int) -> list[float]:
    """One way, sender's commit to receiver's delivery (its graph applied, for a replica),
    a message every 2 ms (latency, not a burst's queueing)."""
    a = ZenohTransport()
    n = rounds + 200
    g = DSRGraph(agent="a")
    g.insert_node("probe", "probe", i=-1, t=0.0)
    replica = Replica("bench", "a", g, a).join() if kind == "replica" else None
    child = spawn(f"{kind}-oneway", a.endpoint, first=str(n))
    time.sleep(0.5)
    try:
        for i in range(n):
            if replica is not None:
                with replica.lock:
                    g.update_node("probe", i=i, t=time.time())
            else:
                a.publish("bench/there", f"{time.time():<20.6f}".encode() + PAYLOAD[20:])
            time.sleep(0.002)
        assert child.stdout is not None
        return json.loads(child.stdout.readline())
    finally:
        stop(child)
        if replica is not None:
            replica.close()
        a.close()


def bench_replica(rounds: int) -> list[float]:
    a = ZenohTransport()
    g = DSRGraph(agent="a")
    g.insert_node("probe", "probe", i=-1)
    g.insert_node("echo", "echo", i=-1)
    seen = threading.Condition()
    last = [-1]

    def on_change(cs) -> None:  # type: ignore[no-untyped-def]
        if cs.agent == "b":
            with seen:
                last[0] = g.get_node("echo").attrs.get("i")
                seen.notify_all()
    g.subscribe(on_change)
    replica = Replica("bench", "a", g, a).join()
    child = spawn("replica", a.endpoint)
    time.sleep(0.5)

    def send(i: int) -> None:
        with replica.lock:
            g.update_node("probe", i=i)

    def wait(i: int) -> None:
        with seen:
            if not seen.wait_for(lambda: last[0] == i, timeout=2.0):
                raise RuntimeError("no answer within 2 s")
    try:
        return round_trips(send, wait, rounds)
    finally:
        stop(child)
        replica.close()
        a.close()


def bench_local(rounds: int) -> list[float]:
    g = DSRGraph(agent="a")
    g.insert_node("probe", "probe", i=-1)
    g.insert_node("echo", "echo", i=-1)
    g.subscribe(lambda cs: g.update_node("echo", i=g.get_node("probe").attrs["i"]) if cs.agent == "a" and
                any(getattr(op, "name", None) == "probe" for op in cs.ops) else None)
    return round_trips(lambda i: g.update_node("probe", i=i), lambda i: None, rounds)


def bench_burst(n: int) -> float:
    """Change sets per second, A's commit of the first to B's applying the last."""
    a = ZenohTransport()
    g = DSRGraph(agent="a")
    g.insert_node("probe", "probe", i=-1)
    replica = Replica("bench", "a", g, a).join()
    child = spawn("count", a.endpoint, first=str(n))
    time.sleep(0.5)
    try:
        t0 = time.perf_counter()
        for i in range(n):
            with replica.lock:
                g.update_node("probe", i=i)
        assert child.stdout is not None and child.stdout.readline().strip() == "got"
        return n / (time.perf_counter() - t0)
    finally:
        stop(child)
        replica.close()
        a.close()


def bench_session(scenario: str, distributed: bool, out: Path) -> tuple[float, dict[str, int]]:
    argv = [sys.executable, "-m", "clarc", "run", "--scenario", scenario, "--out", str(out), "--db", "none",
            "--quiet", *(["--distributed"] if distributed else [])]
    t0 = time.perf_counter()
    subprocess.run(argv, check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    stats: dict[str, int] = {}
    for _, rec in read_records(out / "journal.jsonl"):
        if rec.get("kind") == "agent" and rec.get("event") == "lockstep":
            stats = {k: rec[k] for k in ("turns", "barriers", "restarts")}
    return wall, stats


def bench_join(size: int) -> float:
    a = ZenohTransport()
    g = DSRGraph(agent="a")
    with g.transaction():
        g.insert_node("world", "world")
        for i in range(size - 1):
            g.insert_node(f"n{i}", "thing", i=i, label=f"thing {i}")
            g.insert_or_assign_edge("world", f"n{i}", "has")
    ra = Replica("bench", "a", g, a, query_timeout=120.0).join()
    b = ZenohTransport(listen=[], connect=[a.endpoint])
    time.sleep(0.5)
    gb = DSRGraph(agent="b")
    t0 = time.perf_counter()
    rb = Replica("bench", "b", gb, b, query_timeout=120.0).join()
    seconds = time.perf_counter() - t0
    assert len(gb.nodes) == size, (len(gb.nodes), size)
    rb.close(), ra.close(), b.close(), a.close()
    return seconds


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=2000)
    ap.add_argument("--burst", type=int, default=5000)
    ap.add_argument("--sizes", default="5000,50000")
    ap.add_argument("--scenarios", default="cooperative,leaves_then_returns")
    ap.add_argument("--repeat", type=int, default=3, help="runs of each session (the median is shown)")
    ap.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        kind = args.child[0]
        if kind.endswith("-oneway"):
            child_oneway(kind, args.child[1])
        else:
            {"raw": child_echo_raw, "transport": child_echo_transport, "replica": child_replica,
             "count": child_count}[kind](args.child[1])
        return 0
    print(f"# {datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC, {platform.machine()}, {os.cpu_count()} CPUs, "
          f"Python {platform.python_version()}, load average {os.getloadavg()[0]:.1f}")
    print("| one way, 2 processes over loopback | p50 | p99 |")
    print("|---|---|---|")
    for name, xs in (("raw Zenoh pub/sub, 1 KB", bench_oneway("raw", args.rounds)),
                     ("ZenohTransport pub/sub, 1 KB", bench_oneway("transport", args.rounds)),
                     ("a change set, one replica's commit to another's graph", bench_oneway("replica", args.rounds))):
        print(f"| {name} | {statistics.median(xs):.3f} ms | {pct(xs, 0.99):.3f} ms |", flush=True)
    print("\n| round trip, 2 processes over loopback | p50 | p99 |")
    print("|---|---|---|")
    for name, xs in (("raw Zenoh pub/sub, 1 KB", bench_pubsub("raw", args.rounds)),
                     ("ZenohTransport pub/sub, 1 KB", bench_pubsub("transport", args.rounds)),
                     ("a change set to another replica and its answer back", bench_replica(args.rounds)),
                     ("the same edit and answer on one graph, one process", bench_local(args.rounds))):
        print(f"| {name} | {statistics.median(xs):.3f} ms | {pct(xs, 0.99):.3f} ms |", flush=True)
    print(f"\n{bench_burst(args.burst):,.0f} change sets per second, one process to another "
          f"(a burst of {args.burst:,})", flush=True)
    print("\n| late join (snapshot transfer and merge) | seconds |")
    print("|---|---|")
    for size in map(int, args.sizes.split(",")):
        print(f"| {size:,} nodes | {bench_join(size):.2f} s |", flush=True)
    print("\n| session, virtual time | one process | distributed | ratio | turns | barriers |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for scenario in args.scenarios.split(","):
            ones, manys = [], []
            for k in range(args.repeat):  # alternated, so that the machine's noise hits both
                ones.append(bench_session(scenario, False, Path(tmp) / f"{scenario}-one-{k}")[0])
                wall, stats = bench_session(scenario, True, Path(tmp) / f"{scenario}-many-{k}")
                manys.append(wall)
            one, many = statistics.median(ones), statistics.median(manys)
            print(f"| {scenario} | {one:.1f} s | {many:.1f} s | {many / one:.1f}x | {stats.get('turns', '?')} | "
                  f"{stats.get('barriers', '?')} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
