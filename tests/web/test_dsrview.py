"""The DSR viewer's model over the journal of a real (simulated) session."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from clarc.dsr import DSRGraph, read_journal, replay
from clarc.dsr.journal import read_records
from clarc.errors import JournalError, UsageError
from clarc.session.engine import SessionConfig, SessionEngine
from clarc.web.dsrview import JournalView, layout, plain


@pytest.fixture(scope="module")
def journal(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("dsrview") / "s"
    SessionEngine(SessionConfig(out=out, db=None, hal="sim")).run()
    return out / "journal.jsonl"


@pytest.fixture(scope="module")
def view(journal: Path) -> JournalView:
    return JournalView(journal)


@pytest.fixture(scope="module")
def records(journal: Path) -> list[dict]:
    return [r for _, r in read_records(journal)]


def nodes(graph: dict) -> dict[str, dict]:
    return {n["id"]: n for n in graph["nodes"]}


def edges(graph: dict) -> set[tuple[str, str, str]]:
    return {(e["src"], e["dst"], e["label"]) for e in graph["edges"]}


def answered_at(records: list[dict], item: str) -> float:
    """When a change set first marked ``item`` answered."""
    return next(r["time"] for r in records if r.get("kind") == "changeset"
                for op in r["ops"] if op.get("name") == item and op.get("attrs", {}).get("status") == "answered")


def test_the_graph_at_the_start_differs_from_the_end_as_the_session_went(view, records, journal):
    start, end = view.graph_at(0.0), view.graph_at(None)
    assert nodes(start)["feeding"]["attrs"]["status"] == "pending"
    assert nodes(end)["feeding"]["attrs"]["status"] == "answered"
    assert "total" not in nodes(start)["test"]["attrs"]
    total = json.loads((journal.parent / "results.json").read_text())["total"]
    assert nodes(end)["test"]["attrs"]["total"] == total
    t = answered_at(records, "feeding")
    assert 0 < t < view.span()[1]
    assert nodes(view.graph_at(t - 0.01))["feeding"]["attrs"]["status"] != "answered"
    assert nodes(view.graph_at(t))["feeding"]["attrs"]["status"] == "answered"
    assert end["time"] == view.span()[1] and end["span"] == list(view.span())


def test_the_graph_at_an_instant_is_the_replay_of_the_journal_until_then(view, records, journal):
    t1 = view.span()[1]
    for t in (0.0, answered_at(records, "bathing"), t1 / 3, t1 / 2 + 0.05, t1):
        shown, g = view.graph_at(t), replay(journal, t)
        assert nodes(shown).keys() == set(g.nodes), t
        assert edges(shown) == set(g.edges), t
        assert all(n["attrs"] == {k: plain(v) for k, v in g.nodes[n["id"]].attrs.items()}
                   for n in shown["nodes"]), t


def replayed(journal: Path, instants: list[float]) -> dict[float, tuple[dict, set]]:
    """Positions and edges of the graph at each instant, from one pass of replay over the journal."""
    out, g, pending = {}, DSRGraph(agent="test"), sorted(set(instants))
    for cs in read_journal(journal):
        while pending and cs.time > pending[0]:
            out[pending.pop(0)] = (layout(g)[0], set(g.edges))
        g.apply(cs)
    out.update({t: (layout(g)[0], set(g.edges)) for t in pending})
    return out


def test_checkpoints_and_the_forward_cursor_give_the_graph_of_a_replay(view, journal):
    small = JournalView(journal, checkpoint_every=7)  # many checkpoints, restored often
    t1 = view.span()[1]
    instants = [t1 * i / 11 for i in range(12)]
    steps_back = [t1 * i / 200 for i in range(120, 80, -1)]  # a second or so each
    order = instants + instants[::-3] + [t + 0.1 for t in instants] + steps_back
    expected = replayed(journal, order)
    for t in order:
        g = small.graph_at(t)
        assert ({n["id"]: (n["x"], n["y"]) for n in g["nodes"]}, edges(g)) == expected[t], t
        assert g == view.graph_at(t), t


def test_the_rt_tree_is_laid_out_top_down_and_no_two_nodes_overlap(view):
    g = view.graph_at(None)
    at = {n["id"]: (n["x"], n["y"]) for n in g["nodes"]}
    rt = [e for e in g["edges"] if e["rt"]]
    assert rt and all(e["label"] == "RT" for e in rt)
    for e in rt:
        assert at[e["dst"]][1] == at[e["src"]][1] + 1, e
    children = {e["dst"] for e in rt}
    assert {at[e["src"]][1] for e in rt if e["src"] not in children} == {0.0}  # the root on top
    assert len(set(at.values())) == len(at)
    tree_right = max(at[n][0] for e in rt for n in (e["src"], e["dst"]))
    in_tree = {n for e in rt for n in (e["src"], e["dst"])}
    assert all(x > tree_right for name, (x, _) in at.items() if name not in in_tree)
    assert {grp["type"] for grp in g["groups"]} == {n["type"] for n in g["nodes"] if n["id"] not in in_tree}


def test_the_graph_is_json_with_rounded_numbers(view):
    g = view.graph_at(None)
    json.dumps(g, allow_nan=False)
    person = next(e for e in g["edges"] if e["rt"] and e["dst"] == "person")
    assert all(round(v, 3) == v for v in person["attrs"]["translation"])


def test_firings_near_an_instant_include_the_rule_that_fired_then(view, records):
    fired = next(r for r in records if r.get("kind") == "firing" and r["rule"] == "record_answer"
                 and r["phase"] == "start")
    near = view.firings(fired["time"] + 1.0, window=2.0)
    hit = [f for f in near if (f["agent"], f["rule"]) == ("pelea", "record_answer")]
    assert hit and f"item={fired['bindings']['item']}" in hit[0]["text"]
    assert [f["time"] for f in near] == sorted(f["time"] for f in near)
    assert all(abs(f["time"] - fired["time"] - 1.0) <= 2.0 for f in near)
    assert any(f["kind"] == "say" and f["text"].startswith('says "') for f in view.firings(0.0, 60.0))
    assert len(view.firings(view.span()[1] / 2, window=1e6)) == 50
    assert len(view.firings(view.span()[1] / 2, window=1e6, limit=3)) == 3


def test_refresh_reads_only_complete_new_lines(journal, tmp_path):
    lines = journal.read_bytes().splitlines(keepends=True)
    half = len(lines) // 2
    growing = tmp_path / "journal.jsonl"
    growing.write_bytes(b"".join(lines[:half]))
    live = JournalView(growing)
    assert live.span()[1] < JournalView(journal).span()[1]
    rest = b"".join(lines[half:])
    cut = rest.index(b"\n", len(rest) // 2) + 20  # 20 bytes into a line
    with growing.open("ab") as f:
        f.write(rest[:cut])
    assert live.refresh() == rest[:cut].count(b"\n")
    assert live.refresh() == 0
    with growing.open("ab") as f:
        f.write(rest[cut:])
    assert live.refresh() == rest[cut:].count(b"\n")
    full = JournalView(journal)
    assert live.span() == full.span()
    assert live.graph_at(None) == full.graph_at(None)
    assert live.firings(full.span()[1] / 2) == full.firings(full.span()[1] / 2)


def test_a_wall_clock_journal_counts_from_its_first_change_set(view, records, tmp_path):
    shifted = tmp_path / "journal.jsonl"
    shifted.write_text("".join(json.dumps({**r, "time": r["time"] + 1.7e9}) + "\n" for r in records))
    wall = JournalView(shifted)
    assert wall.span() == view.span()
    t = view.span()[1] / 2
    assert edges(wall.graph_at(t)) == edges(view.graph_at(t))
    assert [f["rule"] for f in wall.firings(t)] == [f["rule"] for f in view.firings(t)]


def test_a_missing_or_broken_journal_is_a_clean_error(tmp_path, journal):
    with pytest.raises(UsageError, match="no such journal"):
        JournalView(tmp_path / "nope.jsonl")
    broken = tmp_path / "broken.jsonl"
    broken.write_bytes(journal.read_bytes().splitlines(keepends=True)[0] + b"{not json\n")
    with pytest.raises(JournalError) as e:
        JournalView(broken)
    assert e.value.line == 2
    empty = tmp_path / "empty.jsonl"
    empty.write_text("")
    assert JournalView(empty).span() == (0.0, 0.0)
    assert JournalView(empty).graph_at(None)["nodes"] == []


def test_a_journal_replaced_by_another_file_is_read_again(records, tmp_path):
    def write(path: Path, shift: float, count: int) -> None:
        path.write_text("".join(json.dumps({**r, "time": r["time"] + shift}) + "\n" for r in records[:count]))

    path = tmp_path / "journal.jsonl"
    write(path, 0.0, 40)
    live = JournalView(path)
    write(tmp_path / "other.jsonl", 100.0, 60)  # longer than the first: only its identity tells
    (tmp_path / "other.jsonl").replace(path)
    live.refresh()
    assert live.span()[0] == 100.0
    assert live.graph_at(None) == JournalView(path).graph_at(None)
