"""The MuJoCo G1 on PCFS feet: built from the URDF of :mod:`biped.g1` with ``MjSpec``.

What is added to the imported URDF:

* a floating base (free joint on the pelvis);
* a slide spring under each toe (``toe_stiffness``, ``toe_damping``, ``toe_armature``), a
  contact sphere and a site ``<side>_toe_<toe>`` at the contact point, and a displacement
  (``jointpos``) and rate (``jointvel``) sensor per toe;
* position servos (PD) on the 29 joints, force-limited at the URDF's efforts, with joint
  armature and damping stated in :class:`BipedModelParams`;
* an IMU site on ``imu_in_pelvis`` with gyro, accelerometer and orientation sensors;
  joint position and velocity sensors;
* collisions: the toes, and the URDF's collision meshes (convex hulls) of every other
  link, against the floor only (no self-collision);
* a ``stand`` keyframe: knees bent, both feet flat, toes compressed by half the weight.

The scene (:func:`scene_spec`) adds the floor and a light; terrains come later.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from biped.errors import BipedError
from biped.g1 import FOOT_SIDES, JOINT_NAMES, TOES, PcfsFootParams, g1_description_dir, pcfs_urdf
from pcfs.errors import check_positive

__all__ = [
    "DEFAULT_COM_OBSERVERS",
    "FEET",
    "BipedModelParams",
    "ROBOT_GEOM_GROUP",
    "compile_scene",
    "default_com_observer",
    "export_model",
    "robot_spec",
    "scene_spec",
    "stand_posture",
]

#: ``--feet`` choices: the PCFS toes, or a rigid sole (:meth:`BipedModelParams.for_feet`).
FEET = ("pcfs", "rigid")

#: The walking stabilizer's CoM source for each of :data:`FEET`, a name of
#: ``walking.COM_OBSERVERS``. PCFS feet feed their spring ZMP to a LIPM observer; rigid
#: feet keep the leg kinematics: their toes, 20 times stiffer, leave more of the load to
#: the sole's hull on an edge, which no toe senses, and a ZMP that misses it misleads the
#: observer (4 cm fields, 20 seeds, measured before the 20 ms refeel delay and the held
#: foot: 1 crossed with it, 11 without).
DEFAULT_COM_OBSERVERS = {"pcfs": "zmp", "rigid": "kinematic"}


def default_com_observer(feet: str) -> str:
    """The walking stabilizer's CoM source for ``feet`` (:data:`DEFAULT_COM_OBSERVERS`).

    Raises:
        BipedError: ``feet`` is not one of :data:`FEET`; the message lists them.
    """
    try:
        return DEFAULT_COM_OBSERVERS[feet]
    except (KeyError, TypeError):
        raise BipedError(f"unknown feet {feet!r} (known: {', '.join(FEET)})") from None


ROBOT_GEOM_GROUP = 3  # collision geoms of the robot
TOE_GEOM_GROUP = 4

# Position-servo stiffness of the leg joints [N m/rad]; their torques stay limited to the
# URDF's efforts. Stiff enough that single support on one leg sags by well under a degree.
_LEG_GAINS = {
    "hip_pitch": 1500.0,
    "hip_roll": 1500.0,
    "hip_yaw": 600.0,
    "knee": 1500.0,
    "ankle_pitch": 800.0,
    "ankle_roll": 600.0,
}


@dataclass(frozen=True)
class BipedModelParams:
    """Simulation parameters of the biped (SI units)."""

    foot: PcfsFootParams = field(default_factory=PcfsFootParams)
    timestep: float = 0.001  # physics step [s]
    leg_damping_ratio: float = 0.02  # servo kd = ratio * kp [s]
    waist_kp: float = 300.0  # [N m/rad]
    arm_kp: float = 60.0  # [N m/rad]
    arm_kd: float = 2.0  # [N m s/rad]
    waist_kd: float = 10.0  # [N m s/rad]
    leg_armature: float = 0.02  # [kg m^2]
    ankle_armature: float = 0.01  # [kg m^2]
    arm_armature: float = 0.005  # [kg m^2]
    joint_damping: float = 0.2  # passive joint damping [N m s/rad]
    floor_friction: float = 1.0  # [-]
    contact_solref: tuple[float, float] = (0.004, 1.0)  # [s], [-]
    knee_bend: float = 0.6  # stand keyframe: knee angle [rad] (hip -k/2, ankle -k/2)

    def __post_init__(self) -> None:
        check_positive("timestep [s]", self.timestep)
        check_positive("knee bend [rad]", self.knee_bend)
        if self.contact_solref[0] < 2 * self.timestep:
            raise BipedError(
                f"contact time constant {self.contact_solref[0]} s must be at "
                f"least two timesteps ({2 * self.timestep} s)"
            )

    @classmethod
    def for_feet(cls, feet: str = "pcfs") -> BipedModelParams:
        """Parameters for ``--feet pcfs|rigid``.

        ``rigid``: the same four toes on springs 20 times stiffer (2e6 N/m each, 0.1 mm
        under half the weight): a rigid sole with a load cell under each contact point, so
        the same estimator and landing controllers can run on it. The toe mode,
        ``sqrt(k / (m + armature))`` = 2830 rad/s, needs a 0.25 ms physics step.
        """
        if feet == "pcfs":
            return cls()
        if feet == "rigid":
            foot = PcfsFootParams(toe_stiffness=2.0e6, toe_damping=1000.0, toe_armature=0.2)
            return cls(foot=foot, timestep=0.00025)
        raise BipedError(f"unknown feet {feet!r} (known: {', '.join(FEET)})")

    def servo_gains(self, joint: str) -> tuple[float, float]:
        """``(kp [N m/rad], kd [N m s/rad])`` of a joint's position servo."""
        for key, kp in _LEG_GAINS.items():
            if key in joint:
                return kp, self.leg_damping_ratio * kp
        if joint.startswith("waist"):
            return self.waist_kp, self.waist_kd
        return self.arm_kp, self.arm_kd

    def armature(self, joint: str) -> float:
        """Reflected rotor inertia of a joint [kg m^2]."""
        if "ankle" in joint:
            return self.ankle_armature
        if any(k in joint for k in ("hip", "knee", "waist")):
            return self.leg_armature
        return self.arm_armature


def stand_posture(params: BipedModelParams = BipedModelParams()) -> dict[str, float]:
    """Joint angles of the ``stand`` keyframe [rad]: legs bent, feet parallel to the pelvis."""
    k = params.knee_bend
    posture = {name: 0.0 for name in JOINT_NAMES}
    for side in FOOT_SIDES:
        posture[f"{side}_hip_pitch_joint"] = -0.5 * k
        posture[f"{side}_knee_joint"] = k
        posture[f"{side}_ankle_pitch_joint"] = -0.5 * k
        posture[f"{side}_elbow_joint"] = 0.3
    posture["left_shoulder_roll_joint"] = 0.15
    posture["right_shoulder_roll_joint"] = -0.15
    return posture


def robot_spec(params: BipedModelParams = BipedModelParams()) -> mujoco.MjSpec:
    """The robot alone (no floor), as an ``MjSpec``."""
    urdf = pcfs_urdf(params.foot).replace(
        '<robot name="g1_29dof_rev_1_0">',
        '<robot name="g1_pcfs"><mujoco><compiler discardvisual="false" fusestatic="false"'
        ' balanceinertia="true"/></mujoco>',
        1,
    )
    spec = mujoco.MjSpec.from_string(urdf)
    spec.modelname = "g1_pcfs"
    spec.option.timestep = params.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.body("pelvis").add_freejoint(name="floating_base")
    for geom in spec.geoms:
        if geom.contype == 0 and geom.conaffinity == 0:
            geom.group = 2  # visual
        elif geom.parent.name.endswith("ankle_roll_link"):
            # The sole's hull reaches the contact plane: the toes are the foot's contacts.
            geom.contype, geom.conaffinity, geom.group = 0, 0, 2
        else:
            geom.contype, geom.conaffinity, geom.group = 0, 1, ROBOT_GEOM_GROUP
            geom.solref = list(params.contact_solref)
    f = params.foot
    for side in FOOT_SIDES:
        for toe in TOES:
            body = spec.body(f"{side}_toe_{toe}")
            body.add_joint(
                name=f"{side}_toe_{toe}",
                type=mujoco.mjtJoint.mjJNT_SLIDE,
                axis=[0, 0, 1],
                stiffness=[f.toe_stiffness, 0.0, 0.0],
                damping=[f.toe_damping, 0.0, 0.0],
                armature=f.toe_armature,
                range=[-f.toe_travel, f.toe_travel],
                limited=True,
            )
            body.add_geom(
                name=f"{side}_toe_{toe}",
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=[f.toe_radius, 0, 0],
                pos=[0, 0, f.toe_radius],
                mass=0.0,
                contype=0,
                conaffinity=1,
                condim=3,
                group=TOE_GEOM_GROUP,
                solref=list(params.contact_solref),
                rgba=[0.8, 0.2, 0.2, 1.0],
            )
            body.add_site(name=f"{side}_toe_{toe}", pos=[0, 0, 0], size=[0.005, 0, 0])
        spec.body(f"{side}_foot").add_site(name=f"{side}_foot", size=[0.005, 0, 0])
    spec.body("imu_in_pelvis").add_site(name="imu", size=[0.01, 0, 0])
    spec.body("trunk").add_site(name="trunk", size=[0.01, 0, 0])
    for name in JOINT_NAMES:
        joint = spec.joint(name)
        joint.armature = params.armature(name)
        joint.damping = [params.joint_damping, 0.0, 0.0]
        kp, kd = params.servo_gains(name)
        effort = float(joint.actfrcrange[1]) if joint.actfrclimited else 0.0
        act = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_position(kp=kp, kv=kd)
        act.ctrlrange = list(joint.range)
        act.ctrllimited = True
        if effort > 0.0:
            act.forcerange = [-effort, effort]
            act.forcelimited = True
    for kind, obj in (
        (mujoco.mjtSensor.mjSENS_GYRO, "gyro"),
        (mujoco.mjtSensor.mjSENS_ACCELEROMETER, "accelerometer"),
        (mujoco.mjtSensor.mjSENS_FRAMEQUAT, "orientation"),
    ):
        spec.add_sensor(
            name=f"imu_{obj}", type=kind, objtype=mujoco.mjtObj.mjOBJ_SITE, objname="imu"
        )
    for name in JOINT_NAMES + tuple(f"{s}_toe_{t}" for s in FOOT_SIDES for t in TOES):
        spec.add_sensor(
            name=f"{name}_pos",
            type=mujoco.mjtSensor.mjSENS_JOINTPOS,
            objtype=mujoco.mjtObj.mjOBJ_JOINT,
            objname=name,
        )
        spec.add_sensor(
            name=f"{name}_vel",
            type=mujoco.mjtSensor.mjSENS_JOINTVEL,
            objtype=mujoco.mjtObj.mjOBJ_JOINT,
            objname=name,
        )
    return spec


def _add_floor(spec: mujoco.MjSpec, params: BipedModelParams) -> None:
    spec.add_texture(
        name="grid",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=[0.2, 0.3, 0.4],
        rgb2=[0.1, 0.2, 0.3],
        width=300,
        height=300,
    )
    spec.add_material(name="grid", textures=["", "grid"], texrepeat=[4, 4], texuniform=True)
    spec.worldbody.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[0, 0, 0.05],
        material="grid",
        contype=1,
        conaffinity=0,
        friction=[params.floor_friction, 0.005, 0.0001],
        solref=list(params.contact_solref),
    )
    spec.worldbody.add_light(
        name="sun", pos=[0, 0, 3], dir=[0, 0, -1], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    )


def scene_spec(params: BipedModelParams = BipedModelParams(), terrain=None) -> mujoco.MjSpec:
    """Robot, floor, light and an optional :class:`biped.terrain.Terrain`.

    The ``stand`` keyframe puts the robot on the ground under the start (a step-down
    course starts on its platform).
    """
    spec = robot_spec(params)
    _add_floor(spec, params)
    start_height = 0.0
    if terrain is not None:
        terrain.add_to(spec, params.contact_solref, params.floor_friction)
        start_height = terrain.height_at(0.0)
    _add_stand_key(spec, params, start_height)
    return spec


def _add_stand_key(spec: mujoco.MjSpec, params: BipedModelParams, ground: float = 0.0) -> None:
    model = spec.compile()
    data = mujoco.MjData(model)
    qpos = model.qpos0.copy()
    for name, angle in stand_posture(params).items():
        qpos[model.joint(name).qposadr[0]] = angle
    # Pre-compress each toe by an eighth of the weight (both feet, four toes each).
    weight = float(model.body_subtreemass[1]) * 9.81
    squeeze = weight / 8.0 / params.foot.toe_stiffness
    for side in FOOT_SIDES:
        for toe in TOES:
            qpos[model.joint(f"{side}_toe_{toe}").qposadr[0]] = squeeze
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    lowest = min(
        data.site_xpos[model.site(f"{side}_toe_{toe}").id, 2] for side in FOOT_SIDES for toe in TOES
    )
    qpos[2] -= lowest + squeeze - ground  # contact sites sit `squeeze` below the toes' rest
    ctrl = np.array([stand_posture(params)[model.actuator(i).name] for i in range(model.nu)])
    spec.add_key(name="stand", qpos=qpos.tolist(), ctrl=ctrl.tolist())


def compile_scene(params: BipedModelParams = BipedModelParams(), terrain=None) -> mujoco.MjModel:
    """The compiled scene (robot on the floor, with ``terrain`` if given)."""
    return scene_spec(params, terrain).compile()


def export_model(out: Path, params: BipedModelParams = BipedModelParams()) -> list[Path]:
    """Write a self-contained MJCF folder: ``g1_pcfs.xml`` (robot), ``scene.xml``, meshes.

    Returns:
        The written files (the meshes excluded).
    """
    out = Path(out)
    assets = out / "assets"
    assets.mkdir(parents=True, exist_ok=True)
    for mesh in (g1_description_dir() / "meshes").glob("*.STL"):
        shutil.copy2(mesh, assets / mesh.name)
    spec = scene_spec(params)
    floor = spec.geom("floor")
    spec.delete(floor)
    spec.delete(spec.light("sun"))
    spec.delete(spec.material("grid"))
    spec.delete(spec.texture("grid"))
    for mesh in spec.meshes:
        mesh.file = str(assets / Path(mesh.file).name)
    xml = spec.to_xml().replace(f"{assets}/", "")
    xml = xml.replace("<compiler ", '<compiler meshdir="assets" ', 1)
    robot = out / "g1_pcfs.xml"
    robot.write_text(xml)
    scene = out / "scene.xml"
    scene.write_text(
        _SCENE.format(
            robot=robot.name,
            friction=params.floor_friction,
            solref=" ".join(f"{x:g}" for x in params.contact_solref),
        )
    )
    return [robot, scene]


_SCENE = """<mujoco model="g1_pcfs scene">
  <include file="{robot}"/>
  <statistic center="0 0 0.7" extent="1.6"/>
  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="140" elevation="-20"/>
  </visual>
  <asset>
    <texture type="2d" name="grid" builtin="checker" rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3"
      width="300" height="300"/>
    <material name="grid" texture="grid" texrepeat="4 4" texuniform="true"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="1"
      conaffinity="0" friction="{friction} 0.005 0.0001" solref="{solref}"/>
  </worldbody>
</mujoco>
"""
