"""A disk cache of synthesized speech: one WAV per (text, voice, rate, volume, engine).

Sessions say the same sentences again and again (every Barthel session
asks the same ten questions, and a second try repeats the first), so
the voice keeps what it rendered. An entry is keyed by a SHA-256 of
everything that changes the audio: the text, the voice, the rate, the
volume and the engine's versions (espeak-ng's and pyttsx3's, so an
upgrade re-renders instead of mixing two voices in one session).

Where (first that is set): the ``cache`` option of the TTS backend, the
``CLARC_TTS_CACHE`` environment variable, ``$XDG_CACHE_HOME/clarc/tts``,
``~/.cache/clarc/tts``. Entries are written atomically (a private
temporary file in the same folder, then :func:`os.replace`), with mode
0600 in folders of mode 0700: what a patient was asked is patient data.
An entry that is not a complete WAV (a torn write, a truncated copy) is
detected when it is read, deleted and counted as ``corrupt``; the caller
renders it again. Nothing is ever evicted: a question read out with its
options is some 400 KB (22 kHz, 16-bit); a whole run of the test suite
leaves some 150 distinct sentences (57 MB). Delete the folder to reclaim it.

Example::

    >>> import tempfile
    >>> cache = AudioCache(Path(tempfile.mkdtemp()) / "tts")
    >>> key = cache.key(text="Hello", voice="gmw/en-us", rate=150, volume=1.0, engine="x")
    >>> cache.get(key) is None, cache.misses
    (True, 1)
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import tempfile
import wave
from pathlib import Path
from typing import IO, Any, Callable

__all__ = ["AudioCache", "CACHE_ENV", "copy_private", "default_cache_dir", "wav_problem"]

CACHE_ENV = "CLARC_TTS_CACHE"
"""The environment variable that moves the cache (a test suite points it at a temporary folder)."""

#: Bumped when the layout or the key changes: old entries are then simply never found.
_FORMAT = 1


def default_cache_dir() -> Path:
    """Where the cache lives when the backend is not told: see the module's docstring."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV]).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base).expanduser() / "clarc" / "tts"


def wav_problem(path: Path, frames: int | None = None) -> str | None:
    """What is wrong with a WAV the voice produced, or None if it is whole.

    Whole means: it opens as 16-bit mono PCM at a positive rate, it holds
    every frame its header announces (a truncated file holds fewer) and, if
    ``frames`` is given, exactly that many (what the worker said it wrote).
    """
    try:
        with wave.open(str(path), "rb") as w:
            if w.getnchannels() != 1 or w.getsampwidth() != 2 or w.getframerate() <= 0:
                return (f"not 16-bit mono audio ({w.getnchannels()} channels, "
                        f"{8 * w.getsampwidth()} bits, {w.getframerate()} Hz)")
            announced = w.getnframes()
            held = len(w.readframes(announced)) // 2
    except FileNotFoundError:
        return "no such file"
    except (OSError, EOFError, wave.Error) as e:
        return f"not a WAV file ({e})"
    if held != announced:
        return f"truncated: {held} of {announced} frames"
    if frames is not None and held != frames:
        return f"{held} frames where {frames} were announced"
    return None


def copy_private(src: Path, dst: Path) -> Path:
    """Copy ``src`` to ``dst`` atomically, ``dst`` created with mode 0600 (whatever the umask).

    A reader of ``dst`` sees the old file or the whole new one, never half
    of it. No fsync: a file torn by a power cut is found by :func:`wav_problem`.
    """
    def fill(out: IO[bytes]) -> None:
        with open(src, "rb") as inp:
            shutil.copyfileobj(inp, out)
    return write_private(dst, fill)


def write_private(dst: Path, fill: Callable[[IO[bytes]], None]) -> Path:
    """Write ``dst`` through a temporary file (mode 0600, whatever the umask)
    that ``fill`` writes, then a rename: never half a file, nothing left behind."""
    fd, tmp = tempfile.mkstemp(dir=dst.parent, prefix=f".{dst.name}.", suffix=".tmp")  # 0600
    try:
        with os.fdopen(fd, "wb") as out:
            fill(out)
        os.replace(tmp, dst)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    return dst


def _private_dir(path: Path) -> None:
    """Make ``path`` (and missing parents) as folders of mode 0700."""
    if path.is_dir():
        return
    _private_dir(path.parent)
    with contextlib.suppress(FileExistsError):  # another process made it meanwhile
        path.mkdir(mode=0o700)
        os.chmod(path, 0o700)  # mkdir's mode is masked by the umask


class AudioCache:
    """WAV files by key, under ``root``; counts hits, misses and corrupt entries.

    Safe to share between processes (sessions running at once): entries are
    replaced atomically, and two writers of one key write the same audio.

    Args:
        root: the cache folder (made, mode 0700, when the first entry is stored).
    """

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root).expanduser()
        self.hits = 0
        self.misses = 0
        self.corrupt = 0

    @staticmethod
    def key(**parts: Any) -> str:
        """The key of the audio made from ``parts`` (JSON-serialisable values)."""
        blob = json.dumps({"format": _FORMAT, **parts}, sort_keys=True, ensure_ascii=False)
        return hashlib.sha256(blob.encode("utf-8")).hexdigest()

    def path(self, key: str) -> Path:
        """Where the entry of ``key`` lives (two-letter shards keep folders small)."""
        return self.root / key[:2] / f"{key}.wav"

    def get(self, key: str) -> Path | None:
        """The entry's WAV if it is there and whole; a broken one is deleted (None)."""
        path = self.path(key)
        problem = wav_problem(path)
        if problem is None:
            self.hits += 1
            return path
        if path.exists():
            self.corrupt += 1
            with contextlib.suppress(OSError):
                path.unlink()
        self.misses += 1
        return None

    def put(self, key: str, wav: Path) -> Path:
        """Store a copy of ``wav`` as the entry of ``key``; return the entry's path."""
        path = self.path(key)
        _private_dir(path.parent)
        return copy_private(wav, path)

    def __repr__(self) -> str:
        return (f"AudioCache({str(self.root)!r}: {self.hits} hits, {self.misses} misses, "
                f"{self.corrupt} corrupt)")
