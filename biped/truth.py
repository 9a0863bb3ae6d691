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
        # The feet and shanks (the G1's knee link is its shank): they may brush a step
        # edge without the robot falling; a thigh, the pelvis, torso or arms may not.
        feet_bodies = {
            model.body(f"{s}_{link}").id
            for s in FOOT_SIDES
            for link in ("knee_link", "ankle_pitch_link", "ankle_roll_link")
        }
        self._feet = self._toes | {
            i for i in range(model.ngeom) if int(model.geom_bodyid[i]) in feet_bodies
        }
        self._toe_index = {
            model.geom(f"{s}_toe_{t}").id: (s, j) for s in FOOT_SIDES for j, t in enumerate(TOES)
        }
        self._toe_side = {model.geom(f"{s}_toe_{t}").id: s for s in FOOT_SIDES for t in TOES}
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
            geom above the shanks (toes, ankle and knee links) touches the ground.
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
            if robot not in self._feet:
                other = True
            mujoco.mj_contactForce(self.model, data, i, self._wrench)
            frame = np.asarray(c.frame).reshape(3, 3)
            positions.append(np.array(c.pos))
            forces.append(sign * (frame.T @ self._wrench[:3]))
        if not positions:
            return np.zeros((0, 3)), np.zeros((0, 3)), other
        return np.array(positions), np.array(forces), other

    def foot_contacts(self, data: mujoco.MjData) -> dict[str, tuple[float, float | None]]:
        """Per foot: vertical ground force on its toes, and their contacts' height.

        Returns:
            By side: the vertical force [N] and the force-weighted height of the contact
            points [m] (None without contact).
        """
        force = {side: 0.0 for side in FOOT_SIDES}
        moment = {side: 0.0 for side in FOOT_SIDES}
        for i in range(data.ncon):
            c = data.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            if g1 in self._floor and g2 in self._toe_side:
                side = self._toe_side[g2]
            elif g2 in self._floor and g1 in self._toe_side:
                side = self._toe_side[g1]
            else:
                continue
            mujoco.mj_contactForce(self.model, data, i, self._wrench)
            frame = np.asarray(c.frame).reshape(3, 3)
            fz = abs(float((frame.T @ self._wrench[:3])[2]))
            force[side] += fz
            moment[side] += fz * float(c.pos[2])
        return {
            side: (force[side], moment[side] / force[side] if force[side] > 1e-6 else None)
            for side in FOOT_SIDES
        }

    def toe_contact_heights(self, data: mujoco.MjData) -> dict[str, NDArray]:
        """Per foot, the height of each toe's ground contact (``TOES`` order) [m].

        NaN for a toe not touching the ground.
        """
        out = {side: np.full(len(TOES), np.nan) for side in FOOT_SIDES}
        for i in range(data.ncon):
            c = data.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            toe = g2 if g1 in self._floor else g1 if g2 in self._floor else None
            if toe is None or toe not in self._toe_index:
                continue
            side, j = self._toe_index[toe]
            out[side][j] = float(c.pos[2])
        return out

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
        """The robot is down: pelvis low, tilted over, or touching the ground above its shanks."""
        if data.qpos[2] < min_height or self.tilt_deg(data) > max_tilt_deg:
            return True
        return self.ground_contacts(data)[2]
