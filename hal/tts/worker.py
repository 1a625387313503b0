"""The voice's worker process: pyttsx3 on espeak-ng, away from the robot's process.

libespeak-ng runs through ctypes, and a fault in it (a segmentation fault
was seen in pyttsx3's ``Synth`` during a session) kills the process it
runs in. So it runs here, in a process of its own that renders WAV files
on request, and :mod:`hal.tts.supervisor` restarts it when it dies.

Started by the supervisor as ``python -m hal.tts.worker [--fault KIND]``.

Protocol: JSON Lines, one object per line, both ways. JSON escapes
newlines and (``ensure_ascii``) every non-ASCII character, so a line is
always exactly one whole message, whatever the text says::

    worker: {"op": "hello", "pid": 4242, "espeak": "1.51", "pyttsx3": "2.99", "voices": [...]}
        or: {"op": "unavailable", "reason": "..."}            (then exit status 3)
    parent: {"op": "render", "id": 1, "text": "...", "voice": "gmw/en-us", "rate": 150,
             "volume": 1.0, "path": "/tmp/.../1.wav", "fault": null}
    worker: {"op": "done", "id": 1, "frames": 51200, "rate": 22050}
        or: {"op": "error", "id": 1, "error": "..."}

Replies go to a private copy of the original stdout; file descriptor 1
itself is pointed at stderr, so nothing else (pyttsx3 prints "Audio saved
to ..." for every file, C code may print too) can break a reply.

The worker exits when its stdin closes (the parent closed it, or died) and
also when it is orphaned while busy (a watcher thread sees the parent
change): it never outlives the robot. It ignores SIGINT: a Ctrl-C in the
terminal reaches the whole process group, and the session, not the voice,
decides what a Ctrl-C means (it closes the worker when it is done).

Fault injection, for the tests of the supervisor (``fault`` in a request,
``--fault`` at start): ``segv`` / ``kill`` send SIGSEGV / SIGKILL to the
worker itself from inside espeak's synthesis callback, half-way through
the sentence's words (at start: before the hello); ``hang`` blocks there
forever; ``garbage`` answers a line that is not JSON; ``short`` truncates
the WAV it wrote; ``error`` reports a synthesis error; ``exit`` (at start)
exits with status 1 before the hello.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.metadata
import json
import os
import signal
import sys
import threading
import time
import wave
from typing import IO, Any

__all__ = ["main"]

#: Exit status of a worker that cannot run here (pyttsx3 or espeak-ng missing).
UNAVAILABLE = 3
#: What ``--fault`` and a request's ``fault`` may say.
START_FAULTS = frozenset({"segv", "kill", "hang", "garbage", "exit"})
RENDER_FAULTS = frozenset({"segv", "kill", "hang", "garbage", "short", "error"})


def main(argv: list[str] | None = None) -> int:
    """Serve render requests from stdin until it closes."""
    parser = argparse.ArgumentParser(prog="python -m hal.tts.worker")
    parser.add_argument("--fault", choices=sorted(START_FAULTS))
    args = parser.parse_args(argv)
    replies = _reply_stream()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _exit_when_orphaned(os.getppid())
    if args.fault:
        _fault_at_start(args.fault, replies)
    try:
        engine, hello = _load()
    except _Unavailable as e:
        _send(replies, {"op": "unavailable", "reason": str(e)})
        return UNAVAILABLE
    _send(replies, {"op": "hello", "pid": os.getpid(), **hello})
    for line in sys.stdin.buffer:
        request = json.loads(line)  # a parent that sends garbage gets a traceback and EOF
        if request.get("op") != "render":
            continue
        if request.get("fault") == "garbage":  # not even JSON
            replies.write("Audio saved to\n")
            replies.flush()
            continue
        _send(replies, _serve(engine, request))
    return 0


# -- the protocol ------------------------------------------------------------

def _reply_stream() -> IO[str]:
    """A private copy of stdout for replies; fd 1 (and ``sys.stdout``) go to stderr."""
    replies = os.fdopen(os.dup(1), "w", encoding="ascii", buffering=1)
    os.dup2(2, 1)
    sys.stdout = sys.stderr
    return replies


def _send(replies: IO[str], message: dict[str, Any]) -> None:
    replies.write(json.dumps(message) + "\n")
    replies.flush()


def _exit_when_orphaned(parent: int) -> None:
    """Exit once the parent is gone, even while espeak is stuck (stdin EOF covers the idle case)."""
    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(0)

    threading.Thread(target=watch, name="orphan-watch", daemon=True).start()


def _serve(engine: Any, request: dict[str, Any]) -> dict[str, Any]:
    rid, path, fault = request["id"], request["path"], request.get("fault")
    try:
        if fault == "error":
            raise RuntimeError("injected synthesis error")
        _render(engine, request["text"], request["voice"], int(request["rate"]),
                float(request["volume"]), path, fault)
        with wave.open(path, "rb") as w:
            frames, rate = w.getnframes(), w.getframerate()
        if fault == "short":
            size = os.path.getsize(path)
            os.truncate(path, 44 + (size - 44) // 2)
        return {"op": "done", "id": rid, "frames": frames, "rate": rate}
    except Exception as e:  # the request fails, the worker lives on
        return {"op": "error", "id": rid, "error": f"{type(e).__name__}: {e}"}


# -- faults ------------------------------------------------------------------

def _crash(fault: str) -> None:
    """A real crash or hang, for the supervisor's tests (see the module docstring)."""
    if fault == "segv":
        os.kill(os.getpid(), signal.SIGSEGV)
    elif fault == "kill":
        os.kill(os.getpid(), signal.SIGKILL)
    elif fault == "hang":
        while True:
            time.sleep(3600)


def _fault_at_start(fault: str, replies: IO[str]) -> None:
    if fault == "exit":
        os._exit(1)
    if fault == "garbage":
        replies.write("Segmentation fault (core dumped)?\n")
        replies.flush()
        return
    _crash(fault)


# -- espeak-ng -----------------------------------------------------------------

class _Unavailable(Exception):
    """pyttsx3 or espeak-ng is missing: the reason, with how to get it."""


def _load() -> tuple[Any, dict[str, Any]]:
    """pyttsx3's espeak engine and what the hello says about it."""
    # pyttsx3 (and libespeak-ng with it) is loaded here, in the worker, and only here:
    # the robot's process imports this module too, and must never load espeak.
    try:
        import pyttsx3
        from pyttsx3.drivers import _espeak
    except (ImportError, OSError) as e:  # OSError: _espeak loads libespeak-ng when imported
        what = "pyttsx3: pip install pyttsx3" if "pyttsx3" in str(e) else \
            "espeak-ng (libespeak-ng.so.1 not loadable): apt install espeak-ng"
        raise _Unavailable(f"tts backend 'espeak' needs {what} ({e})") from e
    try:
        engine = pyttsx3.init("espeak")
        voices = sorted(v.id.lower() for v in engine.getProperty("voices"))
    except (ImportError, RuntimeError, OSError, AttributeError) as e:
        raise _Unavailable(f"tts backend 'espeak' needs espeak-ng (libespeak-ng.so.1 not "
                           f"loadable): apt install espeak-ng ({e})") from e
    version = _espeak.Info()
    return engine, {"espeak": version.decode() if isinstance(version, bytes) else str(version),
                    "pyttsx3": importlib.metadata.version("pyttsx3"), "voices": voices}


def _render(engine: Any, text: str, voice: str, rate: int, volume: float, path: str,
            fault: str | None) -> None:
    """Synthesize ``text`` into ``path`` (22050 Hz 16-bit mono), through pyttsx3."""
    done = threading.Event()
    outcome: dict[str, Any] = {}
    words = [0]
    crash_at = max(1, len(text.split()) // 2)

    def finished(name: Any = None, completed: bool = True, **_: Any) -> None:
        outcome["completed"] = completed
        done.set()

    def failed(name: Any = None, exception: Any = None, **_: Any) -> None:
        outcome["error"] = exception
        done.set()

    def word(name: Any = None, **_: Any) -> None:
        # Runs inside espeak's synthesis callback: a fault here is a fault mid-sentence.
        words[0] += 1
        if fault and words[0] == crash_at:
            _crash(fault)

    tokens = [engine.connect("finished-utterance", finished), engine.connect("error", failed),
              engine.connect("started-word", word)]
    try:
        _configure(engine, voice, rate, volume)
        engine.save_to_file(text, path)
        engine.runAndWait()
        # runAndWait may return before the audio is complete (its first call
        # does): the callback is the real end.
        if not done.wait(max(10.0, len(text) / 20)):
            raise RuntimeError("espeak-ng did not finish synthesizing")
        # The callback runs on espeak's thread, which is still busy when it
        # fires; the next runAndWait would see it "playing" and cancel its
        # own utterance. Let it go idle first.
        _wait_idle()
    finally:
        for token in tokens:
            engine.disconnect(token)
    if "error" in outcome:
        raise RuntimeError(f"espeak-ng failed: {outcome['error']}")
    if not outcome.get("completed", True):
        raise RuntimeError("espeak-ng stopped before the end of the sentence")


def _wait_idle(timeout: float = 2.0) -> None:
    """Until espeak's command thread is idle (its last callback has returned)."""
    from pyttsx3.drivers import _espeak  # the worker's own (see _load): loaded by then

    deadline = time.monotonic() + timeout
    while _espeak.IsPlaying() and time.monotonic() < deadline:
        time.sleep(0.002)


def _configure(engine: Any, voice: str, rate: int, volume: float, timeout: float = 2.0) -> None:
    """Set the voice, rate and volume; return once espeak uses them and is idle.

    espeak runs parameter changes on its own thread, in order, and every
    ``runAndWait`` begins with a ``stop()`` that cancels whatever is still
    queued or running there (a change, and with it the next utterance).
    Changes left over from the engine's creation (pyttsx3 queues rate 200)
    could also land after ours. So: queue the volume, then a rate one off
    the target as a barrier, wait until espeak reports it (everything before
    has run), set the rate itself, wait for it, then until espeak is idle.
    Through the driver, not the engine, which queues properties while busy.
    """
    from pyttsx3.drivers import _espeak  # the worker's own (see _load): loaded by then

    driver = engine.proxy._driver
    # pyttsx3's GetParameter binding drops the "current" argument: call the
    # library (current=1: the value in effect, not the default).
    current = _espeak.dll.espeak_GetParameter
    deadline = time.monotonic() + timeout

    def settle(value: int) -> None:
        while current(_espeak.RATE, 1) != value and time.monotonic() < deadline:
            time.sleep(0.001)

    driver.setProperty("voice", voice)  # synchronous in espeak
    driver.setProperty("volume", volume)
    barrier = rate + 1 if rate < 450 else rate - 1
    driver.setProperty("rate", barrier)
    settle(barrier)
    driver.setProperty("rate", rate)
    settle(rate)
    _wait_idle(max(0.0, deadline - time.monotonic()) + 0.5)


if __name__ == "__main__":
    status = main()
    sys.stdout.flush()
    # Not a normal interpreter exit: espeak-ng asserts when it is torn down
    # from Python (pyttsx3 keeps it alive for that reason).
    with contextlib.suppress(Exception):
        sys.stderr.flush()
    os._exit(status)
