"""A session on the wall clock (--realtime): the same engine, real waiting.

A one-question protocol with short sentences keeps it to seconds. Where
the machine has no sound device the voice speaks in silence, with the
durations of the real synthesis, and says so.
"""

from __future__ import annotations

import time
from pathlib import Path

from clarc.session.engine import SessionConfig, SessionEngine
from clarc.session.scenario import loads_scenario
from hal.clock import WallClock
from hal.profile import open_devices
from hal.tts import NO_SOUND

QUICK = Path(__file__).resolve().parents[1] / "data" / "protocols" / "quick.yaml"


def test_a_realtime_session_takes_its_robot_time_on_the_wall_clock(tmp_path):
    scenario = loads_scenario("scenario: rt\ndefault: {answer: 2, by: touch, after: 1s}\n")
    engine = SessionEngine(SessionConfig(protocol=str(QUICK), scenario=scenario, out=tmp_path / "out",
                                         db=tmp_path / "cga.db", realtime=True))
    t0 = time.monotonic()
    outcome = engine.run()
    wall = time.monotonic() - t0
    res = outcome.results
    assert res["status"] == "done", res.get("reason")
    assert res["items"]["walks"] == {"status": "answered", "option": 2, "score": 1, "by": "touch",
                                     "who": "patient", "tries": 1}
    assert res["band"] == "walks"
    # Robot time is wall time here (the session's own seconds, without start-up).
    assert 0.5 * wall < res["duration_s"] <= wall + 0.5
    assert res["duration_s"] > 2.0  # sentences are said at their real length
    # Without an audio output the voice spoke silently, and the session says so.
    with open_devices("sim", WallClock()) as devices:
        silent = devices["tts"].sound_problem() is not None
    assert (f"tts: {NO_SOUND}" in outcome.notes) == silent, outcome.notes
