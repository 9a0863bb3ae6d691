"""Ground truth from MuJoCo, for scoring only (never given to the controller)."""

from __future__ import annotations

import math

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.g1 import FOOT_SIDES, TOES

__all__ = ["GroundTruth"]


class GroundTruth:
    """Reads the true base pose, the contact forces and falls from a MuJoCo model/data."""

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self._floor = {
            model.geom(i).id
            for i in range(model.ngeom)
            if model.geom(i).name.startswith(("floor", "terrain"))
        }
        self._toes = {model.geom(f"{s}_toe_{t}").id for s in FOOT_SIDES for t in TOES}
        self._pelvis = model.body("pelvis").id
        self._wrench = np.zeros(6)

    def base_position(self, data: mujoco.MjData) -> NDArray:
        """True pelvis position [m]."""
        return data.qpos[:3].copy()

    def tilt_deg(self, data: mujoco.MjData) -> float:
        """Angle between the pelvis z axis and the vertical [deg]."""
        zz = float(data.xmat[self._pelvis].reshape(3, 3)[2, 2])
        return math.degrees(math.acos(max(-1.0, min(1.0, zz))))

    def ground_contacts(self, data: mujoco.MjData) -> tuple[NDArray, NDArray, bool]:
        """Contacts with the ground.

        Returns:
            Positions (k, 3) [m], world forces on the robot (k, 3) [N], and whether any
            geom other than a toe touches the ground.
        """
        positions, forces, other = [], [], False
        for i in range(data.ncon):
            c = data.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            if g1 in self._floor:
                robot, sign = g2, 1.0
            elif g2 in self._floor:
                robot, sign = g1, -1.0
            else:
                continue
            if robot not in self._toes:
                other = True
            mujoco.mj_contactForce(self.model, data, i, self._wrench)
            frame = np.asarray(c.frame).reshape(3, 3)
            positions.append(np.array(c.pos))
            forces.append(sign * (frame.T @ self._wrench[:3]))
        if not positions:
            return np.zeros((0, 3)), np.zeros((0, 3)), other
        return np.array(positions), np.array(forces), other

    def cop(self, data: mujoco.MjData) -> NDArray | None:
        """Centre of pressure of all ground contacts (vertical-force weighted) [m]."""
        positions, forces, _ = self.ground_contacts(data)
        if not len(forces) or forces[:, 2].sum() <= 1.0:
            return None
        w = forces[:, 2]
        return (positions * w[:, None]).sum(axis=0) / w.sum()

    def fallen(
        self, data: mujoco.MjData, min_height: float = 0.45, max_tilt_deg: float = 40.0
    ) -> bool:
        """The robot is down: pelvis low, tilted over, or touching the ground elsewhere."""
        if data.qpos[2] < min_height or self.tilt_deg(data) > max_tilt_deg:
            return True
        return self.ground_contacts(data)[2]
