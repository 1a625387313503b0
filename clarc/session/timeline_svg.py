"""The session's timeline as an inline SVG: lanes of bars, replans as dashed lines.

Drawn as SVG elements directly rather than with matplotlib (which the
project uses for `clarc show`): the report is written at the end of every
session, and matplotlib's import and SVG rendering cost about 0.8 s, a
third of a simulated session's wall time, for a drawing of rectangles and
labels. Every string is escaped; the picture scales with the page
(``viewBox``).
"""

from __future__ import annotations

from html import escape
from typing import Callable

from clarc.session.states import ItemStatus
from clarc.session.timeline import Span, Timeline

COLOURS = {ItemStatus.ANSWERED: "#4caf50", ItemStatus.SKIPPED: "#ff9800", ItemStatus.UNFINISHED: "#9e9e9e",
           "speaking": "#2196f3", "silence": "#e53935", "help": "#8e24aa", "wait": "#90caf9",
           "absent": "#616161", "replan": "#d81b60"}
LANES = ("Items", "Speaking", "Waiting", "Patient absent")
PHASE_COLOURS = {"sitting": "#cfd8dc", "standing_up": "#ffcc80", "walking_away": "#80cbc4",
                 "turning": "#ce93d8", "walking_back": "#4db6ac", "sitting_down": "#ffab91",
                 "standing": "#fff59d", "fallen": "#e53935", "absent": "#616161",
                 "pausing": "#ffee58",  # a stop mid-walk (the observational grade counts them)
                 # the three-stage command's hands (the cognitive screening)
                 "taking_right": "#a5d6a7", "taking_left": "#ef9a9a", "folding": "#81d4fa", "placing": "#b39ddb"}
LEGEND = (("answered", "answered"), ("skipped", "skipped"), ("unfinished", "unfinished"),
          ("speaking", "speaking"), ("wait", "waiting"), ("silence", "silence"), ("help", "help"),
          ("absent", "absent"), ("replan", "replan"))

WIDTH, LEFT, RIGHT, TOP, LANE_H, BAR_H = 1000, 110, 20, 26, 34, 22


def timeline_svg(tl: Timeline) -> str:
    """The lanes Items, Speaking, Waiting and Patient absent over session time (and Walk,
    the body tracker's phases, when there are any)."""
    end = max(tl.duration, 1.0)
    plot_w = WIDTH - LEFT - RIGHT
    lanes = LANES + (("Walk",) if tl.walk else ())
    axis_y = TOP + LANE_H * len(lanes)
    height = axis_y + 64

    def x(t: float) -> float:
        return LEFT + plot_w * max(0.0, min(t, end)) / end

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {WIDTH} {height}" '
           f'font-family="sans-serif" font-size="11" role="img" aria-label="session timeline">',
           '<defs><pattern id="hatch" width="6" height="6" patternUnits="userSpaceOnUse" '
           'patternTransform="rotate(45)"><rect width="6" height="6" fill="#ff9800"/>'
           '<line x1="0" y1="0" x2="0" y2="6" stroke="#fff" stroke-width="2"/></pattern></defs>']
    for i, lane in enumerate(lanes):
        y = TOP + LANE_H * i + LANE_H / 2
        out.append(f'<text x="{LEFT - 8}" y="{y + 4:.1f}" text-anchor="end">{escape(lane)}</text>')
    for tick in _ticks(end):
        tx = x(tick)
        out.append(f'<line x1="{tx:.1f}" y1="{TOP}" x2="{tx:.1f}" y2="{axis_y}" stroke="#eee"/>')
        out.append(f'<text x="{tx:.1f}" y="{axis_y + 14}" text-anchor="middle">'
                   f'{int(tick // 60):02d}:{int(tick % 60):02d}</text>')
    out.append(f'<rect x="{LEFT}" y="{TOP}" width="{plot_w}" height="{axis_y - TOP}" fill="none" '
               'stroke="#999"/>')
    out.append(f'<text x="{LEFT + plot_w / 2:.1f}" y="{axis_y + 30}" text-anchor="middle">'
               'session time (mm:ss)</text>')
    for span in tl.items:
        fill = "url(#hatch)" if span.outcome == ItemStatus.SKIPPED else COLOURS.get(span.outcome, "#9e9e9e")
        out.append(_bar(x(span.start), x(span.end), 0, fill, f"{span.item}: {span.outcome}"))
        mid = (x(span.start) + x(span.end)) / 2
        if x(span.end) - x(span.start) > 6 * len(span.item):
            out.append(f'<text x="{mid:.1f}" y="{_y(0) + 4:.1f}" text-anchor="middle">'
                       f'{escape(span.item)}</text>')
    out += [_span(s, 1, COLOURS["speaking"], x) for s in tl.speaking]
    out += [_span(s, 2, COLOURS.get(s.label, COLOURS["wait"]), x) for s in tl.waiting]
    out += [_span(s, 3, COLOURS["absent"], x) for s in tl.absent]
    for s in tl.walk:
        out.append(_span(s, 4, PHASE_COLOURS.get(s.label, "#bdbdbd"), x))
        if x(s.end) - x(s.start) > 5.5 * len(s.label):
            out.append(f'<text x="{(x(s.start) + x(s.end)) / 2:.1f}" y="{_y(4) + 4:.1f}" font-size="9" '
                       f'text-anchor="middle">{escape(s.label.replace("_", " "))}</text>')
    for r in tl.replans:
        rx = x(r.time)
        out.append(f'<line x1="{rx:.1f}" y1="{TOP - 4}" x2="{rx:.1f}" y2="{axis_y}" '
                   f'stroke="{COLOURS["replan"]}" stroke-dasharray="4 3"><title>replan at '
                   f'{int(r.time // 60):02d}:{r.time % 60:04.1f}: {escape(r.reason)}</title></line>')
        out.append(f'<text x="{rx + 2:.1f}" y="{TOP - 6}" font-size="8" fill="{COLOURS["replan"]}">'
                   'replan</text>')
    lx = LEFT
    for key, label in LEGEND:
        fill = "url(#hatch)" if key == ItemStatus.SKIPPED else COLOURS[key]
        out.append(f'<rect x="{lx}" y="{axis_y + 42}" width="12" height="10" fill="{fill}"/>'
                   f'<text x="{lx + 16}" y="{axis_y + 51}">{label}</text>')
        lx += 22 + 7 * len(label)
    out.append("</svg>")
    return "\n".join(out)


def _y(lane: int) -> float:
    return TOP + LANE_H * lane + LANE_H / 2


def _bar(x0: float, x1: float, lane: int, fill: str, title: str) -> str:
    y = _y(lane) - BAR_H / 2
    return (f'<rect x="{x0:.1f}" y="{y:.1f}" width="{max(x1 - x0, 1.0):.1f}" height="{BAR_H}" '
            f'fill="{fill}" stroke="#fff" stroke-width="0.5"><title>{escape(title)}</title></rect>')


def _span(s: Span, lane: int, fill: str, x: Callable[[float], float]) -> str:
    return _bar(x(s.start), x(s.end), lane, fill, s.label)


def _ticks(end: float) -> list[float]:
    """Round minute (or second) marks, six to twelve of them."""
    for step in (5, 10, 15, 30, 60, 120, 300, 600, 900, 1800, 3600):
        if end / step <= 12:
            return [i * step for i in range(int(end // step) + 1)]
    return [0.0, end]
