"""The reading item's check: the synthetic camera shuts the patient's eyes, the detector sees it."""

from __future__ import annotations

import cv2
import pytest

from hal.base import Event
from hal.camera import SyntheticCamera
from hal.vision import MIN_EYE_FACE_PX, Detection, HaarDetector

pytest.importorskip("skimage", reason="the synthetic face is a photograph from scikit-image")

SIM = (320, 240)  # hal/profiles/sim.yaml's camera
VGA = (640, 480)


@pytest.fixture(scope="module")
def detector() -> HaarDetector:
    return HaarDetector()


def judged(detector: HaarDetector, size: tuple[int, int], distance: float, closed: bool,
           noise: float = 0.0, seed: int = 0) -> bool | None:
    """The detector's eye verdict on one synthetic frame (the face must be found)."""
    cam = SyntheticCamera(*size, noise=noise, seed=seed,
                          scene={"distance": distance, "eyes_closed": closed})
    image = cam.read().image
    face = detector.person(image)
    assert face is not None and face.kind == "face", f"no face at {distance} m on {size}"
    return detector.eyes(image, face)


@pytest.mark.parametrize("size", [SIM, VGA], ids=["320x240", "640x480"])
@pytest.mark.parametrize("distance", [1.0, 1.2, 1.5])
def test_open_and_shut_eyes_are_told_apart(detector: HaarDetector, size: tuple[int, int],
                                           distance: float) -> None:
    assert judged(detector, size, distance, closed=False) is True
    assert judged(detector, size, distance, closed=True) is False


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sensor_noise_does_not_change_the_verdict(detector: HaarDetector, seed: int) -> None:
    for distance in (1.0, 1.5):
        assert judged(detector, SIM, distance, closed=False, noise=2.0, seed=seed) is True
        assert judged(detector, SIM, distance, closed=True, noise=2.0, seed=seed) is False


@pytest.mark.parametrize("scale", [0.3, 0.5, 1.0])
def test_open_eyes_in_the_original_photograph(detector: HaarDetector, scale: float) -> None:
    from skimage import data  # a real photograph, not the synthetic camera's pasted crop

    image = cv2.resize(cv2.cvtColor(data.astronaut(), cv2.COLOR_RGB2BGR), None, fx=scale,
                       fy=scale, interpolation=cv2.INTER_AREA)
    face = detector.person(image)
    assert face is not None and face.kind == "face" and detector.eyes(image, face) is True


def test_a_face_too_small_or_no_face_is_not_judged(detector: HaarDetector) -> None:
    cam = SyntheticCamera(*VGA, noise=0)
    image = cam.read().image
    face = detector.person(image)
    assert face is not None and detector.eyes(image, face) is True
    x, y, w, h = face.box
    tiny = MIN_EYE_FACE_PX - 1
    assert detector.eyes(image, Detection("face", (x, y, tiny, tiny), 5.0, 0.0)) is None
    assert detector.eyes(image, Detection("upper_body", face.box, 1.5, 0.0)) is None
    assert "eyes" in detector.supports


def watch(cam: SyntheticCamera, det: HaarDetector, events: list[Event], frames: int) -> list[str]:
    """Observe ``frames`` frames: the events of each, ``eyes`` as ``eyes(closed=...)``, then "|"."""
    names = []
    for _ in range(frames):
        before = len(events)
        det.observe(cam.read())
        for e in events[before:]:
            names.append(f"eyes(closed={e.args['closed']})" if e.name == "eyes" else e.name)
        names.append("|")  # a frame boundary
    return names


def test_observe_reports_the_eyes_shut_and_open_again_debounced() -> None:
    events: list[Event] = []
    cam = SyntheticCamera(*SIM, noise=0, scene={"distance": 1.2})
    det = HaarDetector(debounce=3, emit=events.append)
    assert det.eyes_closed is None
    # The first sighting: the eyes are reported with the person, on the third frame.
    assert watch(cam, det, events, 3) == ["|", "|", "person_seen", "eyes(closed=False)", "|"]
    assert det.eyes_closed is False
    cam.set_scene(eyes_closed=True)  # the patient obeys "CLOSE YOUR EYES"
    assert watch(cam, det, events, 4) == ["|", "|", "eyes(closed=True)", "|", "|"]
    assert det.eyes_closed is True and det.present  # shut eyes: still there, not moved
    cam.set_scene(eyes_closed=False)
    assert watch(cam, det, events, 3) == ["|", "|", "eyes(closed=False)", "|"]
    assert det.eyes_closed is False
    assert events[-1].source == "vision" and events[-1].args == {"closed": False}


def test_a_glimpse_of_shut_eyes_is_not_reported() -> None:
    events: list[Event] = []
    cam = SyntheticCamera(*SIM, noise=0, scene={"distance": 1.0})
    det = HaarDetector(debounce=3, emit=events.append)
    watch(cam, det, events, 3)
    for _ in range(2):  # a blink: shorter than the debounce
        cam.set_scene(eyes_closed=True)
        watch(cam, det, events, 2)
        cam.set_scene(eyes_closed=False)
        watch(cam, det, events, 1)
    assert [e.name for e in events] == ["person_seen", "eyes"] and det.eyes_closed is False


def test_no_eyes_event_without_a_person_and_a_new_sighting_reports_again() -> None:
    events: list[Event] = []
    cam = SyntheticCamera(*SIM, noise=0, scene={"person_visible": False, "eyes_closed": True})
    det = HaarDetector(debounce=2, emit=events.append)
    watch(cam, det, events, 4)
    assert events == [] and det.eyes_closed is None
    cam.set_scene(person_visible=True)
    watch(cam, det, events, 2)
    cam.set_scene(person_visible=False)
    watch(cam, det, events, 2)
    assert [e.name for e in events] == ["person_seen", "eyes", "person_lost"]
    assert events[1].args == {"closed": True} and det.eyes_closed is None  # forgotten
    cam.set_scene(person_visible=True, eyes_closed=False)
    assert watch(cam, det, events, 2) == ["|", "person_seen", "eyes(closed=False)", "|"]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_observe_with_sensor_noise(seed: int) -> None:
    events: list[Event] = []
    cam = SyntheticCamera(*SIM, noise=2.0, seed=seed, scene={"distance": 1.2})
    det = HaarDetector(debounce=3, emit=events.append)
    watch(cam, det, events, 6)
    cam.set_scene(eyes_closed=True)
    watch(cam, det, events, 6)
    cam.set_scene(eyes_closed=False)
    watch(cam, det, events, 6)
    assert [(e.name, e.args.get("closed")) for e in events] == [
        ("person_seen", None), ("eyes", False), ("eyes", True), ("eyes", False)]


class CountingCascade:
    """Stands in for the eye cascade, counting the times it is run."""

    def __init__(self, cascade: object) -> None:
        self.cascade, self.runs = cascade, 0

    def detectMultiScale(self, *args: object, **kw: object) -> object:  # noqa: N802 (OpenCV's name)
        self.runs += 1
        return self.cascade.detectMultiScale(*args, **kw)  # type: ignore[attr-defined]


def test_a_still_scene_is_judged_once_and_only_faces_are_judged() -> None:
    cam = SyntheticCamera(*SIM, noise=0, scene={"person_visible": False})
    det = HaarDetector()
    counting = CountingCascade(det._eye)
    det._eye = counting  # type: ignore[assignment]
    for _ in range(3):
        det.observe(cam.read())
    assert counting.runs == 0  # nobody in view: no eye check
    cam.set_scene(person_visible=True)
    for _ in range(5):
        det.observe(cam.read())
    assert counting.runs == 1  # the same read-only frame: judged once
    cam.set_scene(eyes_closed=True)
    for _ in range(5):
        det.observe(cam.read())
    assert counting.runs == 2 and det.eyes_closed is True
