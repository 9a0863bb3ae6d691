"""The G1 on PCFS feet: MuJoCo and placo views agree; the model and its export run clean."""

from __future__ import annotations

import tempfile

import mujoco
import numpy as np
import placo
import pytest

from biped.errors import BipedError, FrameNotFoundError
from biped.g1 import FOOT_SIDES, JOINT_NAMES, TOES, PcfsFootParams, pcfs_urdf
from biped.kinematics import kinematic_urdf, load_placo_robot, placo_frame, set_placo_state
from biped.model import FEET, compile_scene, default_com_observer, export_model
from pcfs.mujoco_foot import warning_counts

FRAMES = (
    [f"{s}_foot" for s in FOOT_SIDES]
    + [f"{s}_toe_{t}" for s in FOOT_SIDES for t in TOES]
    + ["trunk"]
)


@pytest.fixture(scope="module")
def model():
    return compile_scene()


@pytest.fixture
def placo_robot():
    """Each test's own placo robot (tests set its state)."""
    return load_placo_robot()


def test_same_total_mass(model, placo_robot):
    """Issue 4: total mass within 1 % (and the G1's 33.3 kg: the toes' mass is taken from
    the ankle links)."""
    mujoco_mass = float(model.body_subtreemass[0])
    assert placo_robot.total_mass() == pytest.approx(mujoco_mass, rel=0.01)
    assert mujoco_mass == pytest.approx(33.34, abs=0.01)


def test_placo_robot_leaves_no_file(tmp_path, monkeypatch):
    """Loading the placo robot writes nothing to the temporary folder (each process left a
    URDF there before), and gives the robot that placo loads from the whole URDF, meshes
    included, in a file: the same frames, mass and centre of mass over random
    configurations (to 1e-12; the kinematic URDF drops only visual and collision
    geometry)."""
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    robot = load_placo_robot()
    assert list(tmp_path.iterdir()) == []
    urdf = kinematic_urdf(PcfsFootParams())
    assert "<mesh" not in urdf and "<visual" not in urdf and "<collision" not in urdf
    assert urdf.count("<inertial") == pcfs_urdf(PcfsFootParams()).count("<inertial")
    path = tmp_path / "robot.urdf"
    path.write_text(pcfs_urdf(PcfsFootParams()))
    from_file = placo.HumanoidRobot(str(path), placo.Flags.ignore_collisions)
    assert sorted(robot.frame_names()) == sorted(from_file.frame_names())
    assert robot.total_mass() == pytest.approx(from_file.total_mass(), abs=1e-12)
    rng = np.random.default_rng(1)
    for _ in range(5):
        quat = rng.normal(size=4)
        joints = {name: float(rng.uniform(-0.5, 0.5)) for name in JOINT_NAMES}
        base = rng.uniform(-1.0, 1.0, 3)
        for r in (robot, from_file):
            set_placo_state(r, base, quat / np.linalg.norm(quat), joints)
        np.testing.assert_allclose(robot.com_world(), from_file.com_world(), atol=1e-12)
        for name in FRAMES:
            np.testing.assert_allclose(
                placo_frame(robot, name), placo_frame(from_file, name), atol=1e-12
            )


def test_frames_agree_over_random_configurations(model, placo_robot):
    """Issue 4: foot and contact-point frames within 1 mm over random configurations."""
    data = mujoco.MjData(model)
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(25):
        mujoco.mj_resetData(model, data)
        data.qpos[:3] = rng.uniform(-1.0, 1.0, 3)
        quat = rng.normal(size=4)
        data.qpos[3:7] = quat / np.linalg.norm(quat)
        joints = {}
        for name in JOINT_NAMES:
            lo, hi = model.joint(name).range
            joints[name] = data.qpos[model.joint(name).qposadr[0]] = rng.uniform(lo, hi)
        mujoco.mj_kinematics(model, data)
        set_placo_state(placo_robot, data.qpos[:3], data.qpos[3:7], joints)
        for frame in FRAMES:
            p_mujoco = data.site_xpos[model.site(frame).id]
            p_placo = placo_frame(placo_robot, frame)[:3, 3]
            worst = max(worst, float(np.linalg.norm(p_mujoco - p_placo)))
    assert worst <= 1e-3


def test_missing_frame_lists_the_frames(placo_robot):
    with pytest.raises(FrameNotFoundError) as info:
        placo_frame(placo_robot, "left_hand")
    assert "left_foot" in str(info.value) and "trunk" in str(info.value)


def test_placo_frames_exist():
    urdf = pcfs_urdf()
    for frame in ("left_foot", "right_foot", "trunk", "left_toe_fl", "right_toe_rr"):
        assert f'<link name="{frame}">' in urdf
    assert urdf.count("<sphere") == 0  # the G1 sole spheres are replaced by the toes


def test_model_has_servos_sensors_and_imu(model):
    assert model.nu == 29
    for name in JOINT_NAMES:
        act = model.actuator(name)
        assert act.forcerange[1] > 0  # torque limited, from the URDF
    for sensor in ("imu_gyro", "imu_accelerometer", "imu_orientation", "left_toe_fl_pos"):
        model.sensor(sensor)
    model.site("imu")


def test_stand_keyframe_steps_without_warnings(model):
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
    mujoco.mj_step(model, data, nstep=2000)
    assert warning_counts(data) == {}
    assert data.qpos[2] > 0.7  # still standing on its servos


def test_export_is_self_contained(tmp_path):
    """Issue 4: ``biped model export`` writes a folder that MuJoCo opens on its own."""
    robot, scene = export_model(tmp_path / "g1")
    model = mujoco.MjModel.from_xml_path(str(scene))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
    mujoco.mj_step(model, data, nstep=1000)
    assert warning_counts(data) == {}
    assert "/" not in robot.read_text().split('file="')[1].split('"')[0]  # relative meshes


def test_default_com_observer_by_feet():
    """PCFS feet feed their spring ZMP to the walking CoM observer; rigid feet do not."""
    from walking import COM_OBSERVERS

    assert [default_com_observer(feet) for feet in FEET] == ["zmp", "kinematic"]
    assert all(default_com_observer(feet) in COM_OBSERVERS for feet in FEET)
    with pytest.raises(BipedError, match="'wheels'.*pcfs, rigid"):
        default_com_observer("wheels")
