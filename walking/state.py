"""What the walking controller is given each step: a sensor snapshot and an estimate.

Both are plain data, built by the robot's side (:mod:`biped.sensing` reads the snapshot
from MuJoCo's sensors, :mod:`biped.estimation` folds it into the estimate) and read by
the controllers. They live here, below both, so that :mod:`walking` needs nothing of
the robot it walks but its description (:class:`walking.robot.RobotDescription`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from pcfs.zmp import CopEstimate

__all__ = ["RobotEstimate", "Snapshot"]


@dataclass(frozen=True)
class Snapshot:
    """One reading of every sensor of the robot (SI units)."""

    time: float  # [s]
    joint_positions: NDArray[np.float64]  # (n,) in the robot's joint order [rad]
    joint_velocities: NDArray[np.float64]  # (n,) [rad/s]
    gyro: NDArray[np.float64]  # (3,) IMU angular velocity, IMU frame [rad/s]
    accelerometer: NDArray[np.float64]  # (3,) IMU specific force, IMU frame [m/s^2]
    orientation: NDArray[np.float64]  # (4,) IMU orientation in the world, wxyz [-]
    toe_displacements: NDArray[np.float64]  # (2, toes) compression, [left, right] [m]
    toe_rates: NDArray[np.float64]  # (2, toes) compression rate [m/s]

    def joints(self, names: Sequence[str]) -> dict[str, float]:
        """Joint positions by name [rad].

        Args:
            names: The joints' names, in the order of ``joint_positions``.
        """
        return dict(zip(names, self.joint_positions.tolist(), strict=True))


@dataclass(frozen=True)
class RobotEstimate:
    """What the estimator believes (world frame, SI units)."""

    time: float  # [s]
    p_world_base: NDArray  # (3,) [m]
    quat_world_base: NDArray  # (4,) wxyz
    p_world_com: NDArray  # (3,) [m]
    v_world_com: NDArray  # (3,) [m/s]
    zmp: NDArray | None  # (3,) ZMP from the springs [m], None when unloaded
    feet: dict[str, CopEstimate]  # per-foot centre of pressure and load (toe forces [N])
    contacts: dict[str, NDArray]  # per-foot (toes, 3) contact points, unloaded ground [m]
    T_world_feet: dict[str, NDArray]  # per-foot pose of the foot frame (unloaded toes)

    def load(self, side: str) -> float:
        """Vertical load on one foot from its springs [N]."""
        return self.feet[side].load
