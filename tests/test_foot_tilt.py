"""A foot's tilt (:mod:`walking.foot_tilt`): taken from the ground, from its loaded toes.

The toes are the G1's PCFS toes about the sole centre (:func:`biped.robot.g1_robot`);
the estimates are hand-made, of the right foot.
"""

from __future__ import annotations

import numpy as np
import pytest

from biped.robot import g1_robot
from walking.foot_tilt import contact_tilt, measured_tilt, retilt, tilt_matrix
from walking.landing import LandingParams

DT = 0.005  # control period [s]


def _toes() -> tuple[np.ndarray, np.ndarray]:
    """The G1's toes (x, y) about the sole centre [m] and which are front toes."""
    robot = g1_robot()
    return robot.toe_xy_array, robot.front_mask


def _foot(pitch: float) -> np.ndarray:
    """A foot pose pitched by ``pitch`` [rad] (4×4)."""
    c, s = np.cos(pitch), np.sin(pitch)
    T = np.eye(4)
    T[:3, :3] = [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
    return T


def _toe_heights(roll: float, pitch: float) -> np.ndarray:
    """Toe heights [m] of a foot tilted by (roll, pitch) [rad], exact rotation R_x R_y."""
    xy, _ = _toes()
    points = np.column_stack([xy, np.zeros(len(xy))])
    return (points @ tilt_matrix(np.array([roll, pitch])).T)[:, 2]


def test_measured_tilt_of_a_pitched_foot():
    """A foot pitched 0.12 rad against a level plan measures (0, 0.12) rad; the tilt
    matrix of a tilt measures that tilt back (to rounding, 1e-12 rad)."""
    np.testing.assert_allclose(measured_tilt(np.eye(4), _foot(0.12)), [0.0, 0.12], atol=1e-12)
    T = np.eye(4)
    T[:3, :3] = tilt_matrix(np.array([0.05, -0.1]))
    np.testing.assert_allclose(measured_tilt(np.eye(4), T), [0.05, -0.1], atol=1e-12)


def test_stance_foot_takes_the_ground_tilt_once_all_toes_bear():
    """A stance foot held at a conformed pitch (0.14 rad) whose toe slipped off the edge
    stands flat on four toes: the held tilt follows the measured one by the first-order
    law tilt += (1 - exp(-dt / tau)) error, until within retilt_threshold; on a front and
    a rear toe only its pitch follows; on its front toes only, or with an error inside
    the threshold, it is left alone."""
    p = LandingParams()
    _, front = _toes()
    a = 1.0 - np.exp(-DT / p.retilt_time_constant)
    flat = measured_tilt(np.eye(4), _foot(0.0))
    four = np.ones(4, dtype=bool)
    tilt = np.array([0.0, 0.14])
    expected = 0.14
    for _ in range(200):
        tilt = retilt(tilt, flat, four, front, p, DT)
        if expected > p.retilt_threshold:
            expected -= a * expected
    assert tilt[1] == pytest.approx(expected, abs=1e-12)
    assert 0.0 < tilt[1] <= p.retilt_threshold
    held = np.array([0.0, 0.14])
    on_front = np.array([True, True, False, False])
    assert retilt(held, flat, on_front, front, p, DT) is held  # the foot may be rolling
    near = measured_tilt(np.eye(4), _foot(0.12))
    assert retilt(held, near, four, front, p, DT) is held  # 0.02 rad inside the threshold
    # On a front and a rear toe (fl, rl): the pitch follows by the same law, the roll
    # (0.1 rad held, measured 0) is left alone.
    held = np.array([0.1, 0.14])
    front_and_rear = np.array([True, False, True, False])
    tilt = retilt(held, flat, front_and_rear, front, p, DT)
    np.testing.assert_allclose(tilt, [0.1, 0.14 - a * 0.14], atol=1e-12)


def test_a_foot_on_a_diagonal_at_one_height_is_held_flat():
    """Two diagonal toes (fl, rr) at one height: rolling about that diagonal keeps them
    there, so the orientation the compliant ankle left (a 0.17 rad roll) says nothing of
    the ground; the least-roll tilt that keeps them is flat (no roll, no pitch)."""
    xy, _ = _toes()
    w = LandingParams().roll_weight
    loaded = np.array([True, False, False, True])
    tilt = contact_tilt(xy, np.zeros(4), loaded, 0.0, w)
    np.testing.assert_allclose(tilt, [0.0, 0.0], atol=1e-12)
    # From a measured pitch of -0.09 rad: the nearest tilt that keeps the two toes level,
    # a few milliradians from flat instead of the 0.17 rad roll.
    tilt = contact_tilt(xy, np.zeros(4), loaded, -0.09, w)
    level = (xy[0, 1] - xy[3, 1]) * tilt[0] - (xy[0, 0] - xy[3, 0]) * tilt[1]
    assert level == pytest.approx(0.0, abs=1e-12)
    assert np.all(np.abs(tilt) < 0.005)


def test_a_straddle_on_a_diagonal_is_a_pitch():
    """Front toe fl 40 mm above rear toe rr (a step edge between them, across the foot):
    the tilt kept reproduces that difference, almost all of it as pitch; with a stiffer
    roll weight the roll tends to zero and the pitch to -0.04 / (x_fl - x_rr)."""
    xy, _ = _toes()
    loaded = np.array([True, False, False, True])
    heights = np.array([0.04, np.nan, np.nan, 0.0])
    tilt = contact_tilt(xy, heights, loaded, 0.0, LandingParams().roll_weight)
    # Linearised height difference y·roll − x·pitch, as the method's model.
    difference = (xy[0, 1] - xy[3, 1]) * tilt[0] - (xy[0, 0] - xy[3, 0]) * tilt[1]
    assert difference == pytest.approx(0.04, abs=1e-12)
    assert abs(tilt[0]) < 0.2 * abs(tilt[1])
    tilt = contact_tilt(xy, heights, loaded, 0.0, LandingParams(roll_weight=1e6).roll_weight)
    assert tilt[0] == pytest.approx(0.0, abs=1e-6)
    assert tilt[1] == pytest.approx(-0.04 / (xy[0, 0] - xy[3, 0]), abs=1e-6)


def test_a_foot_on_three_toes_keeps_their_plane():
    """Three toes fix a plane: the tilt is theirs, whatever the prior (source: toe heights
    of an exactly rotated foot, roll 0.05 rad, pitch -0.1 rad; the method is linear in
    the tilt, hence the 1e-3 rad tolerance)."""
    xy, _ = _toes()
    heights = _toe_heights(0.05, -0.1)
    loaded = np.array([True, True, True, False])
    tilt = contact_tilt(xy, heights, loaded, 0.3, LandingParams().roll_weight)
    np.testing.assert_allclose(tilt, [0.05, -0.1], atol=1e-3)


def test_two_front_toes_keep_the_measured_pitch():
    """Only the front toes bear (the heels hang over a lower level): their height
    difference fixes the roll (here none); the pitch stays the measured one."""
    xy, _ = _toes()
    loaded = np.array([True, True, False, False])
    tilt = contact_tilt(xy, np.zeros(4), loaded, -0.2, LandingParams().roll_weight)
    np.testing.assert_allclose(tilt, [0.0, -0.2], atol=1e-12)
