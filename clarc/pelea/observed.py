"""Scoring what the robot saw the patient do on an observed item (Folstein 1975).

An item with ``observe:`` is done, not said; the agent that watches it writes
what it saw as the answer (``person -got-> answer {value: ...}``) and PELEA's
``record_answer`` gives it to :func:`score_seen`:

* ``eyes`` -- the Person agent's verdict, ``"closed"`` or ``"open"``: 1 point
  when the patient closed their eyes on reading the panel;
* ``command`` -- the stages the HMC agent saw, in order
  (:func:`clarc.agents.motion.command_stages`): 1 point each for taking the
  paper in the right hand, folding it, putting it on the floor;
* ``copying`` -- the strokes drawn on the tablet: 1 point when both figures
  have five sides and they intersect in a four-sided figure
  (:func:`clarc.pelea.figures.score_strokes`);
* ``writing`` -- the strokes of the sentence: the clinician scores it (an
  empty page scores 0 here; PELEA keeps any other for review).

:func:`describe_seen` says the same in words, for the results and the report.

>>> score_seen("eyes", "closed"), score_seen("command", ["take_left", "fold", "floor"])
(1, 2)
>>> describe_seen("command", ["take_right", "fold"])
'took the paper in the right hand, folded it'
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from clarc.agents.motion import command_score
from clarc.pelea.figures import score_strokes

KINDS = ("eyes", "command", "copying", "writing")
CANVAS = (1280, 800)
"""The tablet's page, in pixels (hal.touch.SimTablet's size): the strokes' frame."""
_STAGES = {"take_right": "took the paper in the right hand", "take_left": "took the paper in the left hand",
           "fold": "folded it", "floor": "put it on the floor"}


def strokes_of(seen: Any) -> list[list[tuple[float, float]]]:
    """The strokes of a drawing answer (lists of ``[x, y]``), tolerant of anything else."""
    out = []
    for stroke in seen if isinstance(seen, list) else []:
        if isinstance(stroke, list):
            pts = [(float(p[0]), float(p[1])) for p in stroke
                   if isinstance(p, (list, tuple)) and len(p) == 2
                   and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in p)]
            if pts:
                out.append(pts)
    return out


def canvas_for(strokes: Sequence[Sequence[tuple[float, float]]]) -> tuple[int, int]:
    """The page the strokes fit on: the tablet's, or larger when a stroke goes beyond it."""
    xs = [p[0] for s in strokes for p in s] or [0.0]
    ys = [p[1] for s in strokes for p in s] or [0.0]
    return max(CANVAS[0], int(max(xs)) + 2), max(CANVAS[1], int(max(ys)) + 2)


def score_seen(kind: str, seen: Any) -> int:
    """The points of what was seen on an item observed as ``kind``.

    Raises:
        ValueError: ``kind`` is not one of :data:`KINDS`.
    """
    if kind == "eyes":
        return int(seen == "closed")
    if kind == "command":
        return command_score([str(s) for s in seen] if isinstance(seen, list) else [])
    if kind == "copying":
        strokes = strokes_of(seen)
        return score_strokes(strokes, canvas_for(strokes)).score if strokes else 0
    if kind == "writing":
        return 0  # an empty page; a written one waits for the clinician (PELEA's keep_for_review)
    raise ValueError(f"unknown observed item {kind!r} (known: {', '.join(KINDS)})")


def describe_seen(kind: str, seen: Any) -> str:
    """What the robot saw, in words a clinician reads in the report."""
    if kind == "eyes":
        return {"closed": "closed the eyes", "open": "did not close the eyes"}.get(str(seen), "not seen")
    if kind == "command":
        stages = [_STAGES[s] for s in seen if s in _STAGES] if isinstance(seen, list) else []
        return ", ".join(stages) if stages else "did none of the three stages"
    strokes = strokes_of(seen)
    if not strokes:
        return "left the page blank"
    if kind == "copying":
        return score_strokes(strokes, canvas_for(strokes)).reason
    return f"wrote on the tablet ({len(strokes)} strokes): the drawing is kept for review"
