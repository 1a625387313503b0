"""Agents declared as data: where declarations come from, and every way one can be wrong.

Each broken declaration is one clear message naming the declaration's
file:line, raised before any session starts.
"""

from __future__ import annotations

import importlib.metadata
import sys
import textwrap
from pathlib import Path

import pytest

from clarc.agents import declared as declared_mod
from clarc.agents.declared import (AgentDeclarationError, declared, grammar_agent, read_profile,
                                   read_project, resolve)
from clarc.agents.robot import GRAMMARS, build_agents
from clarc.agents.runtime import Runtime
from clarc.agents.scheduler import Scheduler
from clarc.dsr.graph import DSRGraph

WATCH = """\
agent: watch
rules:
  - name: lost
    match: {nodes: {robot: robot, person: person}}
    before: ["robot -lost-> person"]
    action: call_clinician(reason='out of view')
    after: ["robot -lost-> person"]
"""


def project(tmp_path: Path, agents_toml: str, files: dict[str, str] | None = None) -> Path:
    (tmp_path / "pyproject.toml").write_text("[tool.clarc]\n\n" + textwrap.dedent(agents_toml))
    for name, text in (files or {}).items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(textwrap.dedent(text))
    return tmp_path


def test_the_package_declares_clarcs_nine_agents_in_order():
    names = [d.name for d in read_profile()]
    assert names == ["speech", "panel", "tablet", "person", "recorder", "cognidrive", "hmc", "safety", "pelea"]
    assert next(d for d in read_profile() if d.name == "safety").module is None  # grammar only
    assert all(d.origin == "package" and d.where.line > 0 for d in read_profile())
    assert [r.grammar.agent for r in resolve(read_profile(), [GRAMMARS])] == names


def test_a_project_declares_agents_in_both_forms(tmp_path):
    root = project(tmp_path, """\
        [tool.clarc.agents]
        watch = "g/watch.yaml"

        [tool.clarc.agents.other]
        grammar = "g/other.yaml"
        needs = ["camera"]
        """, {"g/watch.yaml": WATCH, "g/other.yaml": WATCH.replace("agent: watch", "agent: other")})
    decls = read_project(root)
    assert [(d.name, d.where.line, d.needs) for d in decls] == [("watch", 4, ()), ("other", 6, ("camera",))]
    assert {r.decl.name for r in resolve(decls)} == {"watch", "other"}


def test_a_missing_grammar_names_the_declaration(tmp_path):
    root = project(tmp_path, """\
        [tool.clarc.agents]
        watch = "g/nowhere.yaml"
        """)
    with pytest.raises(AgentDeclarationError) as e:
        resolve(declared(root))
    assert f"{root / 'pyproject.toml'}:4:1" in str(e.value)
    assert "agent 'watch'" in str(e.value) and "does not exist" in str(e.value)


def test_a_broken_grammar_names_the_declaration_and_the_grammars_own_line(tmp_path):
    root = project(tmp_path, """\
        [tool.clarc.agents.watch]
        grammar = "g/watch.yaml"
        """, {"g/watch.yaml": "agent: watch\nrules:\n  - name: r\n    bfore: []\n"})
    with pytest.raises(AgentDeclarationError) as e:
        resolve(declared(root))
    text = str(e.value)
    assert f"{root / 'pyproject.toml'}:3:1" in text and "does not load" in text
    assert "watch.yaml:4" in text  # the grammar's own error, with its position


def test_a_grammar_for_another_agent_is_refused(tmp_path):
    root = project(tmp_path, '[tool.clarc.agents]\nwatch = "g/w.yaml"\n',
                   {"g/w.yaml": WATCH.replace("agent: watch", "agent: someone_else")})
    with pytest.raises(AgentDeclarationError, match="is for agent 'someone_else'"):
        resolve(declared(root))


def test_two_agents_with_one_name_are_refused(tmp_path):
    root = project(tmp_path, '[tool.clarc.agents]\nspeech = "g/w.yaml"\n', {"g/w.yaml": WATCH})
    with pytest.raises(AgentDeclarationError) as e:
        declared(root)
    assert "declared twice" in str(e.value) and "robot.yaml" in str(e.value)
    assert f"{root / 'pyproject.toml'}:4" in str(e.value)


def test_a_module_that_does_not_import(tmp_path):
    root = project(tmp_path, """\
        [tool.clarc.agents.watch]
        grammar = "g/w.yaml"
        module = "no_such_module_here"
        """, {"g/w.yaml": WATCH})
    with pytest.raises(AgentDeclarationError, match="does not import: ModuleNotFoundError"):
        resolve(declared(root))


def test_a_module_that_raises_on_import(tmp_path, monkeypatch):
    (tmp_path / "explodes_on_import.py").write_text("raise RuntimeError('no camera driver')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    root = project(tmp_path, '[tool.clarc.agents.watch]\ngrammar = "g/w.yaml"\n'
                             'module = "explodes_on_import"\n', {"g/w.yaml": WATCH})
    with pytest.raises(AgentDeclarationError, match="RuntimeError: no camera driver"):
        resolve(declared(root))


def test_a_module_without_an_action_its_grammar_uses(tmp_path, monkeypatch):
    (tmp_path / "watch_handlers.py").write_text("HANDLERS = {'beep': lambda ctx: None}\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    root = project(tmp_path, '[tool.clarc.agents.watch]\ngrammar = "g/w.yaml"\n'
                             'module = "watch_handlers"\n',
                   {"g/w.yaml": WATCH.replace("call_clinician(reason='out of view')", "dance()")})
    with pytest.raises(AgentDeclarationError) as e:
        resolve(declared(root))
    assert "uses action 'dance'" in str(e.value) and "w.yaml:3" in str(e.value)


def test_a_grammar_only_agent_may_use_only_the_grammar_only_actions(tmp_path):
    f = tmp_path / "w.yaml"
    f.write_text(WATCH.replace("call_clinician(reason='out of view')", "dance()"))
    with pytest.raises(AgentDeclarationError, match="grammar-only actions: call_clinician, note, wait"):
        resolve([grammar_agent(f)])


def test_an_entry_point_that_raises(tmp_path, monkeypatch):
    (tmp_path / "broken_plugin.py").write_text("raise ImportError('half installed')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    ep = importlib.metadata.EntryPoint(name="broken", value="broken_plugin", group="clarc.agents")
    monkeypatch.setattr(declared_mod.importlib.metadata, "entry_points", lambda group: [ep])
    with pytest.raises(AgentDeclarationError) as e:
        declared(tmp_path)
    assert "entry point broken = broken_plugin" in str(e.value) and "half installed" in str(e.value)


def test_an_entry_point_agent_runs_its_modules_handlers(tmp_path, monkeypatch):
    (tmp_path / "beeper.py").write_text(textwrap.dedent("""\
        GRAMMAR = "beeper.yaml"
        BEEPS = []
        def beep(ctx, times):
            BEEPS.append(times)
        HANDLERS = {"beep": beep}
        """))
    (tmp_path / "beeper.yaml").write_text(WATCH.replace("agent: watch", "agent: beeper")
                                          .replace("call_clinician(reason='out of view')", "beep(times=2)"))
    monkeypatch.syspath_prepend(str(tmp_path))
    ep = importlib.metadata.EntryPoint(name="beeper", value="beeper", group="clarc.agents")
    monkeypatch.setattr(declared_mod.importlib.metadata, "entry_points", lambda group: [ep])
    decls = [d for d in declared(tmp_path) if d.origin == "entry point"]
    g = DSRGraph()
    g.insert_node("robot", "robot")
    g.insert_node("person", "person")
    g.insert_or_assign_edge("robot", "person", "lost")
    rt = Runtime(g, Scheduler())
    for agent in build_agents({}, agents=resolve(decls)):
        rt.add(agent)
    rt.run()
    assert sys.modules["beeper"].BEEPS == [2]
    assert [(r["rule"], r["phase"]) for r in rt.firings(agent="beeper")] == [("lost", "start"), ("lost", "done")]


def test_grammar_only_actions_run_in_a_runtime(tmp_path):
    g = DSRGraph()
    for n, t in (("robot", "robot"), ("person", "person")):
        g.insert_node(n, t)
    g.insert_or_assign_edge("robot", "person", "lost")
    grammar_file = tmp_path / "watch.yaml"
    grammar_file.write_text(WATCH + """\
  - name: pause
    match: {nodes: {robot: robot, person: person}}
    before: ["robot -lost-> person"]
    action: wait(seconds=2.5)
    after: ["robot -lost-> person", "robot {waited: true}"]
  - name: remember
    match: {nodes: {robot: robot}}
    before: ["robot {waited: true}"]
    action: note(text='waited')
""")
    rt = Runtime(g, Scheduler())
    for agent in build_agents({}, agents=resolve([grammar_agent(grammar_file)])):
        rt.add(agent)
    rt.run()
    done = {r["rule"]: r for r in rt.firings(phase="done")}
    assert done["lost"]["result"] == "watch calls the clinician: out of view"
    assert done["pause"]["time"] == pytest.approx(2.5)  # the wait took its seconds, in virtual time
    notes = [r for r in rt.records() if r["kind"] == "note"]
    assert notes == [{"kind": "note", "time": pytest.approx(2.5), "agent": "watch", "text": "waited"}]


@pytest.mark.parametrize("toml, message", [
    ('[tool.clarc.agents]\nwatch = 3\n', "an agent declaration is a mapping"),
    ('[tool.clarc.agents.watch]\ngrammar = "g.yaml"\nneed = ["camera"]\n', "unknown key 'need'"),
    ('[tool.clarc.agents.Watch-1]\ngrammar = "g.yaml"\n', "lower_case"),
    ('[tool.clarc.agents.watch]\nmodule = "m"\n', "needs 'grammar'"),
    ('[tool.clarc.agents.watch]\ngrammar = "g.yaml"\nneeds = "camera"\n', "must be a list"),
    ('[tool.clarc]\nagents = ["watch"]\n', "must be a table"),
])
def test_malformed_declarations_are_one_message_each(tmp_path, toml, message):
    (tmp_path / "pyproject.toml").write_text(toml)
    with pytest.raises(AgentDeclarationError, match=message) as e:
        declared(tmp_path)
    assert str(e.value).startswith(str(tmp_path / "pyproject.toml"))
