"""Files written whole or not at all: ``clarc lint -o``, ``clarc test --junit``,
``clarc replay -o``.

:func:`write_atomic` writes a temporary file beside the target and renames
it over the target, so a reader (a CI upload step, an editor) never sees
half a report, and a failure leaves the old file, if any, as it was. A
symbolic link is followed (its target is written, the link stays); a device
or a FIFO (``-o /dev/null``, a named pipe) is written into, never replaced.
The rules are :mod:`clarc.dsr.files`', shared with the pictures of
:mod:`clarc.dsr.draw`; here its errors become :class:`UsageError`.
"""

from __future__ import annotations

import os

from clarc.dsr.files import output_target, write_whole
from clarc.errors import UsageError


def check_writable(path: str | os.PathLike[str]) -> None:
    """Fail now, before the work, when ``path`` could not be written: a folder,
    a socket, a missing folder.

    Raises:
        UsageError: why, and what to do.
    """
    try:
        output_target(path)
    except OSError as e:
        raise UsageError(f"cannot write {path}: {e.strerror or e}") from e


def write_atomic(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` (UTF-8) to ``path``, whole or not at all.

    The folder must exist. A new file gets the permissions a new file would
    (an old one keeps its own).

    Raises:
        UsageError: the folder is missing or not writable, ``path`` is a
            folder or a socket, or the write failed (a full disk,
            ``/dev/full``); nothing is left behind.
    """
    data = text.encode("utf-8")
    try:
        write_whole(path, lambda f: f.write(data))
    except OSError as e:
        raise UsageError(f"cannot write {path}: {e.strerror or e}") from e
