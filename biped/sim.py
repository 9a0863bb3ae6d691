"""The simulation loop: MuJoCo physics, the sensing boundary, pushes, ground truth."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.errors import BipedError
from biped.model import BipedModelParams, compile_scene
from biped.sensing import SensorNoise, SensorReader, Snapshot
from biped.truth import GroundTruth

__all__ = ["BipedSim", "Push"]

DIRECTIONS = {"x": (1.0, 0.0), "-x": (-1.0, 0.0), "y": (0.0, 1.0), "-y": (0.0, -1.0)}


@dataclass(frozen=True)
class Push:
    """A horizontal push on the pelvis."""

    force: float  # [N]
    direction: str  # x, -x, y or -y (world axes)
    start: float  # [s]
    duration: float  # [s]

    def __post_init__(self) -> None:
        if self.direction not in DIRECTIONS:
            raise BipedError(
                f"unknown push direction {self.direction!r} (known: {', '.join(DIRECTIONS)})"
            )
        if not (self.force >= 0.0 and self.duration >= 0.0 and self.start >= 0.0):
            raise BipedError(
                f"push force, start and duration must be >= 0, got "
                f"{self.force} N, {self.start} s, {self.duration} s"
            )

    def vector(self, t: float) -> NDArray:
        """World force at time ``t`` [N]."""
        if self.start <= t < self.start + self.duration:
            dx, dy = DIRECTIONS[self.direction]
            return np.array([dx * self.force, dy * self.force, 0.0])
        return np.zeros(3)


class BipedSim:
    """The G1 on PCFS feet in MuJoCo, driven through joint targets.

    Args:
        params: Model parameters.
        model: A compiled scene (e.g. with terrain); built from ``params`` if omitted.
        noise: Sensor noise, or None.
        seed: Seed of the sensor noise.
    """

    def __init__(
        self,
        params: BipedModelParams = BipedModelParams(),
        model: mujoco.MjModel | None = None,
        noise: SensorNoise | None = None,
        seed: int = 0,
    ) -> None:
        self.params = params
        self.model = compile_scene(params) if model is None else model
        self.data = mujoco.MjData(self.model)
        self.reader = SensorReader(self.model, noise, seed)
        self.truth = GroundTruth(self.model)
        self._pelvis = self.model.body("pelvis").id
        self.pushes: list[Push] = []
        # Position servos: force = kp (target - q) - kd q'. The nominal gains, and the
        # per-joint scale the controller may ask for (like the kp/kd of a G1 motor command).
        self._kp = self.model.actuator_gainprm[:, 0].copy()
        self._kd = -self.model.actuator_biasprm[:, 2].copy()
        self._scale = np.ones(self.model.nu)
        self.reset()

    def reset(self) -> Snapshot:
        """Back to the ``stand`` keyframe."""
        mujoco.mj_resetDataKeyframe(self.model, self.data, self.model.key("stand").id)
        mujoco.mj_forward(self.model, self.data)
        return self.reader.read(self.data)

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return float(self.data.time)

    def set_servo_scale(self, scale: NDArray) -> None:
        """Scale each servo's stiffness and damping (``JOINT_NAMES`` order; 1: nominal)."""
        scale = np.asarray(scale, dtype=float)
        if np.array_equal(scale, self._scale):
            return  # the scale in force (checked when it was set)
        if scale.shape != self._scale.shape or not np.all((scale > 0) & np.isfinite(scale)):
            raise BipedError(f"servo scale must be {self._scale.shape[0]} values > 0")
        self._scale = scale.copy()
        m = self.model
        m.actuator_gainprm[:, 0] = self._kp * scale
        m.actuator_biasprm[:, 1] = -self._kp * scale
        m.actuator_biasprm[:, 2] = -self._kd * scale

    def step(self, targets: NDArray, n: int = 1) -> Snapshot:
        """Hold the joint targets for ``n`` physics steps; return the snapshot after them."""
        self.data.ctrl[:] = targets
        if not self.pushes:
            # No force on the pelvis: the n steps in one call (nothing changes between them).
            self.data.xfrc_applied[self._pelvis, :3] = 0.0
            mujoco.mj_step(self.model, self.data, nstep=n)
            return self.reader.read(self.data)
        for _ in range(n):
            force = np.zeros(3)
            for push in self.pushes:
                force = force + push.vector(self.time)
            self.data.xfrc_applied[self._pelvis, :3] = force
            mujoco.mj_step(self.model, self.data)
        return self.reader.read(self.data)

    def diverged(self) -> bool:
        """Non-finite state or a MuJoCo warning (:func:`pcfs.mujoco_foot.warning_counts`)."""
        return (not np.isfinite(self.data.qpos).all()) or bool(self.data.warning.number.any())
