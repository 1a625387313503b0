"""The data a session needs is the package's own, found wherever clarc is
installed, and a project's ``[tool.clarc]`` overrides it."""

from __future__ import annotations

import shutil

import pytest

from clarc.cli import main
from clarc.resources import FOLDERS, ResourceError, load_resources, package_dir
from clarc.session.protocol import list_protocols, load_protocol
from clarc.session.scenario import load_scenario


def test_the_package_ships_every_kind_of_data():
    for kind, wanted in [("protocols", "barthel.yaml"), ("scenarios", "cooperative.yaml"),
                         ("grammars", "pelea.yaml"), ("asp", "cga.lp"), ("profiles", "sim.yaml")]:
        assert (package_dir(kind) / wanted).is_file(), kind
    assert package_dir("ontology").is_file()


def test_outside_any_project_the_package_data_is_used(tmp_path):
    res = load_resources(tmp_path)
    assert res.project is None
    assert res.ontology == package_dir("ontology")
    assert all(res.folders(k) == (package_dir(k),) for k in FOLDERS)


def test_a_project_adds_protocols_and_scenarios_and_replaces_a_grammar(tmp_path):
    (tmp_path / "mine" / "protocols").mkdir(parents=True)
    (tmp_path / "mine" / "scenarios").mkdir()
    (tmp_path / "mine" / "grammars").mkdir()
    shutil.copy(package_dir("protocols") / "barthel.yaml", tmp_path / "mine" / "protocols" / "ward.yaml")
    (tmp_path / "mine" / "scenarios" / "night.yaml").write_text("scenario: night\nprotocol: ward\n")
    shutil.copy(package_dir("grammars") / "speech.yaml", tmp_path / "mine" / "grammars" / "speech.yaml")
    (tmp_path / "pyproject.toml").write_text(
        '[tool.clarc]\nprotocols = "mine/protocols"\nscenarios = "mine/scenarios"\ngrammars = "mine/grammars"\n')
    (tmp_path / "sub").mkdir()
    res = load_resources(tmp_path / "sub")  # found walking up, as ruff finds its configuration
    assert res.project == tmp_path / "pyproject.toml"
    assert {"ward", "barthel"} <= set(list_protocols(res.folders("protocols")))
    assert load_protocol("ward", res.folders("protocols")).file.endswith("mine/protocols/ward.yaml")
    assert load_scenario("night", res.folders("scenarios")).name == "night"
    assert load_scenario("cooperative", res.folders("scenarios")).name  # the package's, still
    assert res.find("grammars", "speech.yaml") == (tmp_path / "mine" / "grammars" / "speech.yaml").resolve()
    assert res.find("grammars", "pelea.yaml") == package_dir("grammars") / "pelea.yaml"


@pytest.mark.parametrize("table, message", [
    ('protocols = "nowhere"', "[tool.clarc] protocols 'nowhere': no such folder"),
    ('ontology = "missing.yaml"', "[tool.clarc] ontology 'missing.yaml': no such file"),
    ("grammars = 3", "[tool.clarc] grammars must be a path"),
])
def test_a_wrong_setting_is_one_clear_message_naming_the_file(tmp_path, capsys, monkeypatch, table, message):
    (tmp_path / "pyproject.toml").write_text(f"[tool.clarc]\n{table}\n")
    with pytest.raises(ResourceError, match="no such|must be"):
        load_resources(tmp_path)
    monkeypatch.chdir(tmp_path)
    assert main(["run", "--db", "none", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert message in err and str(tmp_path / "pyproject.toml") in err and "Traceback" not in err


def test_a_project_that_names_no_ontology_is_checked_against_clarcs_own(tmp_path):
    from clarc.resources import package_dir, project_ontology
    assert project_ontology(tmp_path) is None  # no project: no ontology to check against
    (tmp_path / "pyproject.toml").write_text("[tool.clarc]\n")
    assert project_ontology(tmp_path / "g.yaml") == package_dir("ontology")
    (tmp_path / "mine.yaml").write_text("ontology: 1\ntypes: {}\nlabels: {}\n")
    (tmp_path / "pyproject.toml").write_text('[tool.clarc]\nontology = "mine.yaml"\n')
    assert project_ontology(tmp_path / "g.yaml") == (tmp_path / "mine.yaml").resolve()
