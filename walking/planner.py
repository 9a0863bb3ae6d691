"""Footsteps and CoM/ZMP trajectories: placo's walk pattern generator, replanned online.

The planner keeps a placo trajectory (footsteps, swing feet, CoM from a LIPM/ZMP
preview QP) and replans it every ``replan_period`` from the footsteps ahead. At each
new single support it is *re-anchored*: the whole plan is moved (in x, y and yaw) so that
the planned stance foot sits where the robot estimates its foot really is; without this
the small landing errors of the feet pile up and the plan drifts away from the robot.
The plan is planar (supports at z = 0, the CoM at the walking height above them): the
heights of the ground are the landing phase's business (:mod:`walking.landing`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import placo
from numpy.typing import NDArray

from walking.frames import matrix_yaw, yaw_rotation
from walking.gait import GaitParams, WalkCommand

__all__ = ["PlannedTargets", "WalkPlanner", "planar"]


def planar(T: NDArray) -> NDArray:
    """The planar part of a pose: x, y and yaw kept, z, roll and pitch dropped."""
    T = np.asarray(T)
    out = np.eye(4)
    out[:3, :3] = yaw_rotation(matrix_yaw(T))
    out[:2, 3] = T[:2, 3]
    return out


@dataclass(frozen=True)
class PlannedTargets:
    """What the plan wants at one instant (world frame, SI units)."""

    T_world_left: NDArray
    T_world_right: NDArray
    p_world_CoM: NDArray
    v_world_CoM: NDArray
    p_world_ZMP: NDArray  # (2,)
    R_world_trunk: NDArray
    support: str  # "both", "left" or "right"


class WalkPlanner:
    """Online walk planning with placo.

    Args:
        robot: A placo ``HumanoidRobot`` (the pattern generator reads its model).
        gait: Gait parameters.
    """

    def __init__(self, robot: placo.HumanoidRobot, gait: GaitParams) -> None:
        self.gait = gait
        self.parameters = gait.to_placo()
        self.footsteps_planner = placo.FootstepsPlannerRepetitive(self.parameters)
        self.generator = placo.WalkPatternGenerator(robot, self.parameters)
        self.trajectory = None
        self.omega = math.sqrt(9.81 / gait.com_height)
        self._last_replan = 0.0
        self._support: str | None = None
        self._step = (0.0, 0.0, 0.0)
        self.steps = 0
        self.adjustments = 0  # replans that moved footsteps against a DCM error

    def start(
        self, command: WalkCommand, T_world_left: NDArray, T_world_right: NDArray, t: float = 0.0
    ) -> None:
        """Plan from both feet on the ground at ``t``."""
        self.command(command)
        # The plan is planar: its supports lie at z = 0 and its CoM at the walking height
        # above that; the walking controller adds the heights the feet felt.
        left, right = planar(T_world_left), planar(T_world_right)
        footsteps = self.footsteps_planner.plan(placo.HumanoidRobot_Side.left, left, right)
        supports = placo.FootstepsPlanner.make_supports(
            footsteps, t, True, self.parameters.has_double_support(), True
        )
        com = 0.5 * (left[:3, 3] + right[:3, 3])
        com[2] = self.gait.com_height
        self.trajectory = self.generator.plan(supports, com, t)
        self._last_replan = t

    def command(self, command: WalkCommand) -> None:
        """Change the walk command (taken into account at the next replan)."""
        self._step = command.step(self.gait)
        self._configure(*self._step)

    def _configure(self, dx: float, dy: float, dtheta: float) -> None:
        g = self.gait
        self.footsteps_planner.configure(
            float(np.clip(dx, -g.max_dx, g.max_dx)),
            float(np.clip(dy, -g.max_dy, g.max_dy)),
            float(np.clip(dtheta, -g.max_dtheta, g.max_dtheta)),
            int(g.steps_ahead),
        )

    def _replan(self, t: float) -> bool:
        traj = self.trajectory
        if not self.generator.can_replan_supports(traj, t):
            return False
        supports = self.generator.replan_supports(
            self.footsteps_planner, traj, t, self._last_replan
        )
        self.trajectory = self.generator.replan(supports, traj, t)
        self._last_replan = t
        return True

    def update(
        self, t: float, T_world_stance: dict[str, NDArray], dcm_error: NDArray | None = None
    ) -> None:
        """Re-anchor at a new single support, and replan when due or when pushed.

        Args:
            t: Time [s].
            T_world_stance: Estimated poses of the feet, by side (``"left"``, ``"right"``).
            dcm_error: Estimated minus planned DCM, horizontal, world frame [m]. Beyond
                ``gait.step_adjust_threshold`` the next footsteps move by
                ``gait.step_adjust_gain`` times it (capture-point step adjustment).
        """
        traj = self.trajectory
        support = "both" if traj.support_is_both(t) else str(traj.support_side(t))
        if support != "both" and support != self._support:
            self.steps += 1
            planned = traj.get_T_world_left(t) if support == "left" else traj.get_T_world_right(t)
            traj.apply_transform(planar(T_world_stance[support]) @ np.linalg.inv(planar(planned)))
        self._support = support
        g = self.gait
        pushed = (
            dcm_error is not None
            and g.step_adjust_gain > 0.0
            and float(np.linalg.norm(dcm_error)) > g.step_adjust_threshold
        )
        if pushed and t - self._last_replan >= g.step_adjust_interval:
            heading = T_world_stance["left"]
            yaw = matrix_yaw(heading)
            c, s = math.cos(yaw), math.sin(yaw)
            ex = c * dcm_error[0] + s * dcm_error[1]  # the error in the heading frame
            ey = -s * dcm_error[0] + c * dcm_error[1]
            dx, dy, dtheta = self._step
            self._configure(dx + g.step_adjust_gain * ex, dy + g.step_adjust_gain * ey, dtheta)
            if self._replan(t):
                self.adjustments += 1
            self._configure(*self._step)
        elif t - self._last_replan >= g.replan_period:
            self._replan(t)

    def targets(self, t: float) -> PlannedTargets:
        """Planned feet, CoM, ZMP and trunk orientation at ``t``."""
        traj = self.trajectory
        support = "both" if traj.support_is_both(t) else str(traj.support_side(t))
        return PlannedTargets(
            T_world_left=np.asarray(traj.get_T_world_left(t)),
            T_world_right=np.asarray(traj.get_T_world_right(t)),
            p_world_CoM=np.asarray(traj.get_p_world_CoM(t)),
            v_world_CoM=np.asarray(traj.get_v_world_CoM(t)),
            p_world_ZMP=np.asarray(traj.get_p_world_ZMP(t, self.omega)),
            R_world_trunk=np.asarray(traj.get_R_world_trunk(t)),
            support=support,
        )
