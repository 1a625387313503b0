"""Shared fixtures: the project's ontology and example snapshots."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import settings

# CI runs the property tests on derandomised examples (the same every run), so
# a submission is judged on what was run before it; local runs keep exploring.
settings.register_profile("ci", derandomize=True, database=None)
if os.environ.get("CI"):
    settings.load_profile("ci")

from clarc.dsr import DSRGraph, Ontology

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"


@pytest.fixture(scope="session", autouse=True)
def _private_tts_cache(tmp_path_factory: pytest.TempPathFactory):
    """The voice's audio cache in a folder of the test run's, never the user's
    (one for the whole run: sessions repeat their sentences, so it saves time too)."""
    mp = pytest.MonkeyPatch()
    mp.setenv("CLARC_TTS_CACHE", str(tmp_path_factory.mktemp("tts-cache")))
    yield
    mp.undo()


@pytest.fixture(scope="session")
def ontology() -> Ontology:
    return Ontology.load(ROOT / "rules" / "ontology.yaml")


@pytest.fixture
def clarc_graph(ontology: Ontology) -> DSRGraph:
    """A small CLARC scene checked against the project's ontology."""
    g = DSRGraph(agent="test", ontology=ontology)
    with g.transaction():
        g.insert_node("world", "world")
        g.insert_node("robot", "robot", battery=0.8)
        g.insert_node("person", "person")
        g.insert_node("speaking", "status")
        g.insert_or_assign_edge("world", "robot", "RT", translation=[0, 0, 0])
        g.insert_or_assign_edge("world", "person", "RT", translation=[1.2, 0, 0])
        g.insert_or_assign_edge("robot", "speaking", "is_not")
    return g

pytest_plugins = ["pytester"]
