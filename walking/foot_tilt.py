"""A foot's tilt about its sole centre: measured, taken from the ground, held.

A tilt is ``(roll, pitch)`` [rad] in the foot frame, the rotation ``R_x(roll) R_y(pitch)``
applied to the plan's (level) foot orientation. The walking controller holds one per
foot: frozen when the landing foot conforms to the ground (:func:`contact_tilt` when it
bears on two or three toes only), and following the ground under a stance foot whose
ground moved (:func:`retilt`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from walking.landing import LandingParams

__all__ = ["contact_tilt", "measured_tilt", "retilt", "tilt_matrix"]


def tilt_matrix(tilt: NDArray) -> NDArray:
    """Rotation of a roll then a pitch [rad], in the foot frame: ``R_x(roll) R_y(pitch)``."""
    cr, sr = math.cos(tilt[0]), math.sin(tilt[0])
    cp, sp = math.cos(tilt[1]), math.sin(tilt[1])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    return rx @ ry


def measured_tilt(T_plan: NDArray, T_foot: NDArray) -> NDArray:
    """The foot's measured (roll, pitch) [rad] from the plan's orientation.

    Args:
        T_plan: The plan's pose of the foot (4×4).
        T_foot: The estimated pose of the foot (4×4).
    """
    R = T_plan[:3, :3].T @ T_foot[:3, :3]
    return np.array([math.atan2(R[2, 1], R[1, 1]), math.atan2(R[0, 2], R[0, 0])])


def retilt(
    tilt: NDArray,
    measured: NDArray,
    loaded: NDArray,
    front: NDArray,
    params: LandingParams,
    dt: float,
) -> NDArray:
    """A stance foot whose ground moved under it takes the ground's tilt.

    A toe that slips off a step edge turns the whole foot, and with it the stiff leg
    and the trunk. Once all its toes bear on the ground again, the foot's measured
    orientation is the ground's: the held tilt follows it (beyond ``retilt_threshold``,
    with ``retilt_time_constant``), so that the whole-body IK turns the ankle and the
    trunk stands upright again. A foot that bears on a front and a rear toe, not on all
    four, has the ground's pitch under it but may be rolling about its loaded toes: only
    its pitch follows. (The front toes of a foot that straddled a rise slide off its
    corner and the foot turns flat on the lower level; with its fourth toe a few
    millimetres short of bearing, the held pitch stayed 9.7° nose-up and the whole robot
    turned forward by as much.)

    Args:
        tilt: The held tilt [rad].
        measured: The foot's measured tilt (:func:`measured_tilt`) [rad].
        loaded: Which toes bear (bool, toe order).
        front: Which toes are front toes (bool, toe order).
        params: The landing phase's parameters.
        dt: Control period [s].

    Returns:
        The held tilt, updated (``tilt`` itself when it is left alone) [rad].
    """
    all_four = bool(np.all(loaded))
    if not all_four and not (loaded[front].any() and loaded[~front].any()):
        return tilt
    error = measured - tilt
    if not all_four:
        error[0] = 0.0  # pitch only
    if float(np.max(np.abs(error))) <= params.retilt_threshold:
        return tilt
    a = 1.0 - math.exp(-dt / params.retilt_time_constant)
    return np.clip(tilt + a * error, -params.max_tilt, params.max_tilt)


def contact_tilt(
    toe_xy: NDArray, heights: NDArray, loaded: NDArray, pitch: float, roll_weight: float
) -> NDArray:
    """The foot tilt that keeps its loaded toes where they stand, and least roll.

    A foot that did not conform on all four toes sits on two or three: rolled about a
    diagonal, say, by the compliant ankle, with a toe of each side in the air. Its
    orientation then says little about the ground's. Small tilts ``t = (roll, pitch)``
    move a toe at ``(x, y)`` about the sole centre by ``y·roll − x·pitch``; the tilt
    kept is the one that reproduces the loaded toes' height differences ``A t = b``
    nearest, in the metric ``W = diag(roll_weight, 1)``, to no roll and the measured
    pitch ``t₀``: ``t = t₀ + W⁻¹Aᵀ(A W⁻¹Aᵀ)⁺(b − A t₀)``. The ground is taken level across
    the foot unless its toes say otherwise.

    Args:
        toe_xy: The toes' (x, y) about the sole centre, foot frame (toes, 2) [m].
        heights: Contact heights of the toes (toe order) [m].
        loaded: Which toes bear.
        pitch: The foot's measured pitch [rad].
        roll_weight: ``LandingParams.roll_weight`` [-].
    """
    index = np.flatnonzero(loaded)
    ref, rest = index[0], index[1:]
    xy = toe_xy
    A = np.column_stack([xy[rest, 1] - xy[ref, 1], -(xy[rest, 0] - xy[ref, 0])])
    b = heights[rest] - heights[ref]
    t0 = np.array([0.0, pitch])
    w_inv = np.diag([1.0 / roll_weight, 1.0])
    gain = w_inv @ A.T @ np.linalg.pinv(A @ w_inv @ A.T)
    return t0 + gain @ (b - A @ t0)
