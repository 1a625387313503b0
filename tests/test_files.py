"""Output files (`clarc lint -o`, `clarc test --junit`): links followed, devices and FIFOs written into.

A regular file is replaced atomically; what would be destroyed by a rename
(a device, a FIFO, the link a user pointed at) is not. Nothing under /dev is
ever created, deleted or replaced here: the ``dev_untouched`` fixture makes
any attempt fail the test instead of happening.
"""

from __future__ import annotations

import os
import socket
import stat
import tempfile
import threading
from pathlib import Path
from typing import Any

import pytest

from clarc.cli import main
from clarc.dsr.files import write_whole
from clarc.errors import UsageError
from clarc.files import check_writable, write_atomic

ROOT = Path(__file__).resolve().parents[1]
GRAMMAR = ROOT / "grammars" / "speech.yaml"


def _under_dev(path: Any) -> bool:
    return path is not None and os.path.realpath(os.fspath(path)).startswith("/dev/")


@pytest.fixture
def dev_untouched(monkeypatch: pytest.MonkeyPatch) -> None:
    """A temporary file in /dev or a rename onto it fails the test, before it happens."""
    real_mkstemp, real_replace, real_rename = tempfile.mkstemp, os.replace, os.rename

    def mkstemp(*args: Any, dir: Any = None, **kwargs: Any) -> Any:
        if _under_dev(os.path.join(os.fspath(dir), "x") if dir is not None else None):
            raise AssertionError(f"a temporary file in {dir}")
        return real_mkstemp(*args, dir=dir, **kwargs)

    def guarded(real: Any) -> Any:
        def move(src: Any, dst: Any, **kwargs: Any) -> None:
            if _under_dev(dst):
                raise AssertionError(f"{dst} would be replaced")
            real(src, dst, **kwargs)
        return move

    monkeypatch.setattr(tempfile, "mkstemp", mkstemp)
    monkeypatch.setattr(os, "replace", guarded(real_replace))
    monkeypatch.setattr(os, "rename", guarded(real_rename))


def char_device(path: str) -> bool:
    try:
        return stat.S_ISCHR(os.stat(path).st_mode)
    except OSError:
        return False


def read_fifo(fifo: Path) -> tuple[threading.Thread, list[bytes]]:
    """A reader of ``fifo`` in a thread (opening a FIFO waits for the other end)."""
    got: list[bytes] = []

    def read() -> None:
        with open(fifo, "rb") as f:
            got.append(f.read())

    t = threading.Thread(target=read, daemon=True)
    t.start()
    return t, got


def test_a_fifo_is_written_into_and_stays_a_fifo(tmp_path: Path):
    fifo = tmp_path / "report.sarif"
    os.mkfifo(fifo)
    reader, got = read_fifo(fifo)
    write_atomic(fifo, "the whole report\n")
    reader.join(timeout=10)
    assert got == [b"the whole report\n"]
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert [p.name for p in tmp_path.iterdir()] == ["report.sarif"]  # no temporary file


@pytest.mark.skipif(not char_device("/dev/null"), reason="no /dev/null character device here")
def test_dev_null_is_written_into_not_replaced(dev_untouched: None, tmp_path: Path, capsys):
    write_atomic("/dev/null", "a report nobody reads\n")
    assert main(["lint", str(GRAMMAR), "--format", "sarif", "-o", "/dev/null"]) == 0
    assert capsys.readouterr().err == ""
    assert char_device("/dev/null")


@pytest.mark.skipif(not char_device("/dev/full"), reason="no /dev/full character device here")
def test_dev_full_is_a_clear_error_and_stays_a_device(dev_untouched: None, tmp_path: Path, capsys):
    with pytest.raises(UsageError, match="^cannot write /dev/full: No space left on device$"):
        write_atomic("/dev/full", "x" * 100)
    assert main(["lint", str(GRAMMAR), "--format", "sarif", "-o", "/dev/full"]) == 2
    err = capsys.readouterr().err
    assert "cannot write /dev/full: No space left on device" in err and "Traceback" not in err
    link = tmp_path / "report.sarif"
    link.symlink_to("/dev/full")
    with pytest.raises(UsageError) as e:
        write_atomic(link, "x")
    assert str(e.value) == f"cannot write {link}: No space left on device ({link} is a link to /dev/full)"
    assert link.is_symlink() and char_device("/dev/full")


def test_a_link_to_a_file_writes_the_file_and_stays_a_link(tmp_path: Path):
    (tmp_path / "reports").mkdir()
    target = tmp_path / "reports" / "real.sarif"
    target.write_text("old\n")
    target.chmod(0o640)
    link = tmp_path / "link.sarif"
    link.symlink_to(Path("reports") / "real.sarif")  # relative, as `ln -s` makes them
    write_atomic(link, "new\n")
    assert link.is_symlink() and os.readlink(link) == os.path.join("reports", "real.sarif")
    assert target.read_text() == "new\n"
    assert target.stat().st_mode & 0o777 == 0o640  # the file it replaces keeps its permissions
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["link.sarif", "real.sarif", "reports"]


def test_a_dangling_link_creates_its_target_as_the_shell_does(tmp_path: Path):
    link = tmp_path / "out.xml"
    link.symlink_to(tmp_path / "results.xml")
    write_atomic(link, "<testsuites/>\n")
    assert link.is_symlink() and (tmp_path / "results.xml").read_text() == "<testsuites/>\n"


def test_a_link_into_a_missing_folder_says_where_it_points(tmp_path: Path):
    link = tmp_path / "out.sarif"
    link.symlink_to(tmp_path / "gone" / "out.sarif")
    with pytest.raises(UsageError) as e:
        write_atomic(link, "x")
    assert str(e.value) == (f"cannot write {link}: there is no folder {tmp_path / 'gone'} (create it first) "
                            f"({link} is a link to {tmp_path / 'gone' / 'out.sarif'})")
    assert link.is_symlink() and not (tmp_path / "gone").exists()


def test_a_loop_of_links_is_a_message(tmp_path: Path):
    (tmp_path / "a").symlink_to(tmp_path / "b")
    (tmp_path / "b").symlink_to(tmp_path / "a")
    with pytest.raises(UsageError, match="cannot write .*a: Too many levels of symbolic links"):
        write_atomic(tmp_path / "a", "x")


def test_a_folder_even_through_a_link_stays_an_error(tmp_path: Path):
    (tmp_path / "out").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "out")
    for p in (tmp_path / "out", tmp_path / "link"):
        with pytest.raises(UsageError, match="it is a folder.*; name a file in it"):
            write_atomic(p, "x")
    assert list((tmp_path / "out").iterdir()) == [] and (tmp_path / "link").is_symlink()


def test_a_socket_is_refused_before_any_work(tmp_path: Path):
    path = tmp_path / "s.sock"
    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as s:
        s.bind(str(path))
        with pytest.raises(UsageError, match="it is a socket; name a file, a FIFO or a device"):
            check_writable(path)
        with pytest.raises(UsageError, match="it is a socket"):
            write_atomic(path, "x")
        assert stat.S_ISSOCK(os.lstat(path).st_mode)


def test_a_failing_writer_leaves_the_old_file_and_nothing_down_a_pipe(tmp_path: Path):
    old = tmp_path / "g.png"
    old.write_bytes(b"old")

    def half(f: Any) -> None:
        f.write(b"half a pic")
        raise OSError(28, "No space left on device")

    with pytest.raises(OSError):
        write_whole(old, half)
    assert old.read_bytes() == b"old" and [p.name for p in tmp_path.iterdir()] == ["g.png"]
    fifo = tmp_path / "pipe.png"
    os.mkfifo(fifo)
    with pytest.raises(OSError):  # the content is made before the FIFO is opened: no reader needed
        write_whole(fifo, half)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
