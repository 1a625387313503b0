"""Whole sessions heard for real: the simulated patient says the answers with
espeak-ng in noise at 20 dB SNR and the robot hears them with pocketsphinx
(the ``hearing`` profile), the same code path a microphone would use.

Every English scenario of the library ends as its file expects heard this
way, as it does with the scripted recogniser (tests/session/test_scenarios.py);
the noise is seeded, so each run hears the same. About 100 s on 2 cores,
most of it the MMSE's year and serial sevens.
"""

from __future__ import annotations

import json
import shutil
from datetime import datetime, timezone

import pytest

from clarc.session.engine import SessionConfig, SessionEngine
from clarc.session.scenario import SCENARIOS, load_scenario
from tests.session.test_scenarios import subset

HEARD_ON = datetime(2026, 12, 17, 10, 0, tzinfo=timezone.utc)
ENGLISH = [f for f in sorted(SCENARIOS.glob("*.yaml")) if load_scenario(f).lang == "en"]


def needs_voice_and_ear() -> None:
    pytest.importorskip("pocketsphinx", reason="pocketsphinx is not installed")
    if shutil.which("espeak-ng") is None:
        pytest.skip("espeak-ng is not installed (apt install espeak-ng)")


def test_the_cooperative_barthel_session_scores_the_same_when_heard_for_real(tmp_path) -> None:
    needs_voice_and_ear()
    scenario = load_scenario("cooperative")
    heard = SessionEngine(SessionConfig(scenario=scenario, out=tmp_path / "heard", db=None,
                                        hal="hearing")).run().results
    scripted = SessionEngine(SessionConfig(scenario=scenario, out=tmp_path / "scripted", db=None)).run().results
    assert heard["status"] == "done" and heard["total"] == 95
    assert heard["items"] == scripted["items"]


def test_the_library_has_english_scenarios_of_every_protocol() -> None:
    protocols = {load_scenario(f).protocol for f in ENGLISH}
    assert len(ENGLISH) >= 15 and {"barthel", "mmse", "get_up_and_go"} <= protocols


@pytest.mark.slow
@pytest.mark.parametrize("path", ENGLISH, ids=[f.stem for f in ENGLISH])
def test_every_english_scenario_ends_as_expected_when_heard_for_real(path, tmp_path) -> None:
    needs_voice_and_ear()
    scenario = load_scenario(path)
    engine = SessionEngine(SessionConfig(scenario=scenario, out=tmp_path / "heard", db=None, hal="hearing"))
    # The day the answers were checked: the date, weekday and year are spoken answers, and
    # another day's words shift every later utterance against the seeded noise.
    engine.started_wall = HEARD_ON
    res = engine.run().results
    assert subset(scenario.expect, res) == [], json.dumps(res["items"], indent=1)
