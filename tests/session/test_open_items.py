"""Open items of the cognitive screening: asked without cues, judged against the
session's own date, time and site, with the usual tolerance; and the files
and scenarios that get them wrong, refused at their line."""

from __future__ import annotations

from datetime import date, datetime
from pathlib import Path

import pytest

from clarc.pelea.scoring import score_open
from clarc.session.protocol import ProtocolError, load_protocol
from clarc.session.protocol.open import seasons
from clarc.session.scenario import ScenarioError, loads_scenario

PROTOCOLS = Path(__file__).resolve().parents[2] / "protocols"
SPRING, SUMMER, AUTUMN, WINTER = range(4)


def item(item_id: str, when: datetime, lang: str = "en", place: str = "Madrid"):
    return load_protocol("mmse").for_session(lang, "Teresa", when, place).item(item_id)


def score(item_id: str, said: str, when: datetime, lang: str = "en") -> int:
    """What saying ``said`` scores, through the item's own grammar and rule."""
    from hal.asr import OpenGrammar
    it = item(item_id, when, lang)
    heard = OpenGrammar(it.open.hears, lang=lang).interpret(said)
    return score_open(it.open.rule, it.open.targets, heard.value if heard else [])


def test_the_mmse_has_thirty_points_in_the_published_structure() -> None:
    s = load_protocol("mmse").for_session("en", "Teresa", datetime(2026, 12, 17, 10), "Madrid")
    points = {i.id: i.max_score for i in s.items}
    assert s.max_total == 30
    assert sum(points[k] for k in ("year", "season", "date", "weekday", "month")) == 5
    assert sum(points[k] for k in ("country", "region", "city", "building", "floor")) == 5
    assert (points["registration"], points["attention"], points["recall"], points["naming"],
            points["repetition"], points["command"], points["reading"], points["writing"],
            points["copying"]) == (3, 5, 3, 2, 1, 3, 1, 1, 1)
    # Asked without cues: nothing read out or shown to choose from, asked again alone.
    for i in s.items:
        if i.open is not None:
            assert i.options == () and "one:" not in i.repeat and i.text in i.repeat
    assert [b.low for b in s.bands] == [0, 18, 24] and all("Tombaugh" in b.source for b in s.bands)


@pytest.mark.parametrize("day, right", [
    (date(2026, 7, 15), {SUMMER}),
    (date(2026, 12, 17), {AUTUMN, WINTER}),   # meteorological winter, astronomical autumn
    (date(2026, 3, 25), {WINTER, SPRING}),    # a week from the change either way
    (date(2026, 4, 10), {SPRING}),
])
def test_the_season_is_right_either_way_at_a_change_of_season(day: date, right: set[int]) -> None:
    assert seasons(day) == right


def test_around_midnight_the_day_before_or_after_is_right() -> None:
    late = datetime(2026, 12, 31, 23, 45)  # a Thursday, the last day of the year
    for said in ("Thursday", "Friday"):
        assert score("weekday", said, late) == 1
    assert score("weekday", "Friday", datetime(2026, 12, 31, 12, 0)) == 0
    assert score("date", "the first", late) == score("date", "thirty one", late) == 1
    assert score("year", "twenty twenty seven", late) == score("year", "2026", late) == 1
    assert score("month", "January", late) == 1 and score("month", "January", datetime(2026, 12, 30)) == 0


def test_place_orientation_is_judged_against_the_site_and_city() -> None:
    when = datetime(2026, 12, 17, 10)
    assert score("country", "we are in Spain", when) == 1 and score("country", "France", when) == 0
    assert score("floor", "the ground floor", when) == 1 and score("floor", "first floor", when) == 0
    assert score("city", "Madrid", when) == 1 and score("city", "Barcelona", when) == 0
    assert score("building", "un hospital", when, "es") == 1
    s = load_protocol("mmse").for_session("en", "T", when, "Toledo", {"country": "Spain", "region": "Castile",
                                                                       "building": "clinic", "floor": "first floor"})
    assert s.item("city").open.best == "Toledo" and s.item("floor").open.best == "first floor"


def test_words_sevens_and_sentences_score_what_was_said() -> None:
    when = datetime(2026, 12, 17, 10)
    assert score("registration", "river, bread", when) == 2
    assert score("recall", "I don't know", when) == 0
    assert score("attention", "ninety three eighty six seventy nine seventy two sixty five", when) == 5
    assert score("attention", "ninety three eighty five seventy eight seventy one sixty four", when) == 4
    assert score("attention", "quatre-vingt-treize, quatre-vingt-six", when, "fr") == 2
    assert score("attention", "93, 86, 79, 72, 65", when) == 5  # a transcript in digits
    assert score("date", "the 17th", when) == 1 and score("date", "21st", when) == 0
    assert score("repetition", "the sun shines on the quiet village", when) == 1
    assert score("repetition", "the sun shines on the village", when) == 0


def _mmse_with(tmp_path: Path, old: str, new: str) -> str:
    text = (PROTOCOLS / "mmse.yaml").read_text()
    assert old in text
    bad = tmp_path / "mmse.yaml"
    bad.write_text(text.replace(old, new, 1))
    return str(bad)


@pytest.mark.parametrize("old, new, message", [
    ("    open: weekday\n", "    open: birthday\n", "unknown open check 'birthday'"),
    ("    open: {sevens: 100}\n", "    open: {sevens: 3}\n", "sevens counts down from 3"),
    ("    open: {sevens: 100}\n", "    open: {sevens: 100}\n    options: []\n", "both 'open' and 'options'"),
    ("fr: [clé, pain, rivière]}}\n\n  # -- attention", "fr: [clé, pain]}}\n\n  # -- attention",
     "the words differ in number"),
    ("  again:\n", "  againn:\n", "unknown phrase 'againn'"),
    ("    observe: command\n", "    observe: dancing\n", "unknown observe 'dancing'"),
    ("    observe: eyes\n", "    observe: eyes\n    options: []\n", "both 'observe' and 'options'"),
    ("    pictures: [pencil, watch]\n", "    pictures: [pencil, spoon]\n", "no picture 'spoon'"),
    ("    pictures: [pencil, watch]\n", "    pictures: [pencil, watch, pencil]\n", "'pencil' is listed twice"),
    ("    observe: writing\n", "    shows: {en: A, es: B, fr: C}\n", "'shows' is for an observed item"),
])
def test_bad_open_items_are_refused_at_their_line(tmp_path: Path, old: str, new: str, message: str) -> None:
    with pytest.raises(ProtocolError) as e:
        load_protocol(_mmse_with(tmp_path, old, new))
    assert message in str(e.value) and e.value.line, str(e.value)


@pytest.mark.parametrize("answer, message", [("{answer: 2}", "is an open question"),
                                             ("{answer: best, by: touch}", "is an open question")])
def test_a_scenario_cannot_pick_or_touch_an_answer_to_an_open_question(answer: str, message: str) -> None:
    s = loads_scenario(f"scenario: x\nprotocol: mmse\nitems:\n  weekday: {answer}\n")
    p = load_protocol("mmse").for_session("en", "T", datetime(2026, 12, 17, 10), "Madrid")
    with pytest.raises(ScenarioError, match=message) as e:
        s.check_items({i.id: len(i.options) for i in p.items})
    assert e.value.line == 4


def test_the_clinician_scores_the_items_left_for_review_and_the_total_is_then_read(tmp_path: Path,
                                                                                  capsys) -> None:
    from clarc.cli import main
    from clarc.session.engine import SessionConfig, SessionEngine
    from clarc.session.scenario import load_scenario
    db = tmp_path / "cga.db"
    outcome = SessionEngine(SessionConfig(scenario=load_scenario("mmse_cooperative"), out=tmp_path / "out",
                                          db=db)).run()
    res = outcome.results
    # The robot scores what it heard and saw (29); the sentence written waits for the clinician.
    assert (res["total"], res["max_total"], res["band"], res["pending_review"]) == (29, 30, None, 1)
    assert res["threshold"] == {"above": 20, "met": True, "source": "the CLARC paper's criterion, MMSE > 20"}
    assert (outcome.out / res["items"]["writing"]["drawing"]).stat().st_size > 1000  # the page, as an image
    from clarc.session.store import Store
    with Store(db) as store:  # the clinician's message says what waits for them
        message = store.notifications()[-1]["message"]
    assert message == ("Teresa has finished the cognitive screening: 29 points from the items the robot "
                       "scored; 1 item(s) wait for your review before the total is interpreted.")
    report = (outcome.out / "report.html").read_text()
    assert "Screening threshold: total &gt; 20" in report and "above it" in report
    assert "— of 1, the clinician's" in report and "“key bread river”" in report
    assert '<img src="drawings/writing.png"' in report and '<img src="drawings/copying.png"' in report
    sid = str(outcome.session_id)
    capsys.readouterr()
    assert main(["sessions", "show", sid, "--db", str(db)]) == 0
    out = capsys.readouterr().out
    assert "not interpreted: no score yet for writing" in out
    assert "reading: closed the eyes" in out and "[drawings/writing.png]" in out
    assert main(["sessions", "review", sid, "writing", "1", "--clinician", "C001", "--db", str(db)]) == 0
    said = capsys.readouterr().out
    assert "robot did not score it (pending review), reviewed 1" in said and "None" not in said
    assert main(["sessions", "review", sid, "command", "2", "--clinician", "C001", "--db", str(db)]) == 0
    capsys.readouterr()
    assert main(["sessions", "show", sid, "--db", str(db)]) == 0
    out = capsys.readouterr().out
    assert "29/30 final" in out and "final reading: no cognitive impairment detected" in out
