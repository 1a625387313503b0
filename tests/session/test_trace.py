"""``clarc run --watch``: live tracing like CLIPS' ``watch``, on real (short) sessions.

One session of the one-question protocol, whose patient leaves the camera's
view while asked (so PELEA replans), traced with ``--watch all``, gives the
lines a rule author reads: a firing with its bindings and how its action
ended, the change set it made (old and new values, the journal's time and
number), activations added and withdrawn, plans and replans.
"""

from __future__ import annotations

import contextlib
import doctest
import io
import json
import os
import re
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from clarc.cli import main
from clarc.commands.dsr import _watch
from clarc.dist.netsim import Network
from clarc.dist.replica import Replica
from clarc.dist.share import share
from clarc.dsr import DSRGraph
from clarc.dsr.changes import ChangeSet
from clarc.dsr.journal import read_records
from clarc.session.store import Store
from clarc.session import trace, trace_format
from clarc.session.trace import RuleFilter, Tracer, parse_kinds
from clarc.session.trace_format import change_line, short
from clarc.errors import UsageError

QUICK = Path(__file__).resolve().parents[1] / "data" / "protocols" / "quick.yaml"
LEAVES = """\
scenario: quick-leaves
default: {answer: 2, by: voice, after: 6s}
events:
  - {at: 3s, leaves_view: 30s}
"""
LINE = re.compile(r"^\[ *(\d+\.\d\d)s\] (.*)$")


def traced(tmp: Path, *watch: str) -> tuple[int, list[str], Path]:
    """``clarc run`` of the quick protocol with LEAVES and ``watch`` options: exit code,
    stdout's lines, the output directory."""
    scenario = tmp / "leaves.yaml"
    scenario.write_text(LEAVES)
    out = tmp / "run"
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        code = main(["run", str(QUICK), "--scenario", str(scenario), "--out", str(out), "--db", "none", *watch])
    return code, stdout.getvalue().splitlines(), out


def events(lines: list[str]) -> list[tuple[float, str]]:
    """The trace's lines as (time, text); the summary after them is not one."""
    return [(float(m[1]), m[2]) for m in map(LINE.match, lines) if m]


def journal(out: Path) -> list[dict]:
    return [r for _, r in read_records(out / "journal.jsonl")]


@pytest.fixture(scope="module")
def watched(tmp_path_factory: pytest.TempPathFactory) -> tuple[list[str], list[tuple[float, str]], Path]:
    code, lines, out = traced(tmp_path_factory.mktemp("all"), "--watch", "all")
    assert code == 0
    return lines, events(lines), out


def test_a_firing_shows_its_rule_file_bindings_action_and_how_it_ended(watched):
    lines, trace, out = watched
    fire = [(t, m) for t, text in trace
            if (m := re.match(r"FIRE (\d+) speech\.start_speaking \((.*)\) (\{.*\}) -> say\(text: 'Hi Carlos\.'\)$",
                              text))]
    assert len(fire) == 1, [text for _, text in trace if "start_speaking" in text][:5]
    t, m = fire[0]
    n, where, bindings = m.groups()
    assert where.endswith("grammars/speech.yaml:7") and "text: 'Hi Carlos.'" in bindings
    assert "robot: robot" in bindings  # a node by its name
    # Its action's end, with the same number, at the time the journal has.
    done = [(t2, text) for t2, text in trace if text.startswith(f"DONE {n} speech.start_speaking -> ")]
    assert len(done) == 1
    start, end = (r for r in journal(out) if r["kind"] == "firing" and r["rule"] == "start_speaking"
                  and r["bindings"]["text"] == "Hi Carlos." and r["phase"] in ("start", "done"))
    assert (t, done[0][0]) == (round(start["time"], 2), round(end["time"], 2))
    assert lines[-1].startswith("outputs in ") and lines[-5].startswith("quick for patient P001")  # the summary


def test_the_change_set_a_firing_made_follows_it_with_the_journals_time_and_number(watched):
    _, trace, out = watched
    texts = [text for _, text in trace]
    i = next(k for k, text in enumerate(texts) if text.startswith("FIRE") and "speech.start_speaking" in text)
    change = next(text for text in texts[i + 1:] if text.startswith("CHANGE"))
    m = re.match(r"CHANGE speech\.start_speaking #(\d+): - robot -is_not-> speaking; \+ robot -is-> speaking$",
                 change)
    assert m, change
    cs = next(r for r in journal(out) if r["kind"] == "changeset" and r["seq"] == int(m[1]))
    assert cs["agent"] == "speech"
    assert round(cs["time"], 2) == trace[texts.index(change)][0]
    # Attribute changes show the old and the new value.
    assert any(text.startswith("CHANGE pelea.greeting_said #") and text.endswith("test.greeted: false -> true")
               for text in texts)
    assert any(re.match(r"CHANGE person #\d+: .*person\.distance: [\d.]+ -> [\d.]+", text) for text in texts)


def test_activations_are_shown_added_and_withdrawn_after_the_change_that_made_them(watched):
    _, trace, _ = watched
    texts = [text for _, text in trace]
    waits = [k for k, text in enumerate(texts)
             if re.match(r"==> activation speech\.no_answer \{.*\} \(for 8s: fires at [\d.]+s if it holds\)$", text)]
    gone = [k for k, text in enumerate(texts) if text.startswith("<== activation speech.no_answer {")]
    assert waits and gone and waits[0] < gone[0]
    # The activation comes after the change set that made it (as CLIPS prints the fact first).
    said = texts.index(next(text for text in texts if text.startswith("==> activation pelea.greeting_said {")))
    assert texts[said - 1].startswith("CHANGE speech.start_speaking #") and "robot -finish-> speaking" in texts[said - 1]
    assert "==> activation pelea.greet {test: test, part: part} (on plan)" in texts


def test_plans_replans_steps_and_the_end(watched):
    _, trace, _ = watched
    texts = [text for _, text in trace]
    assert texts.count("PLAN pelea: 7 steps: greet, introduce, ask(walks), record_answer(walks), goodbye, "
                       "store_results, notify_clinician") == 1
    replans = [text for text in texts if text.startswith("PLAN pelea: replan")]
    assert replans == ["PLAN pelea: replan 1 (no longer present): 6 steps: call_back, repeat_question(walks), "
                       "record_answer(walks), goodbye, store_results, notify_clinician"]
    assert "PLAN pelea: step 1/6 call_back" in texts
    assert [text for text in texts if text.startswith("PLAN")][-1] == "PLAN pelea: finished"
    times = [t for t, _ in trace]
    assert times == sorted(times)  # one session's clock, never going back


def test_watch_rule_narrows_firings_activations_and_the_changes_they_made(watched, tmp_path):
    code, lines, _ = traced(tmp_path, "--watch", "rules,activations", "--watch", "changes",
                            "--watch-rule", "speech.start_speaking", "--watch-rule", "person_*")
    assert code == 0
    trace = [text for _, text in events(lines)]
    names = {re.search(r"(?:FIRE \d+|DONE \d+|CANCEL \d+|activation|CHANGE) (\S+?)[ :]", text)[1] for text in trace}
    assert names == {"speech.start_speaking", "person.person_left", "person.person_found"}
    assert {text.split()[0] for text in trace} == {"FIRE", "DONE", "CANCEL", "==>", "CHANGE"}
    # The patient left while the robot spoke: the sentence was cut off, and said so.
    assert any(re.match(r"CANCEL \d+ speech\.start_speaking \(pre-empted: its pattern stopped holding\)$", text)
               for text in trace)
    # Firings keep their numbers, whatever is watched.
    def fired(texts):
        return [text for text in texts if text.startswith("FIRE") and "speech.start_speaking" in text]
    assert fired(trace) == fired([text for _, text in watched[1]])


@pytest.mark.parametrize("argv, says", [
    (["--watch", "rules,bogus"], "--watch 'bogus': not something to watch; give one or more of rules, "
                                 "activations, changes, plan, all"),
    (["--watch", ""], "not something to watch"),
    (["--watch-rule", "speech.start_speakin"], "no rule of this session's agents is called so; did you mean "
                                               "speech.start_speaking"),
    (["--watch", "rules", "--watch-rule", "nosuch.rule_at_all"], "give agent.rule or rule"),
    (["--watch-file", "trace.txt"], "--watch-file FILE is where --watch writes: give --watch KINDS too"),
    (["--watch", "plan", "--watch-file", "no/such/dir/trace.txt"], "--watch-file no/such/dir/trace.txt: cannot "
                                                                   "write it"),
])
def test_bad_watch_options_are_a_usage_error_before_the_session_starts(argv, says, tmp_path, capsys,
                                                                       monkeypatch):
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "run"
    assert main(["run", str(QUICK), "--out", str(out), "--db", "none", *argv]) == 2
    err = capsys.readouterr().err
    assert says in err and "Traceback" not in err
    assert not out.exists()  # no session was begun


def test_with_json_the_trace_goes_to_stderr_and_to_a_private_file_when_asked(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", str(QUICK), "--out", str(out), "--db", "none", "--json", "--watch", "plan"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["status"] == "done"  # stdout stays the results
    assert "PLAN pelea: finished" in captured.err
    trace = tmp_path / "trace.txt"
    assert main(["run", str(QUICK), "--out", str(tmp_path / "run2"), "--db", "none", "--watch", "rules",
                 "--watch-file", str(trace)]) == 0
    assert "FIRE" not in capsys.readouterr().out
    assert re.search(r"^\[ +\d+\.\d\ds\] FIRE 1 ", trace.read_text(), re.M)
    assert stat.S_IMODE(trace.stat().st_mode) == 0o600  # what the patient said: the owner's only


def test_a_reader_that_goes_away_stops_the_session_quietly_and_it_can_be_resumed(tmp_path):
    out, db = tmp_path / "run", tmp_path / "cga.db"
    run = subprocess.Popen([sys.executable, "-m", "clarc", "run", "--out", str(out), "--db", str(db),
                            "--watch", "all"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=tmp_path)
    head = subprocess.run(["head", "-n", "5"], stdin=run.stdout, capture_output=True, text=True, timeout=120)
    assert run.stdout is not None and run.stderr is not None
    run.stdout.close()
    err = run.stderr.read().decode()
    assert run.wait(timeout=120) == 0, err
    assert len(head.stdout.splitlines()) == 5 and all(LINE.match(x) for x in head.stdout.splitlines())
    assert "Traceback" not in err and "Exception ignored" not in err
    assert "clarc run: the trace's reader went away: broken pipe; the session is stopped after " in err
    assert f"lines of trace, interrupted: continue it with clarc run --resume {out}" in err
    # Stopped as Ctrl-C stops it: the journal and the store say interrupted, and why.
    abort = [r for r in journal(out) if r["kind"] == "session" and r.get("event") in ("abort", "end")]
    assert [(r["event"], r["reason"]) for r in abort] == \
        [("abort", "interrupted (the trace's reader went away: broken pipe)")]
    with Store(db) as store:
        assert store.session(1)["status"] == "interrupted"
    assert json.loads((out / "results.json").read_text())["status"] == "interrupted"
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["run", "--resume", str(out), "--quiet"]) == 0
    with Store(db) as store:
        assert store.session(1)["status"] == "done"


# ----------------------------------------------------------- clarc dsr watch --

def _shared(net: Network) -> tuple[DSRGraph, Replica, Replica]:
    """A session's graph shared on the simulated network, and a watcher's replica of it."""
    g = DSRGraph(agent="session", clock=lambda: 12.4)
    with g.transaction():
        g.insert_node("robot", "robot")
        g.insert_node("person", "person", posture="sitting")
        g.insert_node("speaking", "status")
        g.insert_or_assign_edge("robot", "speaking", "is_not")
    session = share(g, "s", net.peer("session"))
    net.run()
    watcher = Replica("s", "watch", DSRGraph(agent="watch"), net.peer("watch"), author_time=True).join()
    net.run()
    return g, session, watcher


def _edit(g: DSRGraph) -> ChangeSet:
    made: list[ChangeSet] = []
    off = g.subscribe(made.append)
    with g.transaction(agent="speech"):
        g.delete_edge("robot", "speaking", "is_not")
        g.insert_or_assign_edge("robot", "speaking", "is")
        g.update_node("person", posture="lying")
    off()
    return made[0]


def _watching(watcher: Replica, ended: threading.Event, result: list[int]) -> threading.Thread:
    """``clarc dsr watch --format text`` on the watcher, in a thread (as on the transport's)."""
    thread = threading.Thread(target=lambda: result.append(_watch(watcher, ended, 30.0, "text")))
    thread.start()
    return thread


def _watched_edit(monkeypatch) -> tuple[ChangeSet, list[str], list[int]]:
    """The lines ``clarc dsr watch --format text`` printed for a session's edit, and its exit code."""
    out = io.StringIO()
    monkeypatch.setattr(sys, "stdout", out)
    net = Network(seed=1)
    g, session, watcher = _shared(net)
    ended, result = threading.Event(), []
    thread = _watching(watcher, ended, result)
    try:
        deadline = time.monotonic() + 10
        while not out.getvalue() and time.monotonic() < deadline:  # the graph as it is, first
            time.sleep(0.01)
        cs = _edit(g)
        net.run()
    finally:
        ended.set()
        thread.join(10)
        session.close()
        watcher.close()
    return cs, out.getvalue().splitlines(), result


def test_dsr_watch_prints_change_sets_as_the_trace_does(monkeypatch):
    cs, lines, result = _watched_edit(monkeypatch)
    assert result == [0]
    assert re.match(r"^\[ *[\d.]+s\] GRAPH 3 nodes, 1 edges \(as it is now\)$", lines[0])
    assert len(lines) == 2
    text = LINE.match(lines[1])[2]
    assert text.split(":", 1)[1] == change_line(cs).split(":", 1)[1]  # the same edits, the same words
    assert text.endswith("- robot -is_not-> speaking; + robot -is-> speaking; person.posture: 'sitting' -> 'lying'")


def test_dsr_watch_shows_the_sessions_time(monkeypatch):
    _, lines, _ = _watched_edit(monkeypatch)
    assert lines[-1].startswith("[   12.40s] CHANGE speech")


def test_dsr_watch_on_a_closed_stdout_ends_quietly(monkeypatch):
    net = Network(seed=1)
    g, session, watcher = _shared(net)
    r, w = os.pipe()
    os.close(r)  # the reader went away
    monkeypatch.setattr(sys, "stdout", os.fdopen(w, "w"))
    ended, result = threading.Event(), []
    thread = _watching(watcher, ended, result)
    thread.join(10)  # the first line already finds the pipe closed: it returns by itself
    try:
        assert result == [0] and not thread.is_alive()
        _edit(g)
        net.run()  # the session and the replica go on, unharmed
        assert watcher.graph.get_edge("robot", "speaking", "is") is not None
    finally:
        ended.set()
        session.close()
        watcher.close()


# ----------------------------------------------------------------- the parts --

def test_watch_values_and_kinds():
    assert parse_kinds(["all"]) == parse_kinds(["rules,activations", "changes,plan"])
    with pytest.raises(UsageError, match="rules, activations, changes, plan, all"):
        parse_kinds(["rule"])
    assert RuleFilter(("start_speaking",)).watches("speech", "start_speaking")
    assert not RuleFilter(("pelea.start_speaking",)).watches("speech", "start_speaking")
    assert short("x" * 100) == "'" + "x" * 39 + "…'"  # 40 characters, quotes aside
    assert short(list(range(10))) == "[0, 1, 2, 3, 4, 5, …+4]"
    assert short(1234.56789) == "1234.568" and short(-0.0001) == "-0.0001"


@pytest.mark.parametrize("module", [trace, trace_format])
def test_module_doctests(module):
    assert doctest.testmod(module).failed == 0


def test_a_tracer_whose_output_fails_stops_writing_and_says_why():
    class Full(io.StringIO):
        def write(self, s: str) -> int:
            raise OSError(28, "No space left on device")
    tracer = Tracer({"changes"}, Full())
    g = DSRGraph(agent="t")
    tracer(g, None, None)  # type: ignore[arg-type]  # no scheduler: nothing to stop
    with g.transaction():
        g.insert_node("robot", "robot")
    with g.transaction():
        g.insert_node("person", "person")  # the DSR goes on
    assert tracer.closed == "the trace's reader went away: no space left on device" and tracer.lines == 0
    assert "person" in g
