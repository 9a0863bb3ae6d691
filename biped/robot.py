"""The G1 on PCFS feet as the walking controller is given it (:mod:`walking.robot`)."""

from __future__ import annotations

from functools import partial
from types import MappingProxyType

from biped.g1 import FOOT_SIDES, JOINT_NAMES, LEG_JOINTS, TOES
from biped.kinematics import load_placo_robot
from biped.model import BipedModelParams, stand_posture
from walking.robot import RobotDescription

__all__ = ["g1_robot"]


def g1_robot(params: BipedModelParams = BipedModelParams()) -> RobotDescription:
    """The G1's description: its joints, its PCFS toes, its standing posture, its kinematics.

    Args:
        params: Robot model parameters (the feet's toe positions, the knee bend of the
            standing posture).
    """
    foot = params.foot
    positions = foot.toe_positions()
    centre = foot.sole_center()[:2]
    toe_xy = tuple((float(x), float(y)) for x, y in (positions[toe][:2] - centre for toe in TOES))
    return RobotDescription(
        joint_names=JOINT_NAMES,
        leg_joints=LEG_JOINTS,
        foot_sides=FOOT_SIDES,
        toes=TOES,
        front_toes=tuple(toe.startswith("f") for toe in TOES),
        toe_xy=toe_xy,
        stand_posture=MappingProxyType(stand_posture(params)),
        ankle_joints=MappingProxyType(
            {side: (f"{side}_ankle_pitch_joint", f"{side}_ankle_roll_joint") for side in FOOT_SIDES}
        ),
        load_kinematics=partial(load_placo_robot, foot),
    )
