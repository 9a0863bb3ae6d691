"""Sensing boundary, estimation and standing balance of the G1 on PCFS feet."""

from __future__ import annotations

import inspect

import numpy as np
import pytest

from biped.balance import BalanceGains, StandingBalance
from biped.episodes import run_stand
from biped.estimation import StateEstimator
from biped.g1 import JOINT_NAMES
from biped.sensing import Snapshot
from biped.sim import BipedSim, Push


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


@pytest.fixture(scope="module")
def standing():
    return run_stand(duration=10.0)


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
