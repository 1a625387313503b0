"""``python kill_at_record.py N clarc-run-args...``: run ``clarc run`` in this
process and SIGKILL it the moment the journal's Nth record is on disk.

``python kill_at_record.py module:Class.method clarc-run-args...``: SIGKILL it
right after the first call of that method returns (e.g. the store's
``save_results``, between which and the next record nothing is journalled).

A real kill (the process gets no chance to clean up), at a point chosen by
record number, so a test can land it anywhere in a session, reproducibly:
between any two change sets, firings or notes, and on either side of the
results being stored. The journal flushes each record, so what is on disk at
the kill is what a crash at that instant would leave.
"""

from __future__ import annotations

import importlib
import os
import signal
import sys

from clarc import cli
from clarc.dsr.journal import JournalWriter


def kill_after_call(target: str) -> None:
    module, _, attr = target.partition(":")
    owner_name, _, method = attr.partition(".")
    owner = getattr(importlib.import_module(module), owner_name)
    real = getattr(owner, method)

    def call_then_die(*args, **kwargs):  # type: ignore[no-untyped-def]
        real(*args, **kwargs)
        os.kill(os.getpid(), signal.SIGKILL)

    setattr(owner, method, call_then_die)


def main() -> int:
    if not sys.argv[1].isdigit():
        kill_after_call(sys.argv[1])
        return cli.main(sys.argv[2:])
    n = int(sys.argv[1])
    written = [0]
    write_record = JournalWriter.write_record

    def counted(self: JournalWriter, record: dict) -> None:  # type: ignore[type-arg]
        write_record(self, record)
        written[0] += 1
        if written[0] == n:
            os.kill(os.getpid(), signal.SIGKILL)

    JournalWriter.write_record = counted  # type: ignore[method-assign]
    return cli.main(sys.argv[2:])


if __name__ == "__main__":
    sys.exit(main())
