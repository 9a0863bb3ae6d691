"""The walking controller: plan, stabilize, whole-body IK, joint targets.

Each control step::

    estimate ──► planner.update (re-anchor, replan) ──► targets(t)
             └─► stabilizer (DCM) ──► CoM command ──► WholeBodyIK ──► joint targets
"""

from __future__ import annotations

import time
from collections import defaultdict

import numpy as np
from numpy.typing import NDArray

from biped.estimation import RobotEstimate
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
        self.timings: dict[str, float] = defaultdict(float)  # wall time per stage [s]

    def start(self, snapshot: Snapshot, estimate: RobotEstimate, command: WalkCommand) -> NDArray:
        """Start walking from the current (standing) state; returns the joint targets."""
        self.ik.reset(estimate.p_world_base, estimate.quat_world_base, snapshot.joints())
        self.planner.start(
            command, estimate.T_world_feet["left"], estimate.T_world_feet["right"], snapshot.time
        )
        return self.step(snapshot, estimate)

    def step(self, snapshot: Snapshot, estimate: RobotEstimate) -> NDArray:
        """One control step; returns the joint targets (``JOINT_NAMES`` order) [rad]."""
        t = snapshot.time
        start = time.perf_counter()
        omega = self.planner.omega
        dcm_error = None
        if self.targets is not None:
            plan = self.targets
            dcm_error = (estimate.p_world_com[:2] + estimate.v_world_com[:2] / omega) - (
                plan.p_world_CoM[:2] + plan.v_world_CoM[:2] / omega
            )
        self.planner.update(t, estimate.T_world_feet, dcm_error)
        self.targets = target = self.planner.targets(t)
        planned = time.perf_counter()
        self.c_cmd = self.stabilizer.com_command(
            target.p_world_CoM,
            target.v_world_CoM,
            estimate.p_world_com,
            estimate.v_world_com,
            self.planner.omega,
        )
        joints = self.ik.solve(
            target.T_world_left, target.T_world_right, self.c_cmd, target.R_world_trunk
        )
        self.timings["planning"] += planned - start
        self.timings["stabilizer_and_ik"] += time.perf_counter() - planned
        return joints
