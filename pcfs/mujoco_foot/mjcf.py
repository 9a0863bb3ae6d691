"""MJCF of the PCFS feet and of their drop-test scenes (text only: no mujoco import).

Three feet share one mass and geometry (:class:`FootModelParams`):

* ``2d`` — the paper's two-dimensional PCFS (its Fig. 2): the sole hangs from the vertical
  foot spring ``K_f``; two arms, front and rear, are hinged to it on rotational springs and
  carry the two point contacts, so both stay on the ground.
* ``3d`` — the foot the biped wears: the vertical spring ``K_f``, then a plate with four
  point contacts, each on its own passive vertical slide spring with a displacement sensor.
* ``rigid`` — the vertical spring replaced by a rigid link, contacts fixed to the plate.

In the drop scene the top of the foot spring is a mocap *carriage*: its height is the
control input ``x2``, exactly. The ground is a plate on a vertical (tilted: normal) slide
joint whose spring and damper are exactly ``K_g`` and ``C_g``; the toe-plate contact itself
is stiff. So the ground's stiffness in N/m does not depend on the load or on ``solimp``,
unlike a negative ``solref``.

Frames: the *sole origin* is the point between the contacts at the level of the unloaded
contact points; ``x1`` of the 1-DOF model is its height. Heights are from the ground's top
surface (``z = 0``).

Numerics: timestep 0.25 ms (implicit-fast), which keeps every spring mode here at
``ω dt < 0.5`` (toes 0.015 kg on 2·10⁴ N/m: 1155 rad/s; ground plate 0.02 kg on
5·10⁴ N/m: 1581 rad/s). The contacts use ``solref = 0.001 1`` (4 steps) and
``solimp = 0.95 0.99 0.001``: a narrower impedance width (0.1 mm) made the resting toes
chatter on the plate in a numerical limit cycle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from pcfs.errors import (
    InvalidParameterError,
    check_finite,
    check_non_negative,
    check_positive,
)
from pcfs.landing.model import DEFAULT_GROUND, GroundParams

__all__ = [
    "FOOT_KINDS",
    "MODELS_DIR",
    "TIMESTEP",
    "TOES",
    "FootModelParams",
    "RigGround",
    "check_foot_kind",
    "foot_xml",
    "scene_xml",
    "write_models",
]

#: Folder of the committed foot models (Menagerie layout), package data of ``models``.
MODELS_DIR = Path(resources.files("models").joinpath("pcfs_foot"))
#: Physics timestep of the drop rig [s].
TIMESTEP = 2.5e-4
FOOT_KINDS = ("2d", "3d", "rigid")
#: Toe names of the 3D foot: front-left, front-right, rear-left, rear-right.
TOES = ("fl", "fr", "rl", "rr")


@dataclass(frozen=True)
class FootModelParams:
    """Mass, geometry and springs of the MuJoCo PCFS feet (SI units).

    ``sole_mass`` is everything below the foot spring, the 1-DOF model's ``m``: the
    slider, the plate and the toes (or arms); the plate gets what the others leave.
    The 3D foot's plate hangs from the slider on a passive ankle gimbal (pitch, roll) at
    the sole origin, so that its four contacts can all meet a tilted ground.
    """

    sole_mass: float = 0.35  # m: all mass below the foot spring [kg]
    toe_mass: float = 0.015  # each toe / arm [kg]
    slider_mass: float = 0.02  # 3D: body between the foot spring and the ankle gimbal [kg]
    ankle_stiffness: float = 5.0  # 3D: passive ankle, each axis [N m/rad]
    ankle_damping: float = 1.0  # 3D: passive ankle, each axis [N m s/rad]
    spring_stiffness: float = 5000.0  # K_f: vertical foot spring [N/m]
    spring_damping: float = 0.0  # vertical foot spring damper [N s/m]
    spring_length: float = 0.05  # l2: carriage to sole origin at rest length [m]
    toe_stiffness: float = 2.0e4  # each 3D toe slide spring [N/m]
    toe_damping: float = 30.0  # each 3D toe slide damper [N s/m] (zeta 0.67)
    toe_armature: float = 0.0  # toe joint armature [kg]
    toe_travel: float = 0.02  # toe slide range, each way [m]
    front_x: float = 0.07  # contact x, front toes [m]
    rear_x: float = -0.07  # contact x, rear toes [m]
    half_width: float = 0.035  # contact |y| [m]
    contact_radius: float = 0.008  # contact sphere radius [m]
    arm_length: float = 0.04  # 2D: hinge to contact, horizontal [m]
    arm_stiffness: float = 32.0  # 2D: rotational spring per arm [N m/rad] (2e4 N/m at the tip)
    arm_damping: float = 0.008  # 2D: rotational damper per arm [N m s/rad]
    friction: float = 1.0  # sliding friction coefficient [-]

    def __post_init__(self) -> None:
        for name in (
            "sole_mass",
            "toe_mass",
            "slider_mass",
            "ankle_stiffness",
            "spring_stiffness",
            "spring_length",
            "toe_stiffness",
            "toe_travel",
            "contact_radius",
            "arm_length",
            "arm_stiffness",
            "friction",
        ):
            check_positive(f"{name}", getattr(self, name))
        for name in (
            "spring_damping",
            "toe_damping",
            "toe_armature",
            "arm_damping",
            "ankle_damping",
        ):
            check_non_negative(f"{name}", getattr(self, name))
        for name in ("front_x", "rear_x"):
            check_finite(name, getattr(self, name))
        check_positive("half_width", self.half_width)
        if not self.rear_x < self.front_x:
            raise InvalidParameterError("rear_x [m]", self.rear_x, f"< front_x = {self.front_x}")
        for kind in FOOT_KINDS:
            if self.plate_mass(kind) <= 0.0:
                raise InvalidParameterError(
                    "sole_mass [kg]", self.sole_mass, "> the toes' and slider's mass"
                )

    def plate_mass(self, kind: str) -> float:
        """Mass of the plate body [kg]: what the sole mass leaves after toes and slider."""
        kind = check_foot_kind(kind)
        if kind == "2d":
            return self.sole_mass - 2 * self.toe_mass
        if kind == "3d":
            return self.sole_mass - 4 * self.toe_mass - self.slider_mass
        return self.sole_mass

    def contact_xy(self, kind: str) -> NDArray[np.float64]:
        """Contact points in the sole frame, ``(n, 2)`` [m]."""
        if check_foot_kind(kind) == "2d":
            return np.array([[self.front_x, 0.0], [self.rear_x, 0.0]])
        w = self.half_width
        return np.array(
            [[self.front_x, w], [self.front_x, -w], [self.rear_x, w], [self.rear_x, -w]]
        )


@dataclass(frozen=True)
class RigGround:
    """Ground of the drop rig: the plate's spring-damper, tilt and an optional step edge."""

    ground: GroundParams = DEFAULT_GROUND
    tilt_deg: float = 0.0  # rotation of the plate about the y axis [deg]
    step_height: float = 0.0  # the half x > step_x is raised by this much [m]
    step_x: float = 0.0  # x of the step edge [m]
    plate_mass: float = 0.02  # mass of the ground plate [kg]

    def __post_init__(self) -> None:
        tilt = check_finite("tilt [deg]", self.tilt_deg)
        if abs(tilt) > 30.0:
            raise InvalidParameterError("tilt [deg]", tilt, "within ±30")
        check_non_negative("step height [m]", self.step_height)
        check_finite("step x [m]", self.step_x)
        check_positive("ground plate mass [kg]", self.plate_mass)


def check_foot_kind(kind: str) -> str:
    """Return ``kind`` if it is one of :data:`FOOT_KINDS`; raise otherwise.

    Raises:
        InvalidParameterError: ``kind`` is not a foot kind.
    """
    if kind not in FOOT_KINDS:
        raise InvalidParameterError("foot", kind, f"one of {', '.join(FOOT_KINDS)}")
    return kind


def _f(x: float) -> str:
    return f"{x:.9g}"


def _vec(*xs: float) -> str:
    return " ".join(_f(x) for x in xs)


def foot_xml(kind: str, p: FootModelParams = FootModelParams()) -> str:
    """MJCF of one foot on its mocap carriage (the "robot" file of the rig).

    Named sites ``contact_<name>`` mark the contact points and ``sole`` the sole origin.
    Sensors: ``foot_spring`` (spring compression [m], 2d/3d), ``toe_<toe>`` (3d) and
    ``arm_<side>`` (2d) displacements, ``foot_force`` (rigid: link force [N]).
    """
    kind = check_foot_kind(kind)
    r = p.contact_radius
    half_len = 0.5 * (p.front_x - p.rear_x) + r
    mid_x = 0.5 * (p.front_x + p.rear_x)
    small = _vec(*(3 * [0.4 * p.toe_mass * r * r]))
    plate_mass = p.plate_mass(kind)
    plate_inertia = _vec(
        plate_mass * (p.half_width**2 + 0.01**2) / 3,
        plate_mass * (half_len**2 + 0.01**2) / 3,
        plate_mass * (half_len**2 + p.half_width**2) / 3,
    )
    lines = [
        f'<mujoco model="pcfs_foot_{kind}">',
        '  <compiler angle="radian" autolimits="true"/>',
        f'  <option timestep="{_f(TIMESTEP)}" integrator="implicitfast"/>',
        "  <default>",
        '    <default class="pcfs">',
        '      <geom contype="0" conaffinity="0" group="2" rgba="0.3 0.35 0.4 1"/>',
        '      <default class="foot_spring">',
        f'        <joint type="slide" axis="0 0 1" stiffness="{_f(p.spring_stiffness)}"'
        f' damping="{_f(p.spring_damping)}" range="-0.04 0.04"/>',
        "      </default>",
        '      <default class="ankle">',
        f'        <joint type="hinge" stiffness="{_f(p.ankle_stiffness)}"'
        f' damping="{_f(p.ankle_damping)}" range="-0.4 0.4"/>',
        "      </default>",
        '      <default class="toe">',
        f'        <joint type="slide" axis="0 0 1" stiffness="{_f(p.toe_stiffness)}"'
        f' damping="{_f(p.toe_damping)}" armature="{_f(p.toe_armature)}"'
        f' range="{_vec(-p.toe_travel, p.toe_travel)}"/>',
        "      </default>",
        '      <default class="arm">',
        f'        <joint type="hinge" axis="0 1 0" stiffness="{_f(p.arm_stiffness)}"'
        f' damping="{_f(p.arm_damping)}" range="-0.5 0.5"/>',
        "      </default>",
        '      <default class="contact">',
        f'        <geom type="sphere" size="{_f(r)}" contype="1" conaffinity="1" group="3"'
        f' condim="3" friction="{_f(p.friction)} 0.005 0.0001" solref="0.001 1"'
        ' solimp="0.95 0.99 0.001" rgba="0.8 0.2 0.2 1"/>',
        '        <site size="0.004" rgba="1 0.5 0 1" group="4"/>',
        "      </default>",
        "    </default>",
        "  </default>",
        "  <worldbody>",
        '    <body name="carriage" mocap="true" pos="0 0 0.15">',
        '      <geom class="pcfs" type="box" size="0.02 0.02 0.01" pos="0 0 0.01"/>',
        '      <site name="spring_top" pos="0 0 0" size="0.004"/>',
        f'      <body name="sole" pos="0 0 {_f(-p.spring_length)}">',
        '        <site name="sole" pos="0 0 0" size="0.004"/>',
        '        <geom class="pcfs" type="capsule" size="0.006"'
        f' fromto="0 0 {_f(2 * r + 0.01)} 0 0 {_f(p.spring_length)}" rgba="0.9 0.7 0.1 1"/>',
    ]
    indent = "        "
    if kind != "rigid":
        lines.append(f'{indent}<joint name="foot_spring" class="foot_spring"/>')
    if kind == "3d":
        # The slider carries the ankle gimbal; the plate and the toes hang from it.
        lines += [
            f'{indent}<inertial pos="0 0 0" mass="{_f(p.slider_mass)}" diaginertia="{small}"/>',
            f'{indent}<body name="plate" pos="0 0 0">',
            f'{indent}  <joint name="ankle_pitch" class="ankle" axis="0 1 0"/>',
            f'{indent}  <joint name="ankle_roll" class="ankle" axis="1 0 0"/>',
        ]
        indent += "  "
    lines += [
        f'{indent}<inertial pos="{_f(mid_x)} 0 {_f(2 * r + 0.005)}" mass="{_f(plate_mass)}"'
        f' diaginertia="{plate_inertia}"/>',
        f'{indent}<geom class="pcfs" type="box" size="{_vec(half_len, p.half_width + r, 0.005)}"'
        f' pos="{_vec(mid_x, 0, 2 * r + 0.005)}"/>',
    ]
    if kind == "2d":
        for side, x in (("front", p.front_x), ("rear", p.rear_x)):
            sign = 1.0 if x > 0 else -1.0
            lines += [
                f'{indent}<body name="arm_{side}" pos="{_vec(x - sign * p.arm_length, 0, r)}">',
                f'{indent}  <joint name="arm_{side}" class="arm"/>',
                f'{indent}  <inertial pos="{_vec(sign * p.arm_length, 0, 0)}"'
                f' mass="{_f(p.toe_mass)}" diaginertia="{small}"/>',
                f'{indent}  <geom class="pcfs" type="capsule" size="0.004"'
                f' fromto="0 0 0 {_vec(sign * p.arm_length, 0, 0)}"/>',
                f'{indent}  <geom name="contact_{side}" class="contact"'
                f' pos="{_vec(sign * p.arm_length, 0, 0)}"/>',
                f'{indent}  <site name="contact_{side}" class="contact"'
                f' pos="{_vec(sign * p.arm_length, 0, -r)}"/>',
                f"{indent}</body>",
            ]
    for toe, (x, y) in zip(TOES, p.contact_xy("3d"), strict=True):
        if kind == "3d":
            lines += [
                f'{indent}<body name="toe_{toe}" pos="{_vec(x, y, 0)}">',
                f'{indent}  <joint name="toe_{toe}" class="toe"/>',
                f'{indent}  <inertial pos="0 0 {_f(r)}" mass="{_f(p.toe_mass)}"'
                f' diaginertia="{small}"/>',
                f'{indent}  <geom name="contact_{toe}" class="contact" pos="0 0 {_f(r)}"/>',
                f'{indent}  <site name="contact_{toe}" class="contact" pos="0 0 0"/>',
                f"{indent}</body>",
            ]
        elif kind == "rigid":
            lines += [
                f'{indent}<geom name="contact_{toe}" class="contact" pos="{_vec(x, y, r)}"/>',
                f'{indent}<site name="contact_{toe}" class="contact" pos="{_vec(x, y, 0)}"/>',
            ]
    if kind == "3d":
        lines.append("        </body>")
    lines += ["      </body>", "    </body>", "  </worldbody>", "  <sensor>"]
    if kind == "rigid":
        lines.append('    <force name="foot_force" site="sole"/>')
    else:
        lines.append('    <jointpos name="foot_spring" joint="foot_spring"/>')
    if kind == "3d":
        lines += [f'    <jointpos name="toe_{t}" joint="toe_{t}"/>' for t in TOES]
        lines += [f'    <jointvel name="toe_{t}_rate" joint="toe_{t}"/>' for t in TOES]
    if kind == "2d":
        lines += [f'    <jointpos name="arm_{s}" joint="arm_{s}"/>' for s in ("front", "rear")]
    lines += ["  </sensor>", "</mujoco>", ""]
    return "\n".join(lines)


def scene_xml(
    kind: str,
    rig: RigGround = RigGround(),
    robot_file: str | None = None,
    start_height: float = 0.10,
    spring_length: float = FootModelParams.spring_length,
) -> str:
    """MJCF of a drop-test scene: includes the foot file, adds light, floor and ground plate.

    The ``hang`` keyframe puts the carriage so that the sole origin is ``start_height``
    above the ground's top surface.
    """
    kind = check_foot_kind(kind)
    robot_file = robot_file or f"pcfs_foot_{kind}.xml"
    g = rig.ground
    tilt = math.radians(rig.tilt_deg)
    # The plate's spring rest position carries the plate's weight: unloaded, q = 0.
    springref = rig.plate_mass * 9.81 * math.cos(tilt) / g.stiffness
    plate_inertia = _vec(*(3 * [rig.plate_mass * 0.3**2 / 6]))
    name = f"drop_{kind}"
    lines = [
        f'<mujoco model="scene_{name}">',
        f'  <include file="{robot_file}"/>',
        '  <statistic center="0 0 0.08" extent="0.4"/>',
        "  <visual>",
        '    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>',
        '    <global azimuth="120" elevation="-20"/>',
        "  </visual>",
        "  <asset>",
        '    <texture type="2d" name="groundplane" builtin="checker" mark="edge"'
        ' rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3" markrgb="0.8 0.8 0.8" width="300" height="300"/>',
        '    <material name="groundplane" texture="groundplane" texuniform="true"'
        ' texrepeat="5 5" reflectance="0.2"/>',
        "  </asset>",
        "  <worldbody>",
        '    <light pos="0 0 1.5" dir="0 0 -1" directional="true"/>',
        '    <geom name="floor" size="0 0 0.05" type="plane" material="groundplane"'
        ' pos="0 0 -0.2" contype="0" conaffinity="0"/>',
        f'    <body name="ground" euler="0 {_f(tilt)} 0">',
        f'      <joint name="ground" type="slide" axis="0 0 1" stiffness="{_f(g.stiffness)}"'
        f' damping="{_f(g.damping)}" springref="{_f(springref)}" range="-0.15 0.05"/>',
        f'      <inertial pos="0 0 -0.01" mass="{_f(rig.plate_mass)}"'
        f' diaginertia="{plate_inertia}"/>',
        '      <geom name="ground" type="box" size="0.3 0.3 0.01" pos="0 0 -0.01"'
        ' rgba="0.5 0.55 0.5 1" contype="1" conaffinity="1" solref="0.001 1"'
        ' solimp="0.95 0.99 0.001"/>',
    ]
    if rig.step_height > 0.0:
        length = 0.3 - rig.step_x
        size = _vec(0.5 * length, 0.3, 0.5 * rig.step_height)
        lines.append(
            f'      <geom name="ground_step" type="box" size="{size}"'
            f' pos="{_vec(rig.step_x + 0.5 * length, 0, 0.5 * rig.step_height)}"'
            ' rgba="0.55 0.5 0.45 1" contype="1" conaffinity="1" solref="0.001 1"'
            ' solimp="0.95 0.99 0.001"/>'
        )
    lines += [
        "    </body>",
        "  </worldbody>",
        "  <keyframe>",
        f'    <key name="hang" mpos="0 0 {_f(start_height + spring_length)}"/>',
        "  </keyframe>",
        "</mujoco>",
        "",
    ]
    return "\n".join(lines)


def write_models(
    directory: Path = MODELS_DIR, params: FootModelParams = FootModelParams()
) -> list[Path]:
    """Write the feet and their default drop scenes (Menagerie layout) into ``directory``."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for kind in FOOT_KINDS:
        path = directory / f"pcfs_foot_{kind}.xml"
        path.write_text(foot_xml(kind, params))
        written.append(path)
        path = directory / f"scene_drop_{kind}.xml"
        path.write_text(scene_xml(kind, spring_length=params.spring_length))
        written.append(path)
    for name, rig in (
        ("scene_tilt10_3d.xml", RigGround(tilt_deg=10.0)),
        ("scene_step_edge_3d.xml", RigGround(step_height=0.01)),
    ):
        path = directory / name
        path.write_text(scene_xml("3d", rig, spring_length=params.spring_length))
        written.append(path)
    return written
