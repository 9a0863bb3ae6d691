"""Whole-body kinematic control through placo: CoM, both feet, trunk orientation, posture.

The solver runs on its own placo robot (the *commanded* robot). Each control step it is
given targets in the world frame of the estimator and returns joint targets for MuJoCo's
position servos.
"""

from __future__ import annotations

import numpy as np
import placo
from numpy.typing import NDArray

from biped.g1 import JOINT_NAMES, LEG_JOINTS, PcfsFootParams
from biped.kinematics import load_placo_robot, set_placo_state

__all__ = ["WholeBodyIK"]


class WholeBodyIK:
    """A placo kinematics solver with the tasks of a standing or walking humanoid.

    Args:
        foot: PCFS foot parameters (for the robot model).
        dt: Control period [s].
        posture: Joint angles the posture task pulls towards [rad].
    """

    def __init__(self, foot: PcfsFootParams, dt: float, posture: dict[str, float]) -> None:
        self.robot = load_placo_robot(foot)
        self.solver = placo.KinematicsSolver(self.robot)
        self.solver.mask_fbase(False)
        self.solver.enable_joint_limits(True)
        self.solver.dt = dt
        eye = np.eye(4)
        self.left = self.solver.add_frame_task("left_foot", eye)
        self.left.configure("left_foot", "soft", 1e3, 1e3)
        self.right = self.solver.add_frame_task("right_foot", eye)
        self.right.configure("right_foot", "soft", 1e3, 1e3)
        self.com = self.solver.add_com_task(np.zeros(3))
        self.com.configure("com", "soft", 1e2)
        self.trunk = self.solver.add_orientation_task("trunk", np.eye(3))
        self.trunk.configure("trunk", "soft", 10.0)
        self.posture = self.solver.add_joints_task()
        self.posture.set_joints(dict(posture))
        self.posture.configure("posture", "soft", 1e-2)
        # The legs do the work: waist and arms stay at their posture (set at reset).
        self.masked = tuple(name for name in JOINT_NAMES if name not in LEG_JOINTS)
        for name in self.masked:
            self.solver.mask_dof(name)
        self._posture = dict(posture)

    def reset(self, p_world_base: NDArray, quat_world_base: NDArray, joints: dict[str, float]):
        """Put the commanded robot at a state (e.g. the estimated one).

        The masked joints (waist, arms) go to their posture.
        """
        joints = dict(joints)
        joints.update({name: self._posture[name] for name in self.masked})
        set_placo_state(self.robot, p_world_base, quat_world_base, joints)

    def frame(self, name: str) -> NDArray:
        """``T_world_<name>`` of the commanded robot."""
        return np.asarray(self.robot.get_T_world_frame(name))

    def com_world(self) -> NDArray:
        """CoM of the commanded robot [m]."""
        return np.asarray(self.robot.com_world())

    def solve(
        self,
        T_world_left: NDArray,
        T_world_right: NDArray,
        p_world_com: NDArray,
        R_world_trunk: NDArray,
        iterations: int = 1,
    ) -> NDArray:
        """Solve for the targets; returns the joint targets in ``JOINT_NAMES`` order [rad]."""
        self.left.T_world_frame = T_world_left
        self.right.T_world_frame = T_world_right
        self.com.target_world = p_world_com
        self.trunk.R_world_frame = R_world_trunk
        for _ in range(iterations):
            self.solver.solve(True)
            self.robot.update_kinematics()
        return np.array([self.robot.get_joint(name) for name in JOINT_NAMES])
