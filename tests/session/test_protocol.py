"""The CGA protocol files and their loader (clarc.session.protocol)."""

from __future__ import annotations

import doctest
from datetime import date, datetime
from pathlib import Path

import pytest

import clarc.session.protocol as protocol_package
from clarc.session.protocol import (Instance, Item, ProtocolError, answers, list_protocols,
                                    load_protocol)

PROTOCOLS = Path(__file__).resolve().parents[2] / "protocols"
CHOICE = str(Path(__file__).resolve().parent / "data" / "orientation_choice.yaml")  # check: items
WHEN = datetime(2025, 3, 14, 10, 30)  # a Friday in spring
LANGS = ("en", "es", "fr")
BARTHEL = {"feeding": [0, 5, 10], "bathing": [0, 5], "grooming": [0, 5], "dressing": [0, 5, 10],
           "bowels": [0, 5, 10], "bladder": [0, 5, 10], "toilet_use": [0, 5, 10],
           "transfers": [0, 5, 10, 15], "mobility": [0, 5, 10, 15], "stairs": [0, 5, 10]}


def session(name: str, lang: str = "en", when: date = WHEN, place: str = "Málaga") -> Instance:
    return load_protocol(name).for_session(lang, "Carlos", when, place)


def correct(item: Item) -> str:
    """The text of the one option scoring 1 of an open item."""
    right = [o.text for o in item.options if o.score == 1]
    assert len(right) == 1 and all(o.score == 0 for o in item.options if o.text not in right)
    return right[0]


# ---------------------------------------------------------- the files ---


@pytest.mark.parametrize("module", [protocol_package, answers], ids=lambda m: m.__name__)
def test_module_doctests(module):
    result = doctest.testmod(module)
    assert result.attempted >= 2 and result.failed == 0


def test_the_repository_has_the_three_protocols():
    assert {"barthel", "mmse", "get_up_and_go"} <= set(list_protocols())


def test_barthel_scores_match_the_table_and_total_100():
    s = session("barthel")
    assert {i.id: [o.score for o in i.options] for i in s.items} == BARTHEL
    assert [i.id for i in s.items] == list(BARTHEL)
    assert [i.order for i in s.items] == list(range(1, 11))
    assert s.max_total == 100 == load_protocol("barthel").max_total
    assert s.item("transfers").max_score == 15


def test_barthel_reads_its_options_with_number_words():
    feeding = session("barthel").item("feeding")
    assert feeding.text == "Do you need help to eat?"
    assert feeding.repeat == ("The answers are: one: I cannot eat on my own, two: I need help to cut food "
                              "or spread butter, or soft food, three: I eat on my own.")
    assert feeding.text in feeding.describe and feeding.repeat.split(": ", 1)[1][:-1] in feeding.describe
    assert [o.index for o in feeding.options] == [1, 2, 3] and feeding.option(2).score == 5
    with pytest.raises(ValueError, match="options 1 to 3"):
        feeding.option(4)


@pytest.mark.parametrize("lang", LANGS)
@pytest.mark.parametrize("name", ["barthel", "mmse", "get_up_and_go"])
def test_every_protocol_loads_in_every_language_with_no_empty_text(name, lang):
    p = load_protocol(name)
    assert p.id == name and p.languages == LANGS
    s = p.for_session(lang, "Carlos", WHEN, "Málaga")
    assert s.lang == lang and s.name.strip()
    texts = [*s.phrases.values(), *(b.label for b in s.bands)]
    for item in s.items:
        texts += [item.text, item.repeat, item.describe, *(o.text for o in item.options)]
    assert texts and all(t.strip() for t in texts)
    templates = {s.phrases[k] for k in ("notify", "notify_incomplete", "notify_review") if k in s.phrases}
    assert all("{" not in t for t in texts if t not in templates)
    for key in ("greeting", "call_back"):
        assert "Carlos" in s.phrases[key]
    assert s.phrases["notify"].format(total=12, max_total=s.max_total).count("12") == 1


def test_notify_keeps_the_total_placeholders_and_escapes_the_name():
    s = load_protocol("barthel").for_session("en", "Ana {x}", WHEN)
    assert s.phrases["notify"].format(total=85, max_total=100) == \
        "Ana {x} has finished the Barthel index: 85 of 100 points."
    assert s.phrases["goodbye"] == "Thank you, Ana {x}. We have finished. Goodbye!"


def test_get_up_and_go_is_timed_with_phases_and_instructions():
    s = session("get_up_and_go", "fr")
    # Its one question comes before the walk: the walking aid, recorded, not added to the time.
    assert s.kind == "timed" and [i.id for i in s.items] == ["walking_aid"]
    assert [o.score for o in s.items[0].options] == [0, 1, 2] and "déambulateur" in s.items[0].options[2].text
    assert s.grades is not None and s.grades.label(5, "fr").startswith("sévèrement") and "Mathias" in s.grades.source
    assert s.phases == ("sitting", "standing_up", "walking_out", "turning", "walking_back", "sitting_down")
    assert "trois mètres" in s.phrases["instructions"] and s.phrases["start"]


# ------------------------------------------ multiple-choice check items ---


@pytest.mark.parametrize("lang, expected", [
    ("en", {"weekday": "Friday", "date": "14", "month": "March", "year": "2025",
            "season": "spring", "city": "Málaga"}),
    ("es", {"weekday": "viernes", "month": "marzo", "season": "primavera"}),
    ("fr", {"weekday": "vendredi", "month": "mars", "season": "printemps"}),
])
def test_check_items_mark_the_right_answer(lang, expected):
    s = session(CHOICE, lang)
    for item_id, answer in expected.items():
        assert correct(s.item(item_id)) == answer, item_id


def test_check_items_options_in_a_fixed_order():
    s = session(CHOICE)
    assert [o.text for o in s.item("weekday").options][:2] == ["Monday", "Tuesday"]
    assert len(s.item("month").options) == 12
    assert [o.text for o in s.item("year").options] == ["2024", "2025", "2026", "2027"]
    assert [o.text for o in s.item("date").options] == ["13", "14", "15", "16"]
    assert [o.text for o in s.item("city").options] == ["Barcelona", "Madrid", "Málaga", "Seville"]
    assert s.item("month").repeat.startswith("The answers are: one: January, two: February")
    assert "twelve: December" in s.item("month").repeat
    assert s == session(CHOICE)  # deterministic
    assert s.max_total == 6


@pytest.mark.parametrize("month, season", [(12, "winter"), (1, "winter"), (2, "winter"), (3, "spring"),
                                           (5, "spring"), (6, "summer"), (8, "summer"), (9, "autumn"),
                                           (11, "autumn")])
def test_seasons_are_meteorological_northern(month, season):
    assert correct(session(CHOICE, when=date(2025, month, 1)).item("season")) == season


@pytest.mark.parametrize("day, options", [(date(2024, 2, 29), ["26", "27", "28", "29"]),
                                          (date(2025, 1, 31), ["28", "29", "30", "31"]),
                                          (date(2025, 1, 1), ["1", "2", "3", "4"])])
def test_date_options_stay_inside_the_month(day, options):
    item = session(CHOICE, when=day).item("date")
    assert [o.text for o in item.options] == options and correct(item) == str(day.day)


def test_city_in_the_file_is_not_offered_twice():
    item = session(CHOICE, "es", place="madrid").item("city")
    assert [o.text for o in item.options] == ["Barcelona", "madrid", "Sevilla", "Valencia"]
    assert correct(item) == "madrid"


def test_city_needs_a_place():
    with pytest.raises(ProtocolError, match="no place"):
        session(CHOICE, place="")


def test_unknown_language():
    with pytest.raises(ProtocolError, match="no wording in 'de'"):
        session("barthel", "de")


# ------------------------------------------------------------- bands ---


@pytest.mark.parametrize("total, label", [(0, "total dependency"), (20, "total dependency"),
                                          (21, "severe dependency"), (60, "severe dependency"),
                                          (61, "moderate dependency"), (90, "moderate dependency"),
                                          (91, "slight dependency"), (99, "slight dependency"),
                                          (100, "independent")])
def test_barthel_bands(total, label):
    assert session("barthel").interpret(total) == label


@pytest.mark.parametrize("seconds, label", [(0, "normal mobility"), (9.9, "normal mobility"),
                                            (10, "independent, slower than normal"),
                                            (13.49, "independent, slower than normal"),
                                            (13.5, "risk of falls"), (19.99, "risk of falls"),
                                            (20, "mobility problems, risk of falls"),
                                            (30, "impaired mobility, risk of falls"),
                                            (95.5, "impaired mobility, risk of falls")])
def test_get_up_and_go_bands_have_the_published_cut_offs(seconds, label):
    """Risk of falls from 13.5 s (Shumway-Cook 2000); 10, 20 and 30 s (Podsiadlo 1991)."""
    assert session("get_up_and_go").interpret(seconds) == label


def test_every_get_up_and_go_band_cites_its_source():
    for band in session("get_up_and_go").bands:
        assert "Podsiadlo" in band.source or "Shumway-Cook" in band.source, band
    assert "Shumway-Cook" in session("get_up_and_go").band(13.5).source


def test_a_band_source_that_is_not_text_is_refused_at_its_line(tmp_path):
    text = (PROTOCOLS / "get_up_and_go.yaml").read_text().replace(
        'source: "Podsiadlo D, Richardson S. J Am Geriatr Soc. 1991;39:142-148 (under 10 s: normal limits)."',
        "source: [1991]", 1)
    bad = tmp_path / "gug.yaml"
    bad.write_text(text)
    with pytest.raises(ProtocolError) as e:
        load_protocol(str(bad))
    assert "'source' must be text" in str(e.value) and e.value.line is not None


def test_bands_in_the_session_language_and_out_of_range():
    assert session("barthel", "es").interpret(100) == "independiente"
    assert session("mmse", "fr").interpret(24) == "pas de trouble cognitif détecté"
    for total in (-1, 101):
        with pytest.raises(ValueError, match="outside the bands"):
            session("barthel").interpret(total)


# --------------------------------------------------------- bad files ---

TINY = """\
protocol: tiny
name: {en: Tiny test, es: Prueba mínima}
kind: questionnaire
languages: [en, es]
phrases:
  greeting: {en: "Hello {patient}", es: "Hola {patient}"}
  intro: {en: Intro, es: Intro}
  options: {en: "Answers: {options}", es: "Respuestas: {options}"}
  describe: {en: "{question} {options}", es: "{question} {options}"}
  call_back: {en: "{patient}, come back", es: "{patient}, vuelva"}
  goodbye: {en: Bye, es: Adiós}
  notify: {en: "{patient}: {total}/{max_total}", es: "{patient}: {total}/{max_total}"}
numbers: {en: [one, two, three], es: [uno, dos, tres]}
items:
  - id: eating
    text: {en: "Do you eat?", es: "¿Come?"}
    options:
      - {score: 0, text: {en: "No", es: "No"}}
      - {score: 5, text: {en: "Yes", es: "Sí"}}
bands:
  - {min: 0, max: 2, label: {en: low, es: bajo}}
  - {min: 3, max: 5, label: {en: high, es: alto}}
"""

TIMED = """\
protocol: walk
name: {en: Walk}
kind: timed
languages: [en]
phrases:
  greeting: {en: Hi}
  intro: {en: Intro}
  instructions: {en: Walk}
  start: {en: Go}
  call_back: {en: Back}
  goodbye: {en: Bye}
  notify: {en: "{total} s"}
phases: [walking]
bands:
  - {min: 0, max: 10, label: {en: fast}}
  - {min: 10, label: {en: slow}}
"""

SECOND_ITEM = """\
  - id: eating
    text: {en: "Again?", es: "¿Otra?"}
    check: year
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "tiny.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def where(text: str, marker: str, skip: int = 0, nth: int = 1) -> tuple[int, int]:
    """Line and column (1-based) of ``marker``'s ``nth`` occurrence, ``skip`` characters in."""
    i = -1
    for _ in range(nth):
        i = text.index(marker, i + 1)
    i += skip
    return text.count("\n", 0, i) + 1, i - (text.rfind("\n", 0, i) + 1) + 1


def test_the_tiny_files_are_valid(tmp_path):
    assert load_protocol(write(tmp_path, TINY)).for_session("es", "Ana", WHEN).interpret(5) == "alto"
    assert load_protocol(write(tmp_path, TIMED)).for_session("en", "Ana", WHEN).interpret(12) == "slow"


# (base, old text, new text, marker of the expected position, skip, nth, message)
BAD = {
    "unknown top key": (TINY, "kind: questionnaire\n", "kind: questionnaire\nlanguage: [en]\n",
                        "language: [en]", 0, 1, "unknown key 'language'.*did you mean 'languages'"),
    "unknown item key": (TINY, "    text: {en: \"Do", "    txet: {en: \"Do", "txet", 0, 1,
                         "unknown key 'txet' in item 1.*did you mean 'text'"),
    "unknown option key": (TINY, "{score: 5,", "{scor: 5,", "{scor:", 1, 1, "did you mean 'score'"),
    "missing language": (TINY, "intro: {en: Intro, es: Intro}", "intro: {en: Intro}",
                         "{en: Intro}", 0, 1, "phrase 'intro' has no 'es' text"),
    "unknown language": (TINY, "es: Prueba mínima}", "es: Prueba mínima, de: Winzig}",
                         "de: Winzig", 0, 1, "unknown language 'de'"),
    "empty text": (TINY, "goodbye: {en: Bye,", 'goodbye: {en: " ",', '" "', 1, 1,
                   "phrase 'goodbye' \\(en\\) is empty"),
    "duplicate item id": (TINY, "bands:\n", SECOND_ITEM + "bands:\n", "eating", 0, 2,
                          "duplicate item id 'eating' \\(first at line 15\\)"),
    "options not ascending": (TINY, "{score: 0, text", "{score: 7, text", "score: 5", 7, 1,
                              "not in ascending score.*\n  hint: .*option 1 is the lowest"),
    "negative score": (TINY, "{score: 0, text", "{score: -1, text", "-1", 0, 1, "whole number >= 0"),
    "one option": (TINY, '      - {score: 5, text: {en: "Yes", es: "Sí"}}\n', "", "- {score: 0", 0, 1,
                   "only one option"),
    "phrase missing": (TINY, "  goodbye: {en: Bye, es: Adiós}\n", "", "greeting", 0, 1,
                       "phrase 'goodbye' is missing"),
    "unknown phrase": (TINY, "  intro:", "  intra:", "intra", 0, 1, "did you mean 'intro'"),
    "unknown placeholder": (TINY, "Hello {patient}", "Hello {pateint}", "{pateint}", 0, 1,
                            "unknown placeholder \\{pateint\\}.*did you mean 'patient'"),
    "placeholder not for this text": (TINY, "Do you eat?", "Do you eat {total}?", "eat {total}", 4, 1,
                                      "item 'eating' text \\(en\\): unknown placeholder \\{total\\}"),
    "unbalanced brace": (TINY, "Bye, es", '"Bye {", es', '"Bye {"', 1, 1, "Single '\\{'"),
    "unknown check": (TINY, "bands:\n", SECOND_ITEM.replace("eating", "day").replace("year", "wekday")
                      + "bands:\n", "wekday", 0, 1, "unknown check 'wekday'.*did you mean 'weekday'"),
    "check without answers": (TINY, "bands:\n",
                              SECOND_ITEM.replace("eating", "day").replace("year", "weekday") + "bands:\n",
                              "weekday", 0, 1, "no answers.weekday"),
    "options and check": (TINY, "    options:\n", "    check: year\n    options:\n", "    options:", 4, 1,
                          "both 'options' and 'check'"),
    "too few number words": (TINY, "en: [one, two, three]", "en: [one]", "[one]", 0, 1,
                             "numbers \\(en\\) has 1 words, but item 'eating' has 2 options"),
    "unknown kind": (TINY, "kind: questionnaire", "kind: quiz", "quiz", 0, 1, "unknown kind 'quiz'"),
    "band gap": (TINY, "{min: 3,", "{min: 4,", "min: 4", 5, 1, "band 2 starts at 4.*leave a gap"),
    "band overlap": (TINY, "{min: 3,", "{min: 2,", "min: 2", 5, 1, "overlap"),
    "band not from 0": (TINY, "{min: 0,", "{min: 1,", "min: 1", 5, 1, "must start at 0"),
    "band upside down": (TINY, "{min: 3, max: 5", "{min: 3, max: 1", "max: 1", 5, 1, "from 3 down to 1"),
    "bands short of the max": (TINY, "{min: 3, max: 5", "{min: 3, max: 4", "max: 4", 5, 1,
                               "ends at 4, but the maximum total is 5"),
    "timed band gap": (TIMED, "{min: 10, label", "{min: 11, label", "min: 11", 5, 1, "leave a gap"),
    "timed open band not last": (TIMED, "{min: 0, max: 10,", "{min: 0,", "{min: 0,", 0, 1, "no 'max'"),
    "answers in a timed protocol": (TIMED, "phases:", "answers: {}\nphases:", "answers", 0, 1,
                                    "a timed protocol has no 'answers'"),
    "python tag": (TINY, "name: {en: Tiny", 'name: !!python/object/apply:os.system ["echo hi"]\nx: {en: Tiny',
                   "!!python", 0, 1, "tag .* is not allowed"),
    "yaml syntax": (TINY, "kind: questionnaire", "kind: [questionnaire", "languages", 9, 1,
                    "YAML syntax error"),
    "duplicate yaml key": (TINY, "kind: questionnaire", "kind: questionnaire\nkind: timed", "kind: timed",
                           0, 1, "duplicate key 'kind'"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_file_names_line_and_column(tmp_path, case):
    base, old, new, marker, skip, nth, message = BAD[case]
    assert old in base
    text = base.replace(old, new, 1)
    path = write(tmp_path, text)
    with pytest.raises(ProtocolError, match=f"(?s){message}") as caught:
        load_protocol(path)
    err = caught.value
    assert (err.file, err.line, err.column) == (str(path), *where(text, marker, skip, nth)), str(err)
    assert str(err).startswith(f"{path}:{err.line}:{err.column}: ")


def test_a_bare_name_that_is_not_a_protocol(tmp_path):
    with pytest.raises(ProtocolError, match="no protocol named 'barthell'") as caught:
        load_protocol("barthell")
    assert "did you mean 'barthel'" in str(caught.value)
    with pytest.raises(ProtocolError, match="cannot read"):
        load_protocol(tmp_path / "missing.yaml")
    with pytest.raises(ProtocolError, match="must be a mapping"):
        load_protocol(write(tmp_path, "- just\n- a list\n"))
