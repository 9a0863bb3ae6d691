"""Ground truth from MuJoCo, for scoring only (never given to the controller)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from biped.g1 import FOOT_SIDES, TOES

__all__ = ["GroundContacts", "GroundTruth"]


@dataclass(frozen=True)
class GroundContacts:
    """The robot's contacts with the ground at one instant (MuJoCo's, for scoring).

    Read once a step by :meth:`GroundTruth.contacts`; every figure below derives from it.
    """

    positions: NDArray  # (k, 3) contact points [m]
    forces: NDArray  # (k, 3) world forces on the robot [N]
    toes: tuple[tuple[str, int] | None, ...]  # per contact: (side, toe index), or None
    touches_above_shanks: bool  # a geom other than a foot's or a shank's touches
    # (k, 3) unit contact normals, from the ground into the robot; None: not read
    normals: NDArray | None = None

    def cop(self) -> NDArray | None:
        """Centre of pressure of all ground contacts (vertical-force weighted) [m]."""
        if not len(self.forces) or self.forces[:, 2].sum() <= 1.0:
            return None
        w = self.forces[:, 2]
        return (self.positions * w[:, None]).sum(axis=0) / w.sum()

    def feet(self) -> dict[str, tuple[float, float | None]]:
        """Per foot: vertical ground force on its toes, and their contacts' height.

        Returns:
            By side: the vertical force [N] and the force-weighted height of the contact
            points [m] (None without contact).
        """
        force = {side: 0.0 for side in FOOT_SIDES}
        moment = {side: 0.0 for side in FOOT_SIDES}
        heights, forces_z = self.positions[:, 2].tolist(), self.forces[:, 2].tolist()
        for toe, z, f in zip(self.toes, heights, forces_z, strict=True):
            if toe is None:
                continue
            fz = abs(f)
            force[toe[0]] += fz
            moment[toe[0]] += fz * z
        return {
            side: (force[side], moment[side] / force[side] if force[side] > 1e-6 else None)
            for side in FOOT_SIDES
        }

    def unsensed_force(self) -> float:
        """Vertical ground force on the robot through other geoms than its toes [N].

        The PCFS springs measure the toes' loads only: an ankle or a shank resting on a
        step's corner carries weight that the estimator cannot see.
        """
        return float(
            sum(
                abs(f)
                for toe, f in zip(self.toes, self.forces[:, 2].tolist(), strict=True)
                if toe is None
            )
        )

    def toe_normals_z(self) -> dict[str, NDArray]:
        """Per foot, the vertical part of each toe's contact normal (``TOES`` order).

        1 for a toe on level ground; near 0 for a toe pressed against a step's riser, whose
        contact sits level with the toe sphere's centre rather than under it (a toe felt
        there reads about one sphere radius below its contact). Of a toe with several
        contacts, the one that bears it (see :meth:`toe_heights`). NaN for a toe not
        touching the ground, or when the normals were not read.
        """
        if self.normals is None:
            return self._by_toe(np.full(len(self.toes), np.nan))
        return self._by_toe(self.normals[:, 2])

    def toe_heights(self) -> dict[str, NDArray]:
        """Per foot, the height of the ground each toe stands on (``TOES`` order) [m].

        The height of the toe's contact that bears the most vertical force: a toe standing
        on a foothold beside a higher one's riser touches both, its foothold under it and
        the riser level with its sphere's centre (a newton or so of friction); it stands on
        the foothold. NaN for a toe not touching the ground.
        """
        return self._by_toe(self.positions[:, 2])

    def _by_toe(self, values: NDArray) -> dict[str, NDArray]:
        """One value per toe, spread over the feet (``TOES`` order): its bearing contact's.

        Of a toe's contacts, the value of the one with the largest vertical force (the
        first of equal ones); NaN where no contact is that toe's.
        """
        out = {side: np.full(len(TOES), np.nan) for side in FOOT_SIDES}
        load = {side: np.full(len(TOES), -np.inf) for side in FOOT_SIDES}
        for toe, value, force in zip(self.toes, values, self.forces, strict=True):
            if toe is None:
                continue
            fz = abs(float(force[2]))
            if fz > load[toe[0]][toe[1]]:
                out[toe[0]][toe[1]] = float(value)
                load[toe[0]][toe[1]] = fz
        return out


def _no_contacts() -> GroundContacts:
    return GroundContacts(np.zeros((0, 3)), np.zeros((0, 3)), (), False, np.zeros((0, 3)))


class GroundTruth:
    """Reads the true base pose, the contact forces and falls from a MuJoCo model/data."""

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self._floor = {
            model.geom(i).id
            for i in range(model.ngeom)
            if model.geom(i).name.startswith(("floor", "terrain"))
        }
        self._toe_index = {
            model.geom(f"{s}_toe_{t}").id: (s, j) for s in FOOT_SIDES for j, t in enumerate(TOES)
        }
        # The feet and shanks (the G1's knee link is its shank): they may brush a step
        # edge without the robot falling; a thigh, the pelvis, torso or arms may not.
        feet_bodies = {
            model.body(f"{s}_{link}").id
            for s in FOOT_SIDES
            for link in ("knee_link", "ankle_pitch_link", "ankle_roll_link")
        }
        self._feet = set(self._toe_index) | {
            i for i in range(model.ngeom) if int(model.geom_bodyid[i]) in feet_bodies
        }
        self._pelvis = model.body("pelvis").id
        self._wrench = np.zeros(6)
        self._is_floor = np.zeros(model.ngeom, dtype=bool)
        self._is_floor[list(self._floor)] = True
        self._is_feet = np.zeros(model.ngeom, dtype=bool)
        self._is_feet[list(self._feet)] = True

    def base_position(self, data: mujoco.MjData) -> NDArray:
        """True pelvis position [m]."""
        return data.qpos[:3].copy()

    def tilt_deg(self, data: mujoco.MjData) -> float:
        """Angle between the pelvis z axis and the vertical [deg]."""
        zz = float(data.xmat[self._pelvis].reshape(3, 3)[2, 2])
        return math.degrees(math.acos(max(-1.0, min(1.0, zz))))

    def contacts(self, data: mujoco.MjData) -> GroundContacts:
        """The robot's ground contacts now: one pass over MuJoCo's contacts.

        On plain floats (a few contacts: NumPy's call overhead was most of the cost); the
        force in world axes is ``frame.T @ wrench[:3]`` summed in NumPy's order.
        """
        n = data.ncon
        if n == 0:
            return _no_contacts()
        con = data.contact
        floor, feet, model, wrench = self._floor, self._feet, self.model, self._wrench
        frames = con.frame.tolist()
        rows, forces, normals, toes, other = [], [], [], [], False
        for i, (g1, g2) in enumerate(con.geom.tolist()):
            if g1 in floor:
                robot, sign = g2, 1.0
            elif g2 in floor:
                robot, sign = g1, -1.0
            else:
                continue
            if robot not in feet:
                other = True
            mujoco.mj_contactForce(model, data, i, wrench)
            w0, w1, w2 = wrench[:3].tolist()
            f = frames[i]  # row-major 3x3: row 0 the normal (MuJoCo's, geom1 to geom2)
            forces.append(
                [
                    sign * (f[0] * w0 + f[3] * w1 + f[6] * w2),
                    sign * (f[1] * w0 + f[4] * w1 + f[7] * w2),
                    sign * (f[2] * w0 + f[5] * w1 + f[8] * w2),
                ]
            )
            normals.append([sign * f[0], sign * f[1], sign * f[2]])
            rows.append(i)
            toes.append(self._toe_index.get(robot))
        if not rows:
            return _no_contacts()
        return GroundContacts(
            con.pos[rows], np.array(forces), tuple(toes), other, np.array(normals)
        )

    def fallen(
        self,
        data: mujoco.MjData,
        min_height: float = 0.45,
        max_tilt_deg: float = 40.0,
        contacts: GroundContacts | None = None,
    ) -> bool:
        """The robot is down: pelvis low, tilted over, or touching the ground above its shanks.

        ``contacts``: this instant's, if already read.
        """
        if data.qpos[2] < min_height or self.tilt_deg(data) > max_tilt_deg:
            return True
        if contacts is not None:
            return contacts.touches_above_shanks
        return self.touches_above_shanks(data)

    def touches_above_shanks(self, data: mujoco.MjData) -> bool:
        """A geom of the robot other than a foot's or a shank's touches the ground.

        :attr:`GroundContacts.touches_above_shanks` of :meth:`contacts`, without the forces.
        """
        if data.ncon == 0:
            return False
        geoms = data.contact.geom
        on_floor = self._is_floor[geoms]
        robot = np.where(on_floor[:, 0], geoms[:, 1], geoms[:, 0])[on_floor.any(axis=1)]
        return not self._is_feet[robot].all()
