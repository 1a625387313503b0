"""The HMC agent (human motion capture): the body tracker's phases become the
patient's posture in the DSR; the tracker itself is polled by the runtime."""

from __future__ import annotations

from typing import Any

from clarc.agents.runtime import Agent, AgentRunner
from clarc.grammar.model import Grammar


def make_hmc(grammar: Grammar, body: Any) -> Agent:
    def setup(runner: AgentRunner) -> None:
        runner.runtime.attach_device("body", body)

    return Agent("hmc", grammar, {}, listens=("body",), devices={"body": body}, setup=setup)
