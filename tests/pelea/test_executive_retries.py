"""PELEA's bookkeeping that a session's outcome depends on, but no scenario pins.

- Retries are counted per step *in a row*: once a step succeeds, a later
  absence of the patient gets its own call-backs (ATTEMPTS), or a patient
  who leaves twice is given up on although each absence was within limits.
- The number of replans (journal, DSR ``plan`` node, results.json) counts
  replans only: the first plan is not one.
- Monitoring's "in progress" band: a state between the one before the
  action and the one after it (here at its edges: holding both, or only
  what they share) is waited on, not replanned.
- A replan is given the rest of the old plan *from the step in flight*, so
  that the stability term can keep the action under way.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Iterator

import pytest

from clarc.dsr import Ontology
from clarc.pelea import executive as executive_module
from clarc.pelea.planner import Plan, observe
from tests.pelea.test_executive import Session, _time_of

ANSWERS = [{"answer": 3, "after": 1.0}, {"answer": 2, "after": 1.0}, {"answer": 1, "after": 1.0}]


@pytest.fixture
def session(ontology: Ontology, tmp_path: Path) -> Iterator[Session]:
    s = Session(ontology, tmp_path)
    yield s
    s.rt.close()


def _away(s: Session, seconds: float) -> None:
    """The patient leaves the camera's view for ``seconds``."""
    s.devices["camera"].set_scene(person_visible=False)
    s.sched.after(seconds, lambda: s.devices["camera"].set_scene(person_visible=True, distance=1.2))


def _replanned(s: Session) -> list[dict[str, Any]]:
    return [p for p in s.plans() if p["event"] == "replanned"]


# ------------------------------------------------------------- retries --


@pytest.mark.slow  # eight replans: ~15 s
def test_each_absence_gets_its_own_call_backs(session: Session) -> None:
    # Each absence lasts three call-back timeouts: within the 5 attempts of
    # one absence, but 6 in all if the count carried over. (Timeouts of 6 s
    # instead of 45 s: the same counting, a tenth of the frames to analyse.)
    session.pelea.timeouts["call_back"] = 6.0
    session.devices["asr"].script(ANSWERS)
    session.sched.at(_time_of(session, "ask", "feeding") + 0.5, lambda: _away(session, 20.0))
    session.sched.at(_time_of(session, "ask", "grooming") + 0.5, lambda: _away(session, 20.0))
    session.run()
    assert session.ended == ["finished"], session.pelea.progress.reason
    rules = session.pelea_rules()
    assert rules.count(("call_back", None)) == 8  # 4 per absence: the first call and 3 retries
    assert session.items()["grooming"]["status"] == "answered"
    timeouts = [p["reason"] for p in _replanned(session) if "timed out" in p["reason"]]
    assert len(timeouts) == 6
    assert session.pelea.progress.attempts == {}  # nothing left over once the plan is done


# ------------------------------------------------------------- replans --


def test_the_first_plan_is_not_a_replan(session: Session) -> None:
    session.devices["asr"].script(ANSWERS)
    session.run()
    assert session.ended == ["finished"]
    assert [p["event"] for p in session.plans()] == ["planned"]
    # The journal's copy of the plan, as `clarc replay` and the report read it.
    assert session.plans()[0]["steps"][:3] == [{"t": 1, "action": "greet", "args": []},
                                               {"t": 2, "action": "introduce", "args": []},
                                               {"t": 3, "action": "ask", "args": ["feeding"]}]
    assert session.pelea.progress.replans == 0
    assert session.g.get_node("plan").attrs["replans"] == 0


def test_every_replan_is_counted_once(session: Session) -> None:
    session.devices["asr"].script([{"answer": 3}, {"silent": True}, {"answer": 2, "after": 1.0},
                                   {"silent": True}, {"silent": True}])
    session.run()
    assert session.ended == ["finished"]
    assert len(_replanned(session)) == 3
    assert session.pelea.progress.replans == 3
    assert session.g.get_node("plan").attrs["replans"] == 3  # as written with the last plan


# ------------------------------------------- the old plan given to replan --


def test_a_replan_keeps_the_step_in_flight_in_the_old_plan(session: Session,
                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[tuple[str | None, list[str], list[str], list[int]]] = []
    real = executive_module.plan

    def spy(g: Any, *, old: Plan | None = None, **kw: Any) -> Plan:
        p = session.pelea.progress
        if old is not None:
            assert p.plan is not None
            rest = [str(st) for st in p.plan.steps[p.k:]]
            calls.append((str(p.step), rest, [str(st) for st in old.steps], [st.t for st in old.steps]))
        return real(g, old=old, **kw)

    monkeypatch.setattr(executive_module, "plan", spy)
    session.devices["asr"].script([{"answer": 3}, {"silent": True}, {"answer": 2, "after": 1.0},
                                   {"answer": 1}])
    session.run()
    assert session.ended == ["finished"]
    assert calls, "the silence was not replanned"
    for in_flight, rest, old, ts in calls:
        assert old[0] == in_flight  # the action under way is not dropped...
        assert old == rest  # ... nor is anything after it
        assert ts == list(range(1, len(old) + 1))  # renumbered from 1


# ------------------------------------------------ monitoring's in-between --


def _pause_at_a_step(s: Session) -> tuple[frozenset[str], int]:
    """Run until PELEA waits on ask(feeding); the observed state and the step index."""
    s.devices["asr"].script([{"answer": 3, "after": 30.0}])
    _time_of(s, "ask", "feeding")
    p = s.pelea.progress
    assert p.status == "running" and str(p.step) == "ask(feeding)"
    return observe(s.g), p.k


def _expect(s: Session, k: int, prev: frozenset[str], exp: frozenset[str]) -> None:
    """Make the plan say that step k goes from ``prev`` to ``exp``."""
    p = s.pelea.progress
    assert p.plan is not None
    states = list(p.plan.states)
    states[k], states[k + 1] = prev, exp
    p.plan = Plan(p.plan.steps, p.plan.horizon, p.plan.seconds, p.plan.stats, tuple(states))


def test_holding_both_the_before_and_after_fluents_is_in_progress(session: Session) -> None:
    obs, k = _pause_at_a_step(session)
    a, b = sorted(obs)[:2]
    # Step k removes a and adds b; the DSR holds both (nothing lost, nothing unexpected).
    _expect(session, k, obs - {b}, obs - {a})
    session.pelea.monitor()
    assert session.pelea.progress.replans == 0 and _replanned(session) == []
    assert session.pelea.progress.status == "running" and session.pelea.progress.k == k


def test_holding_only_what_before_and_after_share_is_in_progress(session: Session) -> None:
    obs, k = _pause_at_a_step(session)
    # Step k removes x and adds y: x is already gone, y not there yet.
    _expect(session, k, obs | {"x_removed"}, obs | {"y_added"})
    session.pelea.monitor()
    assert session.pelea.progress.replans == 0 and _replanned(session) == []


def test_an_unexpected_fluent_is_a_deviation(session: Session) -> None:
    # The other side of the band: the same step, but the DSR holds a fluent
    # neither state has. Monitoring replans.
    obs, k = _pause_at_a_step(session)
    a, b, c = sorted(obs)[:3]
    _expect(session, k, obs - {b, c}, obs - {a, c})
    session.pelea.monitor()
    assert session.pelea.progress.replans == 1
    assert [p["reason"] for p in _replanned(session)] == [f"observed {a}, {c}"]  # a: not removed yet


# ------------------------------------------- a step no rule can carry out --


def test_a_step_no_rule_can_carry_out_is_retried_then_given_up(session: Session,
                                                             caplog: pytest.LogCaptureFixture) -> None:
    runner = session.pelea.runner  # set when the agent joined the runtime
    assert runner is not None
    runner.deliver = lambda *a, **k: 0  # type: ignore[method-assign]
    with caplog.at_level("WARNING", logger="clarc.pelea"):
        session.run()
    p = session.pelea.progress
    assert session.ended == ["failed"]
    assert p.reason == "no rule can carry out greet now; gave up after 3 attempts"
    assert "pelea: no rule of" in caplog.text and "grammars/pelea.yaml can carry out greet now" in caplog.text
