"""The robot the walking controller is given: its description, and the yaw helpers."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from biped.g1 import JOINT_NAMES, LEG_JOINTS, TOES
from biped.model import BipedModelParams, stand_posture
from biped.robot import g1_robot
from pcfs.errors import InvalidParameterError
from walking.frames import matrix_yaw, quat_yaw, yaw_rotation
from walking.state import Snapshot


def test_the_g1_description_is_the_g1s():
    """The G1's joints, legs, toes and standing posture, as :mod:`biped.g1` and
    :mod:`biped.model` give them; the toes about the sole centre from the foot's toe
    positions (source: ``PcfsFootParams.toe_positions`` less ``sole_center``, exact)."""
    params = BipedModelParams()
    robot = g1_robot(params)
    assert robot.joint_names == JOINT_NAMES and robot.leg_joints == LEG_JOINTS
    assert robot.toes == TOES and robot.front_toes == (True, True, False, False)
    assert dict(robot.stand_posture) == stand_posture(params)
    toes = params.foot.toe_positions()
    centre = params.foot.sole_center()[:2]
    np.testing.assert_array_equal(robot.toe_xy_array, [toes[t][:2] - centre for t in TOES])
    assert robot.ankle_joints["left"] == ("left_ankle_pitch_joint", "left_ankle_roll_joint")
    ik = robot.whole_body_ik(0.005)
    assert ik.joint_names == JOINT_NAMES
    assert set(ik.masked) == set(JOINT_NAMES) - set(LEG_JOINTS)


@pytest.mark.parametrize(
    "change, fragment",
    [
        ({"foot_sides": ("right", "left")}, "foot_sides"),
        ({"toes": ("fl",)}, "toes"),
        ({"front_toes": (True, False)}, "front_toes/toe_xy"),
        ({"leg_joints": ("tail_joint",)}, "leg_joints: \\['tail_joint'\\]"),
        ({"ankle_joints": {"left": ("fin_joint",), "right": ()}}, "ankle_joints\\['left'\\]"),
        ({"ankle_joints": {"left": ()}}, "ankle_joints: .*one per foot"),
    ],
)
def test_a_description_names_its_bad_field(change, fragment):
    with pytest.raises(InvalidParameterError, match=fragment):
        replace(g1_robot(), **change)


def test_snapshot_joints_by_name():
    """A snapshot's joint readings by the names given, in their order."""
    n = len(JOINT_NAMES)
    snap = Snapshot(
        time=0.0,
        joint_positions=np.arange(n, dtype=float),
        joint_velocities=np.zeros(n),
        gyro=np.zeros(3),
        accelerometer=np.zeros(3),
        orientation=np.array([1.0, 0.0, 0.0, 0.0]),
        toe_displacements=np.zeros((2, 4)),
        toe_rates=np.zeros((2, 4)),
    )
    joints = snap.joints(JOINT_NAMES)
    assert list(joints) == list(JOINT_NAMES) and joints[JOINT_NAMES[3]] == 3.0
    with pytest.raises(ValueError):
        snap.joints(JOINT_NAMES[:-1])


@pytest.mark.parametrize("yaw", [0.0, 0.7, -2.9, math.pi / 2])
def test_yaw_of_a_quaternion_and_of_its_rotation(yaw):
    """A rotation by ``yaw`` about z (quaternion ``(cos yaw/2, 0, 0, sin yaw/2)``, source:
    the axis-angle form) has that yaw, from the quaternion and from its matrix, to 1e-12
    rad; pitched by 0.1 rad about its own y axis it keeps it."""
    q = np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])
    assert quat_yaw(q) == pytest.approx(yaw, abs=1e-12)
    R = yaw_rotation(yaw)
    assert matrix_yaw(R) == pytest.approx(yaw, abs=1e-12)
    c, s = math.cos(0.1), math.sin(0.1)
    pitch = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    assert matrix_yaw(R @ pitch) == pytest.approx(yaw, abs=1e-12)
