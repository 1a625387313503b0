"""The HMC agent (human motion capture): what the body tracker sees, in the DSR.

Its grammar turns the tracker's phases into the patient's posture. Its
perception does two things with the joints:

* a timed Get Up & Go: from the moment the test's ``walking`` flag is set
  (the robot said "go") until the patient is seated again after sitting
  down, it times the walk and samples the joints (every
  :data:`WALK_PERIOD` s); then it writes ``test {walked: true, walk_s: ...,
  grade: ..., gait: {...}}``, the grade being the observational 1-5 grade
  estimated from the samples (:func:`clarc.agents.motion.gait_grade`);
* the three-stage command of the cognitive screening: while the robot waits
  on an item whose part says ``observe: command``, it follows the hands
  (every :data:`COMMAND_PERIOD` s) until the paper is on the floor or
  :data:`COMMAND_WINDOW` s have passed, and reports the stages it saw as
  ``command_seen(stages=[...])``, which its grammar makes the answer.
"""

from __future__ import annotations

from typing import Any

from clarc.agents.motion import Sample, command_stages, gait_grade
from clarc.agents.runtime import Agent, AgentRunner
from clarc.dsr.changes import ChangeSet
from clarc.grammar.model import Grammar
from hal.base import Event
from hal.capabilities import EventSource, Skeleton, has

WALK_PERIOD = 0.1
"""Seconds between two joint samples of a walk (10 Hz: a stride is about 1 s)."""
COMMAND_PERIOD = 0.2
"""Seconds between two joint samples while the command is watched."""
COMMAND_WINDOW = 30.0
"""How long the robot watches for the command's three stages after asking (seconds)."""
COMMAND_SETTLE = 1.0
"""Seconds watched after the last stage (the paper on the floor) before answering."""


def make_hmc(grammar: Grammar, body: EventSource, *, test: str = "test", part: str = "part",
             person: str = "person") -> Agent:
    walk: dict[str, Any] = {"go": None, "sitting_down": False, "done": False, "samples": []}
    watch: dict[str, Any] = {"since": None, "samples": [], "floor_at": None, "token": 0}

    skeleton = body if has(body, Skeleton) else None  # without joints: timed, not graded or watched

    def joints(now: float) -> Any:
        return skeleton.joints(now) if skeleton is not None else None

    def setup(runner: AgentRunner) -> None:
        runner.runtime.attach_device("body", body)
        g = runner.runtime.graph
        sched = runner.runtime.scheduler

        def sample_walk() -> None:
            if walk["done"]:
                return
            now = sched.now()
            walk["samples"].append((now, joints(now)))
            sched.after(WALK_PERIOD, sample_walk)

        def watch_command(token: int) -> None:
            if token != watch["token"]:
                return  # the wait this watch was for is over
            now = sched.now()
            samples: list[Sample] = watch["samples"]
            samples.append((now, joints(now)))
            waiting = person in g and g.get_edge(person, "answer", "waiting") is not None
            if not waiting:
                _stop()
                return
            if watch["floor_at"] is None and "floor" in command_stages(samples[-int(8 / COMMAND_PERIOD):]):
                watch["floor_at"] = now
            over = now - watch["since"] >= COMMAND_WINDOW
            settled = watch["floor_at"] is not None and now - watch["floor_at"] >= COMMAND_SETTLE
            if over or settled:
                stages = command_stages(samples)
                _stop()
                runner.deliver("command_seen", {"stages": stages})
                return
            sched.after(COMMAND_PERIOD, lambda: watch_command(token))

        def _stop() -> None:
            watch.update(since=None, samples=[], floor_at=None, token=watch["token"] + 1)

        def changed(cs: ChangeSet) -> None:
            if walk["go"] is None and test in g and g.get_node(test).attrs.get("walking") is True:
                walk["go"] = sched.now()
                sched.soon(sample_walk)
            if watch["since"] is None and part in g and g.get_node(part).attrs.get("observe") == "command" \
                    and person in g and g.get_edge(person, "answer", "waiting") is not None:
                watch["since"] = sched.now()
                token = watch["token"]
                sched.soon(lambda: watch_command(token))
        g.subscribe(changed)

    def on_event(runner: AgentRunner, event: Event) -> None:
        if event.name != "phase" or walk["go"] is None or walk["done"]:
            return
        phase = event.args.get("name")
        if phase == "sitting_down":
            walk["sitting_down"] = True
        elif phase == "sitting" and walk["sitting_down"]:
            seconds = event.time - walk["go"]  # when the patient sat, not when it is heard
            walk["done"] = True
            samples = [s for s in walk["samples"] if s[0] <= event.time] + [(event.time, joints(event.time))]
            try:
                graded = gait_attrs(gait_grade(samples))
            except ValueError:  # no joints to grade from (the walk is still timed)
                graded = {}
            g = runner.runtime.graph
            with g.transaction(agent="hmc"):
                g.update_node(test, walked=True, walk_s=round(float(seconds), 2), **graded)

    return Agent("hmc", grammar, {}, listens=("body",), devices={"body": body}, setup=setup,
                 on_event=on_event)


GAIT_ATTRS = ("speed_m_s", "stops", "sway_m", "turn_s", "rise_s")
"""The measures of the walk kept beside the grade, as test attributes ``gait_<measure>``."""


def gait_attrs(gait: Any) -> dict[str, Any]:
    """A :class:`~clarc.agents.motion.Gait` as test attributes (the DSR holds no mappings)."""
    out = {f"gait_{k}": (v if isinstance(v := getattr(gait, k), int) else _r(v)) for k in GAIT_ATTRS}
    return {"grade": gait.grade, **out, "gait_reasons": list(gait.reasons), "gait_source": gait.source}


def gait_record(attrs: dict[str, Any]) -> dict[str, Any] | None:
    """The test attributes of :func:`gait_attrs` as results.json's ``gait`` (None: not graded)."""
    if not isinstance(attrs.get("grade"), int):
        return None
    return {"grade": attrs["grade"], **{k: attrs.get(f"gait_{k}") for k in GAIT_ATTRS},
            "reasons": list(attrs.get("gait_reasons") or []), "source": attrs.get("gait_source")}


def _r(v: float | None) -> float | None:
    return None if v is None else round(float(v), 3)
