"""Whole-body kinematic control through placo: CoM, both feet, trunk orientation, posture.

The solver runs on its own placo robot (the *commanded* robot). Each control step it is
given targets in the world frame of the estimator and returns joint targets for the
robot's position servos. The robot is placo's ``HumanoidRobot``: it has the frames
``left_foot``, ``right_foot`` and ``trunk``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import placo
from numpy.typing import NDArray

__all__ = ["WholeBodyIK", "set_placo_state"]


def set_placo_state(
    robot: placo.HumanoidRobot,
    p_world_base: NDArray[np.float64],
    quat_world_base_wxyz: NDArray[np.float64],
    joints: Mapping[str, float],
    joint_names: Sequence[str],
) -> None:
    """Set the floating base and the joint angles, then update the kinematics.

    Args:
        robot: The placo robot.
        p_world_base: Base position [m].
        quat_world_base_wxyz: Base orientation, a quaternion in MuJoCo's order (wxyz).
        joints: Joint angles by name [rad] (those of ``joint_names`` it holds are set).
        joint_names: The robot's actuated joints.
    """
    w, x, y, z = quat_world_base_wxyz
    q = np.asarray(robot.state.q).copy()
    q[:3] = p_world_base
    q[3:7] = [x, y, z, w]  # Pinocchio: xyzw
    robot.state.q = q
    for name in joint_names:
        if name in joints:
            robot.set_joint(name, float(joints[name]))
    robot.update_kinematics()


class WholeBodyIK:
    """A placo kinematics solver with the tasks of a standing or walking humanoid.

    Args:
        robot: The commanded robot (a placo ``HumanoidRobot`` of its own).
        joint_names: The actuated joints, in the order of the returned targets.
        leg_joints: The joints the solver moves; the others stay at their posture.
        dt: Control period [s].
        posture: Joint angles the posture task pulls towards [rad].
    """

    def __init__(
        self,
        robot: placo.HumanoidRobot,
        joint_names: Sequence[str],
        leg_joints: Sequence[str],
        dt: float,
        posture: Mapping[str, float],
    ) -> None:
        self.robot = robot
        self.joint_names = tuple(joint_names)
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
        self.masked = tuple(name for name in self.joint_names if name not in leg_joints)
        for name in self.masked:
            self.solver.mask_dof(name)
        self._posture = dict(posture)
        self._offsets = np.array([robot.get_joint_offset(name) for name in self.joint_names])

    def reset(
        self, p_world_base: NDArray, quat_world_base: NDArray, joints: Mapping[str, float]
    ) -> None:
        """Put the commanded robot at a state (e.g. the estimated one).

        The masked joints (waist, arms) go to their posture.

        Args:
            p_world_base: Base position [m].
            quat_world_base: Base orientation (wxyz).
            joints: Joint angles by name [rad].
        """
        joints = dict(joints)
        joints.update({name: self._posture[name] for name in self.masked})
        set_placo_state(self.robot, p_world_base, quat_world_base, joints, self.joint_names)

    def frame(self, name: str) -> NDArray:
        """``T_world_<name>`` of the commanded robot."""
        return np.asarray(self.robot.get_T_world_frame(name))

    def solve(
        self,
        T_world_left: NDArray,
        T_world_right: NDArray,
        p_world_com: NDArray,
        R_world_trunk: NDArray,
        iterations: int = 1,
    ) -> NDArray:
        """Solve for the targets; returns the joint targets in ``joint_names`` order [rad]."""
        self.left.T_world_frame = T_world_left
        self.right.T_world_frame = T_world_right
        self.com.target_world = p_world_com
        self.trunk.R_world_frame = R_world_trunk
        for _ in range(iterations):
            self.solver.solve(True)
            self.robot.update_kinematics()
        # The joints' angles where placo keeps them (its get_joint, by offset).
        return np.asarray(self.robot.state.q)[self._offsets]
