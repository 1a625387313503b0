"""The factories of CLARC's own agents, as ``clarc/agents/robot.yaml`` declares them.

Each is ``factory(grammar, env) -> Agent | None`` (None: the agent cannot
run in this session, e.g. the recorder with no output folder); the
declaration's ``needs`` already left it out when a device is missing.
"""

from __future__ import annotations

from typing import Any

from clarc.agents.actions import AgentEnv
from clarc.agents.cognidrive import make_cognidrive
from clarc.agents.hmc import make_hmc
from clarc.agents.person import make_person
from clarc.agents.recorder import make_recorder
from clarc.agents.runtime import Agent
from clarc.agents.screens import make_panel, make_tablet
from clarc.agents.speech import make_speech
from clarc.grammar.model import Grammar
from clarc.pelea.executive import Executive


def speech(grammar: Grammar, env: AgentEnv) -> Agent:
    d = env.devices
    return make_speech(grammar, d["tts"], d.get("asr"), lang=env.lang,
                       audio_dir=env.out / "audio" if env.out else None)


def panel(grammar: Grammar, env: AgentEnv) -> Agent:
    return make_panel(grammar, env.devices["panel"])


def tablet(grammar: Grammar, env: AgentEnv) -> Agent:
    return make_tablet(grammar, env.devices["tablet"])


def person(grammar: Grammar, env: AgentEnv) -> Agent:
    return make_person(grammar, env.devices["camera"], env.devices["vision"],
                       period=env.options.get("perception_period", 0.5))


def recorder(grammar: Grammar, env: AgentEnv) -> Agent | None:
    if env.out is None:  # nowhere to write the video
        return None
    return make_recorder(grammar, env.devices["camera"], env.devices["recorder"],
                         path=env.out / "session.avi", fps=env.options.get("video_fps", 2.0),
                         size=env.options.get("video_size"))


def cognidrive(grammar: Grammar, env: AgentEnv) -> Agent:
    return make_cognidrive(grammar, env.devices["base"])


def hmc(grammar: Grammar, env: AgentEnv) -> Agent:
    return make_hmc(grammar, env.devices["body"])


def pelea(grammar: Grammar, env: AgentEnv) -> Agent | None:
    """PELEA, when the session gives it its services (``env.services["pelea"]``:
    the keyword arguments of :class:`~clarc.pelea.executive.Executive`)."""
    options: dict[str, Any] | None = env.services.get("pelea")
    if options is None:
        return None
    executive = Executive(grammar, **options)
    env.provided["pelea"] = executive
    return executive.agent()
