"""The drop-test rig: a MuJoCo PCFS foot over its ground plate, and MuJoCo's warnings.

:class:`DropRig` compiles the scene of :mod:`pcfs.mujoco_foot.mjcf` and gives the landing
controller what the foot senses (spring force, contact displacements, foot kinematics)
and the scoring what MuJoCo knows (contact forces, the ground's sinkage). This is the only
``pcfs`` module that imports mujoco.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np
from numpy.typing import NDArray

from pcfs.mujoco_foot.mjcf import (
    TOES,
    FootModelParams,
    RigGround,
    check_foot_kind,
    foot_xml,
    scene_xml,
)

__all__ = ["DropRig", "warning_counts"]


def _tilt_matrix(tilt_deg: float) -> NDArray[np.float64]:
    """Rotation of the ground plate: ``tilt_deg`` about the world y axis."""
    a = math.radians(tilt_deg)
    return np.array(
        [[math.cos(a), 0.0, math.sin(a)], [0.0, 1.0, 0.0], [-math.sin(a), 0.0, math.cos(a)]]
    )


def warning_counts(data: mujoco.MjData) -> dict[str, int]:
    """MuJoCo warnings raised so far, by name (only the non-zero ones)."""
    return {
        mujoco.mjtWarning(i).name: int(data.warning[i].number)
        for i in range(len(data.warning))
        if data.warning[i].number > 0
    }


@dataclass
class DropRig:
    """A foot in its drop-test scene, with the sensing the landing controller needs.

    Args:
        kind: ``"2d"``, ``"3d"`` or ``"rigid"``.
        params: Foot parameters.
        rig: Ground of the rig.
        start_height: Height of the sole origin above the ground at the start [m].
    """

    kind: str
    params: FootModelParams = field(default_factory=FootModelParams)
    rig: RigGround = field(default_factory=RigGround)
    start_height: float = 0.10

    def __post_init__(self) -> None:
        check_foot_kind(self.kind)
        robot = foot_xml(self.kind, self.params)
        scene = scene_xml(
            self.kind, self.rig, "foot.xml", self.start_height, self.params.spring_length
        )
        self.model = mujoco.MjModel.from_xml_string(scene, {"foot.xml": robot.encode()})
        self.data = mujoco.MjData(self.model)
        mujoco.mj_resetDataKeyframe(self.model, self.data, 0)
        m = self.model
        self._ground_geoms = {
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, n) for n in ("ground", "ground_step")
        } - {-1}
        names = ("front", "rear") if self.kind == "2d" else TOES
        self.contact_names = tuple(names)
        self._contact_geoms = [
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"contact_{n}") for n in names
        ]
        self._contact_sites = [
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"contact_{n}") for n in names
        ]
        self._sole_site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "sole")
        self._ground_joint = m.joint("ground")
        self._sensor = {m.sensor(i).name: m.sensor(i) for i in range(m.nsensor)}
        # Hang at rest: stretch the springs by the weight they carry, zero the velocities.
        g = -m.opt.gravity[2]
        if self.kind != "rigid":
            self._set_joint(
                "foot_spring", -self.params.sole_mass * g / self.params.spring_stiffness
            )
        if self.kind == "3d":
            for toe in TOES:
                self._set_joint(f"toe_{toe}", -self.params.toe_mass * g / self.params.toe_stiffness)
        mujoco.mj_forward(m, self.data)

    def _set_joint(self, name: str, value: float) -> None:
        self.data.qpos[self.model.joint(name).qposadr[0]] = value

    # -- control and stepping ----------------------------------------------------------

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return float(self.data.time)

    @property
    def timestep(self) -> float:
        """Physics timestep [s]."""
        return float(self.model.opt.timestep)

    def set_spring_top(self, x2: float) -> None:
        """Move the carriage so that the top of the foot spring is at height ``x2`` [m]."""
        self.data.mocap_pos[0, 2] = x2 + 0.0

    def spring_top(self) -> float:
        """Current carriage height ``x2`` [m]."""
        return float(self.data.mocap_pos[0, 2])

    def step(self, n: int = 1) -> None:
        """Advance the physics by ``n`` timesteps; raise on divergence."""
        mujoco.mj_step(self.model, self.data, nstep=n)

    def warnings(self) -> dict[str, int]:
        """MuJoCo warnings raised so far."""
        return warning_counts(self.data)

    # -- what the foot senses ------------------------------------------------------------

    def _read(self, name: str) -> NDArray[np.float64]:
        s = self._sensor[name]
        return self.data.sensordata[s.adr[0] : s.adr[0] + s.dim[0]]

    def spring_force(self) -> float:
        """Force in the foot spring (rigid: in the link) [N], compression positive."""
        if self.kind == "rigid":
            # The force sensor at the sole site reads the interaction between the sole and
            # the carriage; hanging it reads +m g, so compression is its negative.
            return float(-self._read("foot_force")[2])
        return float(self.params.spring_stiffness * self._read("foot_spring")[0])

    def contact_displacements(self) -> NDArray[np.float64]:
        """Spring displacements of the contacts [m], compression positive.

        Toe slides (3d), arm-tip rises from the hinge angles (2d), zeros (rigid).
        """
        if self.kind == "3d":
            return np.array([self._read(f"toe_{t}")[0] for t in TOES])
        if self.kind == "2d":
            # A rise of the contact by L sin(theta): front arm rotates negatively about +y
            # (tip up), rear positively.
            front = -math.sin(self._read("arm_front")[0]) * self.params.arm_length
            rear = math.sin(self._read("arm_rear")[0]) * self.params.arm_length
            return np.array([front, rear])
        return np.zeros(4)

    def contact_rates(self) -> NDArray[np.float64] | None:
        """Compression rates of the 3D toes [m/s] (``None`` for the other feet)."""
        if self.kind != "3d":
            return None
        return np.array([self._read(f"toe_{t}_rate")[0] for t in TOES])

    def contact_damping(self) -> float:
        """Damper of one contact's spring [N s/m] (3D toes)."""
        return self.params.toe_damping if self.kind == "3d" else 0.0

    def contact_stiffness(self) -> float:
        """Vertical stiffness of one contact's spring [N/m]."""
        if self.kind == "2d":
            return self.params.arm_stiffness / self.params.arm_length**2
        return self.params.toe_stiffness

    def contact_points(self) -> NDArray[np.float64]:
        """World positions of the contact sites ``(n, 3)`` [m] (foot kinematics)."""
        return self.data.site_xpos[self._contact_sites].copy()

    def sole_height(self) -> float:
        """Height of the sole origin [m]: ``x1`` of the 1-DOF model."""
        return float(self.data.site_xpos[self._sole_site, 2])

    # -- ground truth (scoring only) -------------------------------------------------------

    def ground_contacts(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Contacts between the foot and the ground plate, from MuJoCo's contact solver.

        Returns:
            ``(positions (k, 3) [m], world forces on the foot (k, 3) [N])``.
        """
        positions, forces = [], []
        wrench = np.zeros(6)
        for i in range(self.data.ncon):
            c = self.data.contact[i]
            geoms = {int(c.geom1), int(c.geom2)}
            if not geoms & self._ground_geoms:
                continue
            mujoco.mj_contactForce(self.model, self.data, i, wrench)
            frame = np.asarray(c.frame).reshape(3, 3)  # rows: normal, tangent1, tangent2
            force = frame.T @ wrench[:3]  # on geom2, from geom1, in world coordinates
            if int(c.geom1) in self._ground_geoms:
                pass  # force acts on geom2 (the foot)
            else:
                force = -force
            positions.append(np.array(c.pos))
            forces.append(force)
        if not positions:
            return np.zeros((0, 3)), np.zeros((0, 3))
        return np.array(positions), np.array(forces)

    def ground_reaction(self) -> float:
        """Total vertical ground reaction on the foot [N] (from the contact forces)."""
        _, forces = self.ground_contacts()
        return float(forces[:, 2].sum()) if len(forces) else 0.0

    def surface_gaps(self, sinkage: float) -> NDArray[np.float64]:
        """Distance of each contact sphere to the ground surface sunk by ``sinkage`` [m].

        The surface is the plate's top (or the step's top under a contact beyond the edge)
        in its unloaded pose, moved ``sinkage`` along its normal; a resting contact has gap
        ``≈ 0``, a hovering one a positive gap.
        """
        rotation = _tilt_matrix(self.rig.tilt_deg)
        normal = rotation[:, 2]
        centres = self.data.geom_xpos[self._contact_geoms]
        in_plate = centres @ rotation  # plate-frame coordinates (unloaded pose)
        offset = np.where(
            (self.rig.step_height > 0) & (in_plate[:, 0] > self.rig.step_x),
            self.rig.step_height,
            0.0,
        )
        return centres @ normal - self.params.contact_radius - offset + sinkage

    def contact_loads_true(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Normal load on each contact sphere and where it acts, from MuJoCo (scoring).

        Returns:
            ``(loads (n,) [N], positions (n, 3) [m])``; an unloaded contact has load 0 and
            the position of its site.
        """
        loads = np.zeros(len(self._contact_geoms))
        positions = self.contact_points()
        wrench = np.zeros(6)
        index = {g: i for i, g in enumerate(self._contact_geoms)}
        for i in range(self.data.ncon):
            c = self.data.contact[i]
            for geom in (int(c.geom1), int(c.geom2)):
                if geom in index:
                    mujoco.mj_contactForce(self.model, self.data, i, wrench)
                    loads[index[geom]] += wrench[0]
                    positions[index[geom]] = c.pos
        return loads, positions

    def ground_sinkage(self) -> float:
        """Displacement of the ground plate along its normal [m] (down positive)."""
        return float(-self.data.qpos[self._ground_joint.qposadr[0]])
