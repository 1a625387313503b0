"""What each agent can do and hear: its actions and HAL events, with typed arguments.

The linter checks grammars against this catalog (unknown action or event,
wrong or missing arguments). Every agent also has the grammar-only actions
(:data:`GRAMMAR_ONLY`, run by :mod:`clarc.agents.actions`); a declared agent
without a module has only those (:func:`catalog_for`); one with a module of
its own is checked for its name only. Argument types are those of the ontology (``str``, ``int``,
``float``, ``number``, ``bool``, ``list``, ``any``); an argument whose name
ends in ``?`` is optional.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Signature:
    name: str
    args: dict[str, str] = field(default_factory=dict)
    description: str = ""

    def required(self) -> set[str]:
        return {a for a in self.args if not a.endswith("?")}

    def accepted(self) -> dict[str, str]:
        return {a.rstrip("?"): t for a, t in self.args.items()}


@dataclass(frozen=True)
class AgentCatalog:
    agent: str
    actions: dict[str, Signature]
    events: dict[str, Signature]


def _sigs(*sigs: Signature) -> dict[str, Signature]:
    return {s.name: s for s in sigs}


GRAMMAR_ONLY: dict[str, Signature] = _sigs(
    Signature("call_clinician", {"reason": "str"},
              "call the clinician (an urgent message that the store and the report keep)"),
    Signature("note", {"text": "str"}, "write a note into the session's journal"),
    Signature("wait", {"seconds": "number"}, "do nothing for some seconds"),
)
"""The actions every agent has without Python."""


CATALOG: dict[str, AgentCatalog] = {
    "speech": AgentCatalog(
        "speech",
        actions=_sigs(Signature("say", {"text": "str", "lang?": "str"},
                                "speak a sentence (TTS); ends when it has been said"),
                      Signature("listen", {"options?": "list", "hears?": "list"},
                                "recognise the answer with the question's grammar (ASR): its "
                                "options, or for an open question the phrases it hears")),
        events=_sigs(Signature("answer", {"value": "any", "confidence?": "float", "by?": "str"},
                               "the recogniser heard one of the question's options"),
                     Signature("command", {"name": "str"}, "help, repeat, or I don't know"),
                     Signature("unrecognised", {"text?": "str"}, "speech that matched no option"),
                     Signature("silence", {}, "the recogniser heard nothing")),
    ),
    "panel": AgentCatalog(
        "panel",
        actions=_sigs(Signature("show", {"text": "str", "options?": "list", "shows?": "str", "pictures?": "list"},
                                "show a question and its options on the chest screen (or the text an "
                                "observed item shows, and pictures: hal.pictures)"),
                      Signature("clear", {}, "clear the chest screen")),
        events=_sigs(Signature("touched", {"option": "int"}, "an option was touched (1-based)")),
    ),
    "tablet": AgentCatalog(
        "tablet",
        actions=_sigs(Signature("offer", {"options": "list", "text?": "str"}, "light up the answer buttons, under the question"),
                      Signature("canvas", {"text": "str"}, "a blank page to draw or write on, and a Done button"),
                      Signature("clear", {}, "switch the buttons off")),
        events=_sigs(Signature("touched", {"option": "int"}, "a button was pressed (1-based)"),
                     Signature("drawn", {"strokes": "list"},
                               "the patient drew on the page and touched Done (strokes: lists of [x, y])")),
    ),
    "person": AgentCatalog(
        "person",
        actions={},
        events=_sigs(Signature("person_seen", {"distance": "float", "bearing?": "float"},
                               "vision sees the patient"),
                     Signature("person_lost", {}, "vision lost the patient"),
                     Signature("eyes", {"closed": "bool"}, "vision judged the patient's eyes closed or open")),
    ),
    "recorder": AgentCatalog(
        "recorder",
        actions=_sigs(Signature("start_recording", {"test": "any"}, "start filming the session"),
                      Signature("stop_recording", {}, "stop filming and close the video")),
        events={},
    ),
    "cognidrive": AgentCatalog(
        "cognidrive",
        actions=_sigs(Signature("drive", {"place": "any"},
                                "drive the base to a place's pose; ends on arrival")),
        events=_sigs(Signature("arrived", {"x": "float", "y": "float", "theta": "float"}),
                     Signature("blocked", {}, "an obstacle stopped the base")),
    ),
    "hmc": AgentCatalog(
        "hmc",
        actions={},
        events=_sigs(Signature("phase", {"name": "str"}, "a phase of the Get Up & Go test began"),
                     Signature("command_seen", {"stages": "list"},
                               "the stages of the three-stage command the tracker saw (take_right, "
                               "take_left, fold, floor), in order")),
    ),
    "safety": AgentCatalog("safety", actions={}, events={}),  # grammar only: the DSR and call_clinician
    "pelea": AgentCatalog(
        "pelea",
        actions=_sigs(Signature("store", {"test": "any"},
                                "store the test's results in the CGAmed store; returns the total"),
                      Signature("notify", {"test": "any"},
                                "send the clinician the message that results wait; returns it"),
                      Signature("call", {"reason": "str"},
                                "call the clinician (an urgent message); returns it"),
                      Signature("score", {"item": "any", "heard": "any"},
                                "score an open answer (the phrases heard) or what the robot saw an "
                                "observed item's patient do; returns the score")),
        events=_sigs(Signature("plan", {"action": "str", "item?": "any", "step?": "int"},
                               "the High Level Executive's next plan action")),
    ),
}
CATALOG = {name: AgentCatalog(name, {**GRAMMAR_ONLY, **c.actions}, c.events) for name, c in CATALOG.items()}


ROLE_EVENTS = {"asr": CATALOG["speech"].events, "panel": CATALOG["panel"].events,
               "tablet": CATALOG["tablet"].events}
"""The events a device of each role reports to the agents that listen to it."""


def catalog_for(agent: str, module: str | None = None, declared: bool = False,
                needs: tuple[str, ...] = ()) -> AgentCatalog | None:
    """What lint checks an agent's calls against: CLARC's own agents' catalog; a
    declared agent without a module has only the grammar-only actions, and hears
    the events of the devices it ``needs``; one with a module of its own is not
    checked (None)."""
    if agent in CATALOG:
        return CATALOG[agent]
    if declared and module is None:
        events = {name: sig for role in needs for name, sig in ROLE_EVENTS.get(role, {}).items()}
        return AgentCatalog(agent, dict(GRAMMAR_ONLY), events)
    return None
