"""The Panel and Tablet agents' actions: show a question, offer its options, clear.

Touches come back from the device as ``touched(option=N)`` events, which the
grammars' ``on:`` rules turn into answers.
"""

from __future__ import annotations

from typing import Any

from clarc.agents.runtime import ActionContext, Agent, Done
from clarc.grammar.model import Grammar


def make_panel(grammar: Grammar, panel: Any) -> Agent:
    def show(ctx: ActionContext, text: str, options: list[Any] | None = None) -> Done:
        panel.show(text, [str(o) for o in options or []])
        return Done()

    def clear(ctx: ActionContext) -> Done:
        panel.clear()
        return Done()

    return Agent("panel", grammar, {"show": show, "clear": clear}, listens=("panel",),
                 devices={"panel": panel})


def make_tablet(grammar: Grammar, tablet: Any) -> Agent:
    def offer(ctx: ActionContext, options: list[Any]) -> Done:
        tablet.show("", [str(o) for o in options])
        return Done()

    def clear(ctx: ActionContext) -> Done:
        tablet.clear()
        return Done()

    return Agent("tablet", grammar, {"offer": offer, "clear": clear}, listens=("tablet",),
                 devices={"tablet": tablet})
