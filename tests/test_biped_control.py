"""Sensing boundary, estimation and standing balance of the G1 on PCFS feet."""

from __future__ import annotations

import inspect
from typing import NamedTuple

import numpy as np
import pytest

from biped.balance import BalanceGains, StandingBalance
from biped.episodes import run_stand
from biped.estimation import StateEstimator
from biped.g1 import JOINT_NAMES
from biped.sensing import Snapshot
from biped.sim import BipedSim, Push
from pcfs.errors import InvalidParameterError


def test_snapshot_reads_the_robot_state():
    """MuJoCo evaluates sensors before integrating, so a snapshot taken after a step reads
    the state at that step's start: one physics step (1 ms) of sensor latency."""
    sim = BipedSim()
    sim.step(sim.data.ctrl.copy(), 9)
    before = sim.data.qpos.copy()
    snap = sim.step(sim.data.ctrl.copy(), 1)
    for i, name in enumerate(JOINT_NAMES):
        joint = sim.model.joint(name)
        assert snap.joint_positions[i] == pytest.approx(before[joint.qposadr[0]], abs=1e-12)
    np.testing.assert_allclose(snap.orientation, before[3:7], atol=1e-12)
    assert snap.toe_displacements.shape == (2, 4)
    assert np.all(snap.toe_displacements > 0)  # standing: every toe compressed


def test_controller_sees_only_the_snapshot():
    """The sensing boundary: the estimator takes a Snapshot, the controller an estimate;
    neither gets MuJoCo's model or data."""
    for method in (StateEstimator.update, StandingBalance.step):
        params = list(inspect.signature(method).parameters)
        assert params[1:] in (["snapshot"], ["estimate"])
    assert set(Snapshot.__dataclass_fields__) == {
        "time",
        "joint_positions",
        "joint_velocities",
        "gyro",
        "accelerometer",
        "orientation",
        "toe_displacements",
        "toe_rates",
    }


class Standing(NamedTuple):
    """The figures of one 10 s stand, read (never changed) by the tests below."""

    fell: bool
    diverged: bool
    max_tilt_deg: float
    zmp_error_rms_m: float
    base_position_error_max_m: float


@pytest.fixture(scope="module")
def standing() -> Standing:
    """One 10 s stand, shared as an immutable record of its figures."""
    result = run_stand(duration=10.0)
    return Standing(*(getattr(result, name) for name in Standing._fields))


def test_stands_ten_seconds(standing):
    assert not standing.fell and not standing.diverged
    assert standing.max_tilt_deg < 2.0


def test_spring_zmp_matches_mujoco_cop_standing(standing):
    """Issue 4: the ZMP from the springs within 1 mm RMS of MuJoCo's centre of pressure."""
    assert standing.zmp_error_rms_m <= 1e-3


def test_base_position_estimate(standing):
    """Leg kinematics from the loaded feet: within 5 mm of the true pelvis position."""
    assert standing.base_position_error_max_m <= 5e-3


@pytest.mark.parametrize("direction", ["x", "-x", "y", "-y"])
def test_survives_a_40N_push(direction):
    """Issue 4: 40 N for 0.2 s at the pelvis, each of the four directions."""
    result = run_stand(duration=4.0, push=Push(40.0, direction, 1.0, 0.2))
    assert not result.fell


def test_balance_feedback_is_what_saves_a_70N_push():
    """Holding the posture falls to 70 N forward for 0.2 s; the DCM feedback survives it."""
    push = Push(70.0, "x", 1.0, 0.2)
    assert run_stand(duration=4.0, push=push, gains=BalanceGains(enabled=False)).fell
    assert not run_stand(duration=4.0, push=push).fell


def test_episode_is_deterministic():
    a = run_stand(duration=1.0, push=Push(30.0, "y", 0.3, 0.2))
    b = run_stand(duration=1.0, push=Push(30.0, "y", 0.3, 0.2))
    assert a.max_tilt_deg == b.max_tilt_deg
    assert a.base_position_error_m == b.base_position_error_m


def test_sensor_noise_is_seeded_and_off_at_zero():
    from biped.errors import BipedError
    from biped.sensing import SensorNoise
    from pcfs.errors import PcfsError

    exact = BipedSim().reader.read(BipedSim().data)
    a = BipedSim(noise=SensorNoise(), seed=3).reset()
    b = BipedSim(noise=SensorNoise(), seed=3).reset()
    c = BipedSim(noise=SensorNoise(), seed=4).reset()
    zero = BipedSim(noise=SensorNoise(scale=0.0), seed=3).reset()
    assert np.array_equal(a.joint_positions, b.joint_positions)
    assert not np.array_equal(a.joint_positions, c.joint_positions)
    assert np.array_equal(zero.joint_positions, exact.joint_positions)
    # The deviations are the stated ones (8 toes: a loose check, 5 sigma).
    assert np.all(np.abs(a.toe_displacements - exact.toe_displacements) < 5 * 5e-6)
    assert np.linalg.norm(a.orientation) == pytest.approx(1.0, abs=1e-12)
    with pytest.raises(BipedError, match="toe_rate"):
        SensorNoise(toe_rate=-1.0)
    with pytest.raises(PcfsError, match=r"sensor noise seed: -2 \(must be an integer >= 0\)"):
        BipedSim(noise=SensorNoise(), seed=-2)


def test_servo_scale_changes_the_gains_and_is_validated():
    from biped.errors import BipedError

    sim = BipedSim()
    kp = sim.model.actuator_gainprm[:, 0].copy()
    scale = np.ones(sim.model.nu)
    scale[3] = 0.1
    sim.set_servo_scale(scale)
    assert sim.model.actuator_gainprm[3, 0] == pytest.approx(0.1 * kp[3])
    assert sim.model.actuator_biasprm[3, 1] == pytest.approx(-0.1 * kp[3])
    with pytest.raises(BipedError, match="> 0"):
        sim.set_servo_scale(np.zeros(sim.model.nu))


def test_estimated_contacts_are_the_true_ones_standing():
    """The toes' compression lifts them up the foot: the estimated contact points (on the
    unloaded ground) sit within 0.5 mm of the true ones (MuJoCo's contact positions, the
    middle of a soft contact's 0.2 mm or so of penetration). (With the compression's sign
    wrong they sat 0.8 mm low.)"""
    sim = BipedSim()
    estimator = StateEstimator(dt=0.001)
    estimate = estimator.reset(sim.reader.read(sim.data), sim.truth.base_position(sim.data))
    for _ in range(200):
        sim.step(sim.data.ctrl.copy())
    estimate = estimator.update(sim.reader.read(sim.data))
    true = sim.truth.contacts(sim.data).toe_heights()
    for side in ("left", "right"):
        assert np.all(np.isfinite(true[side]))
        assert np.allclose(estimate.contacts[side][:, 2], true[side], atol=5e-4)
    # Level ground under every toe: the contact normals point straight up, into the robot.
    normals_z = sim.truth.contacts(sim.data).toe_normals_z()
    for side in ("left", "right"):
        np.testing.assert_allclose(normals_z[side], 1.0, atol=1e-9)
    forces = sim.truth.contacts(sim.data).feet()
    weight = float(sim.model.body_subtreemass[1]) * 9.81
    assert forces["left"][0] + forces["right"][0] == pytest.approx(weight, rel=0.02)


@pytest.mark.parametrize("hold_foot", [True, False])
def test_with_no_toe_anchored_the_last_loaded_foot_stands_still(hold_foot):
    """A standing G1's springs go slack (a flight) as the knee of its more loaded foot
    bends by 0.2 rad: with ``hold_foot`` the base moves so that this foot's estimated
    pose keeps its position (to 1e-9 m), which moves the base by the foot's motion
    relative to it (over 1 cm); without it the base keeps its position and the foot
    moves instead."""
    import dataclasses

    sim = BipedSim()
    for _ in range(200):
        sim.step(sim.data.ctrl.copy())
    estimator = StateEstimator(dt=0.001, hold_foot=hold_foot)
    standing = sim.reader.read(sim.data)
    estimator.reset(standing, sim.truth.base_position(sim.data))
    before = estimator.update(standing)
    held = max(("left", "right"), key=before.load)
    joints = standing.joint_positions.copy()
    joints[JOINT_NAMES.index(f"{held}_knee_joint")] += 0.2
    flight = dataclasses.replace(
        standing,
        joint_positions=joints,
        toe_displacements=np.zeros((2, 4)),
        toe_rates=np.zeros((2, 4)),
    )
    after = estimator.update(flight)
    assert max(after.feet[side].forces.max() for side in ("left", "right")) < 6.0  # toe_load_off
    foot_motion = after.T_world_feet[held][:3, 3] - before.T_world_feet[held][:3, 3]
    base_motion = after.p_world_base - before.p_world_base
    if hold_foot:
        np.testing.assert_allclose(foot_motion, 0.0, atol=1e-9)
        assert np.linalg.norm(base_motion) > 0.01
    else:
        np.testing.assert_allclose(base_motion, 0.0, atol=1e-12)
        assert np.linalg.norm(foot_motion) > 0.01
    with pytest.raises(InvalidParameterError, match="hold_foot: 'yes'"):
        StateEstimator(dt=0.001, hold_foot="yes")


def test_toe_normals_z_are_each_toes_contact_normal():
    """GroundContacts.toe_normals_z: per foot and toe (TOES order), the vertical part of
    the toe's contact normal; 0 for a toe against a riser, NaN for a toe not touching
    and for contacts read without their normals; contacts that are no toe's are left out."""
    from biped.truth import GroundContacts

    contacts = GroundContacts(
        positions=np.zeros((3, 3)),
        forces=np.zeros((3, 3)),
        toes=(("left", 0), ("right", 2), None),
        touches_above_shanks=False,
        normals=np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, 0.6, 0.8]]),
    )
    normals_z = contacts.toe_normals_z()
    np.testing.assert_array_equal(normals_z["left"], [1.0, np.nan, np.nan, np.nan])
    np.testing.assert_array_equal(normals_z["right"], [np.nan, np.nan, 0.0, np.nan])
    unread = GroundContacts(contacts.positions, contacts.forces, contacts.toes, False)
    assert all(np.isnan(unread.toe_normals_z()[side]).all() for side in ("left", "right"))


@pytest.mark.parametrize("riser_last", [True, False])
def test_a_toe_beside_a_riser_stands_on_the_contact_that_bears_it(riser_last):
    """A toe with two contacts stands on the one with the larger vertical force: seed 56
    of the 4 cm fields (stance reference), landing 48, left toe 1 stood on its foothold at
    30.73 mm with 27.8 N and touched a higher foothold's riser level with its sphere's
    centre, 35.67 mm, with 1.1 N (its normal horizontal). Felt at 30.67 mm it was right;
    scored against whichever contact MuJoCo listed last (the riser) it read 5.0 mm off,
    one sphere radius. The order of the contacts does not matter; a toe that touches only
    a riser keeps that contact, and the foot's force sums both."""
    from biped.truth import GroundContacts

    floor = ([0.0, 0.0, 0.03073], [0.0, 0.0, 27.8], [0.0, 0.0, 1.0])
    riser = ([0.005, 0.0, 0.03567], [-3.0, 0.0, 1.1], [-1.0, 0.0, 0.0])
    alone = ([0.2, 0.0, 0.05], [-2.0, 0.0, 11.2], [-1.0, 0.0, 0.0])  # right toe 3
    pair = [floor, riser] if riser_last else [riser, floor]
    rows = [*pair, alone]
    contacts = GroundContacts(
        positions=np.array([r[0] for r in rows]),
        forces=np.array([r[1] for r in rows]),
        toes=(("left", 1), ("left", 1), ("right", 3)),
        touches_above_shanks=False,
        normals=np.array([r[2] for r in rows]),
    )
    heights, normals_z = contacts.toe_heights(), contacts.toe_normals_z()
    assert heights["left"][1] == pytest.approx(0.03073, abs=1e-12)
    assert normals_z["left"][1] == pytest.approx(1.0, abs=1e-12)
    assert heights["right"][3] == pytest.approx(0.05, abs=1e-12)
    assert normals_z["right"][3] == pytest.approx(0.0, abs=1e-12)
    assert np.isnan(heights["left"][[0, 2, 3]]).all()
    assert contacts.feet()["left"][0] == pytest.approx(27.8 + 1.1, abs=1e-9)


def test_unsensed_force_is_the_vertical_force_off_the_toes():
    """GroundContacts.unsensed_force: |f_z| summed over the contacts that are no toe's (an
    ankle resting on a step's corner, whose load the springs cannot measure); the toes'
    forces stay the feet's."""
    from biped.truth import GroundContacts

    contacts = GroundContacts(
        positions=np.zeros((3, 3)),
        forces=np.array([[0.0, 0.0, 120.0], [5.0, 0.0, 80.0], [0.0, 2.0, 30.0]]),
        toes=(("left", 0), None, None),
        touches_above_shanks=False,
    )
    assert contacts.unsensed_force() == pytest.approx(110.0, abs=1e-12)
    assert contacts.feet()["left"][0] == pytest.approx(120.0, abs=1e-12)


def test_odometry_leaves_out_a_slipping_toe():
    """Seven anchored toes agree that the base moved 1 mm forward; one slides 5 mm back
    (off a step's corner): it is left out, and the base moves by the others' step."""
    from biped.estimation import _robust_mean

    steps = np.tile([0.001, 0.0, 0.0], (8, 1))
    steps[3] = [-0.004, 0.0, 0.0]
    weights = np.full(8, 50.0)
    weights[3] = 300.0  # even when it carries the most load
    np.testing.assert_allclose(_robust_mean(steps, weights, 1e-3), [0.001, 0.0, 0.0], atol=1e-15)
    # Within tolerance every toe counts: the load-weighted mean.
    steps[3] = [0.0015, 0.0, 0.0]
    expected = (7 * 50.0 * 0.001 + 300.0 * 0.0015) / (7 * 50.0 + 300.0)
    assert _robust_mean(steps, weights, 1e-3)[0] == pytest.approx(expected, abs=1e-15)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"dt": 0.0}, r"estimator dt \[s\]: 0\.0 \(must be > 0\)"),
        ({"slip_tolerance": -1e-3}, r"slip_tolerance \[m\]: -0\.001"),
        ({"slip_tolerance": float("nan")}, r"slip_tolerance \[m\]: nan"),
        ({"min_load": -5.0}, r"min_load \[N\]: -5\.0"),
        ({"com_velocity_cutoff": 0.0}, r"com_velocity_cutoff \[rad/s\]: 0\.0"),
        ({"toe_load_on": 4.0, "toe_load_off": 6.0}, r"toe_load_on \[N\]: 4\.0 \(must be >= "),
    ],
)
def test_estimator_rejects_bad_parameters_by_name(kwargs, message):
    """Every estimator parameter is checked, before the robot model is loaded; the error
    names the parameter, its unit and the bad value."""
    from pcfs.errors import InvalidParameterError

    with pytest.raises(InvalidParameterError, match=message):
        StateEstimator(**kwargs)


def test_ground_compliance_is_the_ground_give_under_the_toes():
    """The estimator's default ground compliance against MuJoCo's: each standing toe's
    penetration over its normal force (4.0 to 4.5e-6 m/N at 38 to 44 N; its median over a
    walk, loads to 300 N, is the default 3.6e-6 m/N), within 25 %. A bad value is named."""
    import mujoco

    from pcfs.errors import InvalidParameterError

    sim = BipedSim()
    for _ in range(200):
        sim.step(sim.data.ctrl.copy())
    ratios, force = [], np.zeros(6)
    for i in range(sim.data.ncon):
        contact = sim.data.contact[i]
        names = (sim.model.geom(contact.geom1).name, sim.model.geom(contact.geom2).name)
        if any("toe" in name for name in names):
            mujoco.mj_contactForce(sim.model, sim.data, i, force)
            ratios.append(-contact.dist / force[0])
    assert len(ratios) == 8
    default = StateEstimator(dt=0.001).ground_compliance
    assert default == pytest.approx(float(np.median(ratios)), rel=0.25)
    with pytest.raises(InvalidParameterError, match=r"ground_compliance \[m/N\]: -1e-06"):
        StateEstimator(dt=0.001, ground_compliance=-1e-6)


def _landing_row(true_h, predicted_h, peak):
    return {"true_height_m": true_h, "predicted_height_m": predicted_h, "peak_impact_N": peak}


def test_split_landing_peaks_sorts_by_the_ground_the_plan_predicted():
    """A landing is unpredicted when its true ground is more than the 1 cm tolerance above
    or below the prediction (|0.024| and |-0.04| here), predicted within it (0.005 and
    exactly 0.01, the boundary); a row with no true height or no scored peak is in
    neither list; a negative tolerance is refused by name."""
    from biped.episodes import SURPRISE_TOLERANCE, split_landing_peaks

    assert SURPRISE_TOLERANCE == 0.01
    log = [
        _landing_row(0.0, 0.0, 300.0),
        _landing_row(0.04, 0.016, 365.0),  # an unknown step up, 2.4 cm over the plan
        _landing_row(0.025, 0.02, 310.0),
        _landing_row(0.0, 0.04, 290.0),  # an unknown step down
        _landing_row(0.01, 0.0, 250.0),  # on the boundary: predicted
        _landing_row(None, 0.0, 999.0),  # not scored
        _landing_row(0.0, 0.0, None),  # no touchdown seen
    ]
    unpredicted, predicted = split_landing_peaks(log)
    assert unpredicted == [365.0, 290.0]
    assert predicted == [300.0, 310.0, 250.0]
    unpredicted, predicted = split_landing_peaks(log, tolerance=0.03)
    assert unpredicted == [290.0] and len(predicted) == 4
    with pytest.raises(InvalidParameterError, match="tolerance"):
        split_landing_peaks(log, tolerance=-0.01)
