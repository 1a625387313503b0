"""Fuzzing the command line with every file format CLARC reads (issue 11, item 8).

Mutation-based: each real file of the repository (grammars, rule tests and
their snapshots, the ontology, the examples, scenarios, protocols, and a
journal written by a short session) is mutated -- bytes flipped, inserted
or deleted, lines duplicated or dropped, tokens replaced by hostile ones
(a NUL, invalid UTF-8, an alias bomb, a recursive alias, 300 nested '[', a
4,301-digit integer, a Python tag, a 200,000-character string) -- and run
through ``clarc.cli.main`` in-process by the commands that read it. Then
hypothesis drives the CLI's arguments. Every case must:

- return 0, 1 or 2, with no exception escaping ``main`` (run with
  ``CLARC_DEBUG=1``, so that main's last-resort handler lets a bug through);
- print no traceback;
- write every error as ``file:line:col:`` lines (a few messages are about
  a whole file and name only the file, see :data:`WHOLE_FILE`);
- finish within :data:`CASE_SECONDS` (``signal.setitimer``; a hang fails).

The mutations come from a fixed seed and hypothesis is derandomised, so a
run is the same on every machine; the whole module takes about a minute.
"""

from __future__ import annotations

import contextlib
import io
import random
import re
import shutil
import signal
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from clarc.cli import main

ROOT = Path(__file__).resolve().parents[1]
SEED = 20261217
CASE_SECONDS = 20.0
MUTANTS_PER_FILE = 3  # per file and command: about 400 cases in all
RUNS = 8              # `clarc run` cases (a session takes about a second)

pytestmark = pytest.mark.skipif(not hasattr(signal, "setitimer"), reason="needs signal.setitimer")

# Errors about a whole file name the file but no line (there is none to name).
WHOLE_FILE = re.compile(r"the file is larger than|cannot read (file|journal)|a record longer than")
# Lines that are no error: notes, hints, summaries, test reports, ...
NOT_AN_ERROR = re.compile(
    r"^\s*(hint:|note:|\d+ files? checked|\d+ passed|PASS|FAIL|coverage|never fired|interrupted|"
    r"wrote |session |total |outputs in |plan |usage:|clarc: error:|  |\s*$)")
POSITIONED = re.compile(r"^(clarc [a-z]+: |ERROR )?(?P<file>[^\s:][^:]*):(?P<line>\d+):(?P<col>\d+): \S")

# Findings in code other engineers own (clarc/session/**, clarc/commands/run.py and
# sessions.py, hal/**), reported to them under issue 11: matched narrowly, shown as
# warnings on every run instead of failing it, and to be deleted once fixed.
ELSEWHERE: tuple[tuple[re.Pattern[str], str], ...] = ()

HOSTILE: tuple[bytes, ...] = (
    b"\x00", b"\xff", b"\xc3", b"\xed\xa0\x80", b"\t", b"\r", b"\x1b[31m", b"\xef\xbb\xbf",
    b"[" * 300, b"{a: " * 120, b"9" * 4301, b"-" + b"9" * 200, b"1e308", b"nan", b".inf", b"-0",
    b"&a [*a]", b"*undefined", b"&x {y: *x}", b"!!python/object/apply:os.system ['echo pwned']",
    b"!!binary aGVsbG8=", b"!array {dtype: int64, data: [100000000000000000000000000000]}",
    b"!array {dtype: 'S1000000000', data: [a, b]}", b'{"__array__": {"dtype": "S1000000000", "data": ["a"]}}',
    b"<<: {a: 1}", b"? [a, b]\n: c", b"'" + b"x" * 200_000 + b"'", b"\"\\", b"'", b"---\n", b"...\n",
    b"%YAML 1.1\n", b"|-\n", b">\n", b"#", b"~", b"null", b"true", b"[]", b"{}", b"- ", b": ",
    b"$x", b"$", b"$x.y.z", b"-RT->", b"-is->", b"!", b"(", b")", b"**", b"9 ** 9 ** 9",
    b"'a' * 1000000000", b"__import__('os')", b"1:2:3:4:5:6:7:8:9:10:11:12:13:14:15:16:17:18",
    b"0x" + b"f" * 300, b"2e999", b"../../../../etc/passwd", b"/etc/passwd", b"/dev/zero",
    b'{"kind": "changeset"}', b'"time": 1e308', b'"time": NaN', b'"ops": [1]', b'"seq": -1',
)


def _laughs() -> bytes:
    lines = ["&l0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    for i in range(1, 9):
        lines.append(f"&l{i} [{', '.join([f'*l{i - 1}'] * 10)}]")
    return ("[" + ", ".join(lines) + "]").encode()


HOSTILE += (_laughs(),)


def _mutate(data: bytes, rng: random.Random) -> bytes:
    """One random mutation of ``data``: bytes, lines or tokens."""
    lines = data.split(b"\n")
    kind = rng.randrange(9)
    pos = rng.randrange(len(data) + 1)
    if kind == 0:  # flip a byte
        if not data:
            return b"\xff"
        i = rng.randrange(len(data))
        return data[:i] + bytes([data[i] ^ (1 << rng.randrange(8))]) + data[i + 1:]
    if kind == 1:  # insert a hostile token anywhere
        return data[:pos] + rng.choice(HOSTILE) + data[pos:]
    if kind == 2:  # delete a span
        return data[:pos] + data[pos + rng.randrange(1, 64):]
    if kind == 3:  # truncate
        return data[:pos]
    if kind == 4:  # duplicate a line
        i = rng.randrange(len(lines))
        return b"\n".join(lines[:i + 1] + [lines[i]] + lines[i + 1:])
    if kind == 5:  # drop a line
        i = rng.randrange(len(lines))
        return b"\n".join(lines[:i] + lines[i + 1:])
    if kind == 6:  # swap two lines
        i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
        lines[i], lines[j] = lines[j], lines[i]
        return b"\n".join(lines)
    if kind == 7:  # replace a token (a word, a number, a quoted string) by a hostile one
        tokens = list(re.finditer(rb"[A-Za-z_$][\w.]*|-?\d+(?:\.\d+)?|'[^'\n]*'|\"[^\"\n]*\"", data))
        if not tokens:
            return data + rng.choice(HOSTILE)
        m = rng.choice(tokens)
        return data[:m.start()] + rng.choice(HOSTILE) + data[m.end():]
    # replace a value after "key: " by a hostile one (keeps the YAML shape around it)
    values = list(re.finditer(rb"(?<=: )[^\n,}\]]+", data))
    if not values:
        return data + b"\n" + rng.choice(HOSTILE)
    m = rng.choice(values)
    return data[:m.start()] + rng.choice(HOSTILE) + data[m.end():]


_NUMBERS = (b"0", b"-1", b"1e308", b"99999", b"0.0001", b".nan", b"-0.5", b"3", b"1e-300")


def _mutate_number(data: bytes, rng: random.Random) -> bytes:
    """Replace one number by an odd one: the file stays valid YAML, so a session runs
    with it (a 1e308 s delay, a negative option, a NaN score)."""
    numbers = list(re.finditer(rb"(?<![\w.])\d+(?:\.\d+)?(?![\w.])", data))
    if not numbers:
        return data
    m = rng.choice(numbers)
    return data[:m.start()] + rng.choice(_NUMBERS) + data[m.end():]


# ------------------------------------------------------------------ running ---


class Hang(BaseException):
    """Raised by the timer in a case that runs too long (a BaseException: no
    ``except Exception`` in the code under test can swallow it)."""


@dataclass
class Outcome:
    argv: list[str]
    code: int | None
    out: str
    err: str
    seconds: float
    escaped: BaseException | None = None


def _on_timer(signum: int, frame: object) -> None:
    raise Hang()


def run_cli(argv: list[str]) -> Outcome:
    """``main(argv)`` in-process, its output captured, bounded by CASE_SECONDS."""
    out, err = io.StringIO(), io.StringIO()
    previous = signal.signal(signal.SIGALRM, _on_timer)
    signal.setitimer(signal.ITIMER_REAL, CASE_SECONDS)
    start = time.perf_counter()
    code: int | None = None
    escaped: BaseException | None = None
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(argv)
    except Hang as e:
        escaped = e
    except BaseException as e:  # noqa: BLE001 -- anything escaping main is what we look for
        escaped = e
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    return Outcome(argv, code, out.getvalue(), err.getvalue(), time.perf_counter() - start, escaped)


def problems(o: Outcome, *, usage: bool = False) -> list[str]:
    """What is wrong with an outcome (empty: nothing).

    With ``usage``, the arguments themselves were fuzzed: an error about them
    (``clarc CMD: no such file: ...``, argparse's ``usage:``) has no file
    position to give, and is one line.
    """
    found = []
    if isinstance(o.escaped, Hang):
        found.append(f"no answer within {CASE_SECONDS:g} s (a hang)")
    elif o.escaped is not None:
        found.append(f"exception escaped main: {type(o.escaped).__name__}: {str(o.escaped)[:300]}")
    elif o.code not in (0, 1, 2):
        found.append(f"exit code {o.code!r}")
    if "internal error:" in o.err:
        found.append(f"internal error (an exception main caught): {o.err[:500]!r}")
    for stream in (o.err, o.out):
        if "Traceback" in stream:
            found.append("traceback printed:\n" + stream[-2000:])
    lines = o.err.split("\n")  # not splitlines(): a file name may hold U+0085 or U+2028
    if usage:
        return found + [f"usage error on {len(errors)} lines: {o.err[:300]!r}"
                        for errors in [[x for x in lines if x.startswith("clarc ")]] if len(errors) > 1]
    for line in lines:
        if NOT_AN_ERROR.match(line) or WHOLE_FILE.search(line):
            continue
        if not POSITIONED.match(line):
            found.append(f"error line without file:line:col: {line[:300]!r}")
    return found


# ---------------------------------------------------------------- the files ---


@pytest.fixture(scope="module")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A copy of the project's data (so relative paths and the ontology resolve), and a
    journal written by a short session."""
    ws = tmp_path_factory.mktemp("fuzz")
    for folder in ("grammars", "rules", "examples", "scenarios", "protocols"):
        shutil.copytree(ROOT / folder, ws / folder)
    (ws / "pyproject.toml").write_text('[tool.clarc]\nontology = "rules/ontology.yaml"\n')
    o = run_cli(["run", "--scenario", str(ROOT / "scenarios" / "cooperative.yaml"), "--out",
                 str(ws / "session"), "--db", str(ws / "session.db"), "--quiet", "--max-minutes", "20"])
    assert o.code == 0, o
    shutil.copy(ws / "session" / "journal.jsonl", ws / "journal.jsonl")
    return ws


Commands = Callable[[Path, Path], list[list[str]]]


def _formats(ws: Path) -> list[tuple[str, list[Path], Commands]]:
    """(name, files, commands reading a file) for every format."""
    snap = ws / "examples" / "asking_barthel_item.yaml"
    speech = ws / "grammars" / "speech.yaml"
    tests = sorted((ws / "grammars" / "tests").glob("*.test.yaml"))
    return [
        ("grammar", sorted((ws / "grammars").glob("*.yaml")),
         lambda f, tmp: [["lint", str(f)], ["explain", str(f), str(snap)]]),
        ("rule test", tests, lambda f, tmp: [["test", str(f)], ["lint", str(f)]]),
        ("test snapshot", sorted((ws / "grammars" / "tests" / "snapshots").glob("*.yaml")),
         lambda f, tmp: [["show", str(f)], ["explain", str(speech), str(f)]]),
        ("ontology", [ws / "rules" / "ontology.yaml"],
         lambda f, tmp: [["lint", str(f), str(speech)], ["show", str(snap), "--ontology", str(f)]]),
        ("example snapshot", sorted((ws / "examples").glob("*.yaml")),
         lambda f, tmp: [["show", str(f)], ["plan", str(f), "--timeout", "3"], ["lint", str(f)]]),
        ("journal", [ws / "journal.jsonl"],
         lambda f, tmp: [["replay", str(f)], ["replay", str(f), "--at", "30"],
                         ["explain", str(speech), "--watch", str(f)]]),
    ]


@contextlib.contextmanager
def mutated(path: Path, data: bytes) -> Iterator[None]:
    original = path.read_bytes()
    path.write_bytes(data)
    try:
        yield
    finally:
        path.write_bytes(original)


def _report(failures: list[str]) -> str:
    """The message of a failing fuzz test; known findings elsewhere only warn."""
    new = []
    for f in failures:
        owner = next((why for rx, why in ELSEWHERE if rx.search(f)), None)
        if owner is None:
            new.append(f)
        else:
            warnings.warn(f"known, owned elsewhere ({owner}):\n{f}", stacklevel=2)
    return f"{len(new)} failing case(s):\n\n" + "\n\n".join(new[:15]) if new else ""


def test_mutated_files_give_clear_errors(workspace: Path, tmp_path: Path,
                                         monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)  # anything a command writes by default lands here
    monkeypatch.setenv("CLARC_DEBUG", "1")  # a bug escapes main, with its type, instead of one line
    rng = random.Random(SEED)
    failures: list[str] = []
    cases = 0
    for name, files, commands in _formats(workspace):
        # Journals get more mutants: one file, and the only format with three readers.
        per_file = MUTANTS_PER_FILE * (8 if name == "journal" else 3 if len(files) == 1 else 1)
        for f in files:
            data = f.read_bytes()
            for _ in range(per_file):
                mutant = _mutate(data, rng)
                if rng.random() < 0.3:
                    mutant = _mutate(mutant, rng)
                with mutated(f, mutant):
                    for argv in commands(f, tmp_path):
                        cases += 1
                        o = run_cli(argv)
                        for p in problems(o):
                            failures.append(f"{name} {f.name}, clarc {' '.join(argv)}\n"
                                            f"  mutant bytes: {mutant[:300]!r}...\n  {p}")
    assert cases > 300
    report = _report(failures)
    assert not report, report


def test_mutated_scenarios_and_protocols_run_or_give_clear_errors(
        workspace: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("CLARC_DEBUG", "1")
    rng = random.Random(SEED + 1)
    failures: list[str] = []
    scenarios = sorted((workspace / "scenarios").glob("*.yaml"))
    protocols = sorted((workspace / "protocols").glob("*.yaml"))
    ran = 0
    for i in range(RUNS):
        out = tmp_path / f"run{i}"
        if i % 2 == 0:
            target = rng.choice(scenarios)
            argv = ["run", "--scenario", str(target)]
        else:
            target = rng.choice(protocols)
            patient = {"mmse": "mmse_cooperative", "get_up_and_go": "get_up_and_go"}.get(target.stem,
                                                                                      "cooperative")
            argv = ["run", str(target), "--scenario", str(workspace / "scenarios" / f"{patient}.yaml")]
        argv += ["--out", str(out), "--db", str(tmp_path / "store.db"), "--quiet", "--max-minutes", "20"]
        # Half the cases keep the file valid (a number changed), so that a session runs.
        mutant = (_mutate_number if i < RUNS // 2 else _mutate)(target.read_bytes(), rng)
        with mutated(target, mutant):
            o = run_cli(argv)
        ran += o.code == 0
        for p in problems(o):
            failures.append(f"clarc {' '.join(argv)}\n  mutant bytes: {mutant[:300]!r}...\n  {p}")
    assert ran >= 2  # sessions did run with odd values, not only stop at the first error
    report = _report(failures)
    assert not report, report


# ------------------------------------------------------- the CLI's arguments ---

_COMMANDS = ("lint", "test", "show", "explain", "replay", "plan")
_OPTIONS = ("--format", "json", "github", "text", "--select", "--ignore", "C301", "X999", "--strict",
            "--list", "--explain", "--ontology", "--no-ontology", "-k", "(", ".*", "--coverage",
            "--fail-under", "nan", "1e308", "-1", "--rule", "nosuchrule", "--watch", "--at", "4m30s",
            "99999999999999999999", "inf", "-o", "out.png", "out.yaml", "out.json", "out.jpg", "out.dot",
            "--title", "--json", "--max-horizon", "0", "--timeout", "0.5", "--help", "--version", "-")


def _paths(ws: Path) -> list[str]:
    return [str(ws / "grammars" / "speech.yaml"), str(ws / "grammars" / "tests" / "speech.test.yaml"),
            str(ws / "examples" / "asking_barthel_item.yaml"), str(ws / "rules" / "ontology.yaml"),
            str(ws / "journal.jsonl"), str(ws / "grammars"), str(ws / "nosuchfile.yaml"),
            str(ws / "scenarios" / "cooperative.yaml"), str(ws / "protocols" / "barthel.yaml"), "/dev/null"]


def test_cli_arguments_never_give_a_traceback(workspace: Path, tmp_path: Path,
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("CLARC_DEBUG", "1")
    paths = _paths(workspace)
    word = st.one_of(st.sampled_from(_OPTIONS), st.sampled_from(paths),
                     st.text(st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00"),
                             max_size=12))
    failures: list[str] = []

    @settings(max_examples=150, deadline=None, derandomize=True, database=None,
              suppress_health_check=list(HealthCheck))
    @given(st.sampled_from(_COMMANDS), st.lists(word, max_size=6))
    def case(command: str, rest: list[str]) -> None:
        o = run_cli([command, *rest])
        for p in problems(o, usage=True):
            failures.append(f"clarc {' '.join(o.argv)}\n  {p}")

    case()
    report = _report(failures)
    assert not report, report
