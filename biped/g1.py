"""The Unitree G1 of ``example-robot-data``, with PCFS feet added to its URDF.

``example-robot-data`` 6.x ships the URDF and meshes under
``<site-packages>/cmeel.prefix/share/example-robot-data/robots/g1_description``. This module
finds them and writes the URDF that both views of the robot start from: the G1's four sole
spheres per foot are replaced by four PCFS toes (fixed links at the contact points, with the
toes' mass), and massless frames are added for placo (``left_foot``, ``right_foot``,
``trunk``) and for the IMU. MuJoCo then puts each toe on a slide spring
(:mod:`biped.model`); placo keeps it fixed at its unloaded position.

Frames (placo's convention): ``left_foot`` is the centre of the four contact points, on the
sole plane, axes of the ankle roll link; ``left_toe_fl`` … ``left_toe_rr`` are the contact
points (front/rear, left/right); ``trunk`` is the torso link's origin.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache
from importlib import metadata
from pathlib import Path

import numpy as np

from biped.errors import ModelNotFoundError
from pcfs.errors import InvalidParameterError, check_non_negative, check_positive

__all__ = [
    "FOOT_SIDES",
    "JOINT_NAMES",
    "LEG_JOINTS",
    "TOES",
    "PcfsFootParams",
    "g1_description_dir",
    "pcfs_urdf",
]

#: The distribution shipping the G1 and its folder relative to the distribution root.
G1_DISTRIBUTION = "example-robot-data"
G1_RELATIVE = Path("cmeel.prefix/share/example-robot-data/robots/g1_description")
G1_URDF = "urdf/g1_29dof_rev_1_0.urdf"
MESH_PREFIX = "package://example-robot-data/robots/g1_description/meshes/"
FOOT_SIDES = ("left", "right")
TOES = ("fl", "fr", "rl", "rr")
#: The G1's sole: its collision spheres (radius 5 mm) sit at z = -0.03 in the ankle roll frame.
SOLE_Z = -0.035  # [m]

LEG_JOINTS = tuple(
    f"{side}_{j}_joint"
    for side in FOOT_SIDES
    for j in ("hip_pitch", "hip_roll", "hip_yaw", "knee", "ankle_pitch", "ankle_roll")
)
JOINT_NAMES = (
    LEG_JOINTS
    + ("waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint")
    + tuple(
        f"{side}_{j}_joint"
        for side in FOOT_SIDES
        for j in (
            "shoulder_pitch",
            "shoulder_roll",
            "shoulder_yaw",
            "elbow",
            "wrist_roll",
            "wrist_pitch",
            "wrist_yaw",
        )
    )
)


@dataclass(frozen=True)
class PcfsFootParams:
    """The biped's PCFS foot: four toes on vertical slide springs under the G1 sole.

    Sized for a 33 kg robot: standing on one foot (324 N) compresses each toe by about
    81 N / 10⁵ N/m = 0.8 mm. ``toe_armature`` adds reflected inertia to the slide so that
    the toe mode, ``sqrt(k / (m + armature))`` = 707 rad/s, stays at ``ω dt`` = 0.7 at the
    1 ms physics step.
    """

    toe_stiffness: float = 1.0e5  # each toe spring [N/m]
    toe_damping: float = 200.0  # each toe damper [N s/m] (zeta 0.71)
    toe_mass: float = 0.05  # each toe [kg]
    toe_armature: float = 0.15  # each toe slide [kg]
    toe_travel: float = 0.015  # slide range each way [m]
    # Contact sphere [m]; its bottom is the contact point, at the G1 sole spheres' bottom.
    # 3 mm (the G1's spheres are 5 mm): a toe pressed against a step's riser touches it
    # level with its centre and is felt at its bottom, one radius low (README).
    toe_radius: float = 0.003
    front_x: float = 0.12  # toes' x in the ankle roll frame [m] (G1 sole spheres)
    rear_x: float = -0.05  # heels' x [m]
    # Wider than the G1's sole spheres (|y| 0.03 and 0.025 m): a 9 cm wide foot (README).
    front_half_width: float = 0.045  # |y| of the front toes [m]
    rear_half_width: float = 0.04  # |y| of the heels [m]

    def __post_init__(self) -> None:
        for name in (
            "toe_stiffness",
            "toe_mass",
            "toe_travel",
            "toe_radius",
            "front_half_width",
            "rear_half_width",
        ):
            check_positive(name, getattr(self, name))
        for name in ("toe_damping", "toe_armature"):
            check_non_negative(name, getattr(self, name))
        if not self.rear_x < self.front_x:
            raise InvalidParameterError("rear_x [m]", self.rear_x, f"< front_x = {self.front_x}")

    def toe_positions(self) -> dict[str, np.ndarray]:
        """Contact points in the ankle roll frame [m], by toe name.

        The same for both feet: the G1 sole is symmetric about its x axis.
        """
        return {
            "fl": np.array([self.front_x, self.front_half_width, SOLE_Z]),
            "fr": np.array([self.front_x, -self.front_half_width, SOLE_Z]),
            "rl": np.array([self.rear_x, self.rear_half_width, SOLE_Z]),
            "rr": np.array([self.rear_x, -self.rear_half_width, SOLE_Z]),
        }

    def sole_center(self) -> np.ndarray:
        """Centre of the four contact points in the ankle roll frame [m]."""
        return np.mean(list(self.toe_positions().values()), axis=0)


def g1_description_dir() -> Path:
    """Folder of the G1 description inside the installed ``example-robot-data``.

    Found through the distribution's metadata (:mod:`importlib.metadata`), which knows
    where the wheel put its ``cmeel.prefix`` tree.

    Raises:
        ModelNotFoundError: it is not installed; lists the folders searched.
    """
    try:
        distribution = metadata.distribution(G1_DISTRIBUTION)
    except metadata.PackageNotFoundError:
        searched = [f"the installed distributions (no {G1_DISTRIBUTION!r})"]
    else:
        candidate = Path(distribution.locate_file(G1_RELATIVE))
        if (candidate / G1_URDF).is_file():
            return candidate
        searched = [str(candidate)]
    raise ModelNotFoundError("example-robot-data's G1 description", searched)


def _fixed_link(name: str, parent: str, xyz: np.ndarray, mass: float = 0.0) -> str:
    inertial = ""
    if mass > 0.0:
        i = 1e-6
        inertial = (
            f'<inertial><origin xyz="0 0 0"/><mass value="{mass:.9g}"/>'
            f'<inertia ixx="{i}" ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{i}"/></inertial>'
        )
    return (
        f'  <link name="{name}">{inertial}</link>\n'
        f'  <joint name="{name}_fixed" type="fixed">'
        f'<origin xyz="{xyz[0]:.9g} {xyz[1]:.9g} {xyz[2]:.9g}" rpy="0 0 0"/>'
        f'<parent link="{parent}"/><child link="{name}"/></joint>\n'
    )


@lru_cache(maxsize=4)
def pcfs_urdf(params: PcfsFootParams = PcfsFootParams()) -> str:
    """The G1 URDF with PCFS toes and the placo frames; mesh paths absolute.

    The toes' mass is taken from the ankle roll links so the robot's total mass is the G1's.
    """
    root = g1_description_dir()
    text = (root / G1_URDF).read_text()
    text = text.replace(MESH_PREFIX, str(root / "meshes") + "/")
    # Drop the four sole spheres of each ankle roll link: the toes replace them.
    for side in FOOT_SIDES:
        link = re.search(rf'<link name="{side}_ankle_roll_link">.*?</link>', text, re.S)
        body = re.sub(
            r"\s*<collision>\s*<origin[^>]*/>\s*<geometry>\s*<sphere[^>]*/>\s*"
            r"</geometry>\s*</collision>",
            "",
            link.group(0),
        )
        mass = float(re.search(r'<mass value="([^"]+)"', body).group(1))
        body = re.sub(
            r'<mass value="[^"]+"', f'<mass value="{mass - 4 * params.toe_mass:.9g}"', body, count=1
        )
        text = text.replace(link.group(0), body)
    extra = ""
    for side in FOOT_SIDES:
        parent = f"{side}_ankle_roll_link"
        extra += _fixed_link(f"{side}_foot", parent, params.sole_center())
        for toe, xyz in params.toe_positions().items():
            extra += _fixed_link(f"{side}_toe_{toe}", parent, xyz, params.toe_mass)
    extra += _fixed_link("trunk", "torso_link", np.zeros(3))
    # Frames placo's HumanoidRobot measures itself by (leg spacing, head camera).
    for side in FOOT_SIDES:
        extra += _fixed_link(f"{side}_hip_yaw", f"{side}_hip_yaw_link", np.zeros(3))
    for name in ("head_base", "head_pitch", "camera"):
        extra += _fixed_link(name, "head_link", np.zeros(3))
    return text.replace("</robot>", extra + "</robot>")
