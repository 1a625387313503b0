"""The Panel and Tablet agents' actions: show a question, offer its options, clear.

Touches come back from the device as ``touched(option=N)`` events, which the
grammars' ``on:`` rules turn into answers. For the items the robot watches,
the panel shows the item's own text ("CLOSE YOUR EYES") and pictures (the
objects to name, the figure to copy), and the tablet a page to draw on:
its ``drawn(strokes=...)`` event is the answer.
"""

from __future__ import annotations

from typing import Any

from clarc.agents.runtime import ActionContext, Agent, AgentRunner, Done
from clarc.grammar.model import Grammar
from hal.capabilities import Screen, require


def make_panel(grammar: Grammar, panel: Screen) -> Agent:
    def show(ctx: ActionContext, text: str, options: list[Any] | None = None, shows: str | None = None,
             pictures: list[Any] | None = None) -> Done:
        panel.show(shows or text, [str(o) for o in options or []],
                   pictures=tuple(str(p) for p in pictures or ()))
        return Done()

    def clear(ctx: ActionContext) -> Done:
        panel.clear()
        return Done()

    def setup(runner: AgentRunner) -> None:
        require(panel, Screen, role="panel", needed_by="the Panel agent shows the question on it")

    return Agent("panel", grammar, {"show": show, "clear": clear}, listens=("panel",),
                 devices={"panel": panel}, setup=setup)


def make_tablet(grammar: Grammar, tablet: Screen) -> Agent:
    def offer(ctx: ActionContext, options: list[Any], text: str = "") -> Done:
        tablet.show(str(text or ""), [str(o) for o in options])
        return Done()

    def canvas(ctx: ActionContext, text: str) -> Done:
        tablet.show(text, (), canvas=True)
        return Done()

    def clear(ctx: ActionContext) -> Done:
        tablet.clear()
        return Done()

    def setup(runner: AgentRunner) -> None:
        require(tablet, Screen, role="tablet", needed_by="the Tablet agent offers the options on it")

    return Agent("tablet", grammar, {"offer": offer, "canvas": canvas, "clear": clear}, listens=("tablet",),
                 devices={"tablet": tablet}, setup=setup)
