"""The recorder never writes unbounded video: past its limits it drops frames and says so."""

from __future__ import annotations

import numpy as np
import pytest

from hal.base import DeviceError
from hal.recorder import VideoRecorder


def test_frames_past_the_longest_video_are_dropped_once_and_reported(tmp_path):
    events = []
    rec = VideoRecorder(max_seconds=2.0, emit=events.append)
    rec.start(tmp_path / "v.avi", fps=5.0, size=(64, 48))
    frame = np.zeros((48, 64, 3), np.uint8)
    for _ in range(100):  # a clock that ran away: 20 s of frames for a 2 s limit
        rec.write(frame)
    rec.stop()
    assert rec.frames == 10
    assert rec.limited == "10 frames (2 s of video)"
    assert [e.name for e in events].count("limit") == 1


def test_the_largest_file_stops_the_recording(tmp_path):
    rec = VideoRecorder(max_bytes=20_000)
    rec.start(tmp_path / "v.avi", fps=30.0, size=(160, 120))
    noise = np.random.default_rng(1).integers(0, 255, (120, 160, 3), dtype=np.uint8)  # frames MJPG can't shrink
    for _ in range(1000):
        rec.write(noise)
    rec.stop()
    assert rec.limited is not None and "bytes" in rec.limited
    assert rec.frames < 1000
    assert (tmp_path / "v.avi").stat().st_size < 20_000 + 64 * 30_000  # at most 64 frames past the check


def test_limits_must_be_positive():
    with pytest.raises(DeviceError, match="must be > 0"):
        VideoRecorder(max_seconds=0)
