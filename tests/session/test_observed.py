"""The items the robot watches (the MMSE's reading, command, copying, writing) and the
observational Get Up & Go: from the scenario's words to results.json, the store and the report."""

from __future__ import annotations

import json
from datetime import datetime
from pathlib import Path

import pytest

from clarc.cli import main
from clarc.session.engine import SessionConfig, SessionEngine
from clarc.session.protocol import load_protocol
from clarc.session.report import render_report
from clarc.session.scenario import ScenarioError, load_scenario, loads_scenario

# Only the four watched items of the cognitive screening: a session of a minute or two.
WATCHED = """\
protocol: watched
name: {en: watched items}
kind: questionnaire
languages: [en]
reference: "Folstein MF, Folstein SE, McHugh PR. J Psychiatr Res. 1975;12:189-198 (structure and scoring)."
phrases:
  greeting: {en: "Hello {patient}."}
  intro: {en: "A few things to do."}
  options: {en: "The answers are: {options}."}
  describe: {en: "{question} {options}"}
  call_back: {en: "{patient}, please come back."}
  goodbye: {en: "Goodbye."}
  notify: {en: "{patient}: {total} of {max_total}."}
numbers: {en: [one, two]}
items:
  - id: command
    text: {en: "Take the paper in your right hand, fold it in half, and put it on the floor."}
    observe: command
  - id: reading
    text: {en: "Read my screen and do what it says."}
    observe: eyes
    shows: {en: "CLOSE YOUR EYES"}
  - id: copying
    text: {en: "Copy the drawing on the tablet."}
    observe: copying
    pictures: [pentagons]
bands:
  - {min: 0, max: 4, label: {en: low}, source: "none: a test protocol"}
  - {min: 5, max: 5, label: {en: full}, source: "none: a test protocol"}
"""


def _session(tmp_path: Path, items: str, db: Path | None = None):
    (tmp_path / "watched.yaml").write_text(WATCHED)
    scenario = loads_scenario(f"scenario: watched\nprotocol: {tmp_path / 'watched.yaml'}\n"
                              f"patient: {{id: P1, name: Ana}}\nitems:\n{items}")
    return SessionEngine(SessionConfig(scenario=scenario, out=tmp_path / "out", db=db)).run()


def test_what_the_robot_sees_is_scored_as_folstein_scores_it(tmp_path: Path) -> None:
    outcome = _session(tmp_path, "  command: {does: [take_right, floor]}\n"
                                 "  reading: {closes_eyes: true, after: 12s}\n"   # too late: 10 s to obey
                                 "  copying: {draws: tremor}\n")
    items = outcome.results["items"]
    assert (items["command"]["score"], items["command"]["by"]) == (2, "body")
    assert items["command"]["seen"] == "took the paper in the right hand, put it on the floor"
    assert (items["reading"]["score"], items["reading"]["seen"]) == (0, "did not close the eyes")
    assert items["copying"]["score"] == 1  # a shaky hand is not a wrong copy
    assert (outcome.out / "drawings" / "copying.png").stat().st_size > 1000
    assert outcome.results["total"] == 3 and outcome.results["band"] == "low"


def test_a_wrong_copy_scores_0_and_says_why(tmp_path: Path) -> None:
    outcome = _session(tmp_path, "  command: {does: []}\n  reading: {closes_eyes: true}\n"
                                 "  copying: {draws: squares}\n")
    items = outcome.results["items"]
    assert (items["command"]["score"], items["command"]["seen"]) == (0, "did none of the three stages")
    assert (items["reading"]["score"], items["reading"]["by"]) == (1, "camera")
    assert items["copying"]["score"] == 0 and "not five" in items["copying"]["seen"]
    report = (outcome.out / "report.html").read_text()
    assert '<img src="drawings/copying.png"' in report and "did none of the three stages" in report


def test_the_panel_shows_the_items_own_text_and_pictures() -> None:
    p = load_protocol("mmse").for_session("fr", "T", datetime(2026, 12, 17, 10), "Madrid")
    assert p.item("reading").shows == "FERMEZ LES YEUX" and p.item("reading").observe == "eyes"
    assert p.item("naming").pictures == ("pencil", "watch") and p.item("naming").open is not None
    assert p.item("copying").pictures == ("pentagons",)
    assert [p.item(i).max_score for i in ("command", "reading", "writing", "copying")] == [3, 1, 1, 1]


@pytest.mark.parametrize("items, message, line", [
    ("  reading: {answer: 2}\n", "is done, not answered", 4),
    ("  weekday: {closes_eyes: true}\n", "is answered, not watched", 4),
    ("  command: {closes_eyes: true}\n", "is watched as 'command'", 4),
    ("  command: {does: [jump]}\n", "does lists the stages", 4),
    ("  copying: {draws: circle}\n", "unknown drawing 'circle'", 4),
    ("  writing: {writes: ''}\n", "writes takes the sentence", 4),
    ("  reading: {closes_eyes: true, by: touch}\n", "'by' does not apply", 4),
])
def test_a_scenario_that_does_not_fit_a_watched_item_is_refused_at_its_line(items: str, message: str,
                                                                           line: int) -> None:
    p = load_protocol("mmse").for_session("en", "T", datetime(2026, 12, 17, 10), "Madrid")
    with pytest.raises(ScenarioError, match=message) as e:
        s = loads_scenario(f"scenario: x\nprotocol: mmse\nitems:\n{items}")
        s.check_items({i.id: len(i.options) for i in p.items}, {i.id: i.observe for i in p.items if i.observe})
    assert e.value.line == line, str(e.value)


@pytest.mark.parametrize("gait, message", [
    ("{stops: 9}", "stops is how many times"), ("{sway: 2}", "sway is the side-to-side sway"),
    ("{stops: 6}", "do not fit"), ("{limp: true}", "unknown key 'limp'"),
])
def test_a_bad_gait_is_refused_at_its_line(gait: str, message: str) -> None:
    with pytest.raises(ScenarioError, match=message) as e:
        loads_scenario(f"scenario: x\nprotocol: get_up_and_go\nwalk: 8s\ngait: {gait}\n")
    assert e.value.line == 4


def test_stops_split_the_walk_and_keep_its_time() -> None:
    s = loads_scenario("scenario: x\nprotocol: get_up_and_go\nwalk: 20s\ngait: {stops: 3, sway: 0.05}\n")
    assert [p for p, _ in s.walk].count("pausing") == 3 and s.sway == 0.05
    assert abs(sum(t for _, t in s.walk) - 20.0) < 1e-9


def test_the_clinician_confirms_or_changes_the_gait_grade(tmp_path: Path, capsys) -> None:
    db = tmp_path / "cga.db"
    outcome = SessionEngine(SessionConfig(scenario=load_scenario("get_up_and_go_unsteady"), out=tmp_path / "o",
                                          db=db)).run()
    res = outcome.results
    assert res["gait"]["grade"] == 5 and res["gait"]["stops"] == 2 and res["items"]["grade"]["score"] == 5
    assert 0.07 <= res["gait"]["sway_m"] <= 0.13 and "Mathias" in res["gait"]["source"]
    sid = str(outcome.session_id)
    assert main(["sessions", "review", sid, "grade", "7", "--clinician", "C001", "--db", str(db)]) != 0
    assert "not a possible score" in capsys.readouterr().err
    assert main(["sessions", "review", sid, "grade", "4", "--clinician", "C001", "--db", str(db)]) == 0
    capsys.readouterr()
    assert main(["sessions", "show", sid, "--db", str(db)]) == 0
    out = capsys.readouterr().out
    assert "walk: 24.0 s" in out and "gait grade: 4 of 5 (final, the clinician's)" in out
    assert "walking_aid" in out and "stopped twice" in out
    stored = json.loads((outcome.out / "results.json").read_text())
    assert stored["items"]["walking_aid"]["option"] == 2


def test_hostile_results_cannot_put_markup_or_a_link_into_the_report() -> None:
    res = {"protocol": "mmse", "patient": "<b>P</b>", "items": {
        "copying": {"status": "answered", "score": 1, "seen": "<script>alert(1)</script>",
                    "drawing": "javascript:alert(1)"},
        "writing": {"status": "pending_review", "max_score": 1, "seen": "x", "drawing": "../../etc/passwd.png"}},
        "gait": {"grade": "<img src=x onerror=alert(1)>", "reasons": ["<script>"], "source": "<i>"},
        "walk_s": 12.0, "phases": []}
    html = render_report(res, [])
    assert "<script>" not in html and "<img src=x" not in html and "javascript:" not in html
    assert "<img" not in html  # only drawings/<item>.png is ever shown as an image
    assert "&lt;script&gt;" in html


def test_the_place_questions_are_judged_against_the_stores_room(tmp_path: Path, capsys) -> None:
    db = tmp_path / "cga.db"
    assert main(["sessions", "room", "room1", "--city", "Barcelona", "--region", "Catalonia",
                 "--floor", "fourth floor", "--db", str(db)]) == 0
    assert "city 'Barcelona'" in capsys.readouterr().out
    assert main(["sessions", "room", "room1", "--city", "x\ny", "--db", str(db)]) != 0  # one line only
    scenario = loads_scenario("scenario: here\nprotocol: mmse\npatient: {id: P2, name: Eva}\n"
                              "default: {answer: best, after: 3s}\nitems:\n"
                              "  city: {says: Madrid}\n  region: {says: Catalonia}\n")
    res = SessionEngine(SessionConfig(scenario=scenario, out=tmp_path / "o", db=db)).run().results
    items = res["items"]
    assert (items["city"]["score"], items["city"]["heard"]) == (0, "Madrid")  # the clinic is in Barcelona
    assert (items["region"]["score"], items["floor"]["score"]) == (1, 1)
    assert items["floor"]["heard"] == "fourth floor" and items["country"]["heard"] == "Spain"


def test_the_scoring_of_what_is_seen_as_its_docstring_says() -> None:
    import doctest

    import clarc.pelea.observed
    result = doctest.testmod(clarc.pelea.observed)
    assert result.attempted >= 2 and result.failed == 0
