"""The parent's side of the voice's worker process (see :mod:`hal.tts.worker`).

:class:`Worker` is one worker process: it starts it, waits for its hello,
sends render requests and reads the replies with a deadline, and turns
every way the worker can fail into one :class:`WorkerFailure` with a
:class:`FailureKind`. Retrying and giving up are the backend's business
(:class:`hal.tts.espeak.EspeakTTS`).

Why ``subprocess`` and JSON Lines over pipes, not ``multiprocessing``: the
worker needs nothing of the parent (no pickled state, no re-import of the
parent's ``__main__``, which the spawn context does and which is a test
runner or the CLI here), its death is a plain exit status (``-11`` is
SIGSEGV), its pid is known at once, and closing its stdin is a shutdown
that also happens when the parent dies. Replies are read with
``select`` and a deadline, so a hung worker is a timeout, not a hung robot.

A worker that failed is killed and reaped at once (:meth:`Worker.stop`):
no zombie, no second worker left running. Its stderr goes to a private
temporary file, read back to explain a failure (a pipe could fill and
block the worker).
"""

from __future__ import annotations

import contextlib
import json
import os
import select
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any, cast

import hal
from hal.base import BackendUnavailable, DeviceError
from hal.tts import FailureKind
from hal.tts import worker as _worker
from hal.tts.cache import wav_problem

__all__ = ["FailureKind", "FaultPlan", "Hello", "Worker", "WorkerFailure"]

#: The longest reply line taken: a worker that streams without newlines is garbage.
_MAX_LINE = 1 << 20


class WorkerFailure(DeviceError):
    """A worker failed a request or its start; ``kind`` says how."""

    def __init__(self, kind: FailureKind, message: str) -> None:
        super().__init__(message)
        self.kind = kind


@dataclass(frozen=True)
class Hello:
    """What a worker says when it is ready."""

    pid: int
    espeak: str
    pyttsx3: str
    voices: frozenset[str]

    @property
    def engine(self) -> str:
        """The engine's versions, as the audio cache keys them."""
        return f"espeak-ng {self.espeak}; pyttsx3 {self.pyttsx3}"


@dataclass(frozen=True)
class FaultPlan:
    """Faults to inject, parsed from the backend's ``fault`` option (tests only).

    The option is a comma-separated list of ``KIND@WHEN``: ``WHEN`` is a
    number N (the Nth render sent to a worker fails on its first attempt;
    the retry is clean), ``*`` (every render attempt: speech is impossible),
    ``start`` (every worker start) or ``restart`` (every start but the
    first). The kinds are :data:`hal.tts.worker.RENDER_FAULTS` and, at a
    start, :data:`hal.tts.worker.START_FAULTS`.

    >>> plan = FaultPlan.parse("segv@3, exit@restart")
    >>> plan.render(3, 1), plan.render(3, 2), plan.start(1), plan.start(2)
    ('segv', None, None, 'exit')
    """

    renders: tuple[tuple[str, str], ...] = ()
    starts: tuple[tuple[str, str], ...] = ()

    @classmethod
    def parse(cls, spec: str | None) -> "FaultPlan":
        renders, starts = [], []
        for part in filter(None, (p.strip() for p in (spec or "").split(","))):
            kind, _, when = part.partition("@")
            if when in ("start", "restart"):
                if kind not in _worker.START_FAULTS:
                    raise ValueError(f"fault {part!r}: a start fault is one of "
                                     f"{', '.join(sorted(_worker.START_FAULTS))}")
                starts.append((kind, when))
            elif when == "*" or when.isdigit() and int(when) > 0:
                if kind not in _worker.RENDER_FAULTS:
                    raise ValueError(f"fault {part!r}: a render fault is one of "
                                     f"{', '.join(sorted(_worker.RENDER_FAULTS))}")
                renders.append((kind, when))
            else:
                raise ValueError(f"fault {part!r}: expected KIND@N, KIND@*, KIND@start "
                                 f"or KIND@restart")
        return cls(tuple(renders), tuple(starts))

    def render(self, number: int, attempt: int) -> str | None:
        """The fault of attempt ``attempt`` (1, 2) of the ``number``-th render, if any."""
        for kind, when in self.renders:
            if when == "*" or (attempt == 1 and int(when) == number):
                return kind
        return None

    def start(self, number: int) -> str | None:
        """The fault of the ``number``-th worker start (1 is the first), if any."""
        for kind, when in self.starts:
            if when == "start" or number > 1:
                return kind
        return None


class Worker:
    """One running worker process, ready when the constructor returns.

    Args:
        python: the interpreter to run it with (one that has pyttsx3), a path
            or a command with its options (``[python, "-X", "dev"]``).
        timeout: seconds to wait for its hello.
        fault: a start fault to inject (see :class:`FaultPlan`).

    Raises:
        BackendUnavailable: pyttsx3 or espeak-ng is missing where it runs.
        WorkerFailure: it crashed, hung or said garbage before its hello.
    """

    def __init__(self, *, python: str | Sequence[str] | None = None, timeout: float = 15.0,
                 fault: str | None = None) -> None:
        self._buffer = b""
        self._log: IO[bytes] = tempfile.TemporaryFile(prefix="clarc-tts-worker-")
        interpreter = [python] if isinstance(python, str) else list(python or [sys.executable])
        command = [*interpreter, "-m", "hal.tts.worker"]
        if fault:
            command += ["--fault", fault]
        try:
            # close_fds: no other child of ours holds the worker's stdin, so
            # its EOF really means that we closed it or died.
            self._proc = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                          stderr=self._log, bufsize=0, env=_environment(),
                                          close_fds=True)
        except OSError as e:
            self._log.close()
            raise BackendUnavailable(f"cannot run the voice's worker with {interpreter[0]!r}: "
                                     f"{e.strerror or e}") from e
        try:
            self.hello = self._hello(time.monotonic() + timeout)
        except BaseException:
            self.stop()
            raise

    @property
    def pid(self) -> int:
        """The worker's process id."""
        return self._proc.pid

    def render(self, rid: int, text: str, voice: str, rate: int, volume: float, path: Path,
               timeout: float, fault: str | None = None) -> float:
        """Render ``text`` into ``path``; return the seconds of audio written.

        Raises:
            WorkerFailure: it crashed, timed out, failed or answered garbage;
                the worker is then stopped (make a new one).
        """
        try:
            self._send({"op": "render", "id": rid, "text": text, "voice": voice, "rate": rate,
                        "volume": volume, "path": str(path), "fault": fault})
            reply = self._reply(time.monotonic() + timeout)
            if reply.get("op") == "error" and reply.get("id") == rid:
                raise WorkerFailure(FailureKind.ERROR, f"synthesis failed: {reply.get('error')}")
            frames, rate_hz = reply.get("frames"), reply.get("rate")
            if (reply.get("op"), reply.get("id")) != ("done", rid) or not (
                    isinstance(frames, int) and isinstance(rate_hz, int) and rate_hz > 0):
                raise WorkerFailure(FailureKind.GARBAGE, f"an answer that is no reply to "
                                                         f"request {rid}: {_excerpt(reply)}")
            problem = wav_problem(path, frames)
            if problem is not None:
                raise WorkerFailure(FailureKind.GARBAGE, f"its WAV is not whole: {problem}")
            return frames / rate_hz
        except BaseException:  # a failure, or an interruption (Ctrl-C) mid-request: never reuse it
            self.stop()
            raise

    def stop(self) -> None:
        """End the worker (stdin closed, then killed if it lingers) and reap it; idempotent."""
        proc = self._proc
        with contextlib.suppress(OSError):
            if proc.stdin is not None:
                proc.stdin.close()  # an idle worker exits on EOF
        try:
            proc.wait(timeout=1.0)
        except subprocess.TimeoutExpired:  # busy in espeak, or hung: it will not read EOF
            proc.kill()
            proc.wait()
        with contextlib.suppress(OSError):
            if proc.stdout is not None:
                proc.stdout.close()
        self._log.close()

    def kill(self) -> None:
        """Kill it now (it hung) and reap it."""
        with contextlib.suppress(OSError):
            self._proc.kill()
        self._proc.wait()

    # -- the protocol ----------------------------------------------------------

    def _hello(self, deadline: float) -> Hello:
        msg = self._reply(deadline, starting=True)
        if msg.get("op") == "unavailable":
            raise BackendUnavailable(str(msg.get("reason", "the voice's worker cannot run here")))
        try:
            if msg["op"] != "hello":
                raise KeyError("op")
            return Hello(int(msg["pid"]), str(msg["espeak"]), str(msg["pyttsx3"]),
                         frozenset(str(v) for v in msg["voices"]))
        except (KeyError, TypeError, ValueError) as e:
            self.stop()
            raise WorkerFailure(FailureKind.GARBAGE, f"its hello is garbage: {_excerpt(msg)}"
                                ) from e

    def _send(self, message: dict[str, Any]) -> None:
        try:
            cast(IO[bytes], self._proc.stdin).write((json.dumps(message) + "\n").encode("ascii"))
        except (OSError, ValueError):  # ValueError: its stdin was closed by stop()
            raise self._died("before the request") from None

    def _reply(self, deadline: float, starting: bool = False) -> dict[str, Any]:
        """The next reply line, parsed; a failure once ``deadline`` (monotonic) passes."""
        what = "its hello" if starting else "a reply"
        fd = cast(IO[bytes], self._proc.stdout).fileno()
        while b"\n" not in self._buffer:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                self.kill()
                raise WorkerFailure(FailureKind.TIMEOUT, f"no {what} in time: killed{self._tail()}")
            ready, _, _ = select.select([fd], [], [], remaining)
            if not ready:
                continue
            chunk = os.read(fd, 65536)
            if not chunk:
                raise self._died(f"before {what}")
            self._buffer += chunk
            if len(self._buffer) > _MAX_LINE:
                raise WorkerFailure(FailureKind.GARBAGE, f"{what} over {_MAX_LINE} bytes")
        line, _, self._buffer = self._buffer.partition(b"\n")
        try:
            msg = json.loads(line)
        except ValueError:
            msg = None
        if not isinstance(msg, dict):
            raise WorkerFailure(FailureKind.GARBAGE, f"{what} that is not JSON: "
                                                     f"{_excerpt(line.decode(errors='replace'))}")
        return msg

    def _died(self, when: str) -> WorkerFailure:
        """The failure of a worker whose pipe closed: how it ended, and its last words."""
        try:
            status = self._proc.wait(timeout=2.0)
        except subprocess.TimeoutExpired:  # closed its stdout but lives on: end it
            self.kill()
            status = self._proc.returncode
        if status < 0:
            try:
                how = f"killed by {signal.Signals(-status).name}"
            except ValueError:
                how = f"killed by signal {-status}"
        else:
            how = f"exited with status {status}"
        return WorkerFailure(FailureKind.CRASH, f"the worker (pid {self.pid}) {how} {when}"
                                                f"{self._tail()}")

    def _tail(self) -> str:
        """The last line the worker wrote to stderr, if any (why it died, often)."""
        with contextlib.suppress(OSError, ValueError):
            self._log.seek(0)
            lines = [ln for ln in self._log.read()[-4096:].decode(errors="replace").splitlines()
                     if ln.strip() and not ln.startswith("Audio saved to")]
            if lines:
                return f" (it said: {lines[-1].strip()[:200]})"
        return ""


def _environment() -> dict[str, str]:
    """The parent's environment, with this ``hal`` first on the worker's import path."""
    root = str(Path(hal.__file__).resolve().parent.parent)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [root, env.get("PYTHONPATH")]))
    return env


def _excerpt(value: Any) -> str:
    text = value if isinstance(value, str) else json.dumps(value)
    return repr(text[:120] + ("..." if len(text) > 120 else ""))
