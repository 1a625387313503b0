"""Person detection with OpenCV's Haar cascades (role ``vision``).

:class:`HaarDetector` finds frontal faces, and upper bodies when no face is
visible, and estimates where the person is with a pinhole camera model:
the distance from the apparent width of the face, the bearing from its
horizontal offset. :meth:`HaarDetector.eyes` tells whether the eyes in a
face are open. :meth:`HaarDetector.observe` turns a stream of frames into
debounced ``person_seen`` / ``person_lost`` events and ``eyes`` changes.

The cascades ship with ``opencv-python(-headless)`` 4.x in
``cv2.data.haarcascades``; OpenCV 5 drops them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import cv2
import numpy as np

from hal.base import BackendUnavailable, Device
from hal.capabilities import PersonDetector
from hal.camera import DEFAULT_HFOV_DEG, Frame, focal_px

FACE_CASCADE = "haarcascade_frontalface_default.xml"
UPPER_BODY_CASCADE = "haarcascade_upperbody.xml"
EYE_CASCADE = "haarcascade_eye.xml"

#: The eye check resamples a face box to this width first, so that the eye
#: cascade sees eyes of about the same size (and its neighbour counts mean the
#: same) however near the face is: small faces are enlarged, large ones shrunk.
EYE_FACE_PX = 120
#: The part of a face box the eyes are looked for in: from 15% to 60% of its height.
EYE_BAND = (0.15, 0.60)
#: The narrowest face box whose eyes are judged (pixels); see :meth:`HaarDetector.eyes`.
MIN_EYE_FACE_PX = 20


@dataclass(frozen=True)
class Detection:
    """A person found in an image.

    ``distance`` is metres from the camera (a pinhole estimate from the box's
    width); ``bearing`` is radians from the optical axis, positive to the
    left of the image centre (counter-clockwise seen from above, as in the
    DSR's frames: x forward, y left, z up).
    """

    kind: Literal["face", "upper_body"]
    box: tuple[int, int, int, int]  # x, y, w, h in pixels of the image given
    distance: float
    bearing: float

    @property
    def position(self) -> tuple[float, float]:
        """``(forward, left)`` metres in the camera's frame (for an RT edge)."""
        return (self.distance * math.cos(self.bearing), self.distance * math.sin(self.bearing))

    @property
    def area(self) -> int:
        return self.box[2] * self.box[3]


def load_cascade(name: str) -> cv2.CascadeClassifier:
    """One of the Haar cascades shipped in ``cv2.data.haarcascades``.

    Raises:
        BackendUnavailable: this OpenCV does not ship the cascades (OpenCV 5).
    """
    folder = getattr(getattr(cv2, "data", None), "haarcascades", None)
    path = Path(folder or "") / name
    if not folder or not path.is_file():
        raise BackendUnavailable(
            f"vision backend 'haar' needs {name} from cv2.data.haarcascades, which OpenCV "
            f"{cv2.__version__} lacks: opencv-python-headless<5 ships the Haar cascades")
    cascade = cv2.CascadeClassifier(str(path))
    if cascade.empty():
        raise BackendUnavailable(f"vision backend 'haar': OpenCV cannot load {path}: reinstall "
                                 f"opencv-python-headless<5, which ships the Haar cascades")
    return cascade


class HaarDetector(Device):
    """Faces (and upper bodies as a fallback) with OpenCV's Haar cascades.

    Args:
        focal_px: focal length in pixels of the images given; None derives it
            from ``hfov_deg`` and each image's width (554.3 for 640 px at 60°).
        hfov_deg: the camera's horizontal field of view (degrees).
        face_width_m: the real width of the face box the cascade draws.
        upper_body_width_m: the real width of an upper-body box (head and
            shoulders; a rough figure, so those distances are rough too).
        upper_body: look for upper bodies when no face is found.
        scale_factor, min_neighbors, min_face_px: ``detectMultiScale``
            parameters for faces (larger ``min_neighbors``: fewer false alarms).
        max_width: images wider than this are shrunk before detection (speed);
            boxes are always in the pixels of the image given.
        debounce: consecutive frames that must agree before :meth:`observe`
            reports a change.
        move_threshold_m: how far a seen person must move for ``person_moved``.
        min_eye_face_px: the narrowest face box whose eyes :meth:`eyes` judges.
        eye_min_neighbors: ``minNeighbors`` of the eye cascade (an eye needs
            more). On the synthetic camera's photographed face open eyes gather
            30 and more, shut ones 17 at most (measured from 0.6 to 1.7 m at
            320x240 and to 3.4 m at 640x480, sensor noise 0, 2 and 4); the
            open eyes of the original photograph 60 to 120.

    One detector per thread: OpenCV's cascades are not safe to share.
    """

    role = "vision"
    capabilities = Device.capabilities + (PersonDetector,)
    supports = frozenset({"face", "upper_body", "distance", "bearing", "eyes"})

    def __init__(self, *, focal_px: float | None = None, hfov_deg: float = DEFAULT_HFOV_DEG,
                 face_width_m: float = 0.15, upper_body_width_m: float = 0.95,
                 upper_body: bool = True, scale_factor: float = 1.1, min_neighbors: int = 5,
                 min_face_px: int = 24, max_width: int = 960, debounce: int = 3,
                 move_threshold_m: float = 0.25, min_eye_face_px: int = MIN_EYE_FACE_PX,
                 eye_min_neighbors: int = 22, **kw: Any) -> None:
        super().__init__(**kw)
        if debounce < 1:
            raise ValueError(f"debounce must be >= 1 frame, got {debounce}")
        if min_eye_face_px < 1 or eye_min_neighbors < 1:
            raise ValueError(f"min_eye_face_px and eye_min_neighbors must be >= 1, "
                             f"got {min_eye_face_px} and {eye_min_neighbors}")
        if focal_px is not None and focal_px <= 0:
            raise ValueError(f"focal_px must be > 0, got {focal_px}")
        self.focal_px = focal_px
        self.hfov_deg = hfov_deg
        self.face_width_m = face_width_m
        self.upper_body_width_m = upper_body_width_m
        self.scale_factor = scale_factor
        self.min_neighbors = min_neighbors
        self.min_face_px = min_face_px
        self.max_width = max_width
        self.debounce = debounce
        self.move_threshold_m = move_threshold_m
        self.min_eye_face_px = min_eye_face_px
        self.eye_min_neighbors = eye_min_neighbors
        self._face = load_cascade(FACE_CASCADE)
        self._body = load_cascade(UPPER_BODY_CASCADE) if upper_body else None
        self._eye = load_cascade(EYE_CASCADE)
        if not upper_body:
            self.supports = self.supports - {"upper_body"}
        self._present = False  # the debounced state observe() reports
        self._streak = 0  # consecutive frames disagreeing with it
        self._reported: Detection | None = None  # the last position reported
        self._last_image: np.ndarray | None = None
        self._last_found: Detection | None = None
        self._eyes_closed: bool | None = None  # the debounced eye state observe() reports
        self._eye_change: bool | None = None  # the other state frames are showing...
        self._eye_streak = 0  # ...in as many consecutive judged frames
        self._eyes_image: np.ndarray | None = None  # the last image eyes() judged,
        self._eyes_face: Detection | None = None  # in this face,
        self._eyes_open: bool | None = None  # with this verdict

    # --- detection ---------------------------------------------------------

    def detect(self, image: np.ndarray) -> list[Detection]:
        """Faces in a BGR (or grey) image, largest first; upper bodies if there is no face."""
        if image.ndim == 3:
            gray = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
        else:
            gray = image
        h, w = gray.shape[:2]
        shrink = min(1.0, self.max_width / w)
        if shrink < 1.0:
            gray = cv2.resize(gray, (round(w * shrink), round(h * shrink)),
                              interpolation=cv2.INTER_AREA)
        gray = cv2.equalizeHist(gray)
        min_px = max(1, round(self.min_face_px * shrink))
        boxes = self._face.detectMultiScale(gray, scaleFactor=self.scale_factor,
                                            minNeighbors=self.min_neighbors,
                                            minSize=(min_px, min_px))
        kind: Literal["face", "upper_body"] = "face"
        if len(boxes) == 0 and self._body is not None:
            kind = "upper_body"
            boxes = self._body.detectMultiScale(gray, scaleFactor=1.1, minNeighbors=3,
                                                minSize=(2 * min_px, 2 * min_px))
        found = [self._locate(kind, tuple(int(round(v / shrink)) for v in b), w) for b in boxes]
        return sorted(found, key=lambda d: d.area, reverse=True)

    def person(self, image: np.ndarray) -> Detection | None:
        """The largest (so usually the nearest) detection, or None.

        A read-only image that is the very one seen last (a still camera
        sharing its frame) gets the same answer without detecting again.
        """
        if image is self._last_image and not image.flags.writeable:
            return self._last_found
        found = self.detect(image)
        self._last_image = image if not image.flags.writeable else None
        self._last_found = found[0] if found else None
        return found[0] if found else None

    def eyes(self, image: np.ndarray, face: Detection) -> bool | None:
        """Whether the eyes of ``face`` (found in ``image``) are open.

        The eye cascade looks in the upper part of the face box
        (:data:`EYE_BAND`), resampled to :data:`EYE_FACE_PX` pixels wide.

        Returns:
            True when it finds an open eye there; False when it finds none (the
            eyes are shut, or hidden); None when it cannot judge: ``face`` is
            not a face (an upper body), or its box is narrower than
            ``min_eye_face_px`` (:data:`MIN_EYE_FACE_PX`, 20 px). On the
            synthetic camera's face the verdict is right down to 14 px; the
            face cascade finds no face under 24 px (``min_face_px``), which
            is about 1.7 m away on a 320x240 camera and 3.4 m on a 640x480 one.

        A read-only image that is the very one judged last, with the same
        face, gets the same answer without looking again.
        """
        if image is self._eyes_image and face == self._eyes_face and not image.flags.writeable:
            return self._eyes_open
        verdict = self._open_eyes(image, face)
        self._eyes_image = image if not image.flags.writeable else None
        self._eyes_face, self._eyes_open = face, verdict
        return verdict

    def _open_eyes(self, image: np.ndarray, face: Detection) -> bool | None:
        x, y, w, h = face.box
        if face.kind != "face" or w < self.min_eye_face_px:
            return None
        top, bottom = EYE_BAND
        band = image[max(0, y + int(top * h)):max(0, y + int(bottom * h)), max(0, x):x + w]
        if band.size == 0:
            return None  # the box lies outside the image
        if band.ndim == 3:
            band = cv2.cvtColor(band, cv2.COLOR_BGR2GRAY)
        k = EYE_FACE_PX / w
        size = (max(1, round(band.shape[1] * k)), max(1, round(band.shape[0] * k)))
        band = cv2.resize(band, size, interpolation=cv2.INTER_CUBIC if k > 1 else cv2.INTER_AREA)
        smallest = round(0.15 * EYE_FACE_PX)  # an eye's box is about a quarter of the face
        found = self._eye.detectMultiScale(cv2.equalizeHist(band), scaleFactor=1.1,
                                           minNeighbors=self.eye_min_neighbors,
                                           minSize=(smallest, smallest))
        return len(found) > 0

    def _locate(self, kind: Literal["face", "upper_body"], box: tuple[int, ...],
                image_width: int) -> Detection:
        x, y, bw, bh = box
        f = self.focal_px or focal_px(image_width, self.hfov_deg)
        real_width = self.face_width_m if kind == "face" else self.upper_body_width_m
        depth = f * real_width / bw  # along the optical axis
        bearing = -math.atan2(x + bw / 2 - image_width / 2, f)  # image right = negative
        return Detection(kind, (x, y, bw, bh), depth / math.cos(bearing), bearing)

    # --- events ------------------------------------------------------------

    @property
    def present(self) -> bool:
        """Whether :meth:`observe` currently reports a person (debounced)."""
        return self._present

    @property
    def eyes_closed(self) -> bool | None:
        """Whether :meth:`observe` last reported the eyes shut (debounced).

        None before its first ``eyes`` event, and again once the person is lost.
        """
        return self._eyes_closed

    def observe(self, frame: Frame | np.ndarray) -> Detection | None:
        """Detect in one frame of a stream and report changes.

        Emits ``person_seen(distance=, bearing=, kind=)`` once ``debounce``
        consecutive frames show a person while none was reported, and
        ``person_lost()`` once as many show nobody; while a person is seen,
        ``person_moved(distance=, bearing=, kind=)`` when they moved more than
        ``move_threshold_m`` from the last reported position.

        While a person is reported and their face is found, emits
        ``eyes(closed=)`` once ``debounce`` consecutive judged frames (see
        :meth:`eyes`) agree on a state other than the last reported: frames
        without a face, or with a face too small to judge, do not count.
        Losing the person forgets the eye state, so the next sighting reports
        it again (after ``person_seen``).

        Returns:
            This frame's detection (not debounced).
        """
        image = frame.image if isinstance(frame, Frame) else frame
        det = self.person(image)
        if (det is not None) == self._present:
            self._streak = 0
            if det is not None and self._moved(det):
                self._report("person_moved", det)
        else:
            self._streak += 1
            if self._streak >= self.debounce:
                self._streak = 0
                self._present = det is not None
                if det is not None:
                    self._report("person_seen", det)
                else:
                    self._reported = None
                    self.emit("person_lost")
        if det is not None and det.kind == "face":
            self._watch_eyes(self.eyes(image, det))
        elif det is None and not self._present:
            self._forget_eyes()  # nobody (any more): what was seen of the eyes is stale
        return det

    def _watch_eyes(self, is_open: bool | None) -> None:
        if is_open is None:
            return  # not judged: neither for a change nor against it
        closed = not is_open
        if closed == self._eyes_closed:
            self._eye_streak = 0
            return
        if closed != self._eye_change:
            self._eye_change, self._eye_streak = closed, 0
        self._eye_streak += 1
        # Faces count towards presence too, so this streak never outruns the
        # presence streak: person_seen always comes first. Checked all the same.
        if self._eye_streak >= self.debounce and self._present:
            self._eyes_closed, self._eye_streak = closed, 0
            self.emit("eyes", closed=closed)

    def _forget_eyes(self) -> None:
        self._eyes_closed, self._eye_change, self._eye_streak = None, None, 0

    def _moved(self, det: Detection) -> bool:
        if self._reported is None:
            return True
        (x0, y0), (x1, y1) = self._reported.position, det.position
        return math.hypot(x1 - x0, y1 - y0) > self.move_threshold_m

    def _report(self, name: str, det: Detection) -> None:
        self._reported = det
        self.emit(name, distance=round(det.distance, 3), bearing=round(det.bearing, 4),
                  kind=det.kind)
