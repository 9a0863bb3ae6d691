"""The walking package: gait, commands, stabilizer, planner, and walks on PCFS feet."""

from __future__ import annotations

import numpy as np
import pytest

from biped.episodes import run_walk
from biped.kinematics import load_placo_robot
from biped.sim import Push
from pcfs.errors import InvalidParameterError
from walking import DcmStabilizer, GaitParams, WalkCommand, WalkPlanner, planar


def test_command_limits_name_the_value():
    with pytest.raises(InvalidParameterError, match="vx: 0.5"):
        WalkCommand(vx=0.5)
    with pytest.raises(InvalidParameterError, match="yaw_rate"):
        WalkCommand(yaw_rate=float("nan"))


def test_step_from_command():
    """A step lasts T_ss (1 + r_ds) = 0.5 s: 0.2 m/s gives 0.1 m per step."""
    gait = GaitParams()
    assert gait.step_duration == pytest.approx(0.5)
    assert WalkCommand(0.2, 0.1, 0.3).step(gait) == pytest.approx((0.1, 0.05, 0.15))


def test_stabilizer_is_zero_at_zero_error_and_opposes_the_dcm():
    stab = DcmStabilizer(gain=1.0, max_offset=0.05)
    c, v = np.array([0.1, 0.0, 0.66]), np.array([0.2, 0.0, 0.0])
    np.testing.assert_allclose(stab.com_command(c, v, c, v, 3.85), c)
    ahead = stab.com_command(c, v, c + [0.01, 0, 0], v, 3.85)
    assert ahead[0] == pytest.approx(c[0] - 0.01)
    far = stab.com_command(c, v, c + [1.0, 0, 0], v, 3.85)
    assert far[0] == pytest.approx(c[0] - 0.05)  # bounded


def test_planar_keeps_x_y_yaw():
    a = 0.3
    T = np.eye(4)
    T[:3, :3] = [[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]]
    T[:3, 3] = [1.0, 2.0, 3.0]
    P = planar(T)
    np.testing.assert_allclose(P[:3, :3], T[:3, :3], atol=1e-12)
    np.testing.assert_allclose(P[:3, 3], [1.0, 2.0, 0.0])


def test_step_adjustment_moves_the_next_footsteps():
    """A DCM error beyond the threshold replans with the footsteps shifted towards it."""
    planner = WalkPlanner(load_placo_robot(), GaitParams())
    left, right = np.eye(4), np.eye(4)
    left[1, 3], right[1, 3] = 0.1185, -0.1185
    planner.start(WalkCommand(0.2), left, right)
    t = 1.3  # left single support
    now = planner.targets(t)
    before = planner.targets(2.6).T_world_right[1, 3]
    planner.update(
        t, {"left": now.T_world_left, "right": now.T_world_right}, dcm_error=np.array([0.0, -0.06])
    )
    assert planner.adjustments == 1
    after = planner.targets(2.6).T_world_right[1, 3]
    assert after < before - 0.05  # the next right footstep moved out, towards the error
    calm = WalkPlanner(load_placo_robot(), GaitParams())
    calm.start(WalkCommand(0.2), left, right)
    calm.update(
        t, {"left": now.T_world_left, "right": now.T_world_right}, dcm_error=np.array([0.0, -0.01])
    )  # below the threshold: no adjustment
    assert calm.adjustments == 0


def test_planner_alternates_supports_and_advances():
    robot = load_placo_robot()
    planner = WalkPlanner(robot, GaitParams())
    left, right = np.eye(4), np.eye(4)
    left[1, 3], right[1, 3] = 0.1185, -0.1185
    planner.start(WalkCommand(0.2), left, right)
    supports = [planner.targets(t).support for t in np.arange(0.0, 3.0, 0.05)]
    assert {"both", "left", "right"} <= set(supports)
    end = planner.targets(2.9)
    assert end.T_world_left[0, 3] > 0.1 and end.p_world_CoM[2] == pytest.approx(0.66, abs=0.01)


def test_walks_forward():
    """Issue 5 (short): 8 s at 0.2 m/s on flat ground on PCFS feet, spring ZMP within
    3 mm of MuJoCo's CoP in single support."""
    result = run_walk(WalkCommand(0.2), duration=8.0)
    assert not result.fell
    assert result.distance_m == pytest.approx(0.2 * (8.0 - 0.3 - 1.0), rel=0.2)
    assert result.zmp_error_rms_m <= 3e-3
    assert result.steps >= 12


def test_walks_sideways_and_turns():
    side = run_walk(WalkCommand(0.0, 0.1, 0.0), duration=6.0)
    assert not side.fell and side.distance_m > 0.3
    turn = run_walk(WalkCommand(0.0, 0.0, 0.3), duration=6.0)
    assert not turn.fell and turn.turned_rad > 1.0


@pytest.mark.parametrize("direction, start", [("x", 3.0), ("-x", 3.5), ("y", 3.25), ("-y", 3.75)])
def test_push_while_walking(direction, start):
    """Issue 5: a 30 N, 0.2 s push at the pelvis while walking (forward and sideways).
    Not every gait phase survives a sideways push: benchmarks/bench_push_phases.py
    sweeps them."""
    push = Push(30.0, direction, start, 0.2)
    assert not run_walk(WalkCommand(0.2), duration=6.0, push=push).fell


@pytest.mark.slow
def test_walks_thirty_seconds():
    result = run_walk(WalkCommand(0.2), duration=30.0)
    assert not result.fell and result.distance_m > 5.0
