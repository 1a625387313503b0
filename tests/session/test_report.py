"""The timeline, transcript and HTML report built from a synthetic session journal."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from clarc.session.report import render_report, write_report
from clarc.session.timeline import Event, Timeline
from clarc.session.transcript import clock, transcript


def fire(t: float, agent: str, rule: str, phase: str = "done", action: dict | None = None,
         **bindings: Any) -> dict[str, Any]:
    rec: dict[str, Any] = {"kind": "firing", "time": t, "agent": agent, "rule": rule,
                           "phase": phase, "bindings": bindings}
    if action is not None:
        rec["action"] = action
    return rec


def say(t: float, end: float, text: str) -> list[dict[str, Any]]:
    action = {"name": "say", "args": {"text": text}}
    return [fire(t, "speech", "start_speaking", "start", action),
            fire(end, "speech", "start_speaking", "done", action)]


def pelea(t: float, rule: str, **bindings: Any) -> list[dict[str, Any]]:
    return [fire(t, "pelea", rule, "start", **bindings), fire(t, "pelea", rule, "done", **bindings)]


@pytest.fixture
def journal() -> list[dict[str, Any]]:
    """feeding answered by voice; grooming: silence, patient lost, replan, silence, skipped."""
    return [
        {"kind": "session", "time": 0.0, "event": "start", "protocol": "barthel",
         "patient": "P001", "lang": "en"},
        {"kind": "changeset", "time": 0.0, "seq": 1, "agent": "x", "lamport": 1, "ops": []},
        *pelea(1.0, "ask", item="feeding"),
        *say(1.0, 4.0, "Do you need help to eat?"),
        fire(4.0, "speech", "await_answer"),
        {"kind": "patient", "time": 6.0, "event": "answer", "item": "feeding",
         "detail": 'says "three"'},
        fire(6.0, "speech", "got_answer", value=3),
        *pelea(6.5, "record_answer", item="feeding"),
        *pelea(7.0, "ask", item="grooming"),
        *say(7.0, 10.0, "Do you need help to groom yourself?"),
        fire(10.0, "speech", "await_answer"),
        fire(18.0, "speech", "no_answer"),
        fire(20.0, "person", "person_left"),
        {"kind": "plan", "time": 20.5, "event": "replanned", "reason": "patient lost",
         "steps": [{"t": 0, "action": "call_back", "args": []}], "step": None, "seconds": 0.01},
        fire(35.0, "person", "person_found"),
        *pelea(36.0, "repeat_question", item="grooming"),
        *say(36.0, 39.0, "Do you need help to groom yourself?"),
        fire(39.0, "speech", "await_answer"),
        fire(47.0, "speech", "no_answer"),
        *pelea(47.5, "skip_item", item="grooming"),
        *say(48.0, 50.0, "Thank you, goodbye."),
        {"kind": "session", "time": 51.0, "event": "end", "protocol": "barthel",
         "patient": "P001", "lang": "en"},
    ]


@pytest.fixture
def results() -> dict[str, Any]:
    return {"protocol": "barthel", "patient": "P001", "lang": "en",
            "items": {"feeding": {"status": "answered", "option": 3, "score": 10, "by": "voice",
                                  "tries": 1},
                      "grooming": {"status": "skipped", "option": None, "score": None, "by": None,
                                   "tries": 2}},
            "total": 10, "max_total": 15, "answered": 1, "skipped": 1,
            "clinician_called": False, "patient_lost": 1,
            "started": "2025-03-01T10:00:00", "ended": "2025-03-01T10:00:51", "duration_s": 51.0}


# ----------------------------------------------------------------- timeline --

def test_timeline_lanes(journal: list[dict[str, Any]]) -> None:
    tl = Timeline.from_records(journal)
    assert tl.items == [("feeding", 1.0, 6.5, "answered"), ("grooming", 7.0, 47.5, "skipped")]
    assert [(s.start, s.end) for s in tl.speaking] == [(1.0, 4.0), (7.0, 10.0), (36.0, 39.0),
                                                       (48.0, 50.0)]
    assert tl.speaking[0].label == "Do you need help to eat?"
    assert tl.waiting == [(4.0, 6.0, "voice"), (10.0, 18.0, "silence"), (39.0, 47.0, "silence")]
    assert tl.absent == [(20.0, 35.0, "back")]
    assert tl.replans == [(20.5, "patient lost")]
    assert tl.events == [Event(18.0, "silence", ""), Event(47.0, "silence", "")]
    assert tl.duration == 51.0


def test_timeline_events_help_clinician_and_failures() -> None:
    tl = Timeline.from_records([
        fire(1.0, "speech", "await_answer"),
        fire(2.0, "speech", "asks_for_help", what="repeat"),
        *pelea(3.0, "call_clinician"),
        fire(4.0, "tablet", "pressed_button", "failed", option=1) | {"error": "tablet offline"},
        {"kind": "plan", "time": 5.0, "event": "failed", "reason": "no plan", "steps": []},
        {"kind": "mystery", "time": 6.0},
    ])
    assert tl.waiting == [(1.0, 2.0, "help")]
    assert [(e.time, e.kind) for e in tl.events] == [(2.0, "help"), (3.0, "clinician"),
                                                     (4.0, "failure"), (5.0, "failure")]
    assert tl.events[0].detail == "repeat"
    assert "tablet offline" in tl.events[2].detail
    assert tl.duration == 6.0


def test_timeline_of_a_journal_cut_mid_item(journal: list[dict[str, Any]]) -> None:
    cut = journal[:journal.index(fire(20.0, "person", "person_left")) + 1]
    tl = Timeline.from_records(cut)
    assert tl.duration == 20.0
    assert tl.items[-1] == ("grooming", 7.0, 20.0, "unfinished")
    assert tl.absent == [(20.0, 20.0, "open")]
    tl = Timeline.from_records(journal[:journal.index(fire(39.0, "speech", "await_answer")) + 1])
    assert tl.waiting[-1] == (39.0, 39.0, "open")


def test_timeline_from_a_wall_clock_journal_file(journal: list[dict[str, Any]],
                                                 tmp_path: Path) -> None:
    path = tmp_path / "journal.jsonl"
    path.write_text("".join(json.dumps(r | {"time": r["time"] + 1.7e9}) + "\n" for r in journal))
    tl = Timeline.from_journal(path)
    assert tl.items == Timeline.from_records(journal).items
    assert tl.duration == pytest.approx(51.0)


# --------------------------------------------------------------- transcript --

def test_clock() -> None:
    assert clock(0) == "[00:00.0]"
    assert clock(59.96) == "[01:00.0]"
    assert clock(754.5) == "[12:34.5]"


def test_transcript_lines(journal: list[dict[str, Any]]) -> None:
    lines = transcript(journal).splitlines()
    assert "[00:01.0] CLARC: Do you need help to eat?" in lines
    assert "[00:06.0] Patient (voice): option 3" in lines
    assert "[00:18.0] Patient: silence" in lines
    assert "[00:20.0] Patient left the view" in lines
    assert "[00:20.5] PELEA replanned: patient lost" in lines
    assert "[00:35.0] Patient came back" in lines
    assert '[00:06.0] (patient, feeding) says "three"' in lines
    assert "[00:47.5] Item grooming skipped" in lines
    assert lines[0].startswith("[00:00.0] Session started")
    assert lines[-1] == "[00:51.0] Session ended"
    # one line for each sentence said, none for its end
    assert sum("CLARC:" in line for line in lines) == 4


def test_transcript_channels_help_and_clinician() -> None:
    lines = transcript([
        fire(1.0, "panel", "touched_option", option=2),
        fire(2.0, "tablet", "pressed_button", option=1),
        fire(3.0, "speech", "asks_for_help"),
        *pelea(4.0, "call_clinician"),
    ]).splitlines()
    assert lines == ["[00:01.0] Patient (touch): option 2", "[00:02.0] Patient (tablet): option 1",
                     "[00:03.0] Patient asks for help", "[00:04.0] Clinician called"]


# ------------------------------------------------------------------- report --

def test_report_contents(journal: list[dict[str, Any]], results: dict[str, Any]) -> None:
    html = render_report(results, journal, protocol_name="Barthel index",
                         band="severe dependency",
                         item_texts={"feeding": "Do you need help to eat?"})
    assert html.startswith("<!DOCTYPE html>")
    assert "P001" in html and "Barthel index" in html and "2025-03-01" in html
    assert "51.0 s" in html
    feeding = html[html.index('<tr class="answered">'):]
    feeding = feeding[:feeding.index("</tr>")]
    assert "feeding" in feeding and ">10<" in feeding and "voice" in feeding
    assert "Do you need help to eat?" in feeding
    grooming = html[html.index('<tr class="skipped">'):]
    grooming = grooming[:grooming.index("</tr>")]
    assert "grooming" in grooming and "skipped" in grooming and ">2<" in grooming
    assert "10 / 15" in html and "severe dependency" in html
    assert "Silences: 2" in html and "Patient lost 1 time" in html and "Replans: 1" in html
    assert "<svg" in html and "</svg>" in html
    assert "<details>" in html and "Patient left the view" in html
    assert "<?xml" not in html and "http://" not in html.replace("http://www.w3.org", "")


def test_report_timeline_labels_items(journal: list[dict[str, Any]],
                                      results: dict[str, Any]) -> None:
    html = render_report(results, journal)
    svg = html[html.index("<svg"):html.index("</svg>")]
    for label in ("feeding", "grooming", "Speaking", "Waiting", "Patient absent", "replan"):
        assert label in svg


def test_report_escapes_strings(journal: list[dict[str, Any]], results: dict[str, Any]) -> None:
    results = results | {"patient": "<script>alert(1)</script>"}
    html = render_report(results, journal, item_texts={"feeding": "Eat & <b>drink</b>?"},
                         band='"quoted"')
    assert "<script>" not in html
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in html
    assert "Eat &amp; &lt;b&gt;drink&lt;/b&gt;?" in html


def test_report_of_a_journal_cut_mid_item(journal: list[dict[str, Any]],
                                          results: dict[str, Any]) -> None:
    cut = journal[:journal.index(fire(18.0, "speech", "no_answer")) + 1]
    partial = results | {"items": {"feeding": results["items"]["feeding"]}, "total": 10}
    del partial["duration_s"]
    html = render_report(partial, cut)
    assert '<tr class="unfinished">' in html and "grooming" in html
    assert "18.0 s" in html and "<svg" in html


def test_report_with_no_records(results: dict[str, Any]) -> None:
    html = render_report(results, [])
    assert "P001" in html and "</html>" in html


def test_write_report(journal: list[dict[str, Any]], results: dict[str, Any],
                      tmp_path: Path) -> None:
    path = write_report(tmp_path / "report.html", results, journal, band="severe dependency")
    assert path.read_text(encoding="utf-8").count("severe dependency") == 1


def test_a_get_up_and_go_report_shows_the_walk_phase_by_phase_with_what_the_camera_missed(tmp_path: Path) -> None:
    from clarc.session.engine import SessionConfig, SessionEngine
    from clarc.session.scenario import load_scenario
    outcome = SessionEngine(SessionConfig(scenario=load_scenario("get_up_and_go_frail"), out=tmp_path / "out",
                                          db=None)).run()
    phases = outcome.results["phases"]
    assert [p["phase"] for p in phases] == ["sitting", "standing_up", "walking_away", "turning",
                                            "walking_back", "sitting_down"]
    # The phases tile the walk, and the walk's time is from "go" to seated (a little more than rise..sit).
    assert all(a["end"] == b["start"] for a, b in zip(phases, phases[1:]))
    assert phases[-1]["end"] - phases[1]["start"] <= outcome.results["walk_s"]
    unseen = {p["phase"]: p["out_of_view_s"] for p in phases if p["out_of_view_s"]}
    assert "walking_away" in unseen and unseen["walking_away"] > 1  # lost by the camera mid-walk
    report = (outcome.out / "report.html").read_text()
    assert "<h2>The walk, phase by phase</h2>" in report and "<h2>Items</h2>" in report  # aid and grade
    assert "Gait grade <strong>" in report and "Mathias" in report
    assert report.count('<tr class="unseen">') == len(unseen)
    assert ">Walk</text>" in report and "walking away</text>" in report  # its lane on the timeline
