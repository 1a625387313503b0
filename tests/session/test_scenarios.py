"""Every scenario of the library, end to end in virtual time, ends as its file expects.

Each scenario file says what the session should find (``expect:``, a subset
of results.json); the whole robot runs: the agents and PELEA over one DSR,
espeak-ng's voice when installed, Haar vision on synthetic frames, the
simulated patient acting through the recogniser, the panel and the tablet.
"""

from __future__ import annotations

import json

import pytest

from clarc.session.engine import SessionConfig, SessionEngine
from clarc.session.scenario import SCENARIOS, load_scenario

FILES = sorted(SCENARIOS.glob("*.yaml"))


def run(scenario, tmp_path, **config):
    engine = SessionEngine(SessionConfig(scenario=scenario, out=tmp_path / "out", db=tmp_path / "cga.db",
                                         **config))
    return engine.run()


def subset(expected, actual, path="results"):
    """Every key of ``expected`` is in ``actual`` with that value (recursively)."""
    problems = []
    for k, v in expected.items():
        if k not in actual:
            problems.append(f"{path}.{k} missing")
        elif isinstance(v, dict) and isinstance(actual[k], dict):
            problems += subset(v, actual[k], f"{path}.{k}")
        elif actual[k] != v:
            problems.append(f"{path}.{k} = {actual[k]!r}, expected {v!r}")
    return problems


def test_there_are_at_least_ten_scenarios_each_with_an_expected_outcome():
    assert len(FILES) >= 10
    for f in FILES:
        assert load_scenario(f).expect, f"{f.name} says nothing about its outcome"


@pytest.mark.parametrize("path", FILES, ids=[f.stem for f in FILES])
def test_scenario_ends_as_expected(path, tmp_path):
    scenario = load_scenario(path)
    outcome = run(scenario, tmp_path)
    res = outcome.results
    assert subset(scenario.expect, res) == [], json.dumps(res["items"], indent=1)
    # The invariants of every results.json.
    answered = [i for i in res["items"].values() if i["status"] == "answered"]
    if res.get("walk_s") is not None:  # a timed test: the time is the result
        assert res["total"] == res["walk_s"] > 0
        # its items: the questions asked before the walk, and the gait grade the tracker estimated
        assert set(res["items"]) == {"walking_aid", "grade"} and res["items"]["grade"]["score"] == res["gait"]["grade"]
        assert res["gait"]["estimated"] is True and 1 <= res["gait"]["grade"] <= 5
    else:
        assert res["total"] == sum(i["score"] for i in answered)
    assert res["answered"] == len(answered)
    assert all(i["tries"] in (1, 2) for i in answered)
    assert all(i["score"] is None and i["option"] is None for i in res["items"].values()
               if i["status"] != "answered")
    out = outcome.out
    for name in ("results.json", "journal.jsonl", "transcript.txt", "report.html"):
        assert (out / name).stat().st_size > 0, name
    assert json.loads((out / "results.json").read_text()) == res


@pytest.mark.parametrize("lang", ["es", "fr"])
def test_the_same_session_in_spanish_and_french(lang, tmp_path):
    scenario = load_scenario(SCENARIOS / "leaves_then_returns.yaml")
    english = run(scenario, tmp_path / "en").results
    other = run(load_scenario(SCENARIOS / "leaves_then_returns.yaml"), tmp_path / lang, lang=lang).results
    assert other["lang"] == lang
    assert {k: v for k, v in other["items"].items() if k != "dressing"} == \
        {k: v for k, v in english["items"].items() if k != "dressing"}
    # The scenario's patient says "help" in English; the es/fr recogniser's grammar
    # does not take it as a command, so the options are repeated (a second try).
    assert english["items"]["dressing"]["tries"] == 1
    assert other["items"]["dressing"] == {**english["items"]["dressing"], "tries": 2}
    said = (tmp_path / lang / "out" / "transcript.txt").read_text(encoding="utf-8")
    greeting = {"es": "Hola, Carlos. Soy el robot", "fr": "Bonjour Carlos, je suis le robot"}[lang]
    assert greeting in said


def test_the_store_holds_the_session_and_the_clinician_is_notified(tmp_path, capsys):
    from clarc.cli import main
    from clarc.session.store import Store

    outcome = run(load_scenario(SCENARIOS / "silent_item.yaml"), tmp_path)
    with Store(tmp_path / "cga.db") as store:
        stored = store.session(outcome.session_id)
        assert stored["total"] == outcome.results["total"] == 90
        assert stored["items"]["stairs"]["status"] == "skipped"
        (note,) = store.notifications(clinician="C001")
        # One item unanswered: the message says so before the points, and does not read as 90/100.
        assert note["message"] == ("Elena has finished the Barthel index, incomplete: 9 of 10 items answered; "
                                   "90 points from the answered items; not interpreted.")
    # The clinician's side: review one score; the robot's stays beside it.
    db = str(tmp_path / "cga.db")
    assert main(["sessions", "review", str(outcome.session_id), "feeding", "5", "--clinician", "C001",
                 "--note", "needs help cutting", "--db", db]) == 0
    capsys.readouterr()
    assert main(["sessions", "show", str(outcome.session_id), "--db", db, "--json"]) == 0
    shown = json.loads(capsys.readouterr().out)
    assert shown["items"]["feeding"]["score"] == 10 and shown["items"]["feeding"]["final_score"] == 5
    assert shown["final_total"] == 85


def test_the_report_shows_the_session_at_a_glance(tmp_path):
    outcome = run(load_scenario(SCENARIOS / "leaves_then_returns.yaml"), tmp_path)
    html = (outcome.out / "report.html").read_text(encoding="utf-8")
    # grooming is skipped: the total is not interpreted, and the report says why.
    assert outcome.results["band"] is None
    for text in ("P001", "Barthel", "Do you need help to eat?", "grooming", "<svg",
                 str(outcome.results["total"]), "not interpreted: 1 of 10 items"):
        assert text in html, text
    assert "skipped" in html.lower()


def test_an_interrupted_session_says_so_in_its_report(tmp_path):
    outcome = run(load_scenario(SCENARIOS / "long_absence.yaml"), tmp_path)
    html = (outcome.out / "report.html").read_text(encoding="utf-8")
    assert "Incomplete session: interrupted" in html and "gave up" in html
    assert "not interpreted" in html and outcome.results["band"] is None


def test_open_questions_are_checked_against_the_session_clock(tmp_path):
    from datetime import datetime
    from clarc.session.scenario import loads_scenario

    today = datetime.now().astimezone().strftime("%A")  # what the robot's clock says
    other = "Monday" if today != "Monday" else "Tuesday"
    text = ("scenario: days\nprotocol: mmse\ndefault: {answer: best, after: 2s}\n"
            "items:\n  weekday: {says: '%s'}\n  month: {answer: worst}\n")
    right = run(loads_scenario(text % today), tmp_path / "right").results
    wrong = run(loads_scenario(text % other), tmp_path / "wrong").results
    assert right["items"]["weekday"]["score"] == 1 and wrong["items"]["weekday"]["score"] == 0
    assert right["items"]["month"]["score"] == 0  # the worst option of an open question is a wrong one
    assert right["total"] == wrong["total"] + 1


def test_a_scenario_fixes_the_day_its_answers_name(tmp_path):
    from clarc.session.scenario import loads_scenario

    text = ("scenario: thursday\nprotocol: mmse\non: 2026-12-17 %s\ndefault: {answer: best, after: 2s}\n"
            "items:\n  weekday: {says: 'Thursday'}\n  date: {says: 'seventeen'}\n")
    res = run(loads_scenario(text % "10:00"), tmp_path / "thu").results
    assert res["started"].startswith("2026-12-17T10:00")
    assert res["items"]["weekday"]["score"] == 1 and res["items"]["date"]["score"] == 1
    late = run(loads_scenario(text % "23:59"), tmp_path / "late").results  # past midnight by the weekday
    assert late["started"].startswith("2026-12-17T23:59") and late["items"]["date"]["score"] == 1


def test_calling_the_clinician_leaves_an_urgent_message(tmp_path):
    from clarc.session.store import Store

    outcome = run(load_scenario(SCENARIOS / "two_skipped_calls_clinician.yaml"), tmp_path)
    with Store(tmp_path / "cga.db") as store:
        messages = [n["message"] for n in store.notifications(clinician="C001")]
    assert messages[0] == "CLARC asks for you in Room 1: two unanswered items."
    assert outcome.results["clinician_called"] and len(messages) == 2  # the call, then the results


def test_a_timed_test_is_listed_with_its_time(tmp_path, capsys):
    from clarc.cli import main

    outcome = run(load_scenario(SCENARIOS / "get_up_and_go.yaml"), tmp_path)
    assert main(["sessions", "list", "--db", str(tmp_path / "cga.db")]) == 0
    listed = capsys.readouterr().out
    assert "get_up_and_go" in listed and f"{outcome.results['walk_s']} s" in listed
    assert main(["sessions", "show", str(outcome.session_id), "--db", str(tmp_path / "cga.db")]) == 0
    assert "walk: 14.0 s (risk of falls)" in capsys.readouterr().out


def test_the_timed_walk_says_where_its_cut_offs_come_from(tmp_path):
    """14 s: a risk of falls by the published cut-off (13.5 s, Shumway-Cook 2000),
    named in results.json and in the report."""
    outcome = run(load_scenario(SCENARIOS / "get_up_and_go.yaml"), tmp_path)
    assert outcome.results["band"] == "risk of falls"
    assert "Shumway-Cook" in outcome.results["band_source"]
    assert "Cut-offs: Shumway-Cook" in (outcome.out / "report.html").read_text()
