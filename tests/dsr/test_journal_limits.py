"""Hostile journals: one clear file:line:col error from read_journal, replay and the CLI.

Invalid UTF-8 and a 100,000-deep array gave a UnicodeDecodeError and a
RecursionError traceback in `clarc replay` and `clarc explain --watch`.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from clarc.cli import main
from clarc.dsr import JournalError, limits, read_journal, replay

GOOD = ('{"kind": "changeset", "seq": 1, "agent": "a", "lamport": 1, "time": 0.0, "ops": '
        '[{"op": "insert_node", "name": "world", "type": "world", "attrs": {}}]}\n')
ROOT = Path(__file__).resolve().parents[2]


def _journal(tmp_path: Path, second_line: bytes) -> Path:
    path = tmp_path / "journal.jsonl"
    path.write_bytes(GOOD.encode() + second_line + b"\n")
    return path


def _error(path: Path) -> JournalError:
    with pytest.raises(JournalError) as info:
        list(read_journal(path))
    return info.value


def test_invalid_utf8_is_reported_at_the_bad_byte(tmp_path: Path):
    e = _error(_journal(tmp_path, b'{"kind": "n\xc3\xa9\xff"}'))
    assert (e.line, e.column) == (2, 13) and "invalid UTF-8 (byte 0xff)" in e.message


def test_a_100000_deep_array_is_refused_at_the_first_level_too_many(tmp_path: Path):
    e = _error(_journal(tmp_path, b'{"kind": ' + b"[" * 100_000 + b"]" * 100_000 + b"}"))
    assert (e.line, e.column) == (2, 10 + limits.MAX_DEPTH - 1)
    assert f"deeper than {limits.MAX_DEPTH} levels" in e.message


def test_brackets_inside_strings_do_not_count(tmp_path: Path):
    text = '{"kind": "note", "text": "' + "[" * 500 + '"}'
    assert list(read_journal(_journal(tmp_path, text.encode()))) != []


def test_a_huge_integer_is_refused(tmp_path: Path):
    e = _error(_journal(tmp_path, b'{"kind": "changeset", "seq": ' + b"9" * 5000 + b"}"))
    assert (e.line, e.column) == (2, 30) and "more than 100 digits" in e.message


def test_an_overlong_record_is_refused_without_reading_it_whole(tmp_path: Path, monkeypatch):
    monkeypatch.setattr(limits, "MAX_RECORD_BYTES", 1000)
    e = _error(_journal(tmp_path, b'{"kind": "x", "pad": "' + b"x" * 5000 + b'"}'))
    assert e.line == 2 and "longer than 1,000 bytes" in e.message


@pytest.mark.parametrize("record", [
    b'{"kind": "changeset"}',
    b'{"kind": "changeset", "seq": 2, "agent": "a", "lamport": 2, "time": 1, "ops": [1]}',
    b'{"kind": "changeset", "seq": 2, "agent": "a", "lamport": 2, "time": 1, "ops": {"a": 1}}',
    b'{"kind": "changeset", "seq": 2, "agent": "a", "lamport": 2, "time": 1, "ops": [{"op": "x"}]}',
    b'[1, 2]', b'\x00', b'{"kind": "changeset", "seq": "\x00"}',
])
def test_malformed_records_are_one_error_at_their_line(tmp_path: Path, record: bytes):
    e = _error(_journal(tmp_path, record))
    assert e.line == 2 and e.column >= 1 and str(e).startswith(f"{e.file}:2:")


def test_a_change_set_the_dsr_rejects_is_reported_at_its_line(tmp_path: Path):
    bad = GOOD.replace('"seq": 1', '"seq": 2')  # inserts "world" a second time
    path = _journal(tmp_path, bad.strip().encode())
    with pytest.raises(JournalError) as info:
        replay(path)
    assert info.value.line == 2


@pytest.mark.parametrize("second_line", [b'{"kind": "n\xff"}', b"[" * 100_000,
                                         b'{"seq": ' + b"9" * 5000 + b"}"])
@pytest.mark.parametrize("command", [["replay"], ["explain", str(ROOT / "grammars" / "speech.yaml"),
                                                   "--watch"]])
def test_the_cli_reports_one_line_and_exits_2(tmp_path: Path, capsys, command: list[str],
                                              second_line: bytes):
    path = _journal(tmp_path, second_line)
    assert main([*command, str(path), "--no-ontology"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert "Traceback" not in "\n".join(err)
    assert err[0].startswith(f"clarc {command[0]}: {path}:2:")


def test_an_array_dtype_cannot_make_numpy_allocate_gigabytes(tmp_path: Path):
    record = ('{"kind": "changeset", "seq": 2, "agent": "a", "lamport": 2, "time": 1, "ops": '
              '[{"op": "update_node", "name": "world", "attrs": {"v": {"__array__": '
              '{"dtype": "S1000000000", "data": ["a", "b", "c"]}}}}]}')
    e = _error(_journal(tmp_path, record.encode()))
    assert e.line == 2 and "is not allowed" in e.message
