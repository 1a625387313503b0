"""Files written whole or not at all.

:func:`write_atomic` writes a temporary file beside the target and renames
it over the target, so a reader (a CI upload step, an editor) never sees
half a report, and a failure leaves the old file, if any, as it was.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from clarc.errors import UsageError


def write_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` through a temporary file and a rename.

    The folder must exist. The file gets the permissions a new file would
    (or keeps those of the file it replaces).

    Raises:
        UsageError: the folder is missing or not writable, ``path`` is a
            folder, or the write failed (a full disk); nothing is left behind.
    """
    target = Path(path)
    folder = target.parent
    if target.is_dir():
        raise UsageError(f"cannot write {target}: it is a folder; name a file in it")
    if not folder.is_dir():
        raise UsageError(f"cannot write {target}: there is no folder {folder} (create it first)"
                         if not folder.exists() else f"cannot write {target}: {folder} is not a folder")
    try:
        mode = target.stat().st_mode & 0o7777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    tmp: str | None = None
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{target.name}.", suffix=".tmp")
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, target)
        tmp = None
    except OSError as e:
        raise UsageError(f"cannot write {target}: {e.strerror or e}") from e
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass
