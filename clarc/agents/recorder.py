"""The Recorder agent: films the session, with what the robot is doing written on it."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from clarc.agents.runtime import ActionContext, Agent, AgentRunner, Done
from clarc.grammar.model import Grammar
from hal.capabilities import FrameSource, Recorder, require


def overlay(g: Any) -> list[str]:
    """What the robot is doing, read from the DSR, for the video."""
    lines = []
    for e in g.get_edges(src="robot"):
        if e.label in ("is", "finish") and e.dst in g:
            lines.append(f"{e.dst}: {e.label}")
    for e in g.get_edges(label="is_in"):
        if e.attrs.get("text"):
            lines.append(f"says: {e.attrs['text']}")
    for e in g.get_edges(src="person"):
        if e.label in ("waiting", "got", "none"):
            value = f" {e.attrs.get('value')}" if "value" in e.attrs else ""
            lines.append(f"answer: {e.label}{value}")
    for e in g.get_edges(src="robot", dst="person"):
        if e.label in ("is_with", "lost", "searching"):
            lines.append(f"person: {e.label}")
    return lines


def make_recorder(grammar: Grammar, camera: FrameSource, recorder: Recorder, *, path: str | Path,
                  fps: float = 2.0, size: tuple[int, int] | None = None) -> Agent:
    state = {"on": False}

    def tick(runner: AgentRunner) -> None:
        if not state["on"] or not recorder.recording:
            return
        frame = camera.read()
        if frame is not None:
            recorder.write(frame, overlay(runner.runtime.graph))
        runner.runtime.scheduler.after(1.0 / fps, lambda: tick(runner))

    def start_recording(ctx: ActionContext, test: Any = None) -> Done:
        recorder.start(Path(path), fps=fps, size=size or camera.size)
        state["on"] = True
        ctx.scheduler.soon(lambda: tick(ctx.runner))
        return Done(result=str(path))

    def stop_recording(ctx: ActionContext) -> Done:
        state["on"] = False
        out = recorder.stop() if recorder.recording else None
        return Done(result=str(out) if out else None)

    def setup(runner: AgentRunner) -> None:
        require(camera, FrameSource, role="camera", needed_by="the Recorder agent films through it")
        require(recorder, Recorder, role="recorder", needed_by="the Recorder agent films with it")

    return Agent("recorder", grammar, {"start_recording": start_recording,
                                       "stop_recording": stop_recording},
                 listens=(), devices={"camera": camera, "recorder": recorder}, setup=setup)
