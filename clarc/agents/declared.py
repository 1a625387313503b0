"""Agents declared as data: a name, a grammar and, optionally, a Python module.

An agent is declared, not hard-coded. Declarations come from, in order:

1. the robot profile shipped in the package (``clarc/agents/robot.yaml``:
   CLARC's eight agents);
2. installed packages, through the entry point group ``clarc.agents``
   (the entry point's name is the agent's, its value a module with a
   ``GRAMMAR`` path, relative to the module's folder, and the handlers);
3. the project's ``pyproject.toml``::

       [tool.clarc.agents.fall_watch]
       grammar = "grammars/fall_watch.yaml"   # relative to the pyproject.toml
       module  = "myrobot.fall_watch"         # optional: the action handlers
       needs   = ["camera"]                   # optional: device roles it needs

   or, for a grammar-only agent, ``fall_watch = "grammars/fall_watch.yaml"``
   in ``[tool.clarc.agents]``;
4. ``clarc run --agent FILE.yaml`` (a grammar-only agent, for one run; the
   grammar's ``agent:`` is its name).

A module provides the handlers as ``HANDLERS`` (action name -> handler) or
a factory ``make_agent(grammar, env) -> Agent | None`` (``pkg.mod:factory``
names another factory). Every agent also has the grammar-only actions of
:mod:`clarc.agents.actions` (call the clinician, a journal note, a wait).

Everything a declaration names is checked by :func:`resolve` before any
session starts: a grammar that is missing or broken, a module that does
not import or lacks an action its grammar uses, two agents with one name,
an entry point that raises. Each is one :class:`AgentDeclarationError`
naming the declaration's file and line.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import re
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import Any, Callable, Iterable, Sequence

from clarc.agents.actions import GRAMMAR_ONLY
from clarc.dsr.errors import YAMLSourceError
from clarc.dsr.ontology import did_you_mean, project_table
from clarc.dsr.source import Mark, PosDict, PosList, load_yaml, mark_of
from clarc.errors import GrammarError, SourceError
from clarc.grammar.loader import load_grammar
from clarc.grammar.model import Grammar
from clarc.resources import package_dir

ROBOT_PROFILE = Path(__file__).with_name("robot.yaml")
"""CLARC's own agents, in the order the runtime starts them."""

ENTRY_POINTS = "clarc.agents"
_NAME = re.compile(r"^[a-z][a-z0-9_]*$")
_KEYS = ("name", "grammar", "module", "needs", "uses")


class AgentDeclarationError(SourceError):
    """A declared agent cannot run: the message names the declaration's file:line."""


@dataclass(frozen=True)
class AgentDecl:
    """One declared agent.

    Attributes:
        name: the agent's name (a grammar's ``agent:``).
        grammar: the grammar's file name (looked up in the grammar folders) or path.
        module: ``pkg.mod`` or ``pkg.mod:factory`` providing the handlers; None: grammar-only.
        needs: device roles; an agent whose devices are absent is left out of a run.
        uses: device roles it uses when the run has them (the Speech agent's
            recogniser); a process running the agent alone opens these too.
        where: the declaration's position, for messages.
        origin: ``package``, ``entry point``, ``project`` or ``--agent``.
    """

    name: str
    grammar: str
    module: str | None = None
    needs: tuple[str, ...] = ()
    where: Mark = field(default_factory=lambda: Mark("<declaration>", 0, 0))
    origin: str = "project"
    uses: tuple[str, ...] = ()

    def fail(self, message: str, hint: str = "") -> AgentDeclarationError:
        return AgentDeclarationError(f"agent {self.name!r}: {message}", file=self.where.file,
                                     line=self.where.line, column=self.where.column, hint=hint)


@dataclass
class ResolvedAgent:
    """A declaration with its grammar loaded and its handlers found."""

    decl: AgentDecl
    grammar: Grammar
    handlers: dict[str, Any] = field(default_factory=dict)
    factory: Callable[..., Any] | None = None


# ------------------------------------------------------------- reading --

def read_profile(path: str | Path = ROBOT_PROFILE, origin: str = "package") -> list[AgentDecl]:
    """The agents of a robot profile (YAML: ``agents:`` a list of declarations)."""
    path = Path(path)
    try:
        data = load_yaml(path)
    except YAMLSourceError as e:
        raise AgentDeclarationError(e.message, file=e.file, line=e.line, column=e.column,
                                    hint=e.hint) from e
    if not isinstance(data, PosDict) or not isinstance(data.get("agents"), PosList):
        raise AgentDeclarationError("a robot profile is a mapping with 'agents:', a list",
                                    file=str(path), line=1, column=1,
                                    hint="agents:\n  - {name: speech, grammar: speech.yaml, module: ...}")
    out = []
    for i, item in enumerate(data["agents"]):
        mark = data["agents"].mark_of(i)
        out.append(_from_mapping(item, mark, str(path), origin, base=None))
    return out


def _from_mapping(item: Any, mark: Mark, file: str, origin: str, base: Path | None) -> AgentDecl:
    def bad(message: str, at: Mark = mark, hint: str = "") -> AgentDeclarationError:
        return AgentDeclarationError(message, file=file, line=at.line, column=at.column, hint=hint)
    if not isinstance(item, dict):
        raise bad("an agent declaration is a mapping with 'name' and 'grammar'")
    if isinstance(item, PosDict):
        mark = item.mark
    unknown = [k for k in item if k not in _KEYS]
    if unknown:
        raise bad(f"unknown key {unknown[0]!r} in an agent declaration{did_you_mean(str(unknown[0]), _KEYS)}",
                  mark_of(item, unknown[0], mark), hint="keys: " + ", ".join(_KEYS))
    name, grammar, module, needs, uses = (item.get(k) for k in _KEYS)
    if not isinstance(name, str) or not _NAME.match(name):
        raise bad(f"an agent's name must be lower_case letters, digits and '_', not {name!r}",
                  mark_of(item, "name", mark))
    if not isinstance(grammar, str) or not grammar:
        raise bad(f"agent {name!r} needs 'grammar', the path of its grammar file",
                  mark_of(item, "grammar", mark))
    if module is not None and not (isinstance(module, str) and module):
        raise bad(f"agent {name!r}: 'module' must be a module name such as 'myrobot.handlers'",
                  mark_of(item, "module", mark))
    roles = {}
    for key, given in (("needs", needs), ("uses", uses)):
        if given is None:
            given = []
        if not isinstance(given, list) or not all(isinstance(n, str) for n in given):
            raise bad(f"agent {name!r}: {key!r} must be a list of device roles, e.g. [camera]",
                      mark_of(item, key, mark))
        roles[key] = tuple(given)
    path = str(base / grammar) if base is not None else grammar
    return AgentDecl(name, path, module, roles["needs"], mark, origin, uses=roles["uses"])


def read_project(start: str | Path | None = None) -> list[AgentDecl]:
    """The agents of the nearest ``pyproject.toml`` with ``[tool.clarc]``."""
    found = project_table(Path(start) if start is not None else Path.cwd())
    if found is None:
        return []
    pyproject, table = found
    agents = table.get("agents")
    if agents is None:
        return []
    text = pyproject.read_text(encoding="utf-8")
    file = str(pyproject)
    if not isinstance(agents, dict):
        raise AgentDeclarationError("[tool.clarc] agents must be a table of agents",
                                    file=file, line=_toml_line(text, "agents"), column=1,
                                    hint='[tool.clarc.agents]\nfall_watch = "grammars/fall_watch.yaml"')
    out = []
    for name, value in agents.items():
        mark = Mark(file, _toml_line(text, name), 1)
        item = {"grammar": value} if isinstance(value, str) else value
        if isinstance(item, dict):
            item = {"name": name, **item}
        out.append(_from_mapping(item, mark, file, "project", base=pyproject.parent))
    return out


def _toml_line(text: str, name: str) -> int:
    """The line of ``[tool.clarc.agents.NAME]`` or ``NAME =`` (tomllib keeps no positions)."""
    key = re.escape(name)
    patterns = (rf"^\s*\[\s*tool\.clarc\.agents\.{key}\s*\]", rf"^\s*\[\s*tool\.clarc\.{key}\s*\]",
                rf"^\s*{key}\s*=", rf"^\s*\"{key}\"\s*=")
    lines = text.splitlines()
    for pattern in patterns:
        for i, line in enumerate(lines, 1):
            if re.match(pattern, line):
                return i
    return 0


def read_entry_points(group: str = ENTRY_POINTS) -> list[AgentDecl]:
    """Agents that installed packages declare (entry point group ``clarc.agents``)."""
    out = []
    for ep in sorted(importlib.metadata.entry_points(group=group), key=lambda e: e.name):
        dist = ep.dist.name if ep.dist is not None else "?"
        where = Mark(f"entry point {ep.name} = {ep.value} (package {dist})", 0, 0)
        try:
            module = ep.load()
        except Exception as e:  # any error of someone else's package: one message, no traceback
            raise AgentDeclarationError(f"the entry point of agent {ep.name!r} raised "
                                        f"{type(e).__name__}: {e}", file=where.file,
                                        hint=f"fix or uninstall the package {dist}") from e
        grammar = getattr(module, "GRAMMAR", None)
        if not isinstance(module, ModuleType) or not isinstance(grammar, (str, Path)):
            raise AgentDeclarationError(f"the entry point of agent {ep.name!r} must be a module "
                                        "with GRAMMAR, the path of its grammar", file=where.file,
                                        hint=f"fix or uninstall the package {dist}")
        base = Path(module.__file__ or ".").parent
        out.append(AgentDecl(ep.name, str(base / grammar), module.__name__, (), where, "entry point"))
    return out


def grammar_agent(path: str | Path) -> AgentDecl:
    """``clarc run --agent FILE.yaml``: a grammar-only agent, named by the grammar's ``agent:``."""
    where = Mark(str(path), 1, 1)
    g = _load(AgentDecl(Path(path).stem, str(path), where=where, origin="--agent"), [])
    return AgentDecl(g.agent, str(path), None, (), where, "--agent")


def declared(start: str | Path | None = None, extra: Sequence[str | Path] = (),
             profile: str | Path = ROBOT_PROFILE) -> list[AgentDecl]:
    """Every agent declared for a run started in ``start``, checked for one name each."""
    decls = [*read_profile(profile), *read_entry_points(), *read_project(start),
             *(grammar_agent(p) for p in extra)]
    seen: dict[str, AgentDecl] = {}
    for d in decls:
        if d.name in seen:
            first = seen[d.name]
            raise d.fail(f"declared twice: first at {first.where.file}:{first.where.line} "
                         f"({first.origin})", hint="rename one of them (the grammar's agent: too)")
        seen[d.name] = d
    return decls


# ----------------------------------------------------------- resolving --

def _load(decl: AgentDecl, folders: Sequence[Path]) -> Grammar:
    path = Path(decl.grammar)
    if not path.is_absolute() and folders:
        path = next((f / decl.grammar for f in folders if (f / decl.grammar).is_file()), path)
    if not path.is_file():
        raise decl.fail(f"its grammar {str(path)!r} does not exist",
                        hint="fix the path (relative to the file that declares the agent)")
    try:
        return load_grammar(path)
    except (GrammarError, SourceError) as e:
        raise decl.fail(f"its grammar does not load:\n  {e}") from e


def resolve(decls: Iterable[AgentDecl], folders: Sequence[Path] | None = None) -> list[ResolvedAgent]:
    """Load each grammar and find each module's handlers; the first problem is raised.

    ``folders``: where a grammar given by file name is looked up (default:
    the package's grammars; a session gives the project's first).
    """
    if folders is None:
        folders = (package_dir("grammars"),)
    out = []
    for decl in decls:
        grammar = _load(decl, folders)
        if grammar.agent != decl.name:
            raise decl.fail(f"its grammar {grammar.file} is for agent {grammar.agent!r}",
                            hint=f"set 'agent: {decl.name}' in the grammar, or declare it as {grammar.agent!r}")
        resolved = ResolvedAgent(decl, grammar)
        if decl.module is not None:
            _find_handlers(resolved)
        missing = sorted({r.action.name for r in grammar.rules if r.action is not None}
                         - set(resolved.handlers) - set(GRAMMAR_ONLY))
        if missing and resolved.factory is None:
            rule = next(r for r in grammar.rules if r.action is not None and r.action.name in missing)
            where = f"{rule.mark.file}:{rule.mark.line}" if rule.mark else grammar.file
            provider = f"module {decl.module}" if decl.module else "a grammar-only agent"
            raise decl.fail(f"its grammar uses action {missing[0]!r} ({where}), which {provider} "
                            f"does not provide",
                            hint="grammar-only actions: " + ", ".join(sorted(GRAMMAR_ONLY))
                            + ("; or add the handler to the module's HANDLERS" if decl.module else
                               "; or declare a module with the handler"))
        out.append(resolved)
    return out


def _find_handlers(r: ResolvedAgent) -> None:
    decl = r.decl
    assert decl.module is not None
    name, _, attr = decl.module.partition(":")
    try:
        module = importlib.import_module(name)
    except Exception as e:  # the user's module: any error is theirs, told in one message
        raise decl.fail(f"its module {name!r} does not import: {type(e).__name__}: {e}",
                        hint="check the module name and that its package is installed") from e
    if attr:
        factory = getattr(module, attr, None)
        if not callable(factory):
            raise decl.fail(f"module {name!r} has no factory {attr!r}",
                            hint=f"define {attr}(grammar, env) -> Agent in {name}")
        r.factory = factory
        return
    handlers = getattr(module, "HANDLERS", None)
    factory = getattr(module, "make_agent", None)
    if callable(factory):
        r.factory = factory
    elif isinstance(handlers, dict) and all(callable(h) for h in handlers.values()):
        r.handlers = dict(handlers)
    else:
        raise decl.fail(f"module {name!r} has neither HANDLERS (action name -> handler) nor make_agent",
                        hint="define HANDLERS = {'action': handler} in the module")


def known_agents(start: str | Path | None = None, extra: Sequence[str | Path] = ()) -> dict[str, AgentDecl]:
    """The declared agents by name (for lint), without loading their modules.

    Raises:
        AgentDeclarationError: a declaration is malformed, or two share a name.
    """
    return {d.name: d for d in declared(start, extra)}
