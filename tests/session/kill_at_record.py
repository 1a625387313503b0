"""``python kill_at_record.py N clarc-run-args...``: run ``clarc run`` in this
process and SIGKILL it the moment the journal's Nth record is on disk.

A real kill (the process gets no chance to clean up), at a point chosen by
record number, so a test can land it anywhere in a session, reproducibly:
between any two change sets, firings or notes, and on either side of the
results being stored. The journal flushes each record, so what is on disk at
the kill is what a crash at that instant would leave.
"""

from __future__ import annotations

import os
import signal
import sys

from clarc import cli
from clarc.dsr.journal import JournalWriter


def main() -> int:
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
