"""The catalog the linter checks grammars against is what the agents really do."""

from __future__ import annotations

from clarc.agents.catalog import CATALOG
from clarc.agents.robot import build_agents
from clarc.grammar.loader import load_grammar
from clarc.agents.robot import GRAMMARS
from clarc.pelea.executive import Executive


class _Any:
    """A stand-in device: build_agents only stores devices, it calls nothing at build time."""

    size = (640, 480)


def test_every_agent_handles_exactly_the_actions_the_catalog_declares():
    devices = {role: _Any() for role in ("tts", "asr", "panel", "tablet", "camera", "vision",
                                         "recorder", "base", "body")}
    agents = build_agents(devices, out="/tmp/unused")
    agents.append(Executive(load_grammar(GRAMMARS / "pelea.yaml")).agent())  # PELEA needs no device
    assert {a.name for a in agents} == set(CATALOG)
    for agent in agents:
        assert set(agent.handlers) == set(CATALOG[agent.name].actions), agent.name


def test_every_grammar_uses_only_catalogued_actions_and_events():
    for path in sorted(GRAMMARS.glob("*.yaml")):
        g = load_grammar(path)
        cat = CATALOG[g.agent]
        for rule in g.rules:
            if rule.action is not None:
                assert rule.action.name in cat.actions, (path.name, rule.name)
            if rule.on is not None:
                assert rule.on.name in cat.events, (path.name, rule.name)
