"""Mutation testing of CLARC's core: do the tests notice a plausible bug?

Each mutant is one small change to one source file (a comparison flipped, a
boolean operator swapped, a constant moved by one, a statement deleted, a
return value dropped, a condition negated), made in a temporary copy of the
repository -- never in place. The tests that cover the mutated module are
run against the copy with a time limit; a mutant is *killed* when they fail
(or hang: ``timeout``), *survived* when they pass. Equivalent mutants (no
behaviour a test could see changes) are listed with a reason in
``tools/mutate_equivalent.txt``; the score is
``killed / (mutants run - equivalent)``, timeouts counted as killed.

Usage::

    .venv/bin/python tools/mutate.py --list                 # the mutants, by id
    .venv/bin/python tools/mutate.py --per-module 12 --seed 1 --json out.json
    .venv/bin/python tools/mutate.py --module clarc/rete --limit 5
    .venv/bin/python tools/mutate.py --id 'clarc/rete/agenda.py:97:15:ROR:<=-><'

Why hand-written and not mutmut: mutmut 3 copies the project into its own
``mutants/`` layout with trampolines in every function, expects ``src/``
style packages and runs the whole suite per mutant to collect coverage
first; CLARC's suite takes minutes and its tests start subprocesses and
load data files next to the package, which the trampolined copy breaks.
What is needed here is small: the classic operators over ``ast``, a map
from module to the test folders that cover it, sampling with a seed so a
run is bounded (``--per-module``), a per-mutant timeout, and a list of
equivalent mutants. One mutant runs at a time (the machine is shared).
"""

from __future__ import annotations

import argparse
import ast
import difflib
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tarfile
import tempfile
import time
from dataclasses import asdict, dataclass
from io import BytesIO
from pathlib import Path
from typing import Iterator, Sequence

ROOT = Path(__file__).resolve().parent.parent
EQUIVALENT = ROOT / "tools" / "mutate_equivalent.txt"

# Module (a package folder or one file) -> the tests that cover it, most
# specific first so that ``-x`` stops early on a killed mutant. The longest
# matching key wins.
TESTS: dict[str, list[str]] = {
    "clarc/dsr": ["tests/dsr"],
    "clarc/rete": ["tests/rete"],
    "clarc/pelea": ["tests/pelea"],
    "clarc/pelea/executive.py": ["tests/pelea/test_monitoring_wakeups.py", "tests/pelea/test_executive.py",
                                 "tests/pelea/test_executive_retries.py", "tests/pelea/test_mid_session.py"],
    "clarc/pelea/agent.py": ["tests/pelea/test_executive.py", "tests/pelea/test_mid_session.py"],
    "clarc/pelea/monitor.py": ["tests/pelea/test_monitoring_wakeups.py", "tests/pelea/test_executive.py",
                               "tests/pelea/test_executive_retries.py", "tests/pelea/test_mid_session.py"],
    "clarc/pelea/twin.py": ["tests/pelea/test_twin_problem.py", "tests/pelea/test_twin.py"],
    "clarc/pelea/planner.py": ["tests/pelea/test_planner.py", "tests/pelea/test_twin.py",
                               "tests/pelea/test_executive.py", "tests/pelea/test_executive_retries.py",
                               "tests/pelea/test_mid_session.py"],
    "clarc/session/results.py": ["tests/session/test_results_outputs.py"],
    "clarc/session/store.py": ["tests/session/test_store.py", "tests/session/test_store_scores.py",
                               "tests/session/test_store_edges.py", "tests/session/test_results_outputs.py"],
}
# The modules a plain run samples from (``--module`` narrows it).
MODULES = ["clarc/dsr", "clarc/rete", "clarc/pelea", "clarc/session/results.py", "clarc/session/store.py"]
# Copied into the scratch repository; everything else (.git, .venv, runs, caches) is not.
COPY = ["clarc", "hal", "tests", "asp", "grammars", "rules", "protocols", "scenarios", "profiles",
        "examples", "pyproject.toml", "README.md"]
SKIP_DIRS = {"__pycache__", ".pytest_cache", ".mypy_cache", ".hypothesis"}
# Functions not mutated, and why (reported by --list as excluded, never scored).
EXCLUDE: dict[str, dict[str, str]] = {
    "clarc/dsr/draw.py": {"draw": "matplotlib geometry and styling: a picture, checked by eye; "
                                  "to_text, to_dot and layers, which it is built on, are mutated"},
}
# Calls whose deletion no test should be asked to notice (they only log or format).
QUIET_CALLS = {"debug", "info", "warning", "log", "exception"}


@dataclass(frozen=True)
class Mutant:
    """One change at one place: ``path`` relative to the repository root."""

    path: str
    line: int
    col: int
    end_line: int
    end_col: int
    op: str  # e.g. "ROR:<=-><", "DEL", "NEG", "CONST:3->4"
    replacement: str

    @property
    def id(self) -> str:
        return f"{self.path}:{self.line}:{self.col}:{self.op}"

    def apply(self, source: str) -> str:
        lines = source.splitlines(keepends=True)
        start = sum(len(x) for x in lines[:self.line - 1]) + _byte_to_char(lines[self.line - 1], self.col)
        end = sum(len(x) for x in lines[:self.end_line - 1]) + _byte_to_char(lines[self.end_line - 1],
                                                                              self.end_col)
        return source[:start] + self.replacement + source[end:]

    def diff(self, source: str) -> str:
        return "".join(difflib.unified_diff(source.splitlines(keepends=True),
                                            self.apply(source).splitlines(keepends=True),
                                            f"a/{self.path}", f"b/{self.path}", n=1))


def _byte_to_char(line: str, col: int) -> int:
    """ast's col_offset counts UTF-8 bytes."""
    return len(line.encode()[:col].decode(errors="ignore"))


# ------------------------------------------------------------ operators --

_FLIP = {ast.Lt: ast.LtE, ast.LtE: ast.Lt, ast.Gt: ast.GtE, ast.GtE: ast.Gt, ast.Eq: ast.NotEq,
         ast.NotEq: ast.Eq, ast.In: ast.NotIn, ast.NotIn: ast.In, ast.Is: ast.IsNot, ast.IsNot: ast.Is}
_BIN = {ast.Add: ast.Sub, ast.Sub: ast.Add, ast.Mult: ast.FloorDiv, ast.Div: ast.Mult, ast.Mod: ast.Mult,
        ast.BitOr: ast.BitAnd, ast.BitAnd: ast.BitOr}
_SYM = {ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">=", ast.Eq: "==", ast.NotEq: "!=",
        ast.In: "in", ast.NotIn: "not in", ast.Is: "is", ast.IsNot: "is not", ast.Add: "+", ast.Sub: "-",
        ast.Mult: "*", ast.Div: "/", ast.FloorDiv: "//", ast.Mod: "%", ast.BitOr: "|", ast.BitAnd: "&",
        ast.And: "and", ast.Or: "or"}


def _copy(node: ast.AST) -> ast.AST:
    return ast.parse(ast.unparse(node), mode="eval").body if isinstance(node, ast.expr) else node


class _Finder(ast.NodeVisitor):
    """Collects the mutants of one module."""

    def __init__(self, path: str, source: str) -> None:
        self.path = path
        self.lines = source.splitlines()
        self.out: list[Mutant] = []
        self._docstrings: set[int] = set()
        self._annotations: set[int] = set()

    def add(self, node: ast.AST, op: str, replacement: str) -> None:
        if "no mutate" in self.lines[node.lineno - 1]:  # type: ignore[attr-defined]
            return
        self.out.append(Mutant(self.path, node.lineno, node.col_offset,  # type: ignore[attr-defined]
                               node.end_lineno, node.end_col_offset, op, replacement))  # type: ignore[attr-defined]

    def expr(self, node: ast.expr, op: str, new: ast.expr) -> None:
        self.add(node, op, ast.unparse(new))

    # Not mutated: docstrings, annotations, type-checking blocks, __repr__.
    def visit_Module(self, node: ast.Module) -> None:
        self._mark_docstring(node.body)
        self.generic_visit(node)

    def visit_ClassDef(self, node: ast.ClassDef) -> None:
        # Decorators (``@dataclass(eq=False)``) and bases are declarations, not logic.
        self._mark_docstring(node.body)
        for stmt in node.body:
            self.visit(stmt)

    def visit_FunctionDef(self, node: ast.FunctionDef | ast.AsyncFunctionDef) -> None:
        if node.name in EXCLUDE.get(self.path, {}) or node.name in ("__repr__", "__str__") or any(
                isinstance(d, ast.Name) and d.id == "overload" for d in node.decorator_list):
            return
        self._mark_docstring(node.body)
        for a in node.args.args + node.args.kwonlyargs + node.args.posonlyargs:
            if a.annotation is not None:
                self._annotations.add(id(a.annotation))
        for default in node.args.defaults + [d for d in node.args.kw_defaults if d is not None]:
            self.visit(default)
        for stmt in node.body:
            self.visit(stmt)

    visit_AsyncFunctionDef = visit_FunctionDef  # type: ignore[assignment]

    def visit_If(self, node: ast.If) -> None:
        if isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING":
            return
        self.expr(node.test, "NEG", ast.UnaryOp(ast.Not(), _copy(node.test)))  # type: ignore[arg-type]
        self.generic_visit(node)

    def visit_While(self, node: ast.While) -> None:
        self.expr(node.test, "NEG", ast.UnaryOp(ast.Not(), _copy(node.test)))  # type: ignore[arg-type]
        self.generic_visit(node)

    def visit_AnnAssign(self, node: ast.AnnAssign) -> None:
        self._annotations.add(id(node.annotation))
        if node.value is not None:
            self.visit(node.value)

    def _mark_docstring(self, body: list[ast.stmt]) -> None:
        if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
                and isinstance(body[0].value.value, str):
            self._docstrings.add(id(body[0]))

    def generic_visit(self, node: ast.AST) -> None:
        if id(node) in self._annotations:
            return
        super().generic_visit(node)

    # Expressions.
    def visit_Compare(self, node: ast.Compare) -> None:
        for i, op in enumerate(node.ops):
            flip = _FLIP.get(type(op))
            if flip is not None:
                new = ast.Compare(_copy(node.left), [flip() if j == i else o for j, o in enumerate(node.ops)],
                                  [_copy(c) for c in node.comparators])  # type: ignore[misc]
                self.expr(node, f"ROR:{_SYM[type(op)]}->{_SYM[flip]}", new)
        self.generic_visit(node)

    def visit_BoolOp(self, node: ast.BoolOp) -> None:
        other = ast.Or() if isinstance(node.op, ast.And) else ast.And()
        self.expr(node, f"LOR:{_SYM[type(node.op)]}->{_SYM[type(other)]}",
                  ast.BoolOp(other, [_copy(v) for v in node.values]))  # type: ignore[misc]
        self.generic_visit(node)

    def visit_UnaryOp(self, node: ast.UnaryOp) -> None:
        if isinstance(node.op, ast.Not):
            self.expr(node, "NOT:drop", _copy(node.operand))  # type: ignore[arg-type]
        self.generic_visit(node)

    def visit_BinOp(self, node: ast.BinOp) -> None:
        new = _BIN.get(type(node.op))
        if new is not None and not _is_string(node):
            self.expr(node, f"AOR:{_SYM[type(node.op)]}->{_SYM[new]}",
                      ast.BinOp(_copy(node.left), new(), _copy(node.right)))  # type: ignore[arg-type]
        self.generic_visit(node)

    def visit_Constant(self, node: ast.Constant) -> None:
        v = node.value
        if isinstance(v, bool):
            self.expr(node, f"CONST:{v}->{not v}", ast.Constant(not v))
        elif isinstance(v, int):
            self.expr(node, f"CONST:{v}->{v + 1}", ast.Constant(v + 1))
            if v != 0:
                self.expr(node, f"CONST:{v}->{v - 1}", ast.Constant(v - 1))
        elif isinstance(v, float) and v not in (0.0,):
            self.expr(node, f"CONST:{v}->{v + 1}", ast.Constant(v + 1))

    def visit_JoinedStr(self, node: ast.JoinedStr) -> None:
        """Messages: not mutated (their wording is checked by a few tests only)."""

    # Statements.
    def visit_Return(self, node: ast.Return) -> None:
        if node.value is not None and not (isinstance(node.value, ast.Constant) and node.value.value is None):
            self.add(node, "RET:None", "return None")
        self.generic_visit(node)

    def visit_Expr(self, node: ast.Expr) -> None:
        if id(node) in self._docstrings:
            return
        if isinstance(node.value, ast.Call) and not _quiet(node.value):
            self.add(node, "DEL", "pass")
        self.generic_visit(node)

    def visit_Assign(self, node: ast.Assign) -> None:
        if not self._module_level(node):
            self.add(node, "DEL", "pass")
        self.generic_visit(node)

    def visit_AugAssign(self, node: ast.AugAssign) -> None:
        self.add(node, "DEL", "pass")
        new = _BIN.get(type(node.op))
        if new is not None:
            self.add(node, f"AUG:{_SYM[type(node.op)]}=->{_SYM[new]}=",
                     ast.unparse(ast.AugAssign(node.target, new(), node.value)))  # type: ignore[arg-type]
        self.generic_visit(node)

    def visit_Delete(self, node: ast.Delete) -> None:
        self.add(node, "DEL", "pass")
        self.generic_visit(node)

    def visit_Raise(self, node: ast.Raise) -> None:
        self.add(node, "DEL", "pass")
        # The message is not mutated; the exception's arguments may hold logic, rarely.

    def _module_level(self, node: ast.stmt) -> bool:
        return node.col_offset == 0  # constants and tables: mutated through their values


def _is_string(node: ast.BinOp) -> bool:
    return any(isinstance(x, (ast.Constant, ast.JoinedStr)) and isinstance(getattr(x, "value", ""), str)
               for x in (node.left, node.right))


def _quiet(call: ast.Call) -> bool:
    f = call.func
    return isinstance(f, ast.Attribute) and f.attr in QUIET_CALLS and isinstance(f.value, ast.Name) \
        and f.value.id in ("log", "logger", "logging", "warnings")


def mutants_of(root: Path, path: str) -> list[Mutant]:
    """Every candidate mutant of one file (not yet checked to parse: see :func:`valid`)."""
    source = (root / path).read_text()
    finder = _Finder(path, source)
    finder.visit(ast.parse(source))
    return sorted(set(finder.out), key=lambda m: (m.line, m.col, m.op))


def valid(root: Path, m: Mutant) -> bool:
    """A mutant must change the text and still be Python."""
    source = (root / m.path).read_text()
    new = m.apply(source)
    try:
        ast.parse(new)
    except SyntaxError:
        return False
    return new != source


def files_of(root: Path, module: str) -> list[str]:
    p = root / module
    if p.is_file():
        return [module]
    return sorted(str(f.relative_to(root)) for f in p.rglob("*.py") if "__pycache__" not in f.parts
                  and f.name != "__init__.py")


def tests_for(path: str) -> list[str]:
    best = max((k for k in TESTS if path == k or path.startswith(k.rstrip("/") + "/")), key=len)
    return TESTS[best]


def module_of(path: str, modules: Sequence[str]) -> str:
    return max((m for m in modules if path == m or path.startswith(m.rstrip("/") + "/")), key=len)


def load_equivalent(path: Path = EQUIVALENT) -> dict[str, str]:
    """``id -- reason`` per line; ``#`` starts a comment line."""
    out: dict[str, str] = {}
    if not path.exists():
        return out
    for n, line in enumerate(path.read_text().splitlines(), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        mid, sep, reason = line.partition(" -- ")
        if not sep or not reason.strip():
            raise SystemExit(f"{path}:{n}: expected '<mutant id> -- <why it is equivalent>'")
        out[mid.strip()] = reason.strip()
    return out


# --------------------------------------------------------------- running --


def make_copy(rev: str | None) -> Path:
    """A scratch repository: the working tree's files (or a git revision's)."""
    dst = Path(tempfile.mkdtemp(prefix="clarc-mutate-"))
    if rev is not None:
        data = subprocess.run(["git", "archive", rev], cwd=ROOT, check=True, capture_output=True).stdout
        with tarfile.open(fileobj=BytesIO(data)) as tar:
            tar.extractall(dst, filter="data")
        return dst
    for name in COPY:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dst / name, symlinks=True, ignore=shutil.ignore_patterns(*SKIP_DIRS))
        elif src.exists():
            shutil.copy2(src, dst / name)
    return dst


@dataclass
class Result:
    id: str
    module: str
    status: str  # killed | survived | timeout | error | equivalent
    seconds: float
    diff: str = ""
    reason: str = ""
    tail: str = ""


# Loaded into the tests' pytest (-p): the property tests run at most N
# derandomised examples (their own @settings are clamped, not only the
# default), so that every mutant meets the same ones and a run stays bounded.
PLUGIN = """\
from hypothesis import settings
settings.register_profile("mutate", max_examples={examples}, derandomize=True, database=None,
                          deadline=None)
_init = settings.__init__
def _clamped(self, parent=None, **kw):
    if kw.get("max_examples", 0) > {examples}:
        kw["max_examples"] = {examples}
    _init(self, parent, **kw)
settings.__init__ = _clamped
"""


def run_tests(repo: Path, tests: list[str], timeout: float, examples: int = 25) -> tuple[str, float, str]:
    """('passed' | 'failed' | 'timeout' | 'error', seconds, the output's last lines)."""
    (repo / "_mutate_profile.py").write_text(PLUGIN.format(examples=examples))
    env = {k: v for k, v in os.environ.items() if k != "CI"}  # CI would load the suite's own profile
    env.update(PYTHONPATH=str(repo), PYTHONDONTWRITEBYTECODE="1")
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "-p", "_mutate_profile",
           "--hypothesis-profile=mutate", "--no-header", "-o", "addopts=", *tests]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=repo, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True)
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)  # the tests' own subprocesses too
        proc.communicate()
        return "timeout", time.perf_counter() - t0, ""
    tail = "\n".join(out.strip().splitlines()[-3:])
    status = {0: "passed", 1: "failed", 2: "failed"}.get(proc.returncode, "error")
    return status, time.perf_counter() - t0, tail


def check_copy(repo: Path) -> None:
    """The copy's packages, not the checkout's (an editable install would win otherwise)."""
    env = {**os.environ, "PYTHONPATH": str(repo)}
    got = subprocess.run([sys.executable, "-c", "import clarc; print(clarc.__file__)"], cwd=repo, env=env,
                         capture_output=True, text=True, check=True).stdout.strip()
    if not Path(got).resolve().is_relative_to(repo.resolve()):
        raise SystemExit(f"mutate: the tests would import clarc from {got}, not from the copy {repo}")


def select(root: Path, modules: Sequence[str], per_module: int | None, seed: int,
           ids: Sequence[str]) -> list[Mutant]:
    chosen: list[Mutant] = []
    for module in modules:
        pool = [m for f in files_of(root, module) for m in mutants_of(root, f)]
        if ids:
            chosen += [m for m in pool if m.id in ids]
            continue
        # Sample first, check after (parsing every candidate takes a minute).
        random.Random(f"{seed}:{module}").shuffle(pool)
        picked: list[Mutant] = []
        for m in pool:
            if per_module is not None and len(picked) >= per_module:
                break
            if valid(root, m):
                picked.append(m)
        chosen += sorted(picked, key=lambda m: (m.path, m.line, m.col, m.op))
    return chosen


def run(mutants: list[Mutant], modules: Sequence[str], repo: Path, equivalent: dict[str, str],
        timeout_factor: float, verbose: bool, examples: int = 25) -> Iterator[Result]:
    baseline: dict[tuple[str, ...], float] = {}
    for m in mutants:
        module = module_of(m.path, modules)
        tests = tests_for(m.path)
        if m.id in equivalent:
            yield Result(m.id, module, "equivalent", 0.0, m.diff((repo / m.path).read_text()),
                         equivalent[m.id])
            continue
        key = tuple(tests)
        if key not in baseline:
            status, seconds, tail = run_tests(repo, tests, 1800.0, examples)
            if status != "passed":
                raise SystemExit(f"mutate: the unmutated tests fail ({' '.join(tests)}):\n{tail}")
            baseline[key] = seconds
            if verbose:
                print(f"  baseline {' '.join(tests)}: {seconds:.1f} s", file=sys.stderr)
        target = repo / m.path
        original = target.read_text()
        diff = m.diff(original)
        target.write_text(m.apply(original))
        try:
            status, seconds, tail = run_tests(repo, tests, timeout_factor * baseline[key] + 15.0, examples)
        finally:
            target.write_text(original)
        status = {"failed": "killed", "passed": "survived"}.get(status, status)
        yield Result(m.id, module, status, seconds, diff, tail=tail if status == "error" else "")


def _changes(diff: str) -> list[str]:
    """A diff's removed and added lines (without the hunk positions)."""
    return [x for x in diff.splitlines() if x[:1] in "+-" and not x.startswith(("+++", "---"))]


def summarise(results: list[Result], modules: Sequence[str]) -> dict[str, dict[str, float]]:
    out: dict[str, dict[str, float]] = {}
    for module in list(modules) + ["all"]:
        rs = [r for r in results if module == "all" or r.module == module]
        if not rs:
            continue
        c = {s: sum(r.status == s for r in rs) for s in ("killed", "timeout", "survived", "error", "equivalent")}
        scored = len(rs) - c["equivalent"]
        out[module] = {**c, "total": len(rs),
                       "score": round(100.0 * (c["killed"] + c["timeout"]) / scored, 1) if scored else 100.0,
                       "seconds": round(sum(r.seconds for r in rs), 1)}
    return out


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mutate", description=__doc__.split("\n\n")[0])
    p.add_argument("--module", action="append", help=f"a package folder or file (default: {', '.join(MODULES)})")
    p.add_argument("--per-module", type=int, default=None, help="sample this many mutants per module")
    p.add_argument("--limit", type=int, default=None, help="run at most this many mutants in all")
    p.add_argument("--seed", type=int, default=1, help="the sampling seed (default 1)")
    p.add_argument("--id", action="append", default=[], help="run this mutant (repeatable)")
    p.add_argument("--rerun", metavar="JSON",
                   help="run again the survivors (and errors) of an earlier --json report, after new tests; "
                        "the report merges the two")
    p.add_argument("--rev", help="mutate a git revision (git archive) instead of the working tree")
    p.add_argument("--timeout-factor", type=float, default=3.0,
                   help="a mutant's time limit: this times the unmutated tests' time, plus 15 s")
    p.add_argument("--examples", type=int, default=25,
                   help="at most this many hypothesis examples per property test (derandomised; default 25)")
    p.add_argument("--list", action="store_true", help="list the selected mutants and exit")
    p.add_argument("--json", metavar="FILE", help="write every result and the summary to FILE ('-': stdout)")
    p.add_argument("--keep", action="store_true", help="keep the scratch copy")
    p.add_argument("-v", "--verbose", action="store_true")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    modules = args.module or MODULES
    for m in modules:
        if not (ROOT / m).exists():
            print(f"mutate: no module {m}", file=sys.stderr)
            return 2
    equivalent = load_equivalent()
    earlier: list[Result] = []
    ids = list(args.id)
    if args.rerun:
        prev = json.loads(Path(args.rerun).read_text())
        earlier = [Result(**r) for r in prev["results"]]
        ids += [r.id for r in earlier if r.status in ("survived", "error")]
        args.seed, args.per_module = prev["seed"], prev["per_module"]
        if not ids:
            print("mutate: nothing survived in that report", file=sys.stderr)
            return 0
    repo = make_copy(args.rev)
    try:
        mutants = select(repo, modules, args.per_module, args.seed, ids)
        if args.rerun and len(mutants) < len(set(ids)):
            missing = sorted(set(ids) - {m.id for m in mutants})
            print(f"mutate: no longer in the source (it changed): {', '.join(missing)}", file=sys.stderr)
        if args.limit is not None:
            mutants = mutants[:args.limit]
        if args.list:
            for m in mutants:
                print(m.id + ("  (equivalent)" if m.id in equivalent else ""))
            print(f"{len(mutants)} mutants", file=sys.stderr)
            return 0
        check_copy(repo)
        t0 = time.perf_counter()
        results: list[Result] = []
        for i, r in enumerate(run(mutants, modules, repo, equivalent, args.timeout_factor, args.verbose,
                                  args.examples), 1):
            results.append(r)
            print(f"[{i}/{len(mutants)}] {r.status:10} {r.seconds:6.1f} s  {r.id}", file=sys.stderr, flush=True)
        wall = time.perf_counter() - t0
        if earlier:  # the earlier report, with the mutants run again replaced
            again = {r.id: r for r in results}
            before = {r.id: r.diff for r in earlier}
            for r in results:  # an id names file:line:col: if the file changed, it may be another mutant
                if r.id in before and _changes(before[r.id]) != _changes(r.diff):
                    print(f"mutate: {r.id} is another mutant now (the source changed since the report)",
                          file=sys.stderr)
            results = [again.get(r.id, r) for r in earlier]
        summary = summarise(results, modules)
        print(f"\n{'module':28} {'total':>5} {'killed':>6} {'t/out':>5} {'surv':>5} {'equiv':>5} "
              f"{'error':>5} {'score':>6}")
        for module, s in summary.items():
            print(f"{module:28} {s['total']:5} {s['killed']:6} {s['timeout']:5} {s['survived']:5} "
                  f"{s['equivalent']:5} {s['error']:5} {s['score']:5.1f}%")
        print(f"\n{len(results)} mutants; this run: {len(mutants)} in {wall:.0f} s "
              f"(seed {args.seed}, per module {args.per_module})")
        for r in results:
            if r.status in ("survived", "error"):
                print(f"\n--- {r.status}: {r.id}\n{r.diff}{r.tail}")
        if args.json:
            doc = {"date": time.strftime("%Y-%m-%d"), "seed": args.seed, "per_module": args.per_module,
                   "examples": args.examples, "rerun_of": args.rerun,
                   "earlier_wall_s": prev["wall_s"] if args.rerun else None,
                   "wall_s": round(wall, 1), "summary": summary, "results": [asdict(r) for r in results]}
            text = json.dumps(doc, indent=1)
            if args.json == "-":
                print(text)
            else:
                Path(args.json).write_text(text + "\n")
        unknown = sorted(set(equivalent) - {m.id for f in modules for x in files_of(repo, f)
                                            for m in mutants_of(repo, x)}) if equivalent else []
        for u in unknown:
            print(f"mutate: {EQUIVALENT.name}: {u} is no mutant of the source any more", file=sys.stderr)
        return 0
    finally:
        if args.keep:
            print(f"mutate: the copy is kept in {repo}", file=sys.stderr)
        else:
            shutil.rmtree(repo, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
