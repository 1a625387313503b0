"""The scenario format: what a test author writes, and the errors a broken file gets."""

from __future__ import annotations

import pytest

from clarc.cli import main
from clarc.dsr.errors import SourceError
from clarc.session.scenario import ScenarioError, load_scenario, loads_scenario

DESIGN = """\
scenario: leaves-then-returns
protocol: barthel
lang: en
patient: {id: P001, name: Carlos}
default: {answer: 3, by: voice, after: 2s}   # items not listed below
items:
  feeding:  {answer: 3, by: voice, after: 2s}
  bathing:  {answer: 1, by: touch, after: 14s}   # answers after the first timeout
  grooming: {silent: true}                        # never answers: skipped
  dressing: {says: "help", then: {answer: 2, by: voice}}
  bowels:   {says: "banana", then: {answer: 3, by: tablet}}   # misheard first
events:
  - {at: 4m, leaves_view: 30s}                    # out of the camera's view, then back
"""


def test_design_md_scenario_reads_as_written():
    s = loads_scenario(DESIGN)
    assert s.name == "leaves-then-returns" and s.patient == {"id": "P001", "name": "Carlos"}
    assert [str(r) for r in s.responses("dressing")] == ["says 'help' by voice after 2s",
                                                         "answer 2 by voice after 2s"]
    assert s.responses("bathing")[0].after == 14.0 and s.responses("bathing")[0].by == "touch"
    assert s.responses("grooming")[0].silent
    assert s.responses("stairs")[0].answer == 3  # the default
    (ev,) = s.events
    assert (ev.at, ev.kind, ev.duration) == (240.0, "leaves_view", 30.0)


@pytest.mark.parametrize("text, where, words", [
    ("scenario: x\nitems:\n  feeding: {answr: 2}\n", (3, 13), "unknown key 'answr'"),
    ("scenario: x\nitems:\n  feeding: {answer: 2, by: phone}\n", (3, 28), "unknown channel 'phone'"),
    ("scenario: x\nitems:\n  feeding: {answer: 0}\n", (3, 21), "option number"),
    ("scenario: x\nitems:\n  feeding: {answer: 2, silent: true}\n", (3, 12), "exactly one of"),
    ("scenario: x\nitems:\n  feeding: {answer: 2, after: soon}\n", (3, 31), "'after'"),
    ("scenario: x\nevents:\n  - {at: 4m}\n", (3, 5), "needs 'at' and one of"),
    ("scenario: x\nlang: de\n", (2, 7), "unknown language"),
    ("scenario: x\non: next tuesday\n", (2, 5), "not a date and time"),
    ("scenario: x\npatinet: {id: P1}\n", (2, 1), "did you mean 'patient'"),
    ("scenario: x\nitems: [1, 2\n", (2, 0), ""),
])
def test_a_broken_scenario_says_where_and_what(text, where, words):
    with pytest.raises(SourceError) as e:  # ScenarioError, or YAMLSourceError for bad YAML
        loads_scenario(text, "s.yaml")
    if where[1]:
        assert (e.value.line, e.value.column) == where, str(e.value)
    else:
        assert e.value.line == where[0] or e.value.line == where[0] + 1, str(e.value)
    assert words in str(e.value)
    assert str(e.value).startswith("s.yaml:")


def test_clarc_run_refuses_a_scenario_the_protocol_cannot_play(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("scenario: bad\nitems:\n  feding: {answer: 2}\n")
    assert main(["run", "--scenario", str(bad), "--out", str(tmp_path / "o"), "--db", "none"]) == 2
    err = capsys.readouterr().err
    assert f"{bad}:3:3:" in err and "no item 'feding'" in err and "did you mean 'feeding'" in err
    bad.write_text("scenario: bad\nitems:\n  bathing: {answer: 3}\n")
    assert main(["run", "--scenario", str(bad), "--out", str(tmp_path / "o"), "--db", "none"]) == 2
    assert "item 'bathing' has 2 options; answer 3" in capsys.readouterr().err
    assert not (tmp_path / "o" / "journal.jsonl").exists()  # nothing started


def test_a_finished_session_is_not_run_over_nor_resumed(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["run", "--scenario", "silent_item", "--out", str(out), "--db", "none", "--quiet"]) == 0
    capsys.readouterr()
    assert main(["run", "--out", str(out), "--db", "none", "--quiet"]) == 2
    assert "holds a session already" in capsys.readouterr().err
    assert main(["run", "--resume", str(out), "--quiet"]) == 2
    assert "ended already" in capsys.readouterr().err


def test_scenario_names_resolve_in_the_library():
    assert load_scenario("cooperative").name == "cooperative"
    with pytest.raises(ScenarioError, match="did you mean 'cooperative'"):
        load_scenario("cooperativ")


def test_the_live_view_shows_item_speech_patient_and_time():
    from rich.console import Console
    from clarc.commands.run import _LiveView

    view = _LiveView()
    view.update({"time": 75.5, "item": "bathing", "saying": "Can you take a bath?", "speaking": True,
                 "patient": "with the robot", "waiting": False, "done": 1, "items": 10,
                 "plan": "ask(bathing)", "replans": 2, "status": "running"})
    console = Console(record=True, width=100)
    console.print(view._render())
    text = console.export_text()
    for words in ("01:15.5", "1/10 items", "bathing", "says: Can you take a bath?", "with the robot",
                  "ask(bathing)", "replans: 2"):
        assert words in text, words


def test_an_unnamed_scenario_file_is_named_after_the_file(tmp_path):
    f = tmp_path / "quiet_patient.yaml"
    f.write_text("protocol: barthel\ndefault: {silent: true}\n")
    assert load_scenario(f).name == "quiet_patient"
    with pytest.raises(ScenarioError, match="needs a name"):
        loads_scenario("protocol: barthel\n")
