"""Rigid transforms for RT edges.

An RT edge ``a -RT-> b`` holds the pose of ``b`` in the frame of ``a``: the
4x4 matrix ``T`` such that ``p_a = T @ p_b`` for homogeneous points. It is
given either as ``translation`` (metres) and ``rotation`` (Euler angles in
radians, XYZ order: ``R = Rx(rx) @ Ry(ry) @ Rz(rz)``, the convention of
RoboComp's RTMat), or as a full 4x4 ``matrix``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

RT = "RT"
RT_ATTRS = ("translation", "rotation", "matrix")
_TOL = 1e-6


def _rows_xyz(rx: float, ry: float, rz: float) -> list[list[float]]:
    # Rx @ Ry @ Rz multiplied out by hand: RT edges change at frame rate, and
    # three small numpy products cost more than the whole edit.
    cx, sx = math.cos(rx), math.sin(rx)
    cy, sy = math.cos(ry), math.sin(ry)
    cz, sz = math.cos(rz), math.sin(rz)
    return [[cy * cz, -cy * sz, sy],
            [sx * sy * cz + cx * sz, -sx * sy * sz + cx * cz, -sx * cy],
            [-cx * sy * cz + sx * sz, cx * sy * sz + sx * cz, cx * cy]]


def rotation_xyz(rx: float, ry: float, rz: float) -> np.ndarray:
    """The 3x3 rotation ``Rx(rx) @ Ry(ry) @ Rz(rz)``."""
    return np.array(_rows_xyz(rx, ry, rz))


def euler_xyz(rot: np.ndarray) -> tuple[float, float, float]:
    """Inverse of :func:`rotation_xyz` (angles in (-pi, pi])."""
    ry = float(np.arcsin(np.clip(rot[0, 2], -1.0, 1.0)))
    if abs(rot[0, 2]) < 1 - 1e-9:
        rx = float(np.arctan2(-rot[1, 2], rot[2, 2]))
        rz = float(np.arctan2(-rot[0, 1], rot[0, 0]))
    else:  # gimbal lock: rx and rz are coupled; put it all in rx
        rx = float(np.arctan2(rot[2, 1], rot[1, 1]))
        rz = 0.0
    return rx, ry, rz


def _vector3(value: Any, what: str) -> tuple[float, float, float]:
    try:
        if isinstance(value, np.ndarray):
            value = value.tolist()
        x, y, z = (float(c) for c in value)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{what} must be 3 numbers, got {value!r}") from e
    if isinstance(value, str) or not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
        raise ValueError(f"{what} must be 3 finite numbers, got {value!r}")
    return x, y, z


def matrix_from_attrs(attrs: dict[str, Any]) -> np.ndarray:
    """The 4x4 transform of an RT edge's attributes.

    Missing ``translation``/``rotation`` default to zero; ``matrix`` excludes
    both.

    Raises:
        ValueError: malformed values, or a matrix that is not a rigid transform.
    """
    if "matrix" in attrs:
        if "translation" in attrs or "rotation" in attrs:
            raise ValueError("give either matrix or translation/rotation, not both")
        try:
            m = np.asarray(attrs["matrix"], dtype=float)
        except (TypeError, ValueError) as e:
            raise ValueError(f"matrix must be 4x4 numbers: {e}") from e
        if m.shape != (4, 4) or not np.all(np.isfinite(m)):
            raise ValueError(f"matrix must be a finite 4x4 array, got shape {m.shape}")
        rot = m[:3, :3]
        if (not np.allclose(rot @ rot.T, np.eye(3), atol=_TOL)
                or np.linalg.det(rot) < 0 or not np.allclose(m[3], [0, 0, 0, 1], atol=_TOL)):
            raise ValueError("matrix is not a rigid transform (rotation must be orthonormal "
                             "with det +1, last row 0 0 0 1)")
        return m.copy()
    t = _vector3(attrs.get("translation", (0.0, 0.0, 0.0)), "translation")
    r = _vector3(attrs.get("rotation", (0.0, 0.0, 0.0)), "rotation")
    rows = _rows_xyz(*r)
    return np.array([rows[0] + [t[0]], rows[1] + [t[1]], rows[2] + [t[2]], [0.0, 0.0, 0.0, 1.0]])


def invert(m: np.ndarray) -> np.ndarray:
    """Inverse of a rigid transform, exactly (no general matrix inversion)."""
    rot_t = m[:3, :3].T
    out = np.eye(4)
    out[:3, :3] = rot_t
    out[:3, 3] = -rot_t @ m[:3, 3]
    return out
