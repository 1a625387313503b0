"""The ontology file: loading, errors, and discovery via pyproject.toml."""

from __future__ import annotations

from pathlib import Path

import pytest

from clarc.dsr import Ontology, find_ontology
from clarc.dsr.errors import OntologyFileError


def test_project_ontology_declares_the_clarc_vocabulary(ontology):
    for t in ("world", "robot", "person", "status", "test", "test_part", "item", "option",
              "clinician"):
        assert t in ontology.types
    groups = {g.name: g.labels for g in ontology.exclusive}
    assert groups["activity"] == {"is", "is_not", "finish"}
    assert groups["answer"] == {"waiting", "got", "none"}


@pytest.mark.parametrize("text, line, message", [
    ("types: {}\n", 1, "ontology: 1"),
    ("ontology: 1\ntypes:\n  a: {atrs: {x: str}}\n", 3, "did you mean 'attrs'"),
    ("ontology: 1\ntypes:\n  a: {attrs: {x: string}}\n", 3, "unknown type 'string'"),
    ("ontology: 1\ntypes: {a: {}}\nlabels:\n  l: {between: [[a, b]]}\n", 4, "unknown type 'b'"),
    ("ontology: 1\ntypes: {a: {}}\nlabels: {l: {}}\nexclusive:\n  - {labels: [l, m]}\n", 5,
     "undeclared label 'm'"),
    # values of the wrong shape: each was a TypeError (unhashable PosList) before
    ("ontology: 1\ntypes: {robot: {}, status: {}}\nlabels:\n  is: {between: [[[robot], status]]}\n",
     4, "a type name is a string, not ['robot']"),
    ("ontology: 1\ntypes:\n  a: {attrs: {x: [str]}}\n", 3, "unknown type ['str']"),
    ("ontology: 1\ntypes: {a: {}}\nlabels: {l: {}, m: {}}\nexclusive:\n  - {labels: [l, [m]]}\n", 5,
     "undeclared label ['m']"),
    ("ontology: 1\ntypes: {a: {}}\nlabels: {l: {}, m: {}}\nexclusive:\n"
     "  - {labels: [l, m], between: [a, {x: 1}]}\n", 5, "a type name is a string"),
])
def test_malformed_ontology(tmp_path, text, line, message):
    p = tmp_path / "o.yaml"
    p.write_text(text)
    with pytest.raises(OntologyFileError) as e:
        Ontology.load(p)
    assert message in str(e.value) and e.value.line == line


def test_find_ontology_walks_up_like_ruff(tmp_path: Path):
    (tmp_path / "pyproject.toml").write_text('[tool.clarc]\nontology = "rules/o.yaml"\n')
    deep = tmp_path / "grammars" / "tests"
    deep.mkdir(parents=True)
    f = deep / "x.yaml"
    f.write_text("")
    assert find_ontology(f) == tmp_path / "rules" / "o.yaml"
    (deep / "pyproject.toml").write_text("[project]\nname = 'x'\n")  # no [tool.clarc]: keep walking
    assert find_ontology(f) == tmp_path / "rules" / "o.yaml"
    other = tmp_path.parent / f"{tmp_path.name}-elsewhere"
    other.mkdir()
    assert find_ontology(other) is None  # no [tool.clarc] above it: generic
