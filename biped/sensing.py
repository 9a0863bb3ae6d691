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

from biped.errors import BipedError
from biped.g1 import FOOT_SIDES, JOINT_NAMES, TOES
from pcfs.errors import check_seed
from walking.state import Snapshot

__all__ = ["SensorNoise", "SensorReader", "Snapshot"]


@dataclass(frozen=True)
class SensorNoise:
    """White Gaussian noise on every reading, standard deviations at ``scale = 1``.

    The figures are those of the parts a G1-class robot carries: 14-bit joint encoders,
    a MEMS IMU, and a displacement sensor of a few micrometres under each toe.
    """

    scale: float = 1.0  # multiplies every deviation below [-]
    joint_position: float = 2.0e-4  # [rad]
    joint_velocity: float = 0.02  # [rad/s]
    gyro: float = 0.005  # [rad/s]
    accelerometer: float = 0.05  # [m/s^2]
    orientation: float = 0.002  # small rotation of the orientation estimate [rad]
    toe_displacement: float = 5.0e-6  # [m] (0.5 N on a 1e5 N/m toe)
    toe_rate: float = 0.002  # [m/s]

    def __post_init__(self) -> None:
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            if not value >= 0.0 or value == float("inf"):
                raise BipedError(f"sensor noise {name} must be finite and >= 0, got {value!r}")


class SensorReader:
    """Builds :class:`walking.state.Snapshot` objects from a model's sensor data only.

    Its joint readings are in ``biped.g1.JOINT_NAMES`` order, its toes' in
    ``FOOT_SIDES`` × ``TOES`` order.

    Args:
        model: The compiled model.
        noise: Sensor noise, or None for exact readings.
        seed: Seed of the noise (the same seed gives the same readings).
    """

    def __init__(
        self, model: mujoco.MjModel, noise: SensorNoise | None = None, seed: int = 0
    ) -> None:
        self.noise = None if noise is None or noise.scale == 0.0 else noise
        self._rng = np.random.default_rng(check_seed("sensor noise seed", seed))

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
        # Every reading in one gather (one copy of the sensor data), split into views.
        parts = [
            self._q,
            self._dq,
            np.arange(self._gyro.start, self._gyro.stop),
            np.arange(self._acc.start, self._acc.stop),
            np.arange(self._quat.start, self._quat.stop),
            self._toe,
            self._toe_rate,
        ]
        self._all = np.concatenate(parts)
        ends = np.cumsum([len(part) for part in parts]).tolist()
        self._parts = [slice(a, b) for a, b in zip([0, *ends[:-1]], ends, strict=True)]

    def read(self, data: mujoco.MjData) -> Snapshot:
        """The snapshot of the current sensor data (with noise, if any)."""
        values = data.sensordata[self._all]
        q, dq, gyro, acc, quat, toe, toe_rate = (values[part] for part in self._parts)
        snapshot = Snapshot(
            time=float(data.time),
            joint_positions=q,
            joint_velocities=dq,
            gyro=gyro,
            accelerometer=acc,
            orientation=quat,
            toe_displacements=toe.reshape(2, 4),
            toe_rates=toe_rate.reshape(2, 4),
        )
        if self.noise is not None:
            self._add_noise(snapshot)
        return snapshot

    def _add_noise(self, snap: Snapshot) -> None:
        n, rng = self.noise, self._rng
        k = n.scale
        snap.joint_positions[:] += rng.normal(0.0, k * n.joint_position, snap.joint_positions.shape)
        snap.joint_velocities[:] += rng.normal(
            0.0, k * n.joint_velocity, snap.joint_velocities.shape
        )
        snap.gyro[:] += rng.normal(0.0, k * n.gyro, 3)
        snap.accelerometer[:] += rng.normal(0.0, k * n.accelerometer, 3)
        snap.toe_displacements[:] += rng.normal(0.0, k * n.toe_displacement, (2, 4))
        snap.toe_rates[:] += rng.normal(0.0, k * n.toe_rate, (2, 4))
        # A small random rotation of the orientation: q <- q * (1, δ/2).
        dq = np.array([1.0, *(rng.normal(0.0, k * n.orientation, 3) / 2.0)])
        q = np.zeros(4)
        mujoco.mju_mulQuat(q, snap.orientation, dq)
        snap.orientation[:] = q / np.linalg.norm(q)
