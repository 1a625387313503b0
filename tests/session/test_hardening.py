"""A session's files against hostile input: names that climb out of ``runs/``,
hand-edited journals, huge ids, text that is not UTF-8, protocol paths that
point at other files; its outputs private whatever the umask; a store that
two first runs open at once."""

from __future__ import annotations

import json
import multiprocessing
import os
import stat
from pathlib import Path

import pytest

from clarc.cli import main
from clarc.session.store import Store

SECRET = "root:x:0:0:the-first-line-of-a-private-file"


@pytest.fixture(scope="module")
def session(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A whole session started with umask 022 from a scenario whose name climbs
    out of ``runs/``: the folder it ran in."""
    where = tmp_path_factory.mktemp("hostile") / "here"
    where.mkdir()
    scenario = where / "escape.yaml"
    scenario.write_text('scenario: "../../../../elsewhere/ESCAPED"\nprotocol: barthel\n'
                        "default: {answer: 2, by: voice, after: 2s}\n", encoding="utf-8")
    old_cwd, old_umask = os.getcwd(), os.umask(0o022)
    try:
        os.chdir(where)
        assert main(["run", "--scenario", str(scenario), "--db", "cga.db", "--quiet"]) == 0
    finally:
        os.chdir(old_cwd)
        os.umask(old_umask)
    return where


def test_a_scenario_name_never_takes_the_outputs_out_of_runs(session):
    (out,) = (session / "runs").iterdir()
    assert out.name.endswith("-elsewhere-ESCAPED")
    assert (out / "results.json").is_file()
    assert not any(p.name == "ESCAPED" for p in session.parent.rglob("ESCAPED"))


def test_patient_data_is_private_whatever_the_umask(session):
    (out,) = (session / "runs").iterdir()
    files = [session / "cga.db", *(p for p in out.rglob("*") if p.is_file())]
    folders = [session / "runs", out, *(p for p in out.rglob("*") if p.is_dir())]
    assert {"journal.jsonl", "results.json", "transcript.txt", "report.html", "session.avi"} <= \
        {p.name for p in files}
    assert any(p.suffix == ".wav" for p in files), "the audio is patient data too"
    loose = [f"{p.relative_to(session)} {stat.filemode(p.stat().st_mode)}" for p in files
             if p.stat().st_mode & 0o077]
    loose += [f"{p.relative_to(session)}/ {stat.filemode(p.stat().st_mode)}" for p in folders
              if p.stat().st_mode & 0o077]
    assert not loose, loose


def _cut_journal(session: Path, tmp_path: Path, edit) -> Path:
    """A copy of the session as if killed half-way, with its journal edited by ``edit``."""
    (out,) = (session / "runs").iterdir()
    lines = (out / "journal.jsonl").read_text(encoding="utf-8").splitlines()
    records = [json.loads(line) for line in lines[: len(lines) // 2]]
    edit(records)
    cut = tmp_path / "cut"
    cut.mkdir()
    (cut / "journal.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records), encoding="utf-8")
    return cut


@pytest.mark.parametrize("edit, message", [
    (lambda rs: rs[-1].update(time=1e308), "a record's time must be a number of seconds"),
    (lambda rs: rs[-1].update(time=float("nan")), "a record's time must be a number of seconds"),
    (lambda rs: rs[-1].update(time=-1), "a record's time must be a number of seconds"),
    (lambda rs: rs[-1].update(time=rs[-2]["time"] - 5), "goes back"),
    (lambda rs: rs[0].update(protocol_file=[1, 2]), "'protocol_file' must be str or null, not list"),
    (lambda rs: rs[0].update(seed=True), "'seed' must be int, not bool"),
    (lambda rs: rs[0].update(realtime="yes"), "'realtime' must be bool, not str"),
    (lambda rs: rs[0].update(started="yesterday"), "not an ISO date"),
    (lambda rs: rs[0].update(lang="xx"), "lang must be en, es or fr"),
    (lambda rs: rs[0].update(session_id=10 ** 30), "out of range"),
    (lambda rs: rs[0].pop("protocol"), "has no 'protocol'"),
    (lambda rs: rs.pop(0), "no session start record"),
])
def test_a_hand_edited_journal_is_refused_with_its_line(session, tmp_path, capsys, edit, message):
    cut = _cut_journal(session, tmp_path, edit)
    assert main(["run", "--resume", str(cut), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert message in err
    assert f"{cut / 'journal.jsonl'}:" in err and "Traceback" not in err
    assert not (cut / "results.json").exists()


def test_a_protocol_path_never_echoes_the_file_it_points_at(tmp_path, capsys):
    private = tmp_path / "private.txt"
    private.write_text(SECRET + "\nsecond line\n", encoding="utf-8")
    scenario = tmp_path / "peek.yaml"
    scenario.write_text(f"scenario: peek\nprotocol: {private}\n", encoding="utf-8")
    assert main(["run", "--scenario", str(scenario), "--db", "none", "--out", str(tmp_path / "o"),
                 "--quiet"]) == 2
    err = capsys.readouterr().err
    assert SECRET not in err and "the-first-line" not in err
    assert f"{private}:1:1:" in err


def test_session_ids_and_text_the_store_cannot_take_are_clear_messages(tmp_path, capsys):
    db = tmp_path / "cga.db"
    with Store(db) as store:
        store.save_results(None, {"protocol": "barthel", "patient": "P001", "max_total": 100, "items": {
            "feeding": {"status": "answered", "option": 3, "score": 10, "by": "voice", "tries": 1}}})
    assert main(["sessions", "show", "99999999999999999999", "--db", str(db)]) == 2
    err = capsys.readouterr().err
    assert "no session 99999999999999999999" in err and "Traceback" not in err
    # A clinician id typed on a terminal that is not UTF-8 (argv's surrogate escapes).
    bad = b"C\xff01".decode("utf-8", "surrogateescape")
    assert main(["sessions", "review", "1", "feeding", "5", "--clinician", bad, "--db", str(db)]) == 2
    err = capsys.readouterr().err
    assert "not valid UTF-8" in err and "Traceback" not in err
    with Store(db) as store:
        assert store.session(1)["items"]["feeding"]["reviews"] == []  # nothing half-applied


def _open_new_store(path: str, barrier: multiprocessing.synchronize.Barrier, errors) -> None:
    barrier.wait()
    try:
        with Store(path) as store:
            store.ensure_patient("P001")
    except Exception as e:  # noqa: BLE001  (any failure is what this test reports)
        errors.put(f"{type(e).__name__}: {e}")


def test_first_runs_at_once_on_a_new_store_all_open_it(tmp_path):
    ctx = multiprocessing.get_context("spawn")
    errors = ctx.Queue()
    for round_ in range(4):
        path = str(tmp_path / f"new{round_}.db")
        barrier = ctx.Barrier(4)
        procs = [ctx.Process(target=_open_new_store, args=(path, barrier, errors)) for _ in range(4)]
        for p in procs:
            p.start()
        for p in procs:
            p.join(timeout=60)
            assert p.exitcode == 0
        assert stat.S_IMODE(os.stat(path).st_mode) == 0o600
    found = []
    while not errors.empty():
        found.append(errors.get())
    assert not found, found


def test_a_run_that_cannot_start_leaves_no_session_behind(tmp_path, capsys):
    out, db = tmp_path / "out", tmp_path / "cga.db"
    assert main(["run", "--hal", "nosuch", "--out", str(out), "--db", str(db), "--quiet"]) == 2
    assert "no profile named 'nosuch'" in capsys.readouterr().err
    assert not (out / "journal.jsonl").exists() and not db.exists()
    # The same --out takes the next run: nothing there says a session is in it.
    assert main(["run", "--out", str(out), "--db", "none", "--quiet", "--max-minutes", "0.5"]) in (0, 1)
    assert (out / "journal.jsonl").is_file()


@pytest.mark.parametrize("option, value", [("--speed", "nan"), ("--speed", "0"), ("--speed", "-1"),
                                           ("--max-minutes", "nan"), ("--max-minutes", "-1"),
                                           ("--max-minutes", "inf")])
def test_numbers_a_session_cannot_run_with_are_usage_errors(tmp_path, capsys, option, value):
    assert main(["run", option, value, "--out", str(tmp_path / "o"), "--db", "none"]) == 2
    assert "must be a number > 0" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
