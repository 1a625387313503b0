"""A whole session heard for real: the simulated patient says the answers with
espeak-ng in noise at 20 dB SNR and the robot hears them with pocketsphinx
(the ``hearing`` profile), the same code path a microphone would use."""

from __future__ import annotations

import shutil

import pytest

from clarc.session.engine import SessionConfig, SessionEngine
from clarc.session.scenario import load_scenario


def test_the_cooperative_barthel_session_scores_the_same_when_heard_for_real(tmp_path) -> None:
    pytest.importorskip("pocketsphinx", reason="pocketsphinx is not installed")
    if shutil.which("espeak-ng") is None:
        pytest.skip("espeak-ng is not installed (apt install espeak-ng)")
    scenario = load_scenario("cooperative")
    heard = SessionEngine(SessionConfig(scenario=scenario, out=tmp_path / "heard", db=None,
                                        hal="hearing")).run().results
    scripted = SessionEngine(SessionConfig(scenario=scenario, out=tmp_path / "scripted", db=None)).run().results
    assert heard["status"] == "done" and heard["total"] == 95
    assert heard["items"] == scripted["items"]
