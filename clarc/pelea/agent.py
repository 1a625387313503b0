"""PELEA as an agent of the runtime: its grammar and the actions it carries out.

PELEA never commands another agent. Its grammar (``grammars/pelea.yaml``,
HighToLow) turns each plan step into DSR edits; three of its rules call an
action of PELEA's own, handled here: ``store`` (save the results),
``notify`` (tell the clinician), ``call`` (ask for the clinician) and
``score`` (an open answer's score, :mod:`clarc.pelea.scoring`). The
session engine gives its own implementations; the defaults below work on
the DSR alone.
"""

from __future__ import annotations

from typing import Any, Callable

from clarc.agents.runtime import Agent, AgentRunner, Done, Outcome
from clarc.dsr.graph import DSRGraph
from clarc.grammar.model import Grammar
from clarc.pelea.observed import score_seen
from clarc.pelea.scoring import score_open

Store = Callable[[DSRGraph, str], int]
"""``store(graph, test) -> total``: the ``store`` action."""
Notify = Callable[[DSRGraph, str], str]
"""``notify(graph, test) -> message``: the ``notify`` action."""
Call = Callable[[DSRGraph, str], str]
"""``call(graph, reason) -> message``: the ``call`` action."""


def pelea_agent(grammar: Grammar, store: Store, notify: Notify, call: Call,
                setup: Callable[[AgentRunner], None]) -> Agent:
    """The ``pelea`` agent: ``grammar`` with the handlers of its actions."""
    def store_action(ctx: Any, test: Any) -> Outcome:
        return Done(result=int(store(ctx.graph, _name(test))))

    def notify_action(ctx: Any, test: Any) -> Outcome:
        return Done(result=str(notify(ctx.graph, _name(test))))

    def call_action(ctx: Any, reason: str) -> Outcome:
        return Done(result=str(call(ctx.graph, reason)))

    def score_action(ctx: Any, item: Any, heard: Any) -> Outcome:
        attrs = ctx.graph.get_node(_name(item)).attrs
        if attrs.get("observe"):  # what the robot saw the patient do
            return Done(result=score_seen(str(attrs["observe"]), heard))
        said = heard if isinstance(heard, list) else []
        return Done(result=score_open(str(attrs.get("rule")), list(attrs.get("targets") or []), said))

    return Agent("pelea", grammar, {"store": store_action, "notify": notify_action, "call": call_action,
                                    "score": score_action}, setup=setup)


def default_total(g: DSRGraph, test: str) -> int:
    """The ``store`` action by default: the total of the answered items."""
    items = (g.nodes[e.dst] for e in g.get_edges(test, label="has"))
    return sum(int(n.attrs.get("score") or 0) for n in items
               if n.type == "item" and n.attrs.get("status") == "answered")


def default_message(g: DSRGraph, test: str) -> str:
    """The test's notify sentence with its {total} and {max_total} filled in."""
    attrs = g.nodes[test].attrs
    text = str(attrs.get("notify_text") or "The results of the test are ready for validation.")
    for key in ("total", "max_total"):
        text = text.replace("{" + key + "}", str(attrs.get(key) if attrs.get(key) is not None else ""))
    return text


def default_call(g: DSRGraph, reason: str) -> str:
    """The ``call`` action by default: the message alone."""
    return f"CLARC asks for the clinician: {reason}"


def _name(v: Any) -> str:
    return getattr(v, "name", v)
