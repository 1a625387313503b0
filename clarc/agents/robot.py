"""CLARC assembled: its agents over one DSR, one scheduler, and the HAL devices.

>>> # build_robot(graph, devices, scheduler) -> Runtime; see tests/agents/.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Sequence

from clarc.agents.cognidrive import make_cognidrive
from clarc.agents.hmc import make_hmc
from clarc.agents.person import make_person
from clarc.agents.recorder import make_recorder
from clarc.agents.runtime import Agent, Runtime
from clarc.agents.scheduler import Scheduler
from clarc.agents.screens import make_panel, make_tablet
from clarc.agents.speech import make_speech
from clarc.dsr.graph import DSRGraph
from clarc.dsr.journal import JournalWriter
from clarc.grammar.loader import load_grammar
from clarc.resources import package_dir

GRAMMARS = package_dir("grammars")
"""The package's grammars of the CLARC agents."""


def grammar_file(name: str, folders: str | Path | Sequence[Path] = (GRAMMARS,)) -> Path:
    """The grammar ``name`` (``"speech.yaml"``) from the first of ``folders`` that has it."""
    search = (Path(folders),) if isinstance(folders, (str, Path)) else tuple(folders)
    for folder in search:
        if (folder / name).is_file():
            return folder / name
    return search[-1] / name  # loading it says the file is missing, with its path


def build_agents(devices: Mapping[str, Any], *, grammars: str | Path | Sequence[Path] = (GRAMMARS,),
                 lang: str = "en", out: str | Path | None = None, perception_period: float = 0.5,
                 video_fps: float = 2.0, video_size: tuple[int, int] | None = None) -> list[Agent]:
    """The agents whose devices are present (a role missing from ``devices`` leaves its agent out).

    ``grammars``: the folders an agent's grammar is looked up in, in order.
    """
    def g(name: str) -> Path:
        return grammar_file(name, grammars)
    agents: list[Agent] = []
    out_dir = Path(out) if out is not None else None
    if "tts" in devices:
        agents.append(make_speech(load_grammar(g("speech.yaml")), devices["tts"], devices.get("asr"),
                                  lang=lang, audio_dir=out_dir / "audio" if out_dir else None))
    if "panel" in devices:
        agents.append(make_panel(load_grammar(g("panel.yaml")), devices["panel"]))
    if "tablet" in devices:
        agents.append(make_tablet(load_grammar(g("tablet.yaml")), devices["tablet"]))
    if "camera" in devices and "vision" in devices:
        agents.append(make_person(load_grammar(g("person.yaml")), devices["camera"], devices["vision"],
                                  period=perception_period))
    if "camera" in devices and "recorder" in devices and out_dir is not None:
        agents.append(make_recorder(load_grammar(g("recorder.yaml")), devices["camera"],
                                    devices["recorder"], path=out_dir / "session.avi", fps=video_fps,
                                    size=video_size))
    if "base" in devices:
        agents.append(make_cognidrive(load_grammar(g("cognidrive.yaml")), devices["base"]))
    if "body" in devices:
        agents.append(make_hmc(load_grammar(g("hmc.yaml")), devices["body"]))
    return agents


def build_robot(graph: DSRGraph, devices: Mapping[str, Any], scheduler: Scheduler, *,
                journal: JournalWriter | None = None, **options: Any) -> Runtime:
    """A runtime with CLARC's agents; devices' events are routed to the agents listening."""
    runtime = Runtime(graph, scheduler, journal)
    for role in ("asr", "panel", "tablet"):
        if role in devices:
            runtime.attach_device(role, devices[role])
    for agent in build_agents(devices, **options):
        runtime.add(agent)
    return runtime
