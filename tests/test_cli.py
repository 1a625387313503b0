"""The command line: `clarc show`, exit codes and error messages."""

from __future__ import annotations

from pathlib import Path

from clarc.cli import main

EXAMPLE = str(Path(__file__).resolve().parents[1] / "examples" / "asking_barthel_item.yaml")


def test_show_prints_the_graph(capsys):
    assert main(["show", EXAMPLE]) == 0
    out = capsys.readouterr().out
    assert "robot -is_with-> person" in out and "person (person)  at [1.2, 0, 0]" in out


def test_show_draws_png_svg_and_dot(tmp_path, capsys):
    for suffix in ("png", "svg", "dot"):
        target = tmp_path / f"g.{suffix}"
        assert main(["show", EXAMPLE, "-o", str(target)]) == 0
        assert target.stat().st_size > 200
    assert (tmp_path / "g.png").read_bytes().startswith(b"\x89PNG")
    assert "<svg" in (tmp_path / "g.svg").read_text()
    dot = (tmp_path / "g.dot").read_text()
    assert '"robot" -> "person" [label="is_with"]' in dot and "style=dashed" in dot


def test_bad_input_is_a_message_not_a_traceback(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("dsr: 1\nnodes:\n  a: {type: x}\nedges:\n  - a -RT-> a\n")
    assert main(["show", str(bad), "--no-ontology"]) == 2
    err = capsys.readouterr().err
    assert f"{bad}:5:5:" in err and "Traceback" not in err
    assert main(["show", str(tmp_path / "missing.yaml")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert main(["show", EXAMPLE, "-o", str(tmp_path / "x.jpg")]) == 2
    assert main(["nonsense"]) == 2


def test_ontology_is_found_from_pyproject(tmp_path, capsys):
    snap = tmp_path / "s.yaml"
    snap.write_text("dsr: 1\nnodes:\n  r: {type: robto}\n")
    assert main(["show", str(snap)]) == 0  # no pyproject above tmp: generic, said once
    assert "ontology checks are off" in capsys.readouterr().err
    onto = Path(__file__).resolve().parents[1] / "rules" / "ontology.yaml"
    assert main(["show", str(snap), "--ontology", str(onto)]) == 2
    assert "did you mean 'robot'" in capsys.readouterr().err


def test_replay_rebuilds_a_session_at_an_instant(tmp_path, capsys):
    from clarc.dsr import DSRGraph, JournalWriter, load_snapshot

    t = [0.0]
    g = DSRGraph(agent="speech", clock=lambda: t[0])
    journal = tmp_path / "journal.jsonl"
    with JournalWriter(journal).attach(g):
        g.insert_node("robot", "robot")
        g.insert_node("speaking", "status")
        g.insert_or_assign_edge("robot", "speaking", "is_not")
        t[0] = 90.0
        with g.transaction():
            g.delete_edge("robot", "speaking", "is_not")
            g.insert_or_assign_edge("robot", "speaking", "is")
    assert main(["replay", str(journal), "--at", "1m", "--no-ontology"]) == 0
    assert "robot -is_not-> speaking" in capsys.readouterr().out
    out = tmp_path / "end.yaml"
    assert main(["replay", str(journal), "-o", str(out), "--no-ontology"]) == 0
    assert load_snapshot(out).get_edge("robot", "speaking", "is") is not None
    assert main(["replay", str(journal), "--at", "soon"]) == 2
    assert main(["replay", str(journal), "--at", "90", "--no-ontology"]) == 0  # the last change, exactly
    capsys.readouterr()
    assert main(["replay", str(journal), "--at", "2m", "--no-ontology"]) == 2  # not quietly the final state
    assert "past the end of the session, whose DSR last changed at 90.0 s (1m30.0s)" in capsys.readouterr().err
    assert main(["replay", str(tmp_path / "none.jsonl")]) == 2


def test_a_bug_is_one_line_not_a_traceback(monkeypatch, capsys):
    import clarc.commands.show as show

    def broken(args):
        raise TypeError("unhashable type: 'PosList'")
    monkeypatch.setattr(show, "run", broken)
    monkeypatch.delenv("CLARC_DEBUG", raising=False)
    assert main(["show", EXAMPLE]) == 2
    err = capsys.readouterr().err
    assert err.startswith("clarc show: internal error: TypeError: unhashable type: 'PosList'\n")
    assert "Traceback" not in err and "CLARC_DEBUG=1" in err
    monkeypatch.setenv("CLARC_DEBUG", "1")
    import pytest
    with pytest.raises(TypeError):
        main(["show", EXAMPLE])


def test_an_empty_journal_is_a_clear_error(tmp_path, capsys):
    journal = tmp_path / "journal.jsonl"
    journal.write_text("\n")
    assert main(["replay", str(journal), "--no-ontology"]) == 2
    assert capsys.readouterr().err.startswith(f"clarc replay: {journal}:1:1: the journal holds no change set")


def _bomb(indent: str) -> str:
    lines = [f"{indent}l0: &l0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    lines += [f"{indent}l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * 10)}]" for i in range(1, 9)]
    return "\n".join(lines) + "\n"


def test_alias_bombs_in_rule_tests_and_grammars_stop_at_once(tmp_path, capsys):
    import time

    grammar = tmp_path / "g.yaml"
    grammar.write_text("bombs:\n" + _bomb("  ") + "agent: a\nrules:\n  - name: r\n    match:\n"
                       "      nodes:\n        n: {type: robot, attrs: {x: *l8}}\n    action: say(text='x')\n")
    tests = tmp_path / "g.test.yaml"
    tests.write_text("bombs:\n" + _bomb("  ") + "grammar: g.yaml\ncases:\n  - name: c\n    given:\n"
                     "      dsr: 1\n      nodes: {r: {type: robot, attrs: {x: *l8}}}\n    expect: {fires: []}\n")
    for argv in (["lint", str(grammar)], ["test", str(tests)], ["lint", str(tests)]):
        start = time.perf_counter()
        assert main([*argv, "--no-ontology"]) in (1, 2)
        assert time.perf_counter() - start < 5
        out = capsys.readouterr()
        assert "more than 100,000 values" in out.out + out.err and "Traceback" not in out.err


# ------------------------------------------------- pictures a person can read ---

import pytest  # noqa: E402  (appended section)


def test_show_prints_every_attribute_rounded(capsys):
    assert main(["show", EXAMPLE]) == 0
    out = capsys.readouterr().out
    assert 'person     person     name="Carlos" id="P001" visible=true distance=1.2' in out
    assert "world -RT-> person        translation=[1.2, 0, 0] rotation=[0, 0, 3.14]" in out
    assert 'test -is_in-> part        text="Do you need help to eat?" item="feeding" kind="question"' in out


def test_show_only_and_its_mistakes(tmp_path, capsys):
    assert main(["show", EXAMPLE, "--only", "item,option"]) == 0
    out = capsys.readouterr().out
    assert "Nodes (4):" in out and "feeding -has-> feeding_1" in out and "person" not in out
    cases = [
        (["--only", "itme"], "'itme' is no node type or edge label of this graph (did you mean 'item'?)"),
        (["--only", ""], "a name is empty"),
        (["--attrs"], "--attrs draws attributes on a picture"),
        (["--full", "-o", str(tmp_path / "g.png")], "--full is for the text listing"),
        (["-o", str(tmp_path / "g.txt")], "use .png, .svg, .pdf or .dot"),
    ]
    for extra, message in cases:
        assert main(["show", EXAMPLE, *extra]) == 2, extra
        err = capsys.readouterr().err
        assert message in err and "Traceback" not in err, (extra, err)
    assert main(["show", EXAMPLE, "--only", "x"]) == 2  # the known names: the graph's and its ontology's
    assert "types: clinician, device, item, joint," in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []  # nothing written by a refused command


@pytest.fixture(scope="module")
def session_journal(tmp_path_factory) -> Path:
    """A whole Barthel session on the simulated patient, in virtual time."""
    out = tmp_path_factory.mktemp("run")
    assert main(["run", "--quiet", "--out", str(out / "s"), "--db", str(out / "cga.db")]) == 0
    return out / "s" / "journal.jsonl"


def test_replay_of_a_real_session_is_a_picture_that_fits_a_screen(session_journal, tmp_path, capsys):
    from PIL import Image

    out = tmp_path / "end.png"
    assert main(["replay", str(session_journal), "-o", str(out), "--no-ontology"]) == 0
    said = capsys.readouterr().out
    width, height = Image.open(out).size
    assert width <= 1920 and height <= 1080 and f"{width}x{height} px" in said
    assert "option ×30 in 10 boxes" in said  # what was drawn as one box is said
    assert main(["replay", str(session_journal), "--at", "1m", "-o", str(tmp_path / "mid.svg"),
                 "--attrs", "--only", "person,test,item,performs,has,current", "--no-ontology"]) == 0
    assert "<svg" in (tmp_path / "mid.svg").read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["end.png", "mid.svg"]


def test_replay_prints_attributes_and_writes_only_what_only_keeps(session_journal, tmp_path, capsys):
    from clarc.dsr import load_snapshot

    assert main(["replay", str(session_journal), "--no-ontology"]) == 0
    out = capsys.readouterr().out
    assert "person (person)  at [2.49, 1, 0]" in out and "2.4850000000000003" not in out
    assert 'status="answered"' in out and "--full prints them whole" in out
    snap = tmp_path / "items.yaml"
    assert main(["replay", str(session_journal), "--only", "item", "-o", str(snap), "--no-ontology"]) == 0
    assert {n.type for n in load_snapshot(snap).nodes.values()} == {"item"}
    assert main(["replay", str(session_journal), "-o", str(snap), "--attrs", "--no-ontology"]) == 2
    assert "--attrs draws attributes on a picture" in capsys.readouterr().err
    assert main(["replay", str(session_journal), "--only", "plan_actoin", "--no-ontology"]) == 2
    assert "did you mean 'plan_action'" in capsys.readouterr().err


# ------------------------------------- -o onto a link, a FIFO or a device ---

def _small_journal(tmp_path: Path) -> Path:
    from clarc.dsr import DSRGraph, JournalWriter

    g = DSRGraph(agent="speech", clock=lambda: 0.0)
    journal = tmp_path / "journal.jsonl"
    with JournalWriter(journal).attach(g):
        g.insert_node("robot", "robot")
        g.insert_node("speaking", "status")
        g.insert_or_assign_edge("robot", "speaking", "is_not")
    return journal


def test_replay_writes_a_snapshot_through_a_link_and_into_a_fifo(tmp_path, capsys):
    import os
    import stat
    import threading

    from clarc.dsr import load_snapshot, loads_snapshot

    journal = _small_journal(tmp_path)
    (tmp_path / "snaps").mkdir()
    link = tmp_path / "latest.yaml"
    link.symlink_to(Path("snaps") / "end.yaml")  # dangling: its target is created, as `>` does
    assert main(["replay", str(journal), "-o", str(link), "--no-ontology"]) == 0
    assert link.is_symlink() and load_snapshot(tmp_path / "snaps" / "end.yaml").get_edge(
        "robot", "speaking", "is_not") is not None
    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    got: list[str] = []

    def read() -> None:
        with open(fifo, encoding="utf-8") as f:
            got.append(f.read())

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    assert main(["replay", str(journal), "-o", str(fifo), "--no-ontology"]) == 0
    reader.join(timeout=10)
    assert got and set(loads_snapshot(got[0]).nodes) == {"robot", "speaking"}
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    capsys.readouterr()
    (tmp_path / "dir.yaml").mkdir()
    assert main(["replay", str(journal), "-o", str(tmp_path / "dir.yaml"), "--no-ontology"]) == 2
    assert f"cannot write {tmp_path / 'dir.yaml'}: it is a folder; name a file in it" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.rglob("*")) == [
        "dir.yaml", "end.yaml", "journal.jsonl", "latest.yaml", "pipe.json", "snaps"]
