"""The sensing boundary: what the robot could measure, one snapshot per physics step.

The controller sees only joint positions and velocities, the IMU (gyro, accelerometer,
orientation) and the PCFS toe spring displacements and rates, all read from MuJoCo's
sensors. It never reads contact forces, terrain or the true base pose: those are ground
truth, used only to score (:mod:`biped.truth`).

MuJoCo evaluates the sensors before it integrates a step, so the snapshot read after
``mj_step`` describes the state at that step's start: one physics step of latency.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.g1 import FOOT_SIDES, JOINT_NAMES, TOES

__all__ = ["SensorReader", "Snapshot"]


@dataclass(frozen=True)
class Snapshot:
    """One reading of every sensor of the robot (SI units)."""

    time: float  # [s]
    joint_positions: NDArray[np.float64]  # (29,) in JOINT_NAMES order [rad]
    joint_velocities: NDArray[np.float64]  # (29,) [rad/s]
    gyro: NDArray[np.float64]  # (3,) IMU angular velocity, IMU frame [rad/s]
    accelerometer: NDArray[np.float64]  # (3,) IMU specific force, IMU frame [m/s^2]
    orientation: NDArray[np.float64]  # (4,) IMU orientation in the world, wxyz [-]
    toe_displacements: NDArray[np.float64]  # (2, 4) compression, [left, right] x TOES [m]
    toe_rates: NDArray[np.float64]  # (2, 4) compression rate [m/s]

    def joints(self) -> dict[str, float]:
        """Joint positions by name [rad]."""
        return dict(zip(JOINT_NAMES, self.joint_positions.tolist(), strict=True))


class SensorReader:
    """Builds :class:`Snapshot` objects from a model's sensor data only."""

    def __init__(self, model: mujoco.MjModel) -> None:
        def span(name: str) -> slice:
            sensor = model.sensor(name)
            return slice(int(sensor.adr[0]), int(sensor.adr[0] + sensor.dim[0]))

        self._q = np.array([model.sensor(f"{n}_pos").adr[0] for n in JOINT_NAMES])
        self._dq = np.array([model.sensor(f"{n}_vel").adr[0] for n in JOINT_NAMES])
        toes = [f"{s}_toe_{t}" for s in FOOT_SIDES for t in TOES]
        self._toe = np.array([model.sensor(f"{n}_pos").adr[0] for n in toes])
        self._toe_rate = np.array([model.sensor(f"{n}_vel").adr[0] for n in toes])
        self._gyro, self._acc = span("imu_gyro"), span("imu_accelerometer")
        self._quat = span("imu_orientation")

    def read(self, data: mujoco.MjData) -> Snapshot:
        """The snapshot of the current sensor data."""
        s = data.sensordata
        return Snapshot(
            time=float(data.time),
            joint_positions=s[self._q].copy(),
            joint_velocities=s[self._dq].copy(),
            gyro=s[self._gyro].copy(),
            accelerometer=s[self._acc].copy(),
            orientation=s[self._quat].copy(),
            toe_displacements=s[self._toe].reshape(2, 4).copy(),
            toe_rates=s[self._toe_rate].reshape(2, 4).copy(),
        )
