"""hal.vision: Haar detection on a real photograph and on synthetic frames; observe() events."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

import hal
from hal.base import BackendUnavailable, Event
from hal.camera import SyntheticCamera, focal_px
from hal.vision import Detection, HaarDetector

# Where OpenCV 4's frontal-face cascade finds the face in skimage.data.astronaut().
ASTRONAUT_FACE = (177, 67, 93, 93)


class FakeClock:
    def __init__(self) -> None:
        self.t = 0.0

    def now(self) -> float:
        return self.t


@pytest.fixture(scope="module")
def detector() -> HaarDetector:
    return HaarDetector()


@pytest.fixture(scope="module")
def astronaut() -> np.ndarray:
    data = pytest.importorskip("skimage.data", reason="the photograph comes from scikit-image")
    return cv2.cvtColor(data.astronaut(), cv2.COLOR_RGB2BGR)


def iou(a: tuple[int, int, int, int], b: tuple[int, int, int, int]) -> float:
    ax, ay, aw, ah = a
    bx, by, bw, bh = b
    iw = max(0, min(ax + aw, bx + bw) - max(ax, bx))
    ih = max(0, min(ay + ah, by + bh) - max(ay, by))
    return iw * ih / (aw * ah + bw * bh - iw * ih)


def test_face_in_photograph(detector: HaarDetector, astronaut: np.ndarray) -> None:
    faces = [d for d in detector.detect(astronaut) if d.kind == "face"]
    assert len(faces) == 1
    face = faces[0]
    assert iou(face.box, ASTRONAUT_FACE) > 0.7
    # 93 px at the 443-px focal length of a 512-px-wide 60-degree camera: 0.71 m
    # ahead (the distance is to the face, slightly off the optical axis).
    depth = face.distance * math.cos(face.bearing)
    assert depth == pytest.approx(focal_px(512) * 0.15 / face.box[2])
    assert 0.5 < face.distance < 1.0
    # The face is left of the image centre: a positive (counter-clockwise) bearing.
    assert 0.02 < face.bearing < 0.2
    forward, left = face.position
    assert forward == pytest.approx(face.distance * math.cos(face.bearing)) and left > 0
    assert detector.person(astronaut) == face


def test_masked_face_is_not_found(detector: HaarDetector, astronaut: np.ndarray) -> None:
    x, y, w, h = ASTRONAUT_FACE
    masked = astronaut.copy()
    masked[y:y + h, x:x + w] = 128
    assert [d for d in detector.detect(masked) if d.kind == "face"] == []
    assert HaarDetector(upper_body=False).person(masked) is None


def test_distance_follows_the_apparent_size(astronaut: np.ndarray) -> None:
    fixed = HaarDetector(focal_px=focal_px(640))  # one camera: a bigger face is nearer
    per_width = HaarDetector()  # focal from each image's width: the same scene, resampled
    scales = (0.5, 0.75, 1.0, 1.25)
    images = [cv2.resize(astronaut, None, fx=s, fy=s, interpolation=cv2.INTER_AREA) for s in scales]
    near_far = [fixed.person(im) for im in images]
    resampled = [per_width.person(images[0]), per_width.person(images[-1])]
    assert all(d is not None and d.kind == "face" for d in near_far + resampled)
    distances = [d.distance for d in near_far]  # type: ignore[union-attr]
    assert distances == sorted(distances, reverse=True) and len(set(distances)) == len(scales)
    for s, d in zip(scales, distances):  # inversely proportional to the scale
        assert d * s == pytest.approx(distances[2], rel=0.15)
    same = [d.distance for d in resampled]  # type: ignore[union-attr]
    assert max(same) / min(same) < 1.15


@pytest.mark.parametrize("distance, x_offset", [(1.0, 0.0), (2.0, 0.4), (3.0, -0.5)])
def test_synthetic_person_is_detected_where_it_is(detector: HaarDetector, distance: float,
                                                  x_offset: float) -> None:
    pytest.importorskip("skimage", reason="the synthetic face is a photograph from scikit-image")
    cam = SyntheticCamera(scene={"distance": distance, "x_offset": x_offset})
    assert "photo_face" in cam.supports
    det = detector.person(cam.read().image)
    assert det is not None and det.kind == "face"
    assert det.distance == pytest.approx(math.hypot(distance, x_offset), rel=0.2)
    assert det.bearing == pytest.approx(-math.atan2(x_offset, distance), abs=0.05)


def test_synthetic_room_without_person_is_empty(detector: HaarDetector) -> None:
    cam = SyntheticCamera(scene={"person_visible": False})
    assert all(detector.detect(cam.read().image) == [] for _ in range(2))


def scripted(detector: HaarDetector, sequence: list[Detection | None]) -> None:
    """Make ``detector.person`` return the detections of ``sequence`` in turn."""
    it = iter(sequence)
    detector.person = lambda image: next(it)  # type: ignore[method-assign]


def test_observe_debounces_seen_and_lost() -> None:
    events: list[Event] = []
    det = HaarDetector(debounce=3, emit=events.append, clock=FakeClock())
    near = Detection("face", (300, 200, 80, 80), 1.0, 0.0)
    far = Detection("face", (300, 200, 40, 40), 2.0, 0.0)
    blank = np.zeros((8, 8, 3), np.uint8)
    sequence = [near, near, None, near, near, near,  # a one-frame dropout delays "seen"
                near, None, None, near,  # two missing frames are not "lost"
                far,  # moved 1 m
                None, None, None, None]
    scripted(det, sequence)
    names = []
    for i in range(len(sequence)):
        before = len(events)
        det.observe(blank)
        names.append(events[-1].name if len(events) > before else None)
    assert names == [None] * 5 + ["person_seen"] + [None] * 4 + ["person_moved"] + \
        [None, None, "person_lost", None]
    seen = next(e for e in events if e.name == "person_seen")
    assert seen.source == "vision" and seen.args == {"distance": 1.0, "bearing": 0.0,
                                                     "kind": "face"}
    assert events[-1].args == {} and not det.present


def test_observe_on_synthetic_frames() -> None:
    pytest.importorskip("skimage", reason="the synthetic face is a photograph from scikit-image")
    events: list[Event] = []
    cam = SyntheticCamera(scene={"distance": 1.5})
    det = HaarDetector(debounce=2, emit=events.append)
    for _ in range(2):
        assert det.observe(cam.read()) is not None
    cam.set_scene(person_visible=False)
    for _ in range(2):
        assert det.observe(cam.read()) is None
    # The face's eyes are reported with the person (see test_eyes.py).
    assert [e.name for e in events] == ["person_seen", "eyes", "person_lost"]
    assert events[0].args["distance"] == pytest.approx(1.5, rel=0.2)
    assert events[1].args == {"closed": False}


def test_registered_and_explains_missing_cascades(monkeypatch: pytest.MonkeyPatch) -> None:
    assert isinstance(hal.create("vision", "haar", debounce=1), HaarDetector)
    monkeypatch.delattr(cv2, "data")  # as in OpenCV 5
    with pytest.raises(BackendUnavailable, match="opencv-python-headless<5 ships the Haar cascades"):
        HaarDetector()


def test_bad_options_are_refused() -> None:
    with pytest.raises(ValueError, match="debounce"):
        HaarDetector(debounce=0)
    with pytest.raises(ValueError, match="focal_px"):
        HaarDetector(focal_px=0)
