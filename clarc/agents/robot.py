"""CLARC assembled: the declared agents over one DSR, one scheduler, and the HAL devices.

The agents are data (:mod:`clarc.agents.declared`): the package's robot
profile declares CLARC's eight, a project or an installed package adds its
own, ``clarc run --agent`` adds grammar-only ones.

>>> # build_robot(graph, devices, scheduler) -> Runtime; see tests/agents/.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Sequence

from clarc.agents.actions import AgentEnv, grammar_only_handlers
from clarc.agents.declared import ROBOT_PROFILE, ResolvedAgent, read_profile, resolve
from clarc.agents.runtime import Agent, Runtime
from clarc.agents.scheduler import Scheduler
from clarc.dsr.graph import DSRGraph
from clarc.rete.recording import Journal
from clarc.resources import package_dir

GRAMMARS = package_dir("grammars")
"""The package's grammars of the CLARC agents."""

LISTENED = ("asr", "panel", "tablet")
"""The devices whose events the runtime routes to the agents that listen to them."""


def grammar_file(name: str, folders: str | Path | Sequence[Path] = (GRAMMARS,)) -> Path:
    """The grammar ``name`` (``"speech.yaml"``) from the first of ``folders`` that has it."""
    search = (Path(folders),) if isinstance(folders, (str, Path)) else tuple(folders)
    for folder in search:
        if (folder / name).is_file():
            return folder / name
    return search[-1] / name  # loading it says the file is missing, with its path


def make_agent(r: ResolvedAgent, env: AgentEnv) -> Agent | None:
    """The agent of a resolved declaration, or None when this session cannot run it
    (a device it needs is absent, or its factory says so)."""
    if any(role not in env.devices for role in r.decl.needs):
        return None
    if r.factory is not None:
        agent = r.factory(r.grammar, env)
        if agent is None:
            return None
    else:
        # It hears the events of the devices it needs (a touch, an answer).
        agent = Agent(r.decl.name, r.grammar, dict(r.handlers), listens=r.decl.needs,
                      devices={role: env.devices[role] for role in r.decl.needs})
    # The grammar-only actions, unless the agent's own handlers define them.
    agent.handlers = {**grammar_only_handlers(agent.name, env), **agent.handlers}
    return agent


def build_agents(devices: Mapping[str, Any], *, grammars: str | Path | Sequence[Path] = (GRAMMARS,),
                 lang: str = "en", out: str | Path | None = None, perception_period: float = 0.5,
                 video_fps: float = 2.0, video_size: tuple[int, int] | None = None,
                 agents: Sequence[ResolvedAgent] | None = None,
                 env: AgentEnv | None = None) -> list[Agent]:
    """The agents whose devices are present (a role missing from ``devices`` leaves its agent out).

    ``agents``: resolved declarations (default: the package's robot profile);
    ``grammars``: the folders a declared grammar is looked up in, in order.
    """
    folders = (Path(grammars),) if isinstance(grammars, (str, Path)) else tuple(grammars)
    if agents is None:
        agents = resolve(read_profile(ROBOT_PROFILE), folders)
    if env is None:
        env = AgentEnv(devices, lang=lang, out=Path(out) if out is not None else None,
                       options={"perception_period": perception_period, "video_fps": video_fps,
                                "video_size": video_size})
    return [a for r in agents if (a := make_agent(r, env)) is not None]


def build_robot(graph: DSRGraph, devices: Mapping[str, Any], scheduler: Scheduler, *,
                journal: Journal | None = None, **options: Any) -> Runtime:
    """A runtime with the declared agents; devices' events are routed to the agents listening."""
    runtime = Runtime(graph, scheduler, journal)
    for role in LISTENED:
        if role in devices:
            runtime.attach_device(role, devices[role])
    for agent in build_agents(devices, **options):
        runtime.add(agent)
    return runtime
