"""Yaw of poses and quaternions: the one place the stack extracts and rebuilds a heading.

Hand-written rather than :mod:`scipy.spatial.transform`: the walks are chaotic, and
scipy's (and MuJoCo's) quaternion-to-matrix formulas round differently in the last
bits (``w² + x² − y² − z²`` against ``1 − 2 (y² + z²)``), which changes the walks
recorded with these.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["matrix_yaw", "quat_yaw", "yaw_rotation"]


def matrix_yaw(R: NDArray) -> float:
    """The heading of a rotation (or a pose's rotation part) [rad]: ``atan2(R₁₀, R₀₀)``."""
    return math.atan2(R[1, 0], R[0, 0])


def quat_yaw(q: NDArray) -> float:
    """The heading of a unit quaternion ``wxyz`` [rad] (not normalised here).

    ``atan2(2 (x y + w z), 1 − 2 (y² + z²))``: :func:`matrix_yaw` of its rotation matrix.
    """
    w, x, y, z = q
    return math.atan2(2 * (x * y + w * z), 1 - 2 * (y * y + z * z))


def yaw_rotation(yaw: float) -> NDArray[np.float64]:
    """The rotation by ``yaw`` [rad] about the vertical (3×3)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
