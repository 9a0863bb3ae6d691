"""Tests of pcfs.zmp: invariants (hypothesis) and the check against MuJoCo's contact forces."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from pcfs.errors import InvalidParameterError
from pcfs.mujoco_foot import DropRig, RigGround
from pcfs.zmp import center_of_pressure, combined_zmp, contact_loads

coordinate = st.floats(-0.3, 0.3, allow_nan=False)
load = st.floats(0.0, 500.0, allow_nan=False)
points4 = st.lists(st.tuples(coordinate, coordinate), min_size=4, max_size=4)
loads4 = st.lists(load, min_size=4, max_size=4)


def _in_hull(point, points, tol=1e-9):
    """Point inside the convex hull of points (2-D), by a linear program-free test: the
    point is a convex combination iff it is not separated from the points by any edge
    direction; here we check against the hull's edges from scipy."""
    from scipy.spatial import ConvexHull, QhullError

    try:
        hull = ConvexHull(points)
    except QhullError:  # degenerate (collinear): check the bounding segment instead
        lo, hi = points.min(axis=0) - tol, points.max(axis=0) + tol
        return bool(np.all(point >= lo) and np.all(point <= hi))
    return bool(np.all(hull.equations[:, :2] @ point + hull.equations[:, 2] <= tol))


@given(points=points4, forces=loads4)
def test_cop_inside_the_hull_of_loaded_contacts(points, forces):
    p = np.array(points)
    f = np.array(forces)
    assume(f.sum() > 1.0)
    est = center_of_pressure(p, f)
    assert est.loaded
    loaded = p[f > 0]
    assert _in_hull(est.point, loaded, tol=1e-7)


@given(points=points4, level=st.floats(1.0, 500.0))
def test_equal_compression_gives_the_centroid(points, level):
    p = np.array(points)
    loads = contact_loads(np.full(4, level / 2e4), 2e4)
    est = center_of_pressure(p, loads)
    np.testing.assert_allclose(est.point, p.mean(axis=0), atol=1e-12)


@given(points=points4, forces=loads4)
def test_mirrored_input_gives_a_mirrored_cop(points, forces):
    p = np.array(points)
    f = np.array(forces)
    assume(f.sum() > 1.0)
    mirror = np.array([1.0, -1.0])
    a = center_of_pressure(p, f).point
    b = center_of_pressure(p * mirror, f).point
    np.testing.assert_allclose(b, a * mirror, atol=1e-12)


@given(points=points4, forces=loads4, scale=st.floats(0.01, 100.0))
def test_cop_is_invariant_to_a_uniform_scale_of_the_forces(points, forces, scale):
    p = np.array(points)
    f = np.array(forces)
    assume(f.sum() > 1.0 and f.sum() * scale > 1.0)
    np.testing.assert_allclose(
        center_of_pressure(p, f * scale).point, center_of_pressure(p, f).point, atol=1e-12
    )


def test_unloaded_foot_is_flagged():
    est = center_of_pressure(np.zeros((4, 2)), np.zeros(4))
    assert not est.loaded and est.point is None
    hanging = contact_loads(np.full(4, -0.015 * 9.81 / 2e4), 2e4, preload=0.015 * 9.81)
    np.testing.assert_allclose(hanging, 0.0, atol=1e-12)


def test_combined_zmp_of_two_feet():
    """Two feet with 100 N at y = +0.1 and 300 N at y = -0.1: ZMP at y = -0.05."""
    left = center_of_pressure(np.array([[0.0, 0.1], [0.1, 0.1]]), np.array([50.0, 50.0]))
    right = center_of_pressure(np.array([[0.0, -0.1], [0.1, -0.1]]), np.array([150.0, 150.0]))
    zmp = combined_zmp([left, right])
    np.testing.assert_allclose(zmp.point, [0.05, -0.05], atol=1e-12)
    assert zmp.load == pytest.approx(400.0)


def test_bad_input():
    with pytest.raises(InvalidParameterError, match="forces"):
        center_of_pressure(np.zeros((4, 2)), np.array([1.0, -1.0, 1.0, 1.0]))
    with pytest.raises(InvalidParameterError, match="stiffness"):
        contact_loads(np.zeros(4), 0.0)


@pytest.mark.parametrize(
    "rig",
    [RigGround(), RigGround(tilt_deg=10.0), RigGround(step_height=0.01)],
    ids=["flat", "tilt10", "step"],
)
def test_static_cop_matches_mujoco(rig):
    """Issue 3: at rest the CoP from the springs is within 0.5 mm of MuJoCo's, on flat and
    tilted ground (the tilt makes the loads uneven: the CoP sits ~35 mm behind the centre).
    On the step edge the plate pitches ~4 deg over level ground, so the contact sites (the
    sphere bottoms in the toe frame) sit r sin(4 deg) = 0.56 mm off the true contact points:
    0.6 mm there, a known bias of assuming the ground parallel to the sole."""
    sim = DropRig("3d", rig=rig)
    x2 = sim.spring_top()
    for k in range(400):
        sim.set_spring_top(x2 - 0.104 * min(1.0, k / 200))
        sim.step(40)
    loads = contact_loads(
        sim.contact_displacements(),
        sim.contact_stiffness(),
        0.015 * 9.81,
        sim.contact_rates(),
        sim.contact_damping(),
    )
    est = center_of_pressure(sim.contact_points(), loads)
    true_loads, true_points = sim.contact_loads_true()
    truth = center_of_pressure(true_points, true_loads)
    error = np.linalg.norm(est.point[:2] - truth.point[:2])
    limit = 0.5e-3 if rig.step_height == 0 else 0.6e-3
    assert error <= limit
