"""What a lint run looks at: the files given, classified, loaded once.

Project-wide checks (write conflicts, rules nothing can enable) also see the
project's other grammars and snapshots: those under the folder of the
nearest ``pyproject.toml`` with ``[tool.clarc]`` (``grammars/``,
``examples/`` and the rule tests' snapshots), so linting one file still
knows what the other agents do.

Rule-test files (``*.test.yaml``) are read with :mod:`clarc.testing.cases`;
each well-formed one is kept with its grammars and the snapshot of each case
(:class:`RuleTests`), so that the grammar checks look at its expectations and
inline snapshots too.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from clarc.agents.declared import AgentDecl, AgentDeclarationError, known_agents
from clarc.dsr import Ontology, find_ontology
from clarc.dsr.ontology import project_table
from clarc.dsr.errors import OntologyFileError, SourceError, YAMLSourceError
from clarc.dsr.changes import InsertNode, SetEdge
from clarc.dsr.snapshot import from_snapshot
from clarc.dsr.snapshot_codec import decode
from clarc.dsr.source import Mark
from clarc.dsr.source import load_yaml
from clarc.errors import GrammarError
from clarc.grammar.loader import GrammarLoader
from clarc.grammar.model import Grammar
from clarc.resources import project_ontology
from clarc.testing.cases import Case, RuleTestError, RuleTestFile, load_rule_tests

YAML_SUFFIXES = (".yaml", ".yml", ".json")


@dataclass
class GrammarFile:
    """A linted file the grammar checks look at: a grammar or, with ``tests``, a rule-test
    file (``grammar`` None, no errors: the checks that look at tests read ``tests``)."""

    path: Path
    grammar: Grammar | None
    errors: list[GrammarError]
    tests: "RuleTests | None" = None


@dataclass
class SnapshotFile:
    path: Path
    labels: set[str]
    error: SourceError | None = None
    linted: bool = False  # given on the command line (its errors are reported)


@dataclass(frozen=True)
class GivenNode:
    name: str
    type: str
    attrs: dict[str, Any]
    mark: Mark | None


@dataclass(frozen=True)
class GivenEdge:
    src: str
    label: str
    dst: str
    attrs: dict[str, Any]
    mark: Mark | None

    def __str__(self) -> str:
        return f"{self.src} -{self.label}-> {self.dst}"


@dataclass
class Given:
    """The snapshot a rule-test case starts from: inline in the test file, or a file."""

    nodes: dict[str, GivenNode]
    edges: list[GivenEdge]
    inline: bool
    error: SourceError | None = None  # it does not build a DSR (its nodes and edges are empty)


@dataclass
class RuleTests:
    """A ``*.test.yaml`` file being linted, with its grammars and the snapshot of each case."""

    path: Path
    tests: RuleTestFile
    grammars: list[GrammarFile]
    givens: list[Given | None]  # one per case, in order (None: the snapshot file is unreadable)
    raw: Any = None  # the file's YAML data, for positions the test model does not keep

    @property
    def cases(self) -> list[tuple[Case, Given | None]]:
        return list(zip(self.tests.cases, self.givens))


@dataclass
class LintContext:
    ontology: Ontology | None
    ontology_error: SourceError | None = None
    grammars: list[GrammarFile] = field(default_factory=list)  # the files being linted (tests too)
    project_grammars: list[GrammarFile] = field(default_factory=list)  # + the project's others
    snapshots: list[SnapshotFile] = field(default_factory=list)
    snapshot_labels: set[str] = field(default_factory=set)  # in any snapshot of the project
    test_errors: list[RuleTestError] = field(default_factory=list)
    rule_tests: list[RuleTests] = field(default_factory=list)  # the well-formed test files linted
    other_errors: list[SourceError] = field(default_factory=list)
    files: list[Path] = field(default_factory=list)
    # --agent FILE: grammars linted as the agents clarc run --agent adds.
    agent_files: list[str] = field(default_factory=list)
    _agents: dict[Path | None, dict[str, AgentDecl] | None] = field(default_factory=dict)

    def agents_for(self, path: Path) -> dict[str, AgentDecl] | None:
        """The agents declared for the project ``path`` is in (the package's, installed
        packages', the project's, --agent's), by name; None when the declarations
        themselves are broken (reported once, as a file error)."""
        found = project_table(path)
        key = found[0] if found is not None else None
        if key not in self._agents:
            try:
                agents = known_agents(path)
            except AgentDeclarationError as e:
                self.other_errors.append(e)
                self._agents[key] = None
                return None
            for a in self.agent_files:
                gf = next((g for g in self.grammars if g.path.resolve() == Path(a).resolve()), None)
                if gf is not None and gf.grammar is not None and gf.grammar.agent not in agents:
                    agents[gf.grammar.agent] = AgentDecl(gf.grammar.agent, a, where=Mark(a, 1, 1),
                                                         origin="--agent")
            self._agents[key] = agents
        return self._agents[key]


def kind_of(path: Path, data: Any) -> str:
    if path.name.endswith((".test.yaml", ".test.yml")):
        return "test"
    if isinstance(data, dict):
        for key, kind in (("agent", "grammar"), ("ontology", "ontology"), ("dsr", "snapshot")):
            if key in data:
                return kind
    return "other"


def collect(paths: list[str]) -> list[Path]:
    out: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            out += sorted(f for f in p.rglob("*") if f.suffix in YAML_SUFFIXES and f.is_file())
        else:
            out.append(p)
    return out


def _load_grammar(path: Path) -> GrammarFile:
    loader = GrammarLoader(str(path))
    grammar = loader.load_file(path)
    return GrammarFile(path, grammar, loader.errors)


def _snapshot_labels(path: Path, data: Any, ontology: Ontology | None = None,
                     linted: bool = False) -> SnapshotFile:
    try:
        g = from_snapshot(data, source=str(path), ontology=ontology)
    except SourceError as e:
        return SnapshotFile(path, set(), e, linted)
    return SnapshotFile(path, {e.label for e in g.edges.values()}, None, linted)


def _given(data: Any, source: str, inline: bool) -> Given:
    """The nodes and edges of a case's snapshot, each where it is written."""
    try:
        from_snapshot(data, source=source)  # structure and the DSR's invariants (no ontology)
        decoded = decode(data, source)
    except SourceError as e:
        return Given({}, [], inline, e)
    nodes: dict[str, GivenNode] = {}
    edges: list[GivenEdge] = []
    for op in decoded.ops:
        if isinstance(op, InsertNode):
            nodes[op.name] = GivenNode(op.name, op.type, dict(op.attrs),
                                       decoded.marks.get(f"node {op.name!r}"))
        elif isinstance(op, SetEdge):
            edges.append(GivenEdge(op.src, op.label, op.dst, dict(op.attrs),
                                   decoded.marks.get(f"edge {op.src} -{op.label}-> {op.dst}")))
    return Given(nodes, edges, inline)


def _rule_tests(tf: RuleTestFile, known: dict[Path, GrammarFile],
                files: dict[Path, Given | None]) -> RuleTests:
    grammars = []
    for p in getattr(tf, "grammars", []):
        if not isinstance(p, (str, Path)):
            continue
        key = Path(p).resolve()
        if key not in known:
            known[key] = _load_grammar(Path(p))
        grammars.append(known[key])
    givens: list[Given | None] = []
    for case in tf.cases:
        if isinstance(case.given, Path):
            key = case.given.resolve()
            if key not in files:
                try:
                    files[key] = _given(load_yaml(case.given), str(case.given), inline=False)
                except YAMLSourceError:
                    files[key] = None
            givens.append(files[key])
        else:
            givens.append(_given(case.given, str(tf.path), inline=True))
    try:
        raw = load_yaml(tf.path)
    except YAMLSourceError:
        raw = None
    return RuleTests(tf.path, tf, grammars, givens, raw)


def build_context(paths: list[str], ontology_path: str | None = None,
                  no_ontology: bool = False, agent_files: list[str] | None = None) -> LintContext:
    """What lint looks at. ``agent_files``: grammars linted as the agents
    ``clarc run --agent`` would add (grammar-only agents, named by their ``agent:``)."""
    files = collect(list(paths) + list(agent_files or []))
    ontology: Ontology | None = None
    onto_error: SourceError | None = None
    chosen: Path | None = None
    if not no_ontology:
        chosen = Path(ontology_path) if ontology_path else None
        if chosen is None:
            for f in files:
                chosen = project_ontology(f)
                if chosen is not None:
                    break
        if chosen is not None:
            try:
                ontology = Ontology.load(chosen)
            except (OntologyFileError, YAMLSourceError) as e:
                onto_error = e
    ctx = LintContext(ontology, onto_error, files=files)
    seen: set[Path] = set()
    test_files: list[RuleTestFile] = []
    for f in files:
        seen.add(f.resolve())
        if not f.is_file():
            ctx.other_errors.append(YAMLSourceError("no such file", file=str(f)))
            continue
        if f.name.endswith((".test.yaml", ".test.yml")):
            try:
                test_files.append(load_rule_tests(f))
            except RuleTestError as e:
                ctx.test_errors.append(e)
            continue
        try:
            data = load_yaml(f)
        except YAMLSourceError as e:
            if f.parent.name == "grammars" or "agent:" in f.read_text(errors="replace"):
                gf = _load_grammar(f)  # reports the syntax error as a grammar problem
                ctx.grammars.append(gf)
            else:
                ctx.other_errors.append(e)
            continue
        kind = kind_of(f, data)
        if kind == "grammar":
            ctx.grammars.append(_load_grammar(f))
        elif kind == "snapshot":
            ctx.snapshots.append(_snapshot_labels(f, data, ontology, linted=True))
        elif kind == "ontology" and (chosen is None or f.resolve() != chosen.resolve()):
            try:
                Ontology.load(f)
            except (OntologyFileError, YAMLSourceError) as e:
                ctx.other_errors.append(e)
    ctx.project_grammars = list(ctx.grammars)
    root = chosen.parent.parent if chosen is not None and chosen.parent.name == "rules" else None
    if root is None:
        for f in files:
            found = find_ontology(f)
            if found is not None:
                root = found.parent.parent
                break
    if root is not None:
        for f in sorted((root / "grammars").rglob("*.yaml")) if (root / "grammars").is_dir() else []:
            if f.resolve() in seen or f.name.endswith(".test.yaml"):
                continue
            try:
                data = load_yaml(f)
            except YAMLSourceError:
                continue
            kind = kind_of(f, data)
            if kind == "grammar":
                gf = _load_grammar(f)
                if gf.grammar is not None:
                    ctx.project_grammars.append(gf)
            elif kind == "snapshot":
                ctx.snapshots.append(_snapshot_labels(f, data))
        for f in sorted((root / "examples").rglob("*.yaml")) if (root / "examples").is_dir() else []:
            if f.resolve() not in seen:
                try:
                    ctx.snapshots.append(_snapshot_labels(f, load_yaml(f)))
                except YAMLSourceError:
                    pass
    for s in ctx.snapshots:
        ctx.snapshot_labels |= s.labels
    known = {gf.path.resolve(): gf for gf in ctx.project_grammars}
    given_files: dict[Path, Given | None] = {}
    ctx.rule_tests = [_rule_tests(tf, known, given_files) for tf in test_files]
    ctx.grammars += [GrammarFile(rt.path, None, [], rt) for rt in ctx.rule_tests]
    ctx.agent_files = list(agent_files or [])
    for gf in ctx.grammars:  # declaration errors are found before the checks run
        ctx.agents_for(gf.path)
    return ctx
