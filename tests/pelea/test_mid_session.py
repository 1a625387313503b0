"""Any instant of a real session, replayed from its journal, gets a valid plan
that keeps what was already answered (the DSR as PELEA would find it after a
crash, or as a hidden snapshot would show it)."""

from __future__ import annotations

from clarc.dsr.journal import read_journal, replay
from clarc.pelea.planner import plan
from clarc.pelea.twin import validate
from clarc.session.engine import SessionConfig, SessionEngine
from clarc.session.scenario import SCENARIOS, load_scenario


def test_every_instant_of_a_session_gets_a_valid_plan_that_keeps_the_answers(ontology, tmp_path):
    outcome = SessionEngine(SessionConfig(scenario=load_scenario(SCENARIOS / "leaves_then_returns.yaml"),
                                          out=tmp_path / "out", db=None)).run()
    journal = outcome.out / "journal.jsonl"
    end = max(cs.time for cs in read_journal(journal))
    instants = [end * k / 40 for k in range(40)]
    kinds = set()
    for t in instants:
        g = replay(journal, until=t, ontology=ontology)
        done = {n.name for n in g.get_nodes_by_type("item") if n.attrs.get("status") in ("answered", "skipped")}
        p = plan(g)
        assert not {s.args[0] for s in p.steps if s.args} & done, (t, p.names())
        ok, why = validate(g, p)
        assert ok, (t, p.names(), why)
        assert p.names()[-1] == "notify_clinician"
        kinds.add(p.names()[0].split("(")[0])
    # The instants cover the start, the introduction, questions under way (asked
    # again after a crash, without counting a try) and the patient out of view.
    assert {"greet", "introduce", "repeat_question", "call_back"} <= kinds, kinds
