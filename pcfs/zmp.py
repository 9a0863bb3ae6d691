"""Centre of pressure and ZMP from the PCFS spring displacements (NumPy only).

Each contact of a PCFS foot sits on its own spring, so its load is read from the spring's
displacement: ``f_i = k d_i + w_i`` (``w_i`` the weight of the part below the spring, carried
by the ground once it touches). A foot's centre of pressure is the load-weighted mean of
its contact points, ``p = Σ f_i p_i / Σ f_i``; the ZMP of two feet is the same mean over
all their contacts. A foot that carries less than ``min_load`` has no centre of pressure:
its estimate is flagged (``loaded = False``, ``point = None``).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pcfs.errors import InvalidParameterError, check_non_negative

__all__ = ["CopEstimate", "center_of_pressure", "combined_zmp", "contact_loads"]

#: Default smallest load that defines a centre of pressure [N].
MIN_LOAD = 1.0


@dataclass(frozen=True)
class CopEstimate:
    """A centre of pressure, or the flag that there is none."""

    point: NDArray[np.float64] | None  # CoP [m], shape (2,) or (3,); None when unloaded
    load: float  # total load [N]
    points: NDArray[np.float64]  # contact points used [m]
    forces: NDArray[np.float64]  # contact loads used [N]

    @property
    def loaded(self) -> bool:
        """The foot carries a load and has a centre of pressure."""
        return self.point is not None


def contact_loads(
    displacements: ArrayLike,
    stiffness: ArrayLike,
    preload: ArrayLike = 0.0,
    velocities: ArrayLike | None = None,
    damping: ArrayLike = 0.0,
) -> NDArray[np.float64]:
    """Loads of the contacts from their spring displacements [N].

    Args:
        displacements: Spring compressions ``d_i`` [m] (positive: compressed).
        stiffness: Spring stiffness ``k`` [N/m], scalar or per contact.
        preload: Weight below each spring ``w_i`` [N]: a hanging contact reads
            ``d = -w / k`` and gets load 0.
        velocities: Compression rates ``ḋ_i`` [m/s], if the springs have dampers.
        damping: Damper coefficient ``c`` [N s/m], scalar or per contact.

    Returns:
        ``max(0, k d + c ḋ + w)`` per contact.
    """
    d = np.asarray(displacements, dtype=float)
    k = np.asarray(stiffness, dtype=float)
    if np.any(k <= 0) or not np.all(np.isfinite(k)):
        raise InvalidParameterError("contact stiffness [N/m]", stiffness, "finite and > 0")
    load = k * d + np.asarray(preload, dtype=float)
    if velocities is not None:
        load = load + np.asarray(damping, dtype=float) * np.asarray(velocities, dtype=float)
    return np.maximum(load, 0.0)


def center_of_pressure(
    points: ArrayLike, forces: ArrayLike, min_load: float = MIN_LOAD
) -> CopEstimate:
    """Centre of pressure of point contacts.

    Args:
        points: Contact positions ``(n, 2)`` or ``(n, 3)`` [m].
        forces: Normal loads ``(n,)`` [N], non-negative.
        min_load: Below this total load there is no centre of pressure [N].
    """
    p = np.atleast_2d(np.asarray(points, dtype=float))
    f = np.asarray(forces, dtype=float).reshape(-1)
    check_non_negative("min_load [N]", min_load)
    if p.shape[0] != f.shape[0]:
        raise InvalidParameterError("forces", f.shape, f"one per point ({p.shape[0]})")
    if np.any(f < 0) or not np.all(np.isfinite(f)):
        raise InvalidParameterError("contact forces [N]", forces, "finite and >= 0")
    load = float(f.sum())
    if load < min_load or load <= 0.0:
        return CopEstimate(None, load, p, f)
    return CopEstimate((f[:, None] * p).sum(axis=0) / load, load, p, f)


def combined_zmp(feet: Iterable[CopEstimate], min_load: float = MIN_LOAD) -> CopEstimate:
    """ZMP of several feet: the centre of pressure of all their contacts together."""
    feet = list(feet)
    if not feet:
        raise InvalidParameterError("feet", feet, "at least one estimate")
    points = np.concatenate([foot.points for foot in feet])
    forces = np.concatenate([foot.forces for foot in feet])
    return center_of_pressure(points, forces, min_load)
