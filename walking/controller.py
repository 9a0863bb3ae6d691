"""The walking controller: plan, stabilize, whole-body IK, joint targets.

Each control step::

    estimate ──► planner.update (re-anchor, replan) ──► targets(t)
             └─► stabilizer (DCM) ──► CoM command ──► WholeBodyIK ──► joint targets
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from biped.estimation import RobotEstimate
from biped.kinematics import placo_frame, set_placo_state
from biped.model import BipedModelParams, stand_posture
from biped.sensing import Snapshot
from biped.wbc import WholeBodyIK
from walking.gait import GaitParams, WalkCommand
from walking.planner import PlannedTargets, WalkPlanner
from walking.stabilizer import DcmStabilizer

__all__ = ["WalkingController"]


class WalkingController:
    """Walks the G1 on a command.

    Args:
        params: Robot model parameters.
        gait: Gait parameters.
        stabilizer: DCM stabilizer (``gain=0``: open loop).
        dt: Control period [s].
    """

    def __init__(
        self,
        params: BipedModelParams = BipedModelParams(),
        gait: GaitParams = GaitParams(),
        stabilizer: DcmStabilizer = DcmStabilizer(),
        dt: float = 0.005,
    ) -> None:
        self.params, self.gait, self.stabilizer, self.dt = params, gait, stabilizer, dt
        self.ik = WholeBodyIK(params.foot, dt, stand_posture(params))
        self.planner = WalkPlanner(self.ik.robot, gait)
        self.targets: PlannedTargets | None = None
        self.c_cmd = np.zeros(3)

    def start(
        self, snapshot: Snapshot, estimate: RobotEstimate, command: WalkCommand, kinematics
    ) -> NDArray:
        """Start walking from the current (standing) state; returns the joint targets.

        Args:
            snapshot: Current sensing.
            estimate: Current estimate.
            command: Walk command.
            kinematics: A placo robot for the estimated feet (the estimator's).
        """
        self._kinematics = kinematics
        self.ik.reset(estimate.p_world_base, estimate.quat_world_base, snapshot.joints())
        left, right = self._feet(snapshot, estimate)
        self.planner.start(command, left, right, snapshot.time)
        self._t0 = snapshot.time
        return self.step(snapshot, estimate)

    def _feet(self, snapshot: Snapshot, estimate: RobotEstimate) -> tuple[NDArray, NDArray]:
        set_placo_state(
            self._kinematics, estimate.p_world_base, estimate.quat_world_base, snapshot.joints()
        )
        return placo_frame(self._kinematics, "left_foot"), placo_frame(
            self._kinematics, "right_foot"
        )

    def step(self, snapshot: Snapshot, estimate: RobotEstimate) -> NDArray:
        """One control step; returns the joint targets (``JOINT_NAMES`` order) [rad]."""
        t = snapshot.time
        left, right = self._feet(snapshot, estimate)
        self.planner.update(t, {"left": left, "right": right})
        self.targets = target = self.planner.targets(t)
        self.c_cmd = self.stabilizer.com_command(
            target.p_world_CoM,
            target.v_world_CoM,
            estimate.p_world_com,
            estimate.v_world_com,
            self.planner.omega,
        )
        return self.ik.solve(
            target.T_world_left, target.T_world_right, self.c_cmd, target.R_world_trunk
        )
