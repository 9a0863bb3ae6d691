"""The robot as the walking controller sees it: a small description it is given.

:mod:`walking` knows no robot. The robot's side builds a :class:`RobotDescription`
(the G1's: :func:`biped.robot.g1_robot`) and hands it to
:class:`walking.controller.WalkingController`: the joints and their order, the feet and
their toes, the standing posture, and the kinematic model the whole-body IK and the
planner run on.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
import placo
from numpy.typing import NDArray

from pcfs.errors import InvalidParameterError
from walking.wbc import WholeBodyIK

__all__ = ["RobotDescription"]


@dataclass(frozen=True)
class RobotDescription:
    """A biped on toe-sensing feet, as much of it as the walking controller uses.

    Attributes:
        joint_names: The actuated joints, in the order of the joint targets and of the
            snapshot's joint readings.
        leg_joints: The joints the whole-body IK moves (the others hold the posture).
        foot_sides: The feet, ``("left", "right")`` (the plan's names).
        toes: Each foot's toes, in the order of the toe loads and contact points.
        front_toes: Which toes are at the front of the foot (bool, ``toes`` order).
        toe_xy: Each toe's (x, y) about the sole centre, foot frame (``toes`` order) [m].
        stand_posture: The standing joint angles by name [rad].
        ankle_joints: Per foot, the ankle joints whose servos soften as it lands.
        load_kinematics: Makes a new placo ``HumanoidRobot`` of the robot (frames
            ``left_foot``, ``right_foot``, ``trunk``); each caller gets its own.
    """

    joint_names: tuple[str, ...]
    leg_joints: tuple[str, ...]
    foot_sides: tuple[str, ...]
    toes: tuple[str, ...]
    front_toes: tuple[bool, ...]
    toe_xy: tuple[tuple[float, float], ...]  # [m]
    stand_posture: Mapping[str, float]  # [rad]
    ankle_joints: Mapping[str, tuple[str, ...]]
    load_kinematics: Callable[[], placo.HumanoidRobot]

    def __post_init__(self) -> None:
        if tuple(self.foot_sides) != ("left", "right"):
            raise InvalidParameterError("foot_sides", self.foot_sides, "('left', 'right')")
        n = len(self.toes)
        if n < 2:
            raise InvalidParameterError("toes", self.toes, "at least two toes")
        if len(self.front_toes) != n or len(self.toe_xy) != n:
            raise InvalidParameterError(
                "front_toes/toe_xy", (self.front_toes, self.toe_xy), f"one per toe ({n})"
            )
        if set(self.ankle_joints) != set(self.foot_sides):
            raise InvalidParameterError("ankle_joints", dict(self.ankle_joints), "one per foot")
        names = set(self.joint_names)
        for what, joints in (
            ("leg_joints", self.leg_joints),
            ("stand_posture", tuple(self.stand_posture)),
            *((f"ankle_joints[{s!r}]", self.ankle_joints[s]) for s in self.foot_sides),
        ):
            unknown = [j for j in joints if j not in names]
            if unknown:
                raise InvalidParameterError(what, unknown, "joints of joint_names")

    @property
    def toe_xy_array(self) -> NDArray[np.float64]:
        """``toe_xy`` as an array, (toes, 2) [m]."""
        return np.array(self.toe_xy, dtype=float)

    @property
    def front_mask(self) -> NDArray[np.bool_]:
        """``front_toes`` as an array (bool, ``toes`` order)."""
        return np.array(self.front_toes, dtype=bool)

    def whole_body_ik(self, dt: float) -> WholeBodyIK:
        """A whole-body IK on a new kinematic model, pulled towards the standing posture.

        Args:
            dt: Control period [s].
        """
        return WholeBodyIK(
            self.load_kinematics(), self.joint_names, self.leg_joints, dt, self.stand_posture
        )
