"""The in-process network: delivery, faults, partitions, queries, liveliness."""

from __future__ import annotations

from clarc.dist.netsim import Network, intersects


def collect(peer, expr="clarc/s/**"):
    got: list[tuple[str, bytes]] = []
    peer.subscribe(expr, lambda k, p: got.append((k, p)))
    return got


def test_key_expressions():
    assert intersects("clarc/s/cs/*", "clarc/s/cs/a")
    assert intersects("clarc/**", "clarc")
    assert intersects("clarc/s/history/*", "clarc/s/history/*")
    assert not intersects("clarc/s/cs/*", "clarc/s/cs/a/b")
    assert not intersects("clarc/t/**", "clarc/s/cs/a")


def test_delivery_in_order_and_to_self():
    net = Network()
    a, b = net.peer("a"), net.peer("b")
    ga, gb = collect(a), collect(b)
    for i in range(5):
        a.publish("clarc/s/cs/a", bytes([i]))
    assert gb == [] and net.in_flight == 10
    net.run()
    assert [p for _, p in gb] == [bytes([i]) for i in range(5)] == [p for _, p in ga]


def test_faults_are_deterministic_by_seed():
    def trace(seed):
        net = Network(seed, drop=0.2, duplicate=0.2, reorder=0.3, delay=2)
        a, b = net.peer("a"), net.peer("b")
        got = collect(b)
        for i in range(50):
            a.publish("clarc/s/cs/a", bytes([i]))
        net.run()
        return [p[0] for _, p in got], dict(net.stats)
    t1, t2 = trace(3), trace(3)
    assert t1 == t2 and t1 != trace(4)
    got, stats = t1
    assert stats["dropped"] > 0 and stats["duplicated"] > 0
    assert got != sorted(got)  # reordered
    assert len(got) == 50 - stats["dropped"] + stats["duplicated"]


def test_partition_drops_messages_in_flight_and_blocks_queries():
    net = Network()
    a, b, c = net.peer("a"), net.peer("b"), net.peer("c")
    gb, gc = collect(b), collect(c)
    for p in (a, b, c):
        p.serve("clarc/s/snapshot", lambda k, q, name=p.name: name.encode())
    a.publish("clarc/s/cs/a", b"1")
    net.partition({"a", "b"}, {"c"})
    net.run()
    assert len(gb) == 1 and gc == []
    assert sorted(a.query("clarc/s/snapshot")) == [b"a", b"b"]
    assert c.query("clarc/s/snapshot") == [b"c"]
    net.heal()
    a.publish("clarc/s/cs/a", b"2")
    net.run()
    assert gc == [("clarc/s/cs/a", b"2")]
    assert sorted(c.query("clarc/s/**")) == [b"a", b"b", b"c"]


def test_queryable_none_reply_and_unserve():
    net = Network()
    a, b = net.peer("a"), net.peer("b")
    stop = b.serve("clarc/s/history/*", lambda k, q: None if q == b"skip" else k.encode() + q)
    assert a.query("clarc/s/history/x", b"!") == [b"clarc/s/history/x!"]
    assert a.query("clarc/s/history/x", b"skip") == []
    stop()
    assert a.query("clarc/s/history/x") == []


def test_liveliness_follows_tokens_partitions_and_close():
    net = Network()
    a, b = net.peer("a"), net.peer("b")
    events: list[tuple[str, bool]] = []
    b.declare_alive("clarc/s/alive/b")
    a.watch_alive("clarc/s/alive/*", lambda k, alive: events.append((k, alive)))
    assert events == [("clarc/s/alive/b", True)]
    undeclare = a.declare_alive("clarc/s/alive/a")
    net.partition({"a"}, {"b"})
    net.heal()
    undeclare()
    b.close()
    assert events == [("clarc/s/alive/b", True), ("clarc/s/alive/a", True),
                      ("clarc/s/alive/b", False), ("clarc/s/alive/b", True),
                      ("clarc/s/alive/a", False), ("clarc/s/alive/b", False)]
    a.publish("clarc/s/cs/a", b"x")  # nothing to deliver to a closed peer
    assert net.run() == 0
