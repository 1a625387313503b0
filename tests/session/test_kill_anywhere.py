"""Kills lose nothing, wherever they land.

A real session (``clarc run`` in its own process) is SIGKILLed right after
its Nth journal record, for N spread over the whole run, at every record
around the results being stored, and inside each item's second try; each is
resumed with ``clarc run --resume`` and must end with the answers and total
of the run that was never killed. A try the kill cut short is not counted
(the question asked again is free), so an item may end with one try fewer
than in the run never killed, never more.
"""

from __future__ import annotations

import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from clarc.dsr.journal import read_records

SCENARIO = "leaves_then_returns"  # late answers (second tries), a skip, help, a mishearing, an absence
DRIVER = Path(__file__).with_name("kill_at_record.py")
EVERY_NTH = 16  # kill points spread evenly over the run


def clarc_run(out: Path, db: Path, *extra: str, kill_at: int | str | None = None,
              scenario: str = SCENARIO) -> subprocess.CompletedProcess[str]:
    args = ["run", "--scenario", scenario, "--out", str(out), "--db", str(db), "--quiet", "--json", *extra]
    cmd = [sys.executable, str(DRIVER), str(kill_at), *args] if kill_at else \
        [sys.executable, "-m", "clarc.cli", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=240)


def answers(results: dict) -> dict:
    return {item: {k: r[k] for k in ("status", "option", "score", "by")} for item, r in results["items"].items()}


def tries(results: dict) -> dict:
    return {item: r["tries"] for item, r in results["items"].items()}


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, list[dict]]:
    tmp = tmp_path_factory.mktemp("reference")
    done = clarc_run(tmp / "run", tmp / "cga.db")
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout), [r for _, r in read_records(tmp / "run" / "journal.jsonl")]


def kill_points(records: list[dict]) -> list[int]:
    """Record numbers (1-based) to kill at: every n-th, the ones around storing the
    results, and the first records of every second try."""
    n = len(records)
    points = {1 + i * (n - 2) // (EVERY_NTH - 1) for i in range(EVERY_NTH)}
    for i, r in enumerate(records, 1):
        rule = r.get("rule") if r.get("kind") == "firing" else None
        if rule in ("store_results", "notify_clinician"):
            points |= {i - 1, i, i + 1}
        if rule == "repeat_options" and r.get("phase") == "done":
            points |= {i + 1, i + 4}  # the options being read out again / awaited
    return sorted(p for p in points if 1 <= p < n)  # killing at the last record kills nothing


@pytest.mark.slow
def test_a_session_killed_at_any_record_resumes_to_the_same_results(reference, tmp_path):
    expected, records = reference
    points = kill_points(records)
    assert len(points) >= EVERY_NTH

    def kill_and_resume(n: int) -> tuple[int, str, dict | None]:
        out, db = tmp_path / f"kill{n}", tmp_path / f"kill{n}.db"
        killed = clarc_run(out, db, kill_at=n)
        if killed.returncode != -9:
            return n, f"not killed (exit {killed.returncode}): {killed.stderr[-500:]}", None
        resumed = subprocess.run([sys.executable, "-m", "clarc.cli", "run", "--resume", str(out),
                                  "--quiet", "--json"], capture_output=True, text=True, timeout=240)
        if resumed.returncode != 0:
            return n, f"resume exit {resumed.returncode}: {resumed.stderr[-800:]}", None
        for name in ("results.json", "transcript.txt", "report.html"):
            if not (out / name).is_file():
                return n, f"no {name} after the resume", None
        return n, "", json.loads(resumed.stdout)

    with ThreadPoolExecutor(max_workers=2) as pool:  # two processes at a time: this machine's cores
        outcomes = list(pool.map(kill_and_resume, points))
    problems = []
    for n, error, results in outcomes:
        if error:
            problems.append(f"killed at record {n}: {error}")
            continue
        assert results is not None
        extra = {k: (t, tries(expected)[k]) for k, t in tries(results).items() if t > tries(expected)[k]}
        if extra or tries(results).keys() != tries(expected).keys():
            problems.append(f"killed at record {n}: more tries than the run never killed: {extra}")
        if answers(results) != answers(expected) or results["total"] != expected["total"]:
            diff = {k: (v, answers(results).get(k)) for k, v in answers(expected).items()
                    if answers(results).get(k) != v}
            problems.append(f"killed at record {n} ({records[n - 1].get('kind')} "
                            f"{records[n - 1].get('rule') or records[n - 1].get('event') or ''}): "
                            f"total {results['total']} vs {expected['total']}; {diff}")
    assert not problems, "\n".join(problems)


def test_results_stored_but_outputs_missing_are_rebuilt_by_resume(reference, tmp_path):
    """The kill lands after the store took the results, before the files were written."""
    expected, records = reference
    stored = next(i for i, r in enumerate(records, 1)
                  if r.get("kind") == "firing" and r.get("rule") == "store_results" and r.get("phase") == "done")
    out, db = tmp_path / "run", tmp_path / "cga.db"
    killed = clarc_run(out, db, kill_at=stored)
    assert killed.returncode == -9
    assert not (out / "results.json").exists()
    resumed = subprocess.run([sys.executable, "-m", "clarc.cli", "run", "--resume", str(out), "--quiet",
                              "--json"], capture_output=True, text=True, timeout=240)
    assert resumed.returncode == 0, resumed.stderr
    results = json.loads((out / "results.json").read_text())
    assert answers(results) == answers(expected) and results["total"] == expected["total"]
    assert results["status"] == "done"
    assert (out / "report.html").is_file() and (out / "transcript.txt").is_file()
    from clarc.session.store import Store
    with Store(db) as store:
        (row,) = store.sessions()
        assert row["status"] == "done" and row["total"] == expected["total"]
        # The clinician is told once, whether the kill came before or after the message.
        assert len(store.notifications()) == 1
    # Once rebuilt, the session is over: a second resume says so and changes nothing.
    again = subprocess.run([sys.executable, "-m", "clarc.cli", "run", "--resume", str(out), "--quiet"],
                           capture_output=True, text=True, timeout=120)
    assert again.returncode == 2 and "ended already" in again.stderr


def test_an_interrupted_session_killed_while_storing_is_finished_by_resume(tmp_path):
    """The patient never came back: the clinician was called and the session is being
    stored as interrupted (resumable) when the kill comes, before the clinician is told."""
    out, db = tmp_path / "run", tmp_path / "cga.db"
    killed = clarc_run(out, db, kill_at="clarc.session.store:Store.mark_interrupted", scenario="long_absence")
    assert killed.returncode == -9
    resumed = subprocess.run([sys.executable, "-m", "clarc.cli", "run", "--resume", str(out), "--quiet",
                              "--json"], capture_output=True, text=True, timeout=240)
    assert resumed.returncode == 1, resumed.stderr  # an interrupted session: exit 1, as the run would
    results = json.loads((out / "results.json").read_text())
    assert results["status"] == "interrupted" and results["reason"]
    from clarc.session.store import Store
    with Store(db) as store:
        (row,) = store.sessions()
        assert row["status"] == "interrupted"
        assert [n for n in store.notifications() if "was interrupted" in n["message"]]
