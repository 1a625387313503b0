"""Output files written whole or not at all, and the ones that cannot be.

:func:`write_whole` is what every ``-o FILE`` of CLARC writes through:

- a regular file, new or old, is written to a temporary file beside it and
  renamed over it, so a reader (a CI upload step, an editor) never sees half
  of it and a failure leaves the old file as it was;
- a symbolic link is followed: its target is written that way, in the
  target's folder, and the link stays a link (the target of a dangling link
  is created, as the shell's ``>`` does);
- a device or a FIFO (``/dev/null``, ``/dev/stdout``, a named pipe) would be
  destroyed by a rename: it is opened and written into, once the content is
  complete;
- a folder or a socket is refused.

It lives in the DSR package, which imports nothing else of CLARC, so that
:mod:`clarc.dsr.draw` can use it; :mod:`clarc.files` turns its errors into
:class:`~clarc.errors.UsageError`.
"""

from __future__ import annotations

import errno
import io
import os
import stat
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

Writer = Callable[[BinaryIO], object]
"""Writes the content to the binary file it is given (it may seek and tell)."""


def output_target(path: str | os.PathLike[str]) -> tuple[Path, os.stat_result | None]:
    """Where writing ``path`` goes: the path with its symbolic links resolved,
    and what is there now (None: nothing yet).

    Raises:
        OSError: ``path`` cannot be written; its ``strerror`` says why and what
            to do (a folder, a socket, a missing folder, a loop of links).
    """
    p = Path(path)
    real = Path(os.path.realpath(p))
    via = f" ({p} is a link to {real})" if p.is_symlink() else ""
    try:
        st: os.stat_result | None = os.stat(real)
    except (FileNotFoundError, NotADirectoryError):  # nothing there (yet), or a file where a folder should be
        st = None
    except OSError as e:
        raise OSError(e.errno, f"{e.strerror}{via}", str(p)) from e
    if st is None:
        folder = real.parent if via else p.parent
        if not folder.is_dir():
            if folder.exists():
                raise NotADirectoryError(errno.ENOTDIR, f"{folder} is not a folder{via}", str(p))
            raise FileNotFoundError(errno.ENOENT, f"there is no folder {folder} (create it first){via}", str(p))
    elif stat.S_ISDIR(st.st_mode):
        raise IsADirectoryError(errno.EISDIR, f"it is a folder{via}; name a file in it", str(p))
    elif stat.S_ISSOCK(st.st_mode):
        raise OSError(errno.EOPNOTSUPP, f"it is a socket{via}; name a file, a FIFO or a device", str(p))
    return real, st


def write_whole(path: str | os.PathLike[str], write: Writer) -> Path:
    """Write what ``write`` writes to ``path``, whole or not at all (see the module).

    A regular file gets the permissions a new file would, or keeps those of
    the file it replaces. Returns where it was written (a link's target).

    Raises:
        OSError: the target cannot be written (see :func:`output_target`), or
            the write failed (a full disk, ``/dev/full``): no temporary file is
            left behind, and a regular file keeps its old content.
    """
    real, st = output_target(path)
    try:
        _write(real, st, write)
    except OSError as e:
        if not Path(path).is_symlink() or e.errno is None:
            raise
        raise OSError(e.errno, f"{e.strerror} ({path} is a link to {real})", str(path)) from e
    return real


def _write(real: Path, st: os.stat_result | None, write: Writer) -> None:
    if st is not None and not stat.S_ISREG(st.st_mode):
        buf = io.BytesIO()  # the whole content first: nothing half-made goes down a pipe
        write(buf)
        fd = os.open(real, os.O_WRONLY | getattr(os, "O_NOCTTY", 0))  # no O_CREAT: never a new file
        with os.fdopen(fd, "wb") as f:
            f.write(buf.getvalue())
        return
    mode = st.st_mode & 0o7777 if st is not None else _new_file_mode()
    fd, tmp = tempfile.mkstemp(dir=real.parent, prefix=f".{real.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, real)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def _new_file_mode() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask
