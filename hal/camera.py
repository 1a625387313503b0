"""Cameras: frames from an OpenCV device or video file, or drawn when there is none.

A :class:`Camera` hands out :class:`Frame` values (a BGR ``uint8`` image, the
clock's time and a running index). :class:`OpenCVCamera` reads a device index
or a video file with ``cv2.VideoCapture``; :class:`SyntheticCamera` draws a
room and, when the scenario says so, a person whose face is a real photograph
(``skimage.data.astronaut()``) so that a real vision backend detects it.

Cameras do not pace themselves: :meth:`Camera.read` returns the next frame as
soon as it can, and the caller (the Person agent) reads every ``1 / fps``
seconds of its clock.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import cv2
import numpy as np

from hal.base import BackendUnavailable, Device, DeviceError
from hal.capabilities import FrameSource, Staged

#: The horizontal field of view assumed when a camera does not say (degrees).
DEFAULT_HFOV_DEG = 60.0


def focal_px(width: int, hfov_deg: float = DEFAULT_HFOV_DEG) -> float:
    """The pinhole focal length in pixels of a camera ``width`` pixels wide.

    >>> round(focal_px(640, 60.0), 1)
    554.3
    """
    return (width / 2) / math.tan(math.radians(hfov_deg) / 2)


@dataclass(frozen=True, eq=False)
class Frame:
    """One image from a camera."""

    image: np.ndarray  # BGR, uint8, shape (h, w, 3)
    time: float  # the camera's clock when the frame was taken (seconds)
    index: int  # 0 for the first frame the camera delivered

    @property
    def size(self) -> tuple[int, int]:
        """``(width, height)`` in pixels."""
        h, w = self.image.shape[:2]
        return w, h


class Camera(Device):
    """What every camera offers (role ``camera``)."""

    role = "camera"
    capabilities = Device.capabilities + (FrameSource,)
    supports: frozenset[str] = frozenset({"read"})

    def read(self) -> Frame | None:
        """The next frame, or None when there are no more (the end of a file).

        Raises:
            DeviceError: the device stopped delivering frames.
        """
        raise NotImplementedError

    # Set by each camera when it opens.
    _size: tuple[int, int]
    _fps: float

    @property
    def size(self) -> tuple[int, int]:
        """``(width, height)`` of the frames :meth:`read` returns."""
        return self._size

    @property
    def fps(self) -> float:
        """Frames per second the camera delivers (the rate to read at)."""
        return self._fps


class OpenCVCamera(Camera):
    """A camera device (an index such as ``0``) or a video file, through ``cv2.VideoCapture``.

    Args:
        source: a device index, or the path of a video file.
        width, height: the frame size wanted. A device is asked for it; frames
            of another size (always the case for files) are resized.
        loop: start a file again at its end instead of ending.

    At the end of a file :meth:`read` returns None and emits ``ended()`` once.
    """

    supports = frozenset({"read", "device", "file"})

    def __init__(self, source: int | str | Path = 0, width: int | None = None,
                 height: int | None = None, *, loop: bool = False, **kw: Any) -> None:
        super().__init__(**kw)
        self.source = source
        self.loop = loop
        self._is_file = not isinstance(source, int)
        if not isinstance(source, int):  # isinstance, not self._is_file: mypy narrows by it
            path = Path(source)
            if not path.is_file():
                raise DeviceError(f"camera: no video file {str(path)!r}; check the profile's "
                                  f"camera source, or use the 'synthetic' camera backend")
            self._cap = cv2.VideoCapture(str(path))
        else:
            self._cap = cv2.VideoCapture(int(source))
        if not self._cap.isOpened():
            self._cap.release()
            what = f"video file {str(source)!r} (unknown format?)" if self._is_file \
                else f"camera device {source} (none connected, or in use)"
            raise DeviceError(f"camera: cannot open {what}; "
                              f"use the 'synthetic' camera backend where there is no camera")
        if not self._is_file:
            if width:
                self._cap.set(cv2.CAP_PROP_FRAME_WIDTH, width)
            if height:
                self._cap.set(cv2.CAP_PROP_FRAME_HEIGHT, height)
        native = (int(self._cap.get(cv2.CAP_PROP_FRAME_WIDTH)),
                  int(self._cap.get(cv2.CAP_PROP_FRAME_HEIGHT)))
        self._size = _wanted_size(native, width, height)
        self._fps = float(self._cap.get(cv2.CAP_PROP_FPS)) or 30.0
        self._index = 0
        self._ended = False

    @property
    def frame_count(self) -> int | None:
        """Frames in the file as its header says (None for a device)."""
        if not self._is_file:
            return None
        return int(self._cap.get(cv2.CAP_PROP_FRAME_COUNT))

    def read(self) -> Frame | None:
        if self._ended:
            return None
        ok, image = self._cap.read()
        if not ok and self._is_file and self.loop and self._index > 0:
            self._cap.set(cv2.CAP_PROP_POS_FRAMES, 0)
            ok, image = self._cap.read()
        if not ok:
            if not self._is_file:
                raise DeviceError(f"camera device {self.source} stopped delivering frames")
            self._ended = True
            self.emit("ended")
            return None
        if (image.shape[1], image.shape[0]) != self._size:
            image = cv2.resize(image, self._size, interpolation=cv2.INTER_AREA)
        frame = Frame(image, self.clock.now(), self._index)
        self._index += 1
        return frame

    def close(self) -> None:
        self._cap.release()


def _wanted_size(native: tuple[int, int], width: int | None,
                 height: int | None) -> tuple[int, int]:
    """The requested size, the missing side keeping the native aspect ratio."""
    w, h = native
    if width and height:
        return int(width), int(height)
    if width and w:
        return int(width), max(1, round(h * width / w))
    if height and h:
        return max(1, round(w * height / h)), int(height)
    return w, h


# --- the synthetic camera ----------------------------------------------------

@dataclass(frozen=True)
class Scene:
    """What the synthetic camera sees (set by a scenario).

    ``distance`` is metres from the camera along its optical axis; ``x_offset``
    is metres sideways from that axis, positive to the right in the image;
    ``eyes_closed`` draws the person with the eyes shut.
    """

    person_visible: bool = True
    distance: float = 1.5
    x_offset: float = 0.0
    eyes_closed: bool = False

    def __post_init__(self) -> None:
        if not self.distance > 0:
            raise ValueError(f"scene distance must be > 0 metres, got {self.distance!r}")


# Where the camera and the (seated) person's face are above the floor, and the
# sizes the person is drawn with (metres).
CAMERA_HEIGHT_M = 1.2
FACE_HEIGHT_M = 1.15
FACE_WIDTH_M = 0.15
SHOULDER_WIDTH_M = 0.44

# In skimage.data.astronaut() (512 x 512) OpenCV's frontal-face cascade finds
# the face at x=177, y=67, 93 x 93 px. The head (with hair) is cut out around it.
_ASTRO_FACE = (177, 67, 93)  # x, y, width of the face box
_ASTRO_HEAD = (145, 8, 312, 200)  # x0, y0, x1, y1 of the crop
_ASTRO_HEAD_ELLIPSE = ((80, 94), (76, 88))  # centre and axes in the crop
# Pasted into a room, the cascade draws the face box about 11% wider than on
# the original photograph (measured from 0.7 to 3.2 m); the head is shrunk by
# as much so that the detector's distance estimates match the scene's.
_ASTRO_BOX_GAIN = 1.11
# OpenCV's eye cascade (haarcascade_eye.xml, scaleFactor 1.1, minNeighbors 3),
# run on that face box of the original photograph, finds the eyes at
# x=188, y=86, 28 x 28 px and x=231, y=88, 30 x 30 px: their centres, in the
# photograph's pixels. The visible openings around them, measured on a zoomed
# crop, are about 22-24 px wide and 8 px high: the half-axes of the eyelids.
_ASTRO_EYES = ((202, 100), (246, 103))
_ASTRO_EYELID = (13, 5)
# A shut eye's lash line: a dark brown crescent along the lower edge of the
# opening, this thick in the middle (photograph pixels) and tapering to the corners.
_LASH_COLOUR = (30, 40, 62)  # BGR
_LASH_WIDTH = 2.5


class SyntheticCamera(Camera):
    """Frames drawn with OpenCV, for sessions without a camera.

    A room (wall, floor, door, window) and, when ``scene.person_visible``, a
    seated person whose apparent size follows ``scene.distance`` through a
    pinhole camera of ``hfov_deg``. The face is a photograph
    (``skimage.data.astronaut()``) when scikit-image is importable, so Haar
    cascades find it (up to about 3 m at 640 px wide); ``face="drawn"`` (or no
    scikit-image) draws a cartoon face that detectors do not reliably find.
    ``supports`` contains ``"photo_face"`` when the photograph is used.
    With ``scene.eyes_closed`` the eyes are drawn shut: on the photograph,
    eyelids in the face's own skin tone over each eye and a dark lash line, so
    that OpenCV's eye cascade no longer finds eyes in the face it still finds.

    Args:
        width, height, fps: the frames delivered.
        scene: the initial :class:`Scene` (or a mapping of its fields).
        face: ``"auto"`` (the photograph if available), ``"photo"`` (required:
            :class:`~hal.base.BackendUnavailable` without scikit-image) or ``"drawn"``.
        hfov_deg: horizontal field of view.
        noise: standard deviation of the sensor noise added (grey levels).
        seed: the noise's random seed (frames are reproducible).
    """

    capabilities = Camera.capabilities + (Staged,)

    def __init__(self, width: int = 640, height: int = 480, fps: float = 15.0,
                 scene: Scene | Mapping[str, Any] | None = None, *, face: str = "auto",
                 hfov_deg: float = DEFAULT_HFOV_DEG, noise: float = 2.0, seed: int = 0,
                 **kw: Any) -> None:
        super().__init__(**kw)
        if width < 32 or height < 32 or fps <= 0:
            raise ValueError(f"synthetic camera needs width, height >= 32 and fps > 0, "
                             f"got {width}x{height} at {fps}")
        if face not in ("auto", "photo", "drawn"):
            raise ValueError(f"face must be 'auto', 'photo' or 'drawn', got {face!r}")
        self._size = (int(width), int(height))
        self._fps = float(fps)
        self.hfov_deg = hfov_deg
        self.focal_px = focal_px(self._size[0], hfov_deg)
        self.noise = noise
        self._rng = np.random.default_rng(seed)
        self._scene = scene if isinstance(scene, Scene) else Scene(**(scene or {}))
        # The photographed head with the eyes open and with them shut: both drawn
        # once here, at the photograph's resolution, and only scaled per frame.
        self._heads = None if face == "drawn" else _astronaut_heads(required=face == "photo")
        if self._heads is not None:
            self.supports = frozenset({"read", "scene", "photo_face"})
        else:
            self.supports = frozenset({"read", "scene"})
        self._room = _draw_room(*self._size)
        self._still: tuple[Scene, np.ndarray] | None = None
        self._index = 0

    @property
    def scene(self) -> Scene:
        return self._scene

    def set_scene(self, person_visible: bool | None = None, distance: float | None = None,
                  x_offset: float | None = None, eyes_closed: bool | None = None) -> None:
        """Change what the camera sees; an argument left out keeps its value."""
        changes: dict[str, Any] = {k: v for k, v in (("person_visible", person_visible),
                                                     ("distance", distance),
                                                     ("x_offset", x_offset),
                                                     ("eyes_closed", eyes_closed))
                                   if v is not None}
        # One assignment of a new frozen Scene: a reader thread never sees half a change.
        self._scene = dataclasses.replace(self._scene, **changes)

    def read(self) -> Frame:
        scene = self._scene
        if self.noise <= 0 and self._still is not None and self._still[0] == scene:
            # No sensor noise: a still scene is the same image; it is drawn once
            # and shared read-only (a detector may then skip what it has seen).
            frame = Frame(self._still[1], self.clock.now(), self._index)
            self._index += 1
            return frame
        image = self._room.copy()
        if scene.person_visible:
            self._draw_person(image, scene)
        if self.noise <= 0:
            image.flags.writeable = False
            self._still = (scene, image)
        if self.noise > 0:
            noise = self._rng.normal(0.0, self.noise, image.shape).astype(np.int16)
            image = np.clip(image.astype(np.int16) + noise, 0, 255).astype(np.uint8)
        frame = Frame(image, self.clock.now(), self._index)
        self._index += 1
        return frame

    def project(self, scene: Scene | None = None) -> tuple[float, float, float]:
        """Where the person's face is drawn: centre ``(x, y)`` and width in pixels."""
        s = scene or self._scene
        w, h = self._size
        scale = self.focal_px / s.distance  # pixels per metre at the person's distance
        return (w / 2 + scale * s.x_offset,
                h / 2 + scale * (CAMERA_HEIGHT_M - FACE_HEIGHT_M),
                scale * FACE_WIDTH_M)

    def _draw_person(self, image: np.ndarray, scene: Scene) -> None:
        cx, cy, face_w = self.project(scene)
        m = face_w / FACE_WIDTH_M  # pixels per metre
        shirt, arm = (120, 72, 40), (100, 60, 34)
        shoulder_y = cy + 0.19 * m
        half = SHOULDER_WIDTH_M / 2 * m
        bottom = image.shape[0] + 10
        torso = np.array([[cx - half, shoulder_y + 0.05 * m], [cx - half * 0.9, bottom],
                          [cx + half * 0.9, bottom], [cx + half, shoulder_y + 0.05 * m]])
        _fill(image, torso, shirt)
        cv2.ellipse(image, _pt(cx, shoulder_y + 0.06 * m), _pt(half, 0.08 * m), 0, 180, 360,
                    shirt, -1, cv2.LINE_AA)
        for side in (-1, 1):  # arms hanging down the sides
            x = cx + side * half
            _fill(image, np.array([[x - 0.05 * m * side, shoulder_y + 0.06 * m],
                                   [x + 0.04 * m * side, shoulder_y + 0.1 * m],
                                   [x + 0.06 * m * side, bottom],
                                   [x - 0.06 * m * side, bottom]]), arm)
        _fill(image, np.array([[cx - 0.045 * m, cy + 0.06 * m], [cx + 0.045 * m, cy + 0.06 * m],
                               [cx + 0.05 * m, shoulder_y + 0.03 * m],
                               [cx - 0.05 * m, shoulder_y + 0.03 * m]]), (120, 150, 200))
        if self._heads is not None:
            _paste_head(image, self._heads[scene.eyes_closed], cx, cy, face_w)
        else:
            _draw_cartoon_face(image, cx, cy, face_w, eyes_closed=scene.eyes_closed)


def _pt(x: float, y: float) -> tuple[int, int]:
    return int(round(x)), int(round(y))


def _fill(image: np.ndarray, poly: np.ndarray, colour: tuple[int, int, int]) -> None:
    cv2.fillPoly(image, [np.round(poly).astype(np.int32)], colour, cv2.LINE_AA)


def _draw_room(width: int, height: int) -> np.ndarray:
    """A plain room: a lit wall with a door, a window and a picture; a floor."""
    w, h = width, height
    img = np.empty((h, w, 3), np.uint8)
    # The wall gets darker towards the top, as under a ceiling light.
    shade = np.linspace(0.82, 1.0, h)[:, None, None]
    img[:] = (np.array([190, 205, 215]) * shade).astype(np.uint8)
    floor_y = int(h * 0.72)
    img[floor_y:] = (110, 130, 150)
    cv2.rectangle(img, (0, floor_y - 6), (w, floor_y), (235, 240, 240), -1)  # skirting
    for i in range(1, 8):  # floor boards seen in perspective
        x = int(w * i / 8)
        cv2.line(img, (x, floor_y), (int(w / 2 + (x - w / 2) * 2.2), h), (95, 112, 130), 1,
                 cv2.LINE_AA)
    dx0, dx1 = int(w * 0.06), int(w * 0.22)  # door and its handle
    cv2.rectangle(img, (dx0, int(h * 0.18)), (dx1, floor_y - 6), (70, 110, 150), -1)
    cv2.rectangle(img, (dx0, int(h * 0.18)), (dx1, floor_y - 6), (50, 80, 110), 2)
    cv2.circle(img, (dx1 - max(3, w // 80), int(h * 0.47)), max(2, w // 160), (60, 190, 220), -1)
    wx0, wx1, wy0, wy1 = int(w * 0.68), int(w * 0.92), int(h * 0.12), int(h * 0.42)  # window
    cv2.rectangle(img, (wx0, wy0), (wx1, wy1), (235, 215, 175), -1)
    cv2.rectangle(img, (wx0, wy0), (wx1, wy1), (245, 245, 245), 4)
    cv2.line(img, ((wx0 + wx1) // 2, wy0), ((wx0 + wx1) // 2, wy1), (245, 245, 245), 3)
    cv2.line(img, (wx0, (wy0 + wy1) // 2), (wx1, (wy0 + wy1) // 2), (245, 245, 245), 3)
    px0, px1, py0, py1 = int(w * 0.36), int(w * 0.5), int(h * 0.16), int(h * 0.3)  # picture
    cv2.rectangle(img, (px0, py0), (px1, py1), (80, 150, 90), -1)
    cv2.rectangle(img, (px0, py0), (px1, py1), (40, 60, 90), 3)
    return img


def _astronaut_heads(required: bool) -> tuple[np.ndarray, np.ndarray] | None:
    """The head cut out of ``skimage.data.astronaut()`` as BGRA (alpha: a soft ellipse).

    Returns:
        The head with the eyes open and with them shut, or None without
        scikit-image (unless ``required``).
    """
    try:  # scikit-image is optional (a test extra): the drawn face stands in without it
        from skimage import data
    except ImportError as e:
        if required:
            raise BackendUnavailable("synthetic camera face='photo' needs scikit-image "
                                     "(skimage.data.astronaut): pip install scikit-image, "
                                     "or use face='drawn'") from e
        return None
    rgb = data.astronaut()
    x0, y0, x1, y1 = _ASTRO_HEAD
    bgr = cv2.cvtColor(np.ascontiguousarray(rgb[y0:y1, x0:x1]), cv2.COLOR_RGB2BGR)
    alpha = np.zeros(bgr.shape[:2], np.uint8)
    (ex, ey), (ax, ay) = _ASTRO_HEAD_ELLIPSE
    cv2.ellipse(alpha, (ex, ey), (ax, ay), 0, 0, 360, 255, -1, cv2.LINE_AA)
    alpha = cv2.GaussianBlur(alpha, (0, 0), 4)
    eyes = [(x - x0, y - y0) for x, y in _ASTRO_EYES]
    return np.dstack([bgr, alpha]), np.dstack([_shut_eyes(bgr, eyes, _ASTRO_EYELID), alpha])


def _shut_eyes(bgr: np.ndarray, centres: list[tuple[int, int]],
               half_axes: tuple[int, int]) -> np.ndarray:
    """A copy of a photographed face with the eyes at ``centres`` drawn shut.

    Each opening (an ellipse of ``half_axes``) is covered by an eyelid filled
    in from the skin around it (inpainting, so it keeps the face's tone and
    shading), and a lash line is drawn along its lower edge.
    """
    ax, ay = half_axes
    lids = np.zeros(bgr.shape[:2], np.uint8)
    for c in centres:
        cv2.ellipse(lids, c, (ax, ay), 0, 0, 360, 255, -1)
    skin = cv2.GaussianBlur(cv2.inpaint(bgr, lids, 5, cv2.INPAINT_TELEA), (0, 0), 1.0)
    a = cv2.GaussianBlur(lids, (0, 0), 1.0).astype(np.float32)[..., None] / 255
    out = skin * a + bgr * (1 - a)
    # The lash line: a crescent from corner to corner, sagging 3 px, drawn 8x
    # finer and averaged down so that it is smooth at the photograph's scale.
    k, sag = 8, 3.0
    h, w = bgr.shape[:2]
    fine = np.zeros((h * k, w * k), np.uint8)
    t = np.linspace(0, math.pi, 40)
    back = t[::-1]
    for cx, cy in centres:
        top = cy + 2 - sag  # the corners, level with the middle of the opening
        below = np.stack([cx + ax * np.cos(t), top + (sag + _LASH_WIDTH / 2) * np.sin(t)], 1)
        above = np.stack([cx + ax * np.cos(back), top + (sag - _LASH_WIDTH / 2) * np.sin(back)], 1)
        poly = np.concatenate([below, above]) * k + (k - 1) / 2
        cv2.fillPoly(fine, [np.round(poly).astype(np.int32)], 255)
    lash = cv2.resize(fine, (w, h), interpolation=cv2.INTER_AREA)[..., None] / np.float32(255)
    out = np.array(_LASH_COLOUR, np.float32) * lash + out * (1 - lash)
    return np.clip(out + 0.5, 0, 255).astype(np.uint8)


def _paste_head(image: np.ndarray, head: np.ndarray, cx: float, cy: float,
                face_w: float) -> None:
    """Blend the photographed head so its face box is ``face_w`` wide, centred on (cx, cy)."""
    fx, fy, fw = _ASTRO_FACE
    k = face_w / (fw * _ASTRO_BOX_GAIN)
    hh, hw = head.shape[:2]
    size = (max(1, round(hw * k)), max(1, round(hh * k)))
    scaled = cv2.resize(head, size, interpolation=cv2.INTER_AREA if k < 1 else cv2.INTER_LINEAR)
    # Top-left of the scaled crop in the image, so that the face centre lands on (cx, cy).
    ox = round(cx - (fx - _ASTRO_HEAD[0] + fw / 2) * k)
    oy = round(cy - (fy - _ASTRO_HEAD[1] + fw / 2) * k)
    H, W = image.shape[:2]
    x0, y0 = max(ox, 0), max(oy, 0)
    x1, y1 = min(ox + size[0], W), min(oy + size[1], H)
    if x0 >= x1 or y0 >= y1:
        return  # entirely outside the frame
    part = scaled[y0 - oy:y1 - oy, x0 - ox:x1 - ox].astype(np.float32)
    a = part[..., 3:] / 255.0
    roi = image[y0:y1, x0:x1].astype(np.float32)
    image[y0:y1, x0:x1] = (part[..., :3] * a + roi * (1 - a)).astype(np.uint8)


def _draw_cartoon_face(image: np.ndarray, cx: float, cy: float, face_w: float,
                       eyes_closed: bool = False) -> None:
    r = face_w / 2
    cv2.ellipse(image, _pt(cx, cy - 0.25 * r), _pt(1.2 * r, 1.25 * r), 0, 180, 360,
                (40, 70, 110), -1, cv2.LINE_AA)  # hair
    cv2.ellipse(image, _pt(cx, cy), _pt(r, 1.25 * r), 0, 0, 360, (130, 165, 215), -1, cv2.LINE_AA)
    for side in (-1, 1):
        eye = _pt(cx + side * 0.4 * r, cy - 0.2 * r)
        if eyes_closed:  # a lash line sagging under where the eye was
            cv2.ellipse(image, eye, _pt(0.16 * r, 0.07 * r), 0, 0, 180, (40, 30, 30),
                        max(1, round(0.05 * r)), cv2.LINE_AA)
        else:
            cv2.circle(image, eye, max(1, round(0.12 * r)), (40, 30, 30), -1, cv2.LINE_AA)
    cv2.ellipse(image, _pt(cx, cy + 0.45 * r), _pt(0.4 * r, 0.15 * r), 0, 0, 180,
                (60, 60, 150), max(1, round(0.08 * r)), cv2.LINE_AA)
