"""The catalog the linter checks grammars against is what the agents really do."""

from __future__ import annotations

from pathlib import Path

from clarc.agents.actions import AgentEnv
from clarc.agents.catalog import CATALOG, GRAMMAR_ONLY
from clarc.agents.robot import GRAMMARS, build_agents
from clarc.grammar.loader import load_grammar


class _Any:
    """A stand-in device: build_agents only stores devices, it calls nothing at build time."""

    size = (640, 480)


def test_every_agent_handles_exactly_the_actions_the_catalog_declares():
    devices = {role: _Any() for role in ("tts", "asr", "panel", "tablet", "camera", "vision",
                                         "recorder", "base", "body")}
    # PELEA needs no device, only the session's services (here: the defaults).
    env = AgentEnv(devices, out=Path("/tmp/unused"), services={"pelea": {}})
    agents = build_agents(devices, env=env)
    assert [a.name for a in agents] == ["speech", "panel", "tablet", "person", "recorder",
                                        "cognidrive", "hmc", "safety", "pelea"]  # robot.yaml's order
    assert {a.name for a in agents} == set(CATALOG)
    for agent in agents:
        assert set(agent.handlers) == set(CATALOG[agent.name].actions), agent.name
        assert set(GRAMMAR_ONLY) <= set(agent.handlers), agent.name


def test_a_missing_device_leaves_its_agent_out():
    devices = {role: _Any() for role in ("tts", "asr", "panel")}
    names = [a.name for a in build_agents(devices, out="/tmp/unused")]
    assert names == ["speech", "panel", "safety"]  # no PELEA without the session's services either


def test_every_grammar_uses_only_catalogued_actions_and_events():
    for path in sorted(GRAMMARS.glob("*.yaml")):
        g = load_grammar(path)
        cat = CATALOG[g.agent]
        for rule in g.rules:
            if rule.action is not None:
                assert rule.action.name in cat.actions, (path.name, rule.name)
            if rule.on is not None:
                assert rule.on.name in cat.events, (path.name, rule.name)
