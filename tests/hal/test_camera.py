"""hal.camera and hal.recorder: reading video files, synthetic frames, recording with overlays."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

import hal
from hal.base import DeviceError, Event
from hal.camera import Frame, OpenCVCamera, Scene, SyntheticCamera
from hal.recorder import VideoRecorder, annotate, ascii_text

ROOT = Path(__file__).resolve().parents[2]


class FakeClock:
    def __init__(self) -> None:
        self.t = 0.0

    def now(self) -> float:
        return self.t


def write_video(path: Path, frames: int, size: tuple[int, int] = (64, 48)) -> Path:
    """A short MJPG video whose frame i is a flat grey of level 10 * i."""
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, size)
    assert writer.isOpened()
    for i in range(frames):
        writer.write(np.full((size[1], size[0], 3), 10 * i, np.uint8))
    writer.release()
    return path


def read_all(path: Path) -> list[np.ndarray]:
    cap = cv2.VideoCapture(str(path))
    assert cap.isOpened(), f"cannot play back {path}"
    images = []
    while True:
        ok, image = cap.read()
        if not ok:
            break
        images.append(image)
    cap.release()
    return images


# --- OpenCVCamera -----------------------------------------------------------

def test_reads_a_video_file_to_its_end(tmp_path: Path) -> None:
    events: list[Event] = []
    clock = FakeClock()
    cam = OpenCVCamera(str(write_video(tmp_path / "in.avi", 7)), clock=clock, emit=events.append)
    assert cam.size == (64, 48) and cam.fps == pytest.approx(10.0) and cam.frame_count == 7
    frames = []
    while (frame := cam.read()) is not None:
        frames.append(frame)
        clock.t += 0.1
    assert [f.index for f in frames] == list(range(7))
    assert [f.time for f in frames] == pytest.approx([0.1 * i for i in range(7)])
    assert all(f.image.shape == (48, 64, 3) and f.image.dtype == np.uint8 for f in frames)
    assert [round(float(f.image.mean()) / 10) for f in frames] == list(range(7))  # in order
    assert [e.name for e in events] == ["ended"] and events[0].source == "camera"
    assert cam.read() is None and len(events) == 1  # ended once
    cam.close()


def test_file_frames_are_resized_and_can_loop(tmp_path: Path) -> None:
    path = write_video(tmp_path / "in.avi", 3)
    cam = hal.create("camera", "opencv", source=path, width=32, loop=True)
    assert isinstance(cam, OpenCVCamera) and cam.size == (32, 24)
    frames = [cam.read() for _ in range(5)]
    assert all(f is not None and f.size == (32, 24) for f in frames)
    assert [f.index for f in frames if f] == [0, 1, 2, 3, 4]


def test_missing_file_or_device_is_a_device_error(tmp_path: Path) -> None:
    with pytest.raises(DeviceError, match="no video file .*missing.mp4"):
        OpenCVCamera(str(tmp_path / "missing.mp4"))
    (tmp_path / "junk.avi").write_bytes(b"not a video")
    with pytest.raises(DeviceError, match="cannot open video file"):
        OpenCVCamera(tmp_path / "junk.avi")
    with pytest.raises(DeviceError, match="cannot open camera device 9.*synthetic"):
        OpenCVCamera(9)


# --- SyntheticCamera --------------------------------------------------------

def test_synthetic_frames_follow_the_clock_and_the_scene() -> None:
    clock = FakeClock()
    cam = SyntheticCamera(320, 240, fps=12, scene=Scene(person_visible=False), clock=clock)
    assert cam.size == (320, 240) and cam.fps == 12
    empty = cam.read()
    clock.t = 2.5
    cam.set_scene(person_visible=True, distance=1.0)
    person = cam.read()
    assert isinstance(person, Frame) and (empty.index, person.index) == (0, 1)
    assert (empty.time, person.time) == (0.0, 2.5)
    assert person.image.shape == (240, 320, 3) and person.image.dtype == np.uint8
    changed = np.abs(person.image.astype(int) - empty.image.astype(int)).max(axis=2) > 30
    assert 0.05 < changed.mean() < 0.6  # the person covers part of the frame
    cam.set_scene(x_offset=0.3)  # what is left out is kept
    assert cam.scene == Scene(person_visible=True, distance=1.0, x_offset=0.3)
    with pytest.raises(ValueError, match="distance"):
        cam.set_scene(distance=0)


def test_synthetic_person_shrinks_with_distance_and_moves_right() -> None:
    cam = SyntheticCamera(face="drawn", noise=0)
    assert "photo_face" not in cam.supports
    x1, y1, w1 = cam.project(Scene(distance=1.0))
    x2, _, w2 = cam.project(Scene(distance=2.0, x_offset=0.5))
    assert w1 == pytest.approx(2 * w2) and x1 == 320 and x2 > x1
    # Frames are reproducible (seeded noise), so scenarios replay exactly.
    a, b = SyntheticCamera(seed=3), SyntheticCamera(seed=3)
    assert np.array_equal(a.read().image, b.read().image)


@pytest.mark.parametrize("face", ["photo", "drawn"])
@pytest.mark.parametrize("size, distance", [((640, 480), 1.0), ((320, 240), 1.5),
                                            ((640, 480), 2.5)])
def test_synthetic_eyes_shut_only_where_the_eyes_are(face: str, size: tuple[int, int],
                                                      distance: float) -> None:
    if face == "photo":
        pytest.importorskip("skimage", reason="the photographed face comes from scikit-image")
    cam = SyntheticCamera(*size, noise=0, face=face, scene={"distance": distance})
    open_eyes = cam.read().image.astype(int)
    cam.set_scene(eyes_closed=True)
    assert cam.scene == Scene(distance=distance, eyes_closed=True)
    shut = cam.read().image.astype(int)
    cx, cy, face_w = cam.project()
    changed = np.abs(shut - open_eyes).max(axis=2) > 20
    ys, xs = np.nonzero(changed)
    assert len(xs) > 0.02 * face_w ** 2  # a visible change at any distance
    # Only the eyes: one each side of the face's centre, in a band above it.
    assert np.all(np.abs(xs - cx) < 0.4 * face_w) and np.all((ys > cy - 0.3 * face_w) & (ys < cy))
    assert (xs < cx).sum() > 0.3 * len(xs) and (xs > cx).sum() > 0.3 * len(xs)
    # The dark iris gives way to a lid (skin), lighter even with its lash line.
    assert shut[changed].mean() > open_eyes[changed].mean() + 15


# --- VideoRecorder ----------------------------------------------------------

@pytest.mark.parametrize("suffix, codec", [(".avi", "MJPG"), (".mp4", "mp4v")])
def test_recording_is_playable_with_overlays(tmp_path: Path, suffix: str, codec: str) -> None:
    events: list[Event] = []
    clock = FakeClock()
    rec = VideoRecorder(clock=clock, emit=events.append)
    cam = SyntheticCamera(320, 240, scene={"person_visible": False}, face="drawn", clock=clock)
    path = tmp_path / "out" / f"session{suffix}"  # the folder is created
    rec.start(path, fps=10, size=(320, 240))
    assert rec.recording and rec.codec == codec
    raw = []
    overlays = [[], ["speaking: ¿Necesita ayuda para comer?"],
                ["waiting for answer", "person: lost"]]
    for i in range(9):
        frame = cam.read()
        raw.append(frame.image)
        rec.write(frame, overlays[i // 3])
        clock.t += 0.1
    assert rec.stop() == path and not rec.recording
    assert [e.name for e in events] == ["started", "stopped"]
    assert events[0].args == {"path": str(path), "codec": codec}
    assert events[1].args == {"path": str(path), "frames": 9}

    played = read_all(path)
    assert len(played) == 9 and played[0].shape == (240, 320, 3)

    def diff(a: np.ndarray, b: np.ndarray, rows: slice, cols: slice = slice(None)) -> float:
        return float(np.abs(a[rows, cols].astype(int) - b[rows, cols].astype(int)).mean())

    top, middle = slice(0, 40), slice(80, 180)
    assert diff(played[0], raw[0], top) < 8  # no overlay: only compression noise
    assert diff(played[4], raw[4], top) > 30  # the text band is drawn...
    assert diff(played[4], raw[4], middle) < 8  # ...and nothing else
    assert diff(played[4], played[7], top) > 10  # other text, other pixels
    stamp = (slice(215, 240), slice(0, 70))  # bottom left, on every frame
    assert all(diff(played[i], raw[i], *stamp) > 20 for i in (0, 8))


def test_recorder_errors(tmp_path: Path) -> None:
    rec = VideoRecorder()
    with pytest.raises(DeviceError, match="not recording"):
        rec.write(np.zeros((48, 64, 3), np.uint8))
    with pytest.raises(DeviceError, match="not recording"):
        rec.stop()
    with pytest.raises(DeviceError, match="no codec for .xyz"):
        rec.start(tmp_path / "out.xyz", 10, (64, 48))
    (tmp_path / "taken.avi").mkdir()  # a folder where the file should go
    with pytest.raises(DeviceError, match="cannot write .*taken.avi with codecs MJPG"):
        rec.start(tmp_path / "taken.avi", 10, (64, 48))
    rec.start(tmp_path / "ok.avi", 10, (64, 48))
    with pytest.raises(DeviceError, match="already recording"):
        rec.start(tmp_path / "again.avi", 10, (64, 48))
    rec.write(np.zeros((96, 128), np.uint8))  # grey and another size: converted
    rec.close()  # stops
    assert not rec.recording and len(read_all(tmp_path / "ok.avi")) == 1


def test_overlay_text_is_ascii_and_wrapped() -> None:
    assert ascii_text("¿Se levanta sólo de la cama?") == "Se levanta solo de la cama?"
    one = annotate(np.zeros((240, 320, 3), np.uint8), ["short"])
    two = annotate(np.zeros((240, 320, 3), np.uint8),
                   ["speaking: Do you need help to eat, or can you eat on your own?"])
    rows = lambda im: int(np.flatnonzero(im.max(axis=(1, 2)) > 0).max())  # noqa: E731
    assert rows(two) > rows(one)  # the long line wraps onto a second line


def test_hal_does_not_import_clarc() -> None:
    code = ("import sys, hal, hal.camera, hal.recorder, hal.vision; "
            "sys.exit(any(m == 'clarc' or m.startswith('clarc.') for m in sys.modules))")
    assert subprocess.run([sys.executable, "-c", code], cwd=ROOT).returncode == 0
