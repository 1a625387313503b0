"""The DSR a session starts from: Room 1, CLARC, its devices, the patient, the test.

The protocol's content goes into the DSR already worded in the session's
language (each item's question, the sentence reading its options, the
help text; the greeting, the introduction, ...), so PELEA's HighToLow
rules copy attributes and never build sentences.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

from clarc.dsr.graph import DSRGraph
from clarc.dsr.ontology import Ontology
from clarc.session.protocol.model import REVIEWED
from clarc.session.states import ItemStatus

STATUSES = ("speaking", "answer", "help", "recording", "moving")
DEVICES = ("panel", "tablet", "camera", "base")
# test attribute <- protocol phrase
PHRASES = {"greeting": "greeting", "intro": "intro", "call_back": "call_back",
           "goodbye_text": "goodbye", "notify_text": "notify",
           "instructions": "instructions", "start_text": "start"}  # the last two: timed tests


def build_world(ontology: Ontology | str | None, *, protocol: str, lang: str, items: Sequence[Any],
                phrases: Mapping[str, str], patient: Mapping[str, Any], kind: str = "questionnaire",
                clinician: Mapping[str, Any] | None = None, clock: Any = None,
                person_distance: float = 1.2) -> DSRGraph:
    """A fresh DSR for one test.

    Args:
        items: the protocol's items in order, each with ``id``, ``order``,
            ``text``, ``repeat``, ``describe`` and ``options`` (each with
            ``index``, ``text``, ``score``). The robot asks an item with its
            question and its options read out (``prompt``), as CLARC did; an open
            question (an item with a ``check``) with its question only.
        phrases: greeting, intro, call_back, goodbye, notify, in ``lang``.
        patient: ``id`` and ``name``.
    """
    g = DSRGraph(agent="session", ontology=ontology, **({"clock": clock} if clock is not None else {}))
    clinician = dict(clinician or {"id": "C001", "name": "the clinician"})
    with g.transaction():
        g.insert_node("world", "world")
        g.insert_node("room1", "room", {"name": "Room 1"})
        g.insert_node("robot", "robot", {"name": "CLARC", "lang": lang, "state": "ready"})
        g.insert_node("person", "person", {"name": str(patient.get("name", "")),
                                           "id": str(patient.get("id", "")), "role": "patient",
                                           "visible": True, "distance": person_distance})
        g.insert_node("clinician", "clinician", {"name": str(clinician.get("name", "")),
                                                 "id": str(clinician.get("id", ""))})
        g.insert_or_assign_edge("world", "room1", "RT", translation=[0.0, 0.0, 0.0], rotation=[0.0, 0.0, 0.0])
        g.insert_or_assign_edge("room1", "robot", "RT", translation=[1.0, 1.0, 0.0], rotation=[0.0, 0.0, 0.0])
        g.insert_or_assign_edge("world", "person", "RT", translation=[1.0 + person_distance, 1.0, 0.0],
                                rotation=[0.0, 0.0, 3.1416])
        for who in ("robot", "person", "clinician"):
            g.insert_or_assign_edge(who, "room1", "in")
        for s in STATUSES:
            g.insert_node(s, "status", kind=s)
            if s in ("speaking", "recording", "moving"):
                g.insert_or_assign_edge("robot", s, "is_not")
        for d in DEVICES:
            g.insert_node(d, "device", kind=d, state="ready")
            g.insert_or_assign_edge("robot", d, "uses")
        g.insert_or_assign_edge("robot", "person", "is_with")
        test_attrs = {k: str(phrases.get(v, "")) for k, v in PHRASES.items()}
        timed = {"instructed": False, "walking": False, "walked": False} if kind == "timed" else {}
        g.insert_node("test", "test", protocol=protocol, lang=lang, state="running", greeted=False,
                      introduced=False, goodbye=False, stored=False, notified=False, kind=kind,
                      max_total=sum(_max_score(it) for it in items), **timed,
                      **test_attrs)
        g.insert_node("part", "test_part", text="", kind="idle", spoken="", failed="", observe="",
                      shows="", pictures=[])
        g.insert_or_assign_edge("test", "part", "is_in", text="", kind="idle", item="", options=[])
        g.insert_or_assign_edge("person", "test", "performs")
        g.insert_or_assign_edge("clinician", "test", "supervises")
        for it in items:
            opened = getattr(it, "open", None)
            # An open question (what day is it? repeat these words) is asked alone, and
            # asked again alone: what the recogniser hears is scored (clarc.pelea.scoring).
            heard = {"open": True, "hears": list(opened.hears), "rule": opened.rule,
                     "targets": list(opened.targets)} if opened is not None else {"open": False, "hears": []}
            g.insert_node(it.id, "item", id=it.id, order=int(it.order), text=it.text,
                          # a check item (which city?) is asked without its answers read
                          # out: they come as a cue on the second try
                          prompt=it.text if getattr(it, "check", None) or opened else f"{it.text} {it.repeat}",
                          repeat=it.repeat,
                          describe=it.describe, options=[o.text for o in it.options],
                          # an item the clinician scores is not asked by the robot (PELEA sees it done)
                          status=(ItemStatus.PENDING_REVIEW if getattr(it, "review", None) else
                                  ItemStatus.PENDING).value,
                          tries=0, max_score=_max_score(it), **heard,
                          # watched, not heard (clarc.session.protocol.model.OBSERVED): what the
                          # panel shows meanwhile; a drawing the clinician scores (review)
                          observe=getattr(it, "observe", None) or "", shows=getattr(it, "shows", ""),
                          pictures=list(getattr(it, "pictures", ())),
                          review=getattr(it, "observe", None) in REVIEWED)
            g.insert_or_assign_edge("test", it.id, "has")
            for o in it.options:
                name = f"{it.id}_{o.index}"
                g.insert_node(name, "option", index=int(o.index), text=o.text, score=int(o.score))
                g.insert_or_assign_edge(it.id, name, "has")
    return g


def _max_score(item: Any) -> int:
    """An item's most points: its own (open and review items), else its best option's."""
    best = getattr(item, "max_score", None)
    return int(best) if best is not None else max(int(o.score) for o in item.options)
