"""Standing balance: DCM feedback on the CoM command, with the spring ZMP and the IMU.

The G1's joints are stiff position servos; the PCFS toes make the feet compliant, so the
robot rocks on its springs like an inverted pendulum on an elastic base. The controller
moves the commanded CoM (through :class:`walking.wbc.WholeBodyIK`) against the divergent
component of motion ``ξ = c + ċ / ω``::

    c_cmd = c_ref - K_ξ (ξ - c_ref)                              (horizontal)

Moving the commanded CoM back when the robot leans forward makes the ankles push the ZMP
forward, which is what decelerates the CoM. ``c`` comes from the estimator (leg
kinematics from the loaded feet, IMU orientation); ``ċ`` from an observer that predicts
with the LIPM driven by the ZMP measured by the toe springs (``c̈ = ω² (c - p)``) and
corrects with the kinematic CoM (:class:`walking.observer.ComObserver`)::

    ĉ⁺ = ĉ + T v̂ + L_c (c - ĉ),   v̂⁺ = v̂ + T ω² (ĉ - p) + L_v (c - ĉ)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from biped.g1 import JOINT_NAMES
from biped.model import BipedModelParams
from biped.robot import g1_robot
from pcfs.errors import check_non_negative, check_positive
from walking.frames import quat_yaw, yaw_rotation
from walking.observer import ComObserver, ComObserverGains
from walking.state import RobotEstimate, Snapshot

__all__ = ["BalanceGains", "StandingBalance"]


@dataclass(frozen=True)
class BalanceGains:
    """Gains of the standing balance controller."""

    dcm: float = 1.0  # K_ξ: CoM command per metre of DCM error [-]
    observer_position: float = 0.3  # L_c: observer correction of the CoM [-]
    observer_velocity: float = 6.0  # L_v: observer correction of the velocity [1/s]
    use_zmp: bool = True  # False: the observer ignores the spring ZMP (kinematics only)
    max_offset: float = 0.06  # bound on |c_cmd - c_ref| [m]
    enabled: bool = True  # False: hold the initial posture (no feedback)

    def __post_init__(self) -> None:
        check_non_negative("dcm gain", self.dcm)
        check_non_negative("observer position gain", self.observer_position)
        check_non_negative("observer velocity gain [1/s]", self.observer_velocity)
        check_positive("max CoM offset [m]", self.max_offset)


def _yaw_matrix(quat: NDArray) -> NDArray:
    """The rotation by a quaternion's (``wxyz``, normalised here) heading."""
    return yaw_rotation(quat_yaw(quat / np.linalg.norm(quat)))


class StandingBalance:
    """Keeps the robot standing on both feet.

    Args:
        params: Biped model parameters (posture, foot).
        gains: Balance gains.
        dt: Control period [s].
    """

    def __init__(
        self,
        params: BipedModelParams = BipedModelParams(),
        gains: BalanceGains = BalanceGains(),
        dt: float = 0.005,
    ) -> None:
        self.params = params
        self.gains = gains
        self.dt = dt
        robot = g1_robot(params)
        self.posture = dict(robot.stand_posture)
        self.ik = robot.whole_body_ik(dt)
        self.c_ref = np.zeros(3)
        self.c_cmd = np.zeros(3)
        self.omega = 1.0
        self._observer_gains = ComObserverGains(gains.observer_position, gains.observer_velocity)
        self.observer: ComObserver | None = None
        self._targets: NDArray | None = None

    def start(self, snapshot: Snapshot, estimate: RobotEstimate) -> NDArray:
        """Initialise from the current estimate; returns the first joint targets."""
        self.ik.reset(estimate.p_world_base, estimate.quat_world_base, snapshot.joints(JOINT_NAMES))
        self.T_left = self.ik.frame("left_foot")
        self.T_right = self.ik.frame("right_foot")
        # Level the feet (the ground is taken flat) and aim the CoM between them.
        for T in (self.T_left, self.T_right):
            T[:3, :3] = _yaw_matrix(estimate.quat_world_base)
        middle = 0.5 * (self.T_left[:3, 3] + self.T_right[:3, 3])
        self.c_ref = np.array([middle[0], middle[1], estimate.p_world_com[2]])
        self.omega = math.sqrt(9.81 / (self.c_ref[2] - middle[2]))
        self.R_trunk = _yaw_matrix(estimate.quat_world_base)
        self.c_cmd = self.c_ref.copy()
        self.observer = ComObserver(self.omega, self.dt, self._observer_gains)
        self.observer.reset(estimate.p_world_com, np.zeros(2))
        self._targets = self.ik.solve(self.T_left, self.T_right, self.c_cmd, self.R_trunk, 5)
        return self._targets

    def _observe(self, estimate: RobotEstimate) -> tuple[NDArray, NDArray]:
        """CoM and CoM velocity (horizontal) from kinematics and the spring ZMP."""
        c = estimate.p_world_com[:2]
        if not self.gains.use_zmp or estimate.zmp is None:
            return c, estimate.v_world_com[:2]
        return self.observer.update(c, estimate.zmp)

    def step(self, estimate: RobotEstimate) -> NDArray:
        """One control step; returns the joint targets (``JOINT_NAMES`` order) [rad]."""
        if not self.gains.enabled:
            return self._targets
        c, v = self._observe(estimate)
        self.xi = c + v / self.omega
        offset = -self.gains.dcm * (self.xi - self.c_ref[:2])
        norm = float(np.linalg.norm(offset))
        if norm > self.gains.max_offset:
            offset *= self.gains.max_offset / norm
        self.c_cmd = self.c_ref.copy()
        self.c_cmd[:2] += offset
        self._targets = self.ik.solve(self.T_left, self.T_right, self.c_cmd, self.R_trunk)
        return self._targets
