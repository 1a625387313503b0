"""The lint tests' project: the real ontology, the example snapshots, an empty grammars/."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HEAD = '[tool.clarc]\nontology = "rules/ontology.yaml"\n'


@pytest.fixture
def project(tmp_path: Path) -> Path:
    """A project with the real ontology and the example snapshots (labels they hold)."""
    (tmp_path / "rules").mkdir()
    shutil.copy(ROOT / "rules" / "ontology.yaml", tmp_path / "rules" / "ontology.yaml")
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    (tmp_path / "grammars").mkdir()
    (tmp_path / "pyproject.toml").write_text(HEAD)
    return tmp_path
