"""The HMC agent (human motion capture): the body tracker's phases become the
patient's posture in the DSR (its grammar); and, in a timed Get Up & Go, its
perception times the walk: from the moment the test's ``walking`` flag is
set (the robot said "go") until the patient is seated again after sitting
down, written as ``test {walked: true, walk_s: ...}``."""

from __future__ import annotations

from typing import Any

from clarc.agents.runtime import Agent, AgentRunner
from clarc.dsr.changes import ChangeSet
from clarc.grammar.model import Grammar
from hal.base import Event
from hal.capabilities import EventSource


def make_hmc(grammar: Grammar, body: EventSource, *, test: str = "test") -> Agent:
    walk: dict[str, Any] = {"go": None, "sitting_down": False, "done": False}

    def setup(runner: AgentRunner) -> None:
        runner.runtime.attach_device("body", body)
        g = runner.runtime.graph

        def changed(cs: ChangeSet) -> None:
            if walk["go"] is None and test in g and g.get_node(test).attrs.get("walking") is True:
                walk["go"] = runner.runtime.scheduler.now()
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
            g = runner.runtime.graph
            with g.transaction(agent="hmc"):
                g.update_node(test, walked=True, walk_s=round(float(seconds), 2))

    return Agent("hmc", grammar, {}, listens=("body",), devices={"body": body}, setup=setup,
                 on_event=on_event)
