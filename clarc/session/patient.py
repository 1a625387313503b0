"""The simulated patient: a scenario acted out through the robot's own devices.

The patient does what a person in front of CLARC would: when the robot
waits for an answer (``person -waiting-> answer`` appears in the DSR) it
answers the current item the scenario's way, by voice (through the
recogniser), by touching the chest panel, or by pressing the tablet, after
the scenario's delay; it stays silent, says something the recogniser does
not understand, or asks for help. An answer that comes later than the
robot waits is given during the next wait, as a slow patient would. Timed
events move the patient out of the camera's view and back, or make them fall
in front of the body tracker (and the clinician come and acknowledge the
robot's call). The patient never writes the DSR: the robot perceives it
through its devices.
"""

from __future__ import annotations

import random
from dataclasses import dataclass
from typing import Any, Callable

from clarc.dsr.changes import ChangeSet
from clarc.dsr.graph import DSRGraph
from clarc.session.scenario import Response, Scenario
from hal.capabilities import Drawable, Playable, Pressable, ScriptableRecognizer, Staged
from hal.drawing import sim_strokes
from hal.profile import Devices

#: The device a response's ``by`` acts on (voice goes through the recogniser).
SCREENS = {"touch": "panel", "tablet": "tablet"}
FALLEN_FOR = 3600.0  # a fallen patient stays down until the clinician comes
EYES_SHUT_FOR = 4.0  # seconds a patient keeps the eyes closed on reading "close your eyes"
STAGE_PHASES = {"take_right": ("taking_right", 2.5), "take_left": ("taking_left", 2.5),
                "fold": ("folding", 2.5), "floor": ("placing", 3.0)}
"""How the body tracker plays each stage of the three-stage command (phase, seconds)."""
BEST_SENTENCE = {"en": "The garden is full of flowers.", "es": "El jardín está lleno de flores.",
                 "fr": "Le jardin est plein de fleurs."}
# What a patient told to give the best or the worst answer does on an observed item.
OBSERVED_PICKS: dict[str, dict[str, dict[str, Any]]] = {
    "eyes": {"best": {"closes_eyes": True}, "worst": {"closes_eyes": False}},
    "command": {"best": {"does": ("take_right", "fold", "floor")}, "worst": {"does": ()}},
    "copying": {"best": {"draws": "pentagons"}, "worst": {"draws": "one_pentagon"}},
    "writing": {"best": {"writes": ""}, "worst": {"draws": "nothing"}},  # "": the language's sentence
}


@dataclass
class _Pending:
    item: str
    response: Response
    due: float | None = None  # set by the first wait that meets it
    delivered: bool = False  # the robot perceived it (an answer, a request, a silence)


class SimulatedPatient:
    """Acts a :class:`Scenario` on ``devices`` (``asr``, ``panel``, ``tablet``, ``camera``, ``body``).

    The patient speaks through a scripted recogniser, touches pressable screens,
    steps out of a staged camera's view and walks in front of a body tracker that
    plays a script; the devices report it all when it happens.

    Args:
        note: journals what the patient did (``{"kind": "patient", ...}``).
        scores: the scores of an item's options, in order (for ``answer: any/best/worst``).

    Raises:
        MissingCapability: a device the scenario needs cannot be acted on that way
            (the recogniser is not scripted, a screen it answers on cannot be
            pressed, the camera's scene cannot be set).
    """

    def __init__(self, scenario: Scenario, graph: DSRGraph, scheduler: Any, devices: Devices, *,
                 scores: Callable[[str], list[int]], note: Callable[[dict[str, Any]], None] | None = None,
                 says: Callable[[str], tuple[str, str] | None] = lambda item: None,
                 acknowledge: Callable[[], None] = lambda: None, seed: int = 1,
                 observed: Callable[[str], str | None] = lambda item: None, lang: str = "en") -> None:
        self.scenario = scenario
        self.g = graph
        self.sched = scheduler
        self.devices = devices
        self.scores = scores
        self.says = says  # an open item's right and wrong answers (None: the item has options)
        self.acknowledge = acknowledge  # the scenario's clinician acknowledges the robot's calls
        self.observed = observed  # an item the robot watches: its kind (eyes, command, copying, writing)
        self.lang = lang
        self.seed = seed
        self.fallen = False
        self.note = note or (lambda rec: None)
        self.asr, self.screens, self.camera = _acted_on(scenario, devices)
        self.rng = random.Random(seed)
        self.used: dict[str, int] = {}  # item -> responses of its chain used up
        self.pending: _Pending | None = None
        self.relative_until = -1.0
        self.who: dict[str, str] = {}  # item -> who gave the answer the robot heard
        self.lost = 0
        self._walked = False  # the Get Up & Go walk was started

    @staticmethod
    def check(scenario: Scenario, devices: Devices) -> None:
        """Refuse now, before a session starts, devices the scenario's patient cannot act on.

        Raises:
            MissingCapability: as the constructor would.
        """
        _acted_on(scenario, devices)

    def attach(self, since: float = 0.0) -> Callable[[], None]:
        """Start acting; a session resumed at ``since`` skips the events already over."""
        for ev in self.scenario.events:
            left = ev.at + ev.duration - since  # seconds of the event still to come
            if ev.at >= since:
                start, left = ev.at, ev.duration
            elif left > 0:
                start = since  # under way when the session stopped
            else:
                continue
            if ev.kind == "leaves_view" and self.camera is not None:
                camera = self.camera
                self.sched.at(start, lambda d=left, c=camera: self._leave(c, d))
            elif ev.kind == "relative_answers":
                self.sched.at(start, lambda d=left: self._relative(d))
            elif ev.kind == "falls" and ev.at >= since:
                self.sched.at(start, self._fall)
            elif ev.kind == "clinician_ack" and ev.at >= since:
                self.sched.at(start, self.acknowledge)  # as `clarc sessions ack` would
        return self.g.subscribe(self._changed)

    # ----------------------------------------------------------- the waits --

    def _changed(self, cs: ChangeSet) -> None:
        if not self._walked and "body" in self.devices and "test" in self.g \
                and self.g.get_node("test").attrs.get("walking") is True:
            self._walked = True  # "go!": the patient gets up and walks, as the scenario says
            self.sched.soon(self._walk)
        for d in cs.deltas:
            if d.kind != "edge" or d.new is None or d.old is not None or d.new.src != "person":
                continue
            if d.new.label == "waiting":
                # Now, before the robot's recogniser starts listening on this wait.
                self._waiting()
                return
            self._perceived(d.new.label)

    def _perceived(self, label: str) -> None:
        """The robot took in what the patient said: an answer, a request, or (for
        silence and words it could not match) the end of its wait."""
        p = self.pending
        if p is None or p.response.by != "voice" or p.delivered:
            return
        r = p.response
        if label in ("got", "wants") or (label == "none" and (r.silent or r.says is not None)):
            p.delivered = True
            self._delivered(p)

    def _current(self) -> str | None:
        for e in self.g.get_edges("test", label="current"):
            return e.dst
        return None

    def _waiting(self) -> None:
        if self.g.get_edge("person", "answer", "waiting") is None or self.fallen:
            return
        item = self._current()
        if item is None:
            return
        now = self.sched.now()
        p = self.pending
        if p is not None and (p.item != item or p.delivered):
            self.pending = p = None
        if p is None:
            p = self.pending = self._next(item)
            if p is None:
                return  # the chain is used up: the patient has nothing more to say
        if p.due is None:
            p.due = now + p.response.after
        r = p.response
        if r.observed is not None or (r.silent and self.observed(item) is not None):
            self.sched.at(max(p.due, now), lambda: self._act(p))
        elif r.by == "voice":
            self.asr.clear()
            self.asr.script([_asr_response(r, max(0.0, p.due - now))])
        else:
            self.sched.at(max(p.due, now), lambda: self._press(p))

    def recall(self, records: list[dict[str, Any]]) -> None:
        """A resumed session: what the patient already gave is not given again,
        and who gave the answers heard before is remembered."""
        self.used = {}
        for rec in records:
            if rec.get("kind") == "patient" and rec.get("event") == "delivered" and rec.get("item"):
                self.used[rec["item"]] = self.used.get(rec["item"], 0) + 1
        self.who.update(answered_by(records))

    def _delivered(self, p: _Pending) -> None:
        r = p.response
        rec: dict[str, Any] = {"kind": "patient", "event": "delivered", "item": p.item, "detail": str(r)}
        if not r.silent and (r.answer is not None or r.observed is not None
                             or (r.says is not None and self.says(p.item) is not None)):
            rec["who"] = r.who  # the journal alone tells who answered (a rebuild, a resume)
        self.note(rec)

    def _next(self, item: str) -> _Pending | None:
        chain = self.scenario.responses(item)
        n = self.used.get(item, 0)
        if n >= len(chain):
            if chain and (chain[-1].silent or self.observed(item) is not None):
                n = len(chain) - 1  # silent stays silent; asked again, a patient does it again
            else:
                return None
        self.used[item] = n + 1
        r = chain[n]
        spoken = self.says(item)
        kind = self.observed(item)
        if kind is not None and not r.silent and r.observed is None:
            # An item the robot watches: the patient does it, the best or the worst way.
            pick = r.answer if r.answer in ("best", "worst") else self.rng.choice(("best", "worst"))
            act = dict(OBSERVED_PICKS[kind][str(pick)])
            if act.get("writes") == "":
                act["writes"] = BEST_SENTENCE.get(self.lang, BEST_SENTENCE["en"])
            r = Response(**{**r.__dict__, "answer": None, "by": "voice", **act})
        elif spoken is not None and not r.silent and r.says is None and r.command is None:
            # An open question: nothing to pick or touch; the patient says the answer.
            right, wrong = spoken
            pick = r.answer if r.answer in ("best", "worst") else \
                self.rng.choice(("best", "worst")) if r.answer == "any" else "best"
            r = Response(**{**r.__dict__, "answer": None, "by": "voice",
                            "says": right if pick == "best" else wrong})
        elif r.answer in ("any", "best", "worst"):
            scores = self.scores(item)
            pick = {"any": lambda: self.rng.randint(1, len(scores)),
                    "best": lambda: 1 + scores.index(max(scores)),
                    "worst": lambda: 1 + scores.index(min(scores))}[str(r.answer)]
            r = Response(**{**r.__dict__, "answer": pick()})
        if self.sched.now() < self.relative_until and r.who == "patient":
            r = Response(**{**r.__dict__, "who": "relative"})
        self._log(item, f"will give: {r}")
        if not r.silent and (r.answer is not None or r.observed is not None
                             or (spoken is not None and r.says is not None)):
            self.who[item] = r.who
        return _Pending(item, r)

    def _act(self, p: _Pending) -> None:
        """Do what the robot watches: close the eyes, the three-stage command, draw or write."""
        if self.pending is not p or self.fallen:
            return
        if self.g.get_edge("person", "answer", "waiting") is None or self._current() != p.item:
            return  # the robot is not watching now: done at its next wait
        r = p.response
        self.pending = None
        if r.silent:
            self._log(p.item, "does nothing")
            return
        if r.closes_eyes is not None:
            if r.closes_eyes:
                camera = self.devices.require("camera", Staged, "the simulated patient closes the eyes")
                camera.set_scene(eyes_closed=True)
                self.sched.after(EYES_SHUT_FOR, lambda: camera.set_scene(eyes_closed=False))
        elif r.does is not None:
            body = self.devices.require("body", Playable, "the simulated patient's hands do the command")
            body.play([("sitting", 1.0)] + [STAGE_PHASES[s] for s in r.does] + [("sitting", FALLEN_FOR)])
        else:
            tablet = self.devices.require("tablet", Drawable, "the simulated patient draws on the tablet")
            kind = "text" if r.writes is not None else str(r.draws)
            tablet.draw(sim_strokes(kind, seed=self.seed, text=r.writes or ""))
        self._delivered(p)  # journalled as what the patient did

    def _press(self, p: _Pending) -> None:
        if self.pending is not p:
            return
        if self.g.get_edge("person", "answer", "waiting") is None or self._current() != p.item:
            return  # the robot is not listening now: try again at its next wait
        self.screens[p.response.by].press(int(p.response.answer))  # type: ignore[arg-type]
        self._log(p.item, f"pressed {p.response.answer} on the {SCREENS[p.response.by]}")
        self._delivered(p)
        self.pending = None

    def _walk(self) -> None:
        body = self.devices.require("body", Playable, "the simulated patient walks the Get Up & Go")
        script = list(self.scenario.walk) + [("sitting", 1.0)]
        body.play(script, sway=self.scenario.sway)
        self._log(None, "gets up and walks: " + ", ".join(f"{p} {t:.1f} s" for p, t in self.scenario.walk))

    # --------------------------------------------------------------- events --

    def _leave(self, camera: Staged, seconds: float) -> None:
        camera.set_scene(person_visible=False)
        self.lost += 1
        self._log(self._current(), f"leaves the camera's view for {seconds:g} s")
        self.sched.after(seconds, lambda: self._back(camera))

    def _back(self, camera: Staged) -> None:
        camera.set_scene(person_visible=True)
        self._log(self._current(), "is back in front of the robot")

    def _fall(self) -> None:
        body = self.devices.require("body", Playable, "the simulated patient falls in front of the body tracker")
        body.play([("fallen", FALLEN_FOR)])
        self.fallen = True
        self.asr.clear()  # on the floor, the patient answers nothing
        self._log(self._current(), "falls to the floor")

    def clinician_comes(self) -> None:
        """The clinician has acknowledged the robot's call and come: a patient who had fallen is
        helped back to the chair."""
        if self.fallen:
            self.devices.require("body", Playable, "the patient gets up").play([("sitting", FALLEN_FOR)])
            self.fallen = False
            item = self._current()
            if item is not None:  # the question in hand is asked again: answered as the scenario says
                self.used.pop(item, None)
                self.pending = None
        self._log(self._current(), "the clinician comes")

    def _relative(self, seconds: float) -> None:
        self.relative_until = self.sched.now() + seconds
        self._log(self._current(), f"a relative answers for {seconds:g} s")

    def _log(self, item: str | None, detail: str) -> None:
        self.note({"kind": "patient", "event": "act", "item": item, "detail": detail})


def _acted_on(scenario: Scenario, devices: Devices
              ) -> tuple[ScriptableRecognizer, dict[str, Pressable], Staged | None]:
    """The devices the scenario's patient acts on, as what it does with them: the scripted
    recogniser, the screens it answers on (by ``by``), the camera it steps out of (if it does).
    The body tracker is asked for when the walk starts (only a timed test has one)."""
    asr = devices.require("asr", ScriptableRecognizer,
                          "the simulated patient needs a scripted recogniser")
    used = {r.by for chain in (scenario.default, *scenario.items.values()) for r in chain}
    screens: dict[str, Pressable] = {
        by: devices.require(role, Pressable, f"the scenario's patient answers by {by} on it")
        for by, role in SCREENS.items() if by in used}
    if any(ev.kind == "falls" for ev in scenario.events):
        devices.require("body", Playable, "the scenario's patient falls in front of the body tracker")
    camera = None
    if any(ev.kind == "leaves_view" for ev in scenario.events):
        camera = devices.require("camera", Staged, "the scenario's patient leaves the camera's view")
    return asr, screens, camera


def answered_by(records: list[dict[str, Any]]) -> dict[str, str]:
    """Who gave each item's answer (``patient`` or ``relative``), from the journal's records."""
    out: dict[str, str] = {}
    for rec in records:
        if rec.get("kind") == "patient" and rec.get("event") == "delivered" \
                and isinstance(rec.get("item"), str) and isinstance(rec.get("who"), str):
            out[rec["item"]] = rec["who"]
    return out


def _asr_response(r: Response, after: float) -> dict[str, Any]:
    out: dict[str, Any] = {"after": round(after, 3), "confidence": r.confidence}
    if r.silent:
        return {"silent": True}
    if r.says is not None:
        out["says"] = r.says
    elif r.command is not None:
        out["command"] = r.command
    else:
        out["answer"] = r.answer
    return out
