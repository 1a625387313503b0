"""Video recording of a session with what the robot is doing drawn on it (role ``recorder``).

:class:`VideoRecorder` writes frames with ``cv2.VideoWriter``; each frame
gets the overlay lines it is given (``"speaking: Do you need help to eat?"``,
``"waiting for answer"``, ``"person: lost"``) and a timestamp from the
frame's (or the clock's) time, so a clinician can see afterwards what the
robot did when. The codec follows the file's suffix, with fallbacks.
"""

from __future__ import annotations

import unicodedata
from pathlib import Path
from typing import Any, Mapping, Sequence

import cv2
import numpy as np

from hal.base import Device, DeviceError
from hal.capabilities import Recorder
from hal.camera import Frame

#: suffix -> FOURCC codes tried in order (the first that opens the file wins).
CODECS: Mapping[str, tuple[str, ...]] = {
    ".mp4": ("mp4v", "avc1"),
    ".avi": ("MJPG", "XVID"),
    ".mkv": ("MJPG", "XVID"),
    ".mov": ("mp4v", "MJPG"),
}


class VideoRecorder(Device):
    """Records frames with overlays to a video file.

    Args:
        codecs: replaces :data:`CODECS` (suffix -> FOURCC codes to try).
        timestamp: draw the time on every frame.
        max_seconds: the longest video, in seconds of video (``frames / fps``).
        max_bytes: the largest file. Past either limit the frames are
            dropped (``limited`` says why): a session whose clock runs away
            must never fill the disk.

    Emits ``started(path=, codec=)``, ``limit(path=, frames=, reason=)`` once
    when a limit is reached, and ``stopped(path=, frames=)``.
    """

    role = "recorder"
    capabilities = Device.capabilities + (Recorder,)
    supports = frozenset({"video", "overlay", "timestamp"})

    def __init__(self, *, codecs: Mapping[str, Sequence[str]] | None = None,
                 timestamp: bool = True, max_seconds: float = 4 * 3600.0,
                 max_bytes: int = 2 * 1024 ** 3, **kw: Any) -> None:
        super().__init__(**kw)
        if max_seconds <= 0 or max_bytes <= 0:
            raise DeviceError("recorder: max_seconds and max_bytes must be > 0")
        self.max_seconds = float(max_seconds)
        self.max_bytes = int(max_bytes)
        self.limited: str | None = None  # why frames are being dropped, once a limit is reached
        self._max_frames = 0
        self.codecs = {k.lower(): tuple(v) for k, v in (codecs or CODECS).items()}
        self.timestamp = timestamp
        self._writer: cv2.VideoWriter | None = None
        self._path: Path | None = None
        self._size = (0, 0)
        self._frames = 0
        self.codec: str | None = None  # the FOURCC of the current (or last) file
        # The last frame written, overlays drawn (a live view shows it; replaced, never changed).
        self.last_frame: np.ndarray | None = None

    @property
    def recording(self) -> bool:
        return self._writer is not None

    @property
    def path(self) -> Path | None:
        """The file being (or last) written."""
        return self._path

    @property
    def frames(self) -> int:
        """Frames written to the current (or last) file."""
        return self._frames

    def start(self, path: str | Path, fps: float = 15.0,
              size: tuple[int, int] = (640, 480)) -> None:
        """Open ``path`` for ``size`` = ``(width, height)`` frames at ``fps``.

        Raises:
            DeviceError: already recording, an unknown suffix, or no codec
                could open the file.
        """
        path = Path(path)
        if self._writer is not None:
            raise DeviceError(f"recorder: already recording to {self._path}; stop() first")
        tried = self.codecs.get(path.suffix.lower())
        if not tried:
            raise DeviceError(f"recorder: no codec for {path.suffix or 'a file without suffix'} "
                              f"({path}); use one of {', '.join(sorted(self.codecs))}")
        w, h = int(size[0]), int(size[1])
        if w <= 0 or h <= 0 or fps <= 0:
            raise DeviceError(f"recorder: bad size {size} or fps {fps} for {path}")
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise DeviceError(f"recorder: cannot create the folder of {path}: {e}") from e
        for fourcc in tried:
            writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*fourcc), float(fps), (w, h))
            if writer.isOpened():
                break
            writer.release()
        else:
            raise DeviceError(f"recorder: cannot write {path} with codecs {', '.join(tried)} "
                              f"(is the path writable? does this OpenCV have the encoder?); "
                              f"'.avi' with MJPG is the most widely available")
        self._writer, self._path, self._size, self._frames = writer, path, (w, h), 0
        self._max_frames = max(1, int(fps * self.max_seconds))
        self.limited = None
        self.codec = fourcc
        self.emit("started", path=str(path), codec=fourcc)

    def write(self, frame: Frame | np.ndarray, overlay: Sequence[str] = ()) -> None:
        """Add one frame, with ``overlay`` lines and the timestamp drawn on a copy.

        Frames of another size are resized to the recording's size.
        """
        if self._writer is None:
            raise DeviceError("recorder: write() while not recording; start() first")
        if self.limited is None:
            self.limited = self._limit()
            if self.limited is not None:
                self.emit("limit", path=str(self._path), frames=self._frames, reason=self.limited)
        if self.limited is not None:
            return
        if isinstance(frame, Frame):
            image, t = frame.image, frame.time
        else:
            image, t = frame, self.clock.now()
        if image.ndim == 2:
            image = cv2.cvtColor(image, cv2.COLOR_GRAY2BGR)
        if (image.shape[1], image.shape[0]) != self._size:
            image = cv2.resize(image, self._size, interpolation=cv2.INTER_AREA)
        else:
            image = image.copy()
        annotate(image, overlay, t if self.timestamp else None)
        self._writer.write(image)
        self.last_frame = image
        self._frames += 1

    def _limit(self) -> str | None:
        if self._frames >= self._max_frames:
            return f"{self._frames} frames ({self.max_seconds:g} s of video)"
        # The file's size is read every 64 frames: cheap, and a frame is small.
        if self._frames % 64 == 0 and self._path is not None and self._path.exists() \
                and self._path.stat().st_size >= self.max_bytes:
            return f"{self._path.stat().st_size} bytes"
        return None

    def stop(self) -> Path:
        """Close the file and return its path.

        Raises:
            DeviceError: not recording.
        """
        if self._writer is None or self._path is None:
            raise DeviceError("recorder: stop() while not recording")
        self._writer.release()
        self._writer = None
        self.emit("stopped", path=str(self._path), frames=self._frames)
        return self._path

    def close(self) -> None:
        if self._writer is not None:
            self.stop()


def annotate(image: np.ndarray, lines: Sequence[str], time: float | None = None) -> np.ndarray:
    """Draw ``lines`` (top left, wrapped to the width) and ``time`` (bottom left) in place.

    Text is drawn over a darkened band so it stays readable on any background;
    non-ASCII text is transliterated (:func:`ascii_text`). Returns ``image``.
    """
    h, w = image.shape[:2]
    font = cv2.FONT_HERSHEY_SIMPLEX
    scale = max(0.35, w / 1100)
    thick = 1 if w < 900 else 2
    line_h = int(cv2.getTextSize("Ag", font, scale, thick)[0][1] * 1.9)
    margin = max(4, w // 80)
    wrapped = [part for line in lines
               for part in _wrap(ascii_text(line), w - 2 * margin, font, scale, thick)]
    if wrapped:
        _darken(image, 0, 0, w, margin + line_h * len(wrapped))
        for i, text in enumerate(wrapped):
            cv2.putText(image, text, (margin, margin + line_h * (i + 1) - line_h // 3), font,
                        scale, (255, 255, 255), thick, cv2.LINE_AA)
    if time is not None:
        stamp = format_time(time)
        (tw, th), _ = cv2.getTextSize(stamp, font, scale, thick)
        _darken(image, 0, h - th - 2 * margin, tw + 2 * margin, h)
        cv2.putText(image, stamp, (margin, h - margin), font, scale, (0, 255, 255), thick,
                    cv2.LINE_AA)
    return image


def format_time(t: float) -> str:
    """Session time as ``H:MM:SS.s``.

    >>> format_time(3725.25)
    '1:02:05.2'
    """
    minutes, seconds = divmod(max(t, 0.0), 60)
    hours, minutes = divmod(int(minutes), 60)
    return f"{hours}:{minutes:02d}:{seconds:04.1f}"


_PUNCTUATION = str.maketrans({"¿": "", "¡": "", "«": '"', "»": '"', "‘": "'", "’": "'",
                              "“": '"', "”": '"', "–": "-", "—": "-", "…": "..."})


def ascii_text(text: str) -> str:
    """``text`` in the ASCII that OpenCV's Hershey fonts can draw (Spanish and French too).

    >>> ascii_text("¿Necesita ayuda para comer?")
    'Necesita ayuda para comer?'
    >>> ascii_text("Préférez-vous « oui » ?")
    'Preferez-vous " oui " ?'
    """
    decomposed = unicodedata.normalize("NFKD", text.translate(_PUNCTUATION))
    return "".join(c if ord(c) < 128 else ("" if unicodedata.combining(c) else "?")
                   for c in decomposed)


def _wrap(text: str, width: int, font: int, scale: float, thick: int) -> list[str]:
    """Split ``text`` at spaces into lines no wider than ``width`` pixels."""
    lines: list[str] = []
    current = ""
    for word in text.split():
        candidate = f"{current} {word}" if current else word
        if current and cv2.getTextSize(candidate, font, scale, thick)[0][0] > width:
            lines.append(current)
            current = word
        else:
            current = candidate
    return lines + [current] if current else lines


def _darken(image: np.ndarray, x0: int, y0: int, x1: int, y1: int) -> None:
    y0, x0 = max(y0, 0), max(x0, 0)
    band = image[y0:y1, x0:x1]
    band[:] = (band.astype(np.uint16) * 2 // 5).astype(np.uint8)
