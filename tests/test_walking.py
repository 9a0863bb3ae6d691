"""The walking package: gait, commands, stabilizer, planner, landing phase, and walks."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from biped.episodes import run_walk
from biped.kinematics import load_placo_robot
from biped.sim import Push
from pcfs.errors import InvalidParameterError
from pcfs.landing import ComplianceController, PIController, PIDController
from walking import (
    WALKING_OBSERVER_GAINS,
    ComObserver,
    ComObserverGains,
    DcmStabilizer,
    GaitParams,
    WalkCommand,
    WalkPlanner,
    check_com_observer,
    planar,
)
from walking.landing import FootLanding, LandingParams, LandingRecord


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


@pytest.mark.parametrize(
    "kwargs, fragment",
    [
        ({"position": 1.5}, r"observer position gain: 1.5 \(must be in \[0, 1\]\)"),
        ({"position": float("nan")}, "position gain: nan"),
        ({"velocity": -1.0}, r"observer velocity gain \[1/s\]: -1.0"),
    ],
)
def test_observer_gains_name_the_bad_value(kwargs, fragment):
    with pytest.raises(InvalidParameterError, match=fragment):
        ComObserverGains(**kwargs)


def test_com_observer_names_and_the_stabilizer_field():
    assert check_com_observer("zmp") == "zmp"
    with pytest.raises(InvalidParameterError, match="'foo' .must be one of kinematic, zmp"):
        check_com_observer("foo")
    with pytest.raises(InvalidParameterError, match="ComObserverGains or None"):
        DcmStabilizer(com_observer="zmp")
    assert DcmStabilizer.with_com_observer("zmp").com_observer == WALKING_OBSERVER_GAINS
    assert DcmStabilizer.with_com_observer("kinematic") == DcmStabilizer()
    with pytest.raises(InvalidParameterError, match="'imu' .must be one of kinematic, zmp"):
        DcmStabilizer.with_com_observer("imu")
    with pytest.raises(InvalidParameterError, match="omega"):
        ComObserver(0.0, 0.005)


def test_observer_is_still_at_rest_over_its_zmp():
    """Zero error: CoM over the ZMP, kinematic CoM where the observer is, no velocity."""
    obs = ComObserver(3.86, 0.005, WALKING_OBSERVER_GAINS)
    c = np.array([0.12, -0.03, 0.66])
    obs.reset(c, np.zeros(3))
    for _ in range(100):
        c_hat, v_hat = obs.update(c, c[:2].copy())
    np.testing.assert_array_equal(c_hat, c[:2])
    np.testing.assert_array_equal(v_hat, np.zeros(2))


def test_observer_without_correction_integrates_the_lipm():
    """With both gains zero the observer is the LIPM driven by the ZMP, integrated once a
    period (explicit Euler). Against the closed form of ``c̈ = ω² (c - p)`` from
    ``c(0) - p = d``, ``ċ(0) = v0``: ``c(t) = p + d cosh(ωt) + (v0/ω) sinh(ωt)``. Euler's
    relative error after ``t`` is about ``ω² T t / 2`` = 3.7e-4 here; tolerance 1e-3."""
    omega, dt, steps = 3.86, 1e-4, 5000
    obs = ComObserver(omega, dt, ComObserverGains(position=0.0, velocity=0.0))
    p, d, v0 = np.array([0.05, 0.0]), np.array([0.01, -0.004]), np.array([0.02, 0.01])
    obs.reset(p + d, v0)
    for _ in range(steps):
        c_hat, v_hat = obs.update(np.zeros(2), p)  # the kinematic CoM is not looked at
    t = steps * dt
    c_true = p + d * np.cosh(omega * t) + v0 / omega * np.sinh(omega * t)
    v_true = d * omega * np.sinh(omega * t) + v0 * np.cosh(omega * t)
    np.testing.assert_allclose(c_hat, c_true, rtol=1e-3)
    np.testing.assert_allclose(v_hat, v_true, rtol=1e-3)


def test_observer_without_a_zmp_follows_the_kinematic_ramp():
    """No ZMP (the feet unloaded): the observer is a type-2 loop on the kinematic CoM, so
    a CoM moving at a constant velocity ``V`` is tracked with no velocity error once the
    transient has died (both poles decay by 0.71 a period with these gains). Its steady
    state, from the update equations with ``v̂ = V``: ``L_c (V T - δ) = 0``, so the CoM
    estimate leads the kinematic one by ``δ = V T``, one period."""
    dt, velocity = 0.005, np.array([0.2, -0.05])
    obs = ComObserver(3.86, dt, WALKING_OBSERVER_GAINS)
    obs.reset(np.zeros(2), np.zeros(2))
    for k in range(1, 400):
        c = velocity * k * dt
        c_hat, v_hat = obs.update(c, None)
    np.testing.assert_allclose(v_hat, velocity, atol=1e-9)
    np.testing.assert_allclose(c_hat, c + velocity * dt, atol=1e-9)


def test_walks_with_the_spring_zmp_observer():
    """The stabilizer's CoM from the spring-ZMP observer: a flat walk does not fall, and it
    is another walk than the kinematic one (the observer is in the loop). On PCFS feet it
    is run_walk's default: the same walk as the observer named."""
    observed = run_walk(
        WalkCommand(0.2),
        duration=4.0,
        stabilizer=DcmStabilizer(com_observer=WALKING_OBSERVER_GAINS),
    )
    kinematic = run_walk(WalkCommand(0.2), duration=4.0, stabilizer=DcmStabilizer())
    default = run_walk(WalkCommand(0.2), duration=4.0)
    assert not observed.fell and observed.distance_m > 0.5
    assert observed.distance_m != kinematic.distance_m
    assert default.distance_m == observed.distance_m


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


@pytest.mark.parametrize("ratio", [0.2, 0.0])
def test_foot_rise_ratio_shapes_the_swing_height(ratio):
    """placo's swing height is a cubic with zero end speeds up to the apex H over the first
    (1 - r) / 2 of the swing and back down over the last (1 - r) / 2, the apex held in
    between (placo's SwingFootCubic knots): z = H (3 u^2 - 2 u^3), u the fraction of the
    rise or descent done. With r = 0 the descent takes the whole second half."""
    gait = GaitParams(foot_rise_ratio=ratio)
    planner = WalkPlanner(load_placo_robot(), gait)
    left, right = np.eye(4), np.eye(4)
    left[1, 3], right[1, 3] = 0.1185, -0.1185
    planner.start(WalkCommand(0.2), left, right)
    traj = planner.trajectory
    t0, t1 = float(traj.get_part_t_start(1.3)), float(traj.get_part_t_end(1.3))
    assert str(traj.support_side(1.3)) == "left" and t1 - t0 == pytest.approx(0.4)
    for f in np.linspace(0.0, 1.0, 21)[:-1]:
        u = min(1.0, min(f, 1.0 - f) / ((1.0 - ratio) / 2.0))
        expected = gait.foot_height * (3 * u**2 - 2 * u**3)
        z = planner.targets(t0 + f * (t1 - t0)).T_world_right[2, 3]
        assert z == pytest.approx(expected, abs=1e-9), f


@pytest.mark.parametrize("ratio", [1.0, -0.1, float("nan"), True])
def test_foot_rise_ratio_refused_outside_0_1(ratio):
    with pytest.raises(InvalidParameterError, match=r"foot_rise_ratio: .* \(must be in \[0, 1\)\)"):
        GaitParams(foot_rise_ratio=ratio)


def test_gait_params_with_options_take_none_as_the_default():
    assert GaitParams.with_options() == GaitParams()
    given = GaitParams.with_options(foot_rise_ratio=0.0, single_support=0.35)
    assert given == GaitParams(foot_rise_ratio=0.0, single_support_duration=0.35)
    assert GaitParams.with_options(single_support=0.35).foot_rise_ratio == 0.0
    with pytest.raises(InvalidParameterError, match="single_support_duration: 0.0"):
        GaitParams.with_options(single_support=0.0)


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
    3 mm of MuJoCo's CoP in single support (the flat-ground walk, ``landing="off"``). With
    the landing phase on, the compliant ankle of each landing leaves the feet's toes less
    settled in single support: within 5 mm (README)."""
    result = run_walk(WalkCommand(0.2), duration=8.0, landing="off")
    assert not result.fell
    assert result.distance_m == pytest.approx(0.2 * (8.0 - 0.3 - 1.0), rel=0.2)
    assert result.zmp_error_rms_m <= 3e-3
    landing = run_walk(WalkCommand(0.2), duration=8.0)
    assert not landing.fell and landing.distance_m > 1.0
    assert landing.zmp_error_rms_m <= 5e-3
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
    """30 s on flat ground. The felt ground stays at the floor's height: worst felt toe
    within 2 mm of MuJoCo's contacts (measured 0.9 mm; with the ground's give under the
    toes left out of the estimate the felt toes crept up to 16.8 mm)."""
    result = run_walk(WalkCommand(0.2), duration=30.0)
    assert not result.fell and result.distance_m > 5.0
    assert result.max_landing_height_error_m <= 0.002


# ---------------------------------------------------------------- issue 6: landing phase


def _landing(**overrides) -> FootLanding:
    params = LandingParams(**overrides)
    record = LandingRecord("left", 0.0, 0.1, 0.0)
    return FootLanding(params, 0.005, record)


def test_landing_uses_the_pcfs_controllers():
    """The landing phase drives a controller object of pcfs.landing, not a copy."""
    assert isinstance(LandingParams().make_controller(0.005), PIController)
    assert isinstance(LandingParams(mode="pid").make_controller(0.005), PIDController)
    assert isinstance(LandingParams(mode="compliance").make_controller(0.005), ComplianceController)


def test_landing_params_name_the_bad_value():
    with pytest.raises(InvalidParameterError, match="'hop'"):
        LandingParams(mode="hop")
    with pytest.raises(InvalidParameterError, match="-0.1"):
        LandingParams(ki=-0.1)
    with pytest.raises(InvalidParameterError, match="stance_reference: 'yes'"):
        LandingParams(stance_reference="yes")
    with pytest.raises(InvalidParameterError, match="stance_depth"):
        LandingParams(stance_depth=float("nan"))
    with pytest.raises(InvalidParameterError, match="stance_depth .m.: '0.004'"):
        LandingParams(stance_depth="0.004")
    with pytest.raises(InvalidParameterError, match="0.1 .must be in"):
        LandingParams(stance_depth=0.1)
    with pytest.raises(InvalidParameterError, match="landing off"):
        LandingParams(mode="off", stance_reference=True)
    for rate in (0.0, -0.1, float("nan"), True, "0.1"):
        with pytest.raises(InvalidParameterError, match="touchdown_rate .m/s.: "):
            LandingParams(touchdown_rate=rate)
    with pytest.raises(InvalidParameterError, match="touchdown_rate .m/s.: 0.1 .must be inf"):
        LandingParams(mode="off", touchdown_rate=0.1)
    assert LandingParams(mode="off").touchdown_rate == math.inf
    # A found ground is a load of contact_force - converge_tolerance: it must be above 0.
    with pytest.raises(InvalidParameterError, match=r"contact_force \[N\]: 20.0 .must be >"):
        LandingParams(contact_force=20.0)
    assert LandingParams(contact_force=20.5, converge_tolerance=20.0).contact_force == 20.5


def test_landing_params_defaults_are_the_modes():
    """The defaults revision: a landing that plans has the stance reference, a 0.1 m/s
    touchdown rate and a 50 N contact force by default; ``off`` plans no landing, so it has
    neither the stance reference nor a touchdown rate; each can be given off again."""
    from walking.landing import DEFAULT_TOUCHDOWN_RATE

    for mode in ("pi", "pid", "compliance"):
        p = LandingParams(mode=mode)
        assert (p.stance_reference, p.touchdown_rate, p.contact_force) == (True, 0.1, 50.0)
    assert DEFAULT_TOUCHDOWN_RATE == 0.1
    off = LandingParams(mode="off")
    assert (off.stance_reference, off.touchdown_rate) == (False, math.inf)
    old = LandingParams(stance_reference=False, touchdown_rate=math.inf, contact_force=60.0)
    assert (old.stance_reference, old.touchdown_rate, old.contact_force) == (False, math.inf, 60.0)
    assert LandingParams(mode="off", stance_reference=False) == off
    assert GaitParams().foot_rise_ratio == 0.0  # the gait's, off's walk too


def test_landing_params_with_options_take_none_as_the_default():
    """``LandingParams.with_options``: an option left at None is the mode's default, one
    given reaches its field, and the fields' own checks still apply."""
    assert LandingParams.with_options("pid") == LandingParams(mode="pid")
    assert LandingParams.with_options("off") == LandingParams(mode="off")
    given = LandingParams.with_options(
        "pi", stance_reference=False, touchdown_rate=0.2, contact_force=60.0
    )
    assert given == LandingParams(stance_reference=False, touchdown_rate=0.2, contact_force=60.0)
    with pytest.raises(InvalidParameterError, match="touchdown_rate .m/s.: 0.1 .must be inf"):
        LandingParams.with_options("off", touchdown_rate=0.1)


def _press_on_a_spring(params: LandingParams, v: float, n: int) -> tuple[np.ndarray, float]:
    """A landing whose reference descends at ``v`` [m/s] from 2 cm onto ground at z = 0
    of stiffness 1e5 N/m (F = K max(0, -x2)), before its planned touchdown (F_r = 0):
    the force of each period [N], and the touchdown time [s]."""
    landing = FootLanding(params, 0.005, LandingRecord("left", 0.0, 1.0, 0.0))
    x2, forces = 0.02, []
    for k in range(n):
        force = 1e5 * max(0.0, -x2)
        x2 = landing.step(0.005 * k, force, 0.02 - v * 0.005 * k, False, 0.0, 330.0)
        forces.append(force)
    return np.array(forces), landing.record.touchdown_time


def test_touchdown_rate_bounds_the_force_excess_of_an_early_touchdown():
    """Against a reference still descending at v, x2 is at rest only where
    K_I (F - F_r) = v (x2' = x2r' + K_P F' + K_I (F - F_r) = 0 at a steady F): the force
    settles v / K_I above F_r, 500 N at 0.5 m/s; with touchdown_rate the reference comes
    down at most that fast after touchdown, and the force settles rate / K_I above F_r
    (100 N at 0.1 m/s, the default). Before touchdown the rate changes nothing."""
    v, p = 0.5, LandingParams(touchdown_rate=math.inf)
    free, t_free = _press_on_a_spring(p, v, 34)  # the integral reaches 7 cm at step 36
    capped, t_capped = _press_on_a_spring(replace(p, touchdown_rate=0.1), v, 60)
    assert t_free == t_capped == pytest.approx(0.05, abs=1e-9)
    assert free[:10] == pytest.approx(capped[:10], abs=1e-9)
    assert free[24:] == pytest.approx(v / p.ki, abs=15.0)
    assert capped[30:] == pytest.approx(0.1 / p.ki, abs=5.0)


def test_support_height_is_the_felt_ground_or_the_stance_command():
    """The ground the swing and the CoM height plan from: the support foot's felt height
    without stance_reference; with it (the default), the ground its command stands for: stance_depth
    above that command's sole (the command less the foot frame's height over its toes,
    ``_frame_above_ground``), a command 5 mm higher plans 5 mm higher, whatever the felt
    height says."""
    from walking import WalkingController

    felt = WalkingController(landing=LandingParams(stance_reference=False))
    felt.felt["left"] = 0.031
    felt._frame_above_ground = 0.040
    z_cmd = {"left": 0.080, "right": 0.200}
    assert felt._support_height("left", z_cmd) == 0.031
    params = LandingParams(stance_reference=True, stance_depth=0.004)
    command = WalkingController(landing=params)
    command.felt["left"] = 0.031
    command._frame_above_ground = 0.040
    assert command._support_height("left", z_cmd) == pytest.approx(0.044, abs=1e-12)
    z_cmd["left"] += 0.005
    assert command._support_height("left", z_cmd) == pytest.approx(0.049, abs=1e-12)


def test_landing_follows_the_plan_at_zero_force_error():
    """Before the planned touchdown F_r = 0: a foot in the air (F = 0) follows x2r exactly."""
    landing = _landing()
    for k in range(20):
        x2_ref = 0.05 - 0.001 * k
        assert landing.step(0.005 * k, 0.0, x2_ref, False, 0.0, 330.0) == x2_ref


def test_late_touchdown_reaches_down_at_ki_search_force_to_the_limit():
    """Past the planned touchdown with no ground: F_r ramps to search_force and the integral
    lowers the foot by K_I T sum(F_r) (independent sum of the ramp), down to reach_limit."""
    p = LandingParams()
    landing = _landing()
    T, n = 0.005, 40
    expected_sum = 0.0
    for k in range(n):
        x2 = landing.step(T * k, 0.0, 0.0, True, 0.0, 330.0)
        expected_sum += p.search_force * min(1.0, (k * T) / p.force_ramp_time)
    kp_term = -p.kp * p.search_force  # the ramp is complete by the last step
    assert x2 == pytest.approx(kp_term - p.ki * T * expected_sum, rel=1e-9)
    for k in range(n, 2000):
        x2 = landing.step(T * k, 0.0, 0.0, True, 0.0, 330.0)
    assert x2 == pytest.approx(-p.reach_limit - p.kp * p.search_force, rel=1e-9)


def test_early_touchdown_lifts_the_foot_and_converges():
    """Ground higher than planned: F > F_r lifts x2 above x2r; the touchdown is recorded when
    the filtered force passes touch_force, convergence after converge_time within tolerance."""
    p = LandingParams()
    landing = _landing()
    x2 = 0.0
    for k in range(30):
        x2 = landing.step(0.005 * k, 150.0, 0.0, True, 0.0, 330.0)
    assert x2 > 0.0
    assert landing.record.touchdown_time is not None
    assert not landing.converged  # 150 N vs the 60 N contact force
    f_ref = p.contact_force
    for k in range(30, 60):
        landing.step(0.005 * k, f_ref, 0.0, True, 0.0, 330.0)
    assert landing.converged and landing.supporting
    assert landing.record.convergence_time > 0.0


def test_no_convergence_on_the_first_steps_of_the_ramp():
    """A foot that touched (filtered force past touch_force) and bounced back into the air
    reads F = 0 while F_r ramps from zero: |F - F_r| is within converge_tolerance (20 N) for
    the first 20 ms of the 50 ms ramp to 60 N, but that is no convergence; none is recorded
    until the force meets a reference of at least the contact force."""
    p = LandingParams()
    landing = _landing()
    for k in range(4):
        landing.step(0.005 * k, 200.0, 0.0, False, 0.0, 330.0)
    assert landing.record.touchdown_time is not None
    for k in range(4, 30):  # in the air before the planned touchdown: the filter empties
        landing.step(0.005 * k, 0.0, 0.0, False, 0.0, 330.0)
    k0 = 30
    for k in range(k0, k0 + 12):  # F = 0: ramp to 60 N over 10 steps, then held
        landing.step(0.005 * k, 0.0, 0.0, True, 0.0, 330.0)
        assert not landing.converged
    for k in range(k0 + 12, k0 + 40):
        landing.step(0.005 * k, p.contact_force, 0.0, True, 0.0, 330.0)
    assert landing.converged


def test_weight_share_reference():
    """After touchdown F_r is the larger of the contact force and the planned share m g s."""
    landing = _landing()
    for k in range(30):
        landing.step(0.005 * k, 100.0, 0.0, True, 0.0, 330.0)
    assert landing.force_reference(0.0, 330.0) == pytest.approx(LandingParams().contact_force)
    assert landing.force_reference(0.8, 330.0) == pytest.approx(264.0)


def _walker_with_a_plan():
    """A walking controller whose planner has planned a 0.2 m/s walk from t = 0, feet
    side by side at the gait's spacing (no simulation)."""
    from walking import WalkCommand, WalkingController

    walker = WalkingController()
    T_left, T_right = np.eye(4), np.eye(4)
    T_left[1, 3], T_right[1, 3] = 0.5 * walker.gait.feet_spacing, -0.5 * walker.gait.feet_spacing
    walker.planner.start(WalkCommand(vx=0.2), T_left, T_right, 0.0)
    return walker


def test_a_replan_mid_swing_keeps_the_swing_progress():
    """A step adjustment replans placo mid-swing, and placo's new trajectory starts a new
    part at the replan's tau. The swing's progress (which drives the swing foot's height
    and tilt references) must go on from the lift-off: (tau - t_lift) / (t_end - t_lift)
    with t_lift and t_end read from the plan before the replan, not restart at 0."""
    walker = _walker_with_a_plan()
    traj, dt = walker.planner.trajectory, walker.dt
    k = 0
    while traj.support_is_both(k * dt):
        k += 1
    side = str(traj.support_side(k * dt))
    t_lift, t_end = traj.get_part_t_start(k * dt), traj.get_part_t_end(k * dt)
    walker.tau = k * dt
    assert walker._progress(side) == pytest.approx(((k * dt - t_lift) / (t_end - t_lift), t_end))
    mid = round((t_lift + 0.7 * (t_end - t_lift)) / dt) * dt
    assert walker.planner._replan(mid)
    assert walker.planner.trajectory.get_part_t_start(mid) == pytest.approx(mid)  # new part
    walker.tau = mid
    progress, end = walker._progress(side)
    assert end == pytest.approx(t_end, abs=1e-9)
    assert progress == pytest.approx((mid - t_lift) / (t_end - t_lift), abs=1e-9)
    assert progress > 0.6


def test_a_waiting_landing_is_past_its_touchdown_and_reaches_down():
    """The plan's clock waits for a landing at the last tau of a single support (its next
    step would enter the double support). There the landing is past its planned
    touchdown, so F_r ramps to search_force and the foot reaches down while the clock
    waits (the issue's late touchdown); one period earlier it is not. Checked at every
    single support of the first 3 s of a plan: that tau is the part's end, or (placo's
    part times carry rounding, e.g. 2.0399999 for 2.04) one period short of it, where the
    old rule (tau + T/2 >= the part's end) left the waiting foot following x2r in the air."""
    walker = _walker_with_a_plan()
    traj, dt = walker.planner.trajectory, walker.dt
    ends = [
        k
        for k in range(round(3.0 / dt))
        if not traj.support_is_both(k * dt) and traj.support_is_both((k + 1) * dt)
    ]
    assert len(ends) >= 4
    short = [k for k in ends if k * dt + 0.5 * dt < traj.get_part_t_end(k * dt)]
    assert short  # the case the old rule missed is among them
    for k in ends:
        side = str(traj.support_side(k * dt))
        walker.tau = k * dt
        assert walker._past_touchdown(side)
        walker.tau = (k - 1) * dt
        assert not walker._past_touchdown(side)
    # The clock holds at that tau for a landing that has not found the ground.
    k = short[0]
    side = str(traj.support_side(k * dt))
    record = LandingRecord(
        side="right" if side == "left" else "left",
        start_time=0.0,
        planned_touchdown_time=(k + 1) * dt,
        predicted_height=0.0,
    )
    walker._landing = FootLanding(LandingParams(), dt, record)
    walker.tau = (k - 1) * dt
    for _ in range(4):
        walker._advance_clock()
    assert walker.tau == pytest.approx(k * dt) and record.waited == pytest.approx(3 * dt)
    # F = 0 against the ramp to search_force: x2 = -K_P F_r - K_I T sum(F_r).
    p = LandingParams()
    f_ref, x2 = [], 0.0
    for j in range(20):
        x2 = walker._landing.step(j * dt, 0.0, 0.0, walker._past_touchdown(side), 0.0, 330.0)
        f_ref.append(p.search_force * min(1.0, j * dt / p.force_ramp_time))
    assert x2 == pytest.approx(-p.kp * f_ref[-1] - p.ki * dt * sum(f_ref), rel=1e-9)
    assert x2 < -0.01


def test_a_landing_records_when_the_plan_reached_its_touchdown():
    """LandingRecord.planned_touchdown_time: predicted when the landing starts (0.1 s here),
    then the time the plan's clock reached the touchdown (its first step past it, 0.12 s),
    where a wait for the landing starts; later steps leave it there."""
    dt = 0.005
    record = LandingRecord(
        side="left", start_time=0.0, planned_touchdown_time=0.1, predicted_height=0.0
    )
    landing = FootLanding(LandingParams(), dt, record)
    for k in range(40):
        landing.step(k * dt, 0.0, 0.0, k >= 24, 0.0, 330.0)
        if k == 23:
            assert record.planned_touchdown_time == 0.1
    assert record.planned_touchdown_time == pytest.approx(24 * dt, abs=1e-12)


def test_crosses_an_unknown_step_up_where_the_flat_walker_falls():
    """Issue 6: +4 cm step 1.175 m ahead, unknown to the planner. With the PI landing (the
    defaults: the stance reference, a 0.1 m/s touchdown rate, a 50 N contact force, the
    rise ratio 0) the G1 crosses it; the flat-ground walker (off, the same gait) falls on
    it (measured at 8.9 s). The issue's "pi at most half of off": the course's largest
    touchdown with pi against off's, measured 275.4 N against 696.1 N (0.40). Worst felt
    toe 0.49 mm (the issue's 5 mm). The two landings that meet ground the plan did not
    predict (true more than 1 cm off the prediction: a foot straddling the edge, then the
    first one on the top) touch down at 228 and 170 N, within the range of the course's
    landings on predicted ground (151-275 N; at most 400 N here, against 654 N planned
    from the felt ground: the next test). A foot straddling the edge rests its ankle's
    hull on the corner for part of the course, where the springs cannot sense the load
    (measured 0.59 s over 50 N through contacts that are no toe's; 0 with the defaults
    before the defaults revision, README)."""
    from biped.episodes import run_course, split_landing_peaks

    pi = run_course("step-up", 0.04, landing="pi")
    off = run_course("step-up", 0.04, landing="off")
    assert pi.crossed and not pi.fell
    assert off.fell and not off.crossed
    assert pi.max_landing_height_error_m <= 0.005
    assert pi.peak_impact_N <= 0.5 * off.peak_impact_N
    surprises, predicted = split_landing_peaks(pi.landing_log)
    assert len(surprises) == 2 and len(predicted) >= 10
    assert max(surprises) <= max(predicted) <= 400.0
    # Every scored toe stood on level ground (its contact normal vertical), the step's top
    # included: no toe was scored against the riser (a toe there reads one radius low).
    normals = [n for r in pi.landing_log for n in r["toe_contact_normal_z"] or [] if n is not None]
    assert len(normals) >= 40 and min(normals) >= 0.99
    assert pi.landings >= 10
    assert pi.unsensed_contact_time_s < 1.0


def test_the_felt_ground_plan_lands_harder_on_predicted_ground():
    """With the swing and the CoM height planned from the stance foot's felt height instead
    of its command (``stance_reference=False``, the rest the defaults), the +4 cm course
    is crossed, but its landings on predicted ground peak at over 500 N (measured 654 N;
    at most 400 N with the stance reference, the test above): a landed foot frozen above
    its felt ground lowers the robot against it, and the next swing meets the ground
    earlier in its descent, and faster (the README's landing section)."""
    from biped.episodes import run_course, split_landing_peaks

    result = run_course("step-up", 0.04, landing=LandingParams(stance_reference=False))
    assert result.crossed and not result.fell
    assert result.max_landing_height_error_m <= 0.005
    surprises, predicted = split_landing_peaks(result.landing_log)
    assert len(predicted) >= 10
    assert max(predicted) >= 500.0


def test_crosses_an_unknown_step_down():
    """Issue 6: -4 cm step 1.175 m ahead: crossed with the foot reaching down (the plan
    waited), felt within the issue's 5 mm (measured 0.52 mm with the defaults, 1.2 mm with
    the defaults before the defaults revision; 38 mm with the 8 cm swing
    apex before a landing's toes that stop bearing were forgotten: a foot that bounced
    off the edge's corner). Each landing starts at half its 0.4 s single support
    (start_fraction 0.5), so its log's planned touchdown, the time the plan's clock
    reached it, is 0.2 s later, less up to two control periods (the first step at half
    the swing; placo's rounding of the part's end)."""
    from biped.episodes import run_course

    pi = run_course("step-down", 0.04, landing="pi")
    assert pi.crossed and not pi.fell and pi.waited_s > 0.0
    assert pi.max_landing_height_error_m <= 0.005
    assert pi.unsensed_contact_time_s == 0.0
    lead = [r["planned_touchdown_time_s"] - r["start_time_s"] for r in pi.landing_log]
    assert lead and all(0.2 - 2 * 0.005 - 1e-9 <= x <= 0.2 + 1e-9 for x in lead)


def test_climbs_unknown_two_centimetre_stairs():
    """Issue 6's stairs: five unknown 2 cm rises, 0.3 m runs, from 1.175 m ahead. The PI
    landing climbs them and feels every landing within the issue's 5 mm (measured 1.2 mm,
    37 landings; 0.5 mm and 36 with the defaults before the defaults revision, 3.5 mm with
    the 6 cm swing apex); the flat-ground walker trips on them
    and falls (measured at 8.5 s with the 6 cm apex). The PI walker climbs 4 cm stairs
    too (README, stretch cases)."""
    from biped.episodes import run_course

    pi = run_course("stairs", 0.02, landing="pi")
    off = run_course("stairs", 0.02, landing="off")
    assert pi.crossed and not pi.fell and pi.landings >= 20
    assert pi.max_landing_height_error_m <= 0.005
    assert off.fell and not off.crossed


def _stance_estimate(forces, z, pitch: float = 0.0):
    """A stand-in estimate of the right foot: toe loads [N], contact heights [m], pitch."""
    from types import SimpleNamespace

    c, s = np.cos(pitch), np.sin(pitch)
    T = np.eye(4)
    T[:3, :3] = [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
    contacts = np.zeros((4, 3))
    contacts[:, 2] = z
    foot = SimpleNamespace(forces=np.asarray(forces, dtype=float))
    return SimpleNamespace(
        feet={"right": foot}, contacts={"right": contacts}, T_world_feet={"right": T}
    )


@pytest.fixture(scope="module")
def walker():
    from walking import WalkingController

    return WalkingController()


def test_stance_foot_takes_the_ground_tilt_once_all_toes_bear(walker):
    """A stance foot held at a conformed pitch (0.14 rad) whose toe slipped off the edge
    stands flat on four toes: the held tilt follows the measured one by the first-order
    law tilt += (1 - exp(-dt / tau)) error, until within retilt_threshold; on a front and
    a rear toe only its pitch follows; on its front toes only, or with an error inside
    the threshold, it is left alone."""
    p = walker.landing_params
    a = 1.0 - np.exp(-walker.dt / p.retilt_time_constant)
    flat = _stance_estimate([80.0] * 4, [0.0] * 4, pitch=0.0)
    walker.tilt["right"] = np.array([0.0, 0.14])
    expected = 0.14
    for _ in range(200):
        walker._retilt("right", flat, np.eye(4))
        if expected > p.retilt_threshold:
            expected -= a * expected
    assert walker.tilt["right"][1] == pytest.approx(expected, abs=1e-12)
    assert 0.0 < walker.tilt["right"][1] <= p.retilt_threshold
    walker.tilt["right"] = np.array([0.0, 0.14])
    walker._retilt("right", _stance_estimate([80.0, 80.0, 0.0, 0.0], [0.0] * 4), np.eye(4))
    assert walker.tilt["right"][1] == 0.14  # on its front toes: the foot may be rolling
    walker._retilt("right", _stance_estimate([80.0] * 4, [0.0] * 4, pitch=0.12), np.eye(4))
    assert walker.tilt["right"][1] == 0.14  # 0.02 rad inside the threshold
    # On a front and a rear toe (fl, rl): the pitch follows by the same law, the roll
    # (0.1 rad held, measured 0) is left alone.
    walker.tilt["right"] = np.array([0.1, 0.14])
    walker._retilt("right", _stance_estimate([80.0, 0.0, 80.0, 0.0], [0.0] * 4), np.eye(4))
    np.testing.assert_allclose(walker.tilt["right"], [0.1, 0.14 - a * 0.14], atol=1e-12)


def test_toes_that_bear_after_landing_are_felt_through_the_felt_ones(walker):
    """A foot landed on its rear toes (felt 0.024 m, odometry 0.030 m: correction -6 mm)
    rolls onto its front toes (odometry 0.050 m): they are felt at 0.044 m, and the foot's
    felt height becomes the load-weighted mean of its four toes."""
    walker.felt_toes["right"] = np.array([np.nan, np.nan, 0.024, 0.024])
    forces = [100.0, 100.0, 300.0, 300.0]
    walker._fill_felt_toes(_stance_estimate(forces, [0.050, 0.050, 0.030, 0.030]), "right")
    np.testing.assert_allclose(walker.felt_toes["right"], [0.044, 0.044, 0.024, 0.024], atol=1e-12)
    expected = (2 * 100.0 * 0.044 + 2 * 300.0 * 0.024) / 800.0
    assert walker.felt["right"] == pytest.approx(expected, abs=1e-12)


def test_odometry_correction_is_the_load_weighted_felt_minus_estimated_height(walker):
    """Toes felt at 0.024 m, estimated at 0.030 m (100 N) and 0.026 m (300 N): the
    correction is (100 * -6 mm + 300 * -2 mm) / 400 N = -3 mm. A loaded toe not yet felt
    (0.040 m) and an unloaded one do not count; with no loaded toe felt there is none."""
    walker.felt_toes["right"] = np.array([0.024, 0.024, np.nan, 0.024])
    estimate = _stance_estimate([100.0, 300.0, 200.0, 0.0], [0.030, 0.026, 0.040, 0.010])
    assert walker._odometry_correction(estimate, "right") == pytest.approx(-0.003, abs=1e-12)
    walker.felt_toes["right"] = np.full(4, np.nan)
    assert walker._odometry_correction(estimate, "right") is None


def test_a_support_toe_that_stops_bearing_is_felt_anew(walker):
    """Front toes felt on a step's top (0.048 m) slip to the lower level: unloaded (under
    refeel_force) for longer than refeel_delay (the default 20 ms: five 5 ms periods)
    they are forgotten; bearing again they are felt through the rear toes (felt 0.024 m,
    odometry 0.030 m: correction -6 mm), so the felt ground does not keep the top they
    slipped off."""
    assert walker.landing_params.refeel_delay == pytest.approx(0.02)
    walker.felt_toes["right"] = np.array([0.048, 0.048, 0.024, 0.024])
    slipping = _stance_estimate([0.0, 0.0, 150.0, 150.0], [0.05, 0.05, 0.03, 0.03])
    for _ in range(5):
        walker._fill_felt_toes(slipping, "right")
    assert np.isnan(walker.felt_toes["right"][:2]).all()
    walker._fill_felt_toes(_stance_estimate([100.0] * 4, [0.030] * 4), "right")
    np.testing.assert_allclose(walker.felt_toes["right"], [0.024] * 4, atol=1e-12)
    assert walker.felt["right"] == pytest.approx(0.024, abs=1e-12)


def test_a_bouncing_foot_keeps_its_felt_toes_for_refeel_delay(walker):
    """With the default refeel_delay of 20 ms (four 5 ms periods) a foot felt at 0.040 m
    that bounces (no toe bearing for four periods) keeps its felt toes; bearing again with
    the odometry 5 mm high (0.045 m) its offset takes the drift: the odometry correction is
    -5 mm and no toe is re-felt. A fifth period off forgets them, as one period does with a
    delay of 0."""
    from walking import WalkingController
    from walking.landing import LandingParams

    bouncy = walker
    assert bouncy.dt == 0.005
    assert bouncy.landing_params.refeel_delay == pytest.approx(0.02)
    for periods, kept in ((4, True), (5, False)):
        bouncy.felt_toes["right"] = np.full(4, 0.040)
        bouncy._toe_offset["right"] = 0.0
        # No toe unloaded, and nowhere it bore before (a re-landing: the next test).
        bouncy._reset_toe_memory("right")
        for _ in range(periods):
            bouncy._fill_felt_toes(_stance_estimate([0.0] * 4, [0.050] * 4), "right")
        assert np.isfinite(bouncy.felt_toes["right"]).all() == kept
        bearing = _stance_estimate([100.0] * 4, [0.045] * 4)
        bouncy._fill_felt_toes(bearing, "right")
        if kept:
            np.testing.assert_allclose(bouncy.felt_toes["right"], [0.040] * 4, atol=1e-12)
            assert bouncy._odometry_correction(bearing, "right") == pytest.approx(-0.005)
        else:
            assert np.isnan(bouncy.felt_toes["right"]).all()
            assert bouncy._odometry_correction(bearing, "right") is None
    at_once = WalkingController(landing=LandingParams(refeel_delay=0.0))
    at_once.felt_toes["right"] = np.full(4, 0.040)
    at_once._fill_felt_toes(_stance_estimate([0.0] * 4, [0.050] * 4), "right")
    assert np.isnan(at_once.felt_toes["right"]).all()
    with pytest.raises(InvalidParameterError, match="refeel_delay"):
        LandingParams(refeel_delay=-0.01)


def _fly(w):
    """The right stance foot of ``w``, felt at 0.040 m on four toes (odometry 0.040 m),
    bounces clear: five 5 ms periods with no toe bearing forget every felt toe
    (refeel_delay 20 ms)."""
    w.felt_toes["right"] = np.full(4, 0.040)
    w._toe_offset["right"] = 0.0
    w._reset_toe_memory("right")
    w._fill_felt_toes(_stance_estimate([100.0] * 4, [0.040] * 4), "right")
    for _ in range(5):
        w._fill_felt_toes(_stance_estimate([0.0] * 4, [0.050] * 4), "right")
    assert np.isnan(w.felt_toes["right"]).all()


def _bounce_clear(w, z_back, xy_shift=(0.0, 0.0)):
    """The right stance foot of ``w`` bounces clear (:func:`_fly`) and comes down with its
    toes at ``z_back`` in the odometry [m], moved by ``xy_shift`` [m]; returns the
    estimate it came down with."""
    _fly(w)
    back = _stance_estimate([100.0] * 4, np.broadcast_to(z_back, 4))
    back.contacts["right"][:, :2] += xy_shift
    w._fill_felt_toes(back, "right")
    return back


def test_a_stance_foot_that_bounced_clear_takes_its_felt_toes_back_where_it_relands(walker):
    """A stance foot felt at 0.040 m bounces clear of the ground and all its felt toes are
    forgotten: with none left nothing could be felt again. It comes down where it stood,
    the odometry 3 mm high after the flight (0.043 m; or 10 mm, or 14 mm as through the
    flights of seeds 148 and 190 of the 4 cm fields with the stance reference: four toes
    that agree, within reland_pair_drift, 20 mm, and reland_pair_tolerance, 25 mm, in x
    and y): each toe takes its felt height back (0.040 m), so the foot's offset measures
    the flight's drift (-3, -10, -14 mm) and the odometry correction cancels it. Come
    down 25 mm lower or 30 mm aside, or with reland_tolerance 0, nothing is taken back.
    """
    from walking import WalkingController
    from walking.landing import LandingParams

    p = walker.landing_params
    assert p.reland_pair_tolerance == pytest.approx(0.025)
    assert p.reland_pair_drift == pytest.approx(0.020)
    for drift in (0.003, 0.010, 0.014):
        back = _bounce_clear(walker, 0.040 + drift)
        np.testing.assert_allclose(walker.felt_toes["right"], [0.040] * 4, atol=1e-12)
        assert walker._toe_offset["right"] == pytest.approx(-drift, abs=1e-12)
        assert walker._odometry_correction(back, "right") == pytest.approx(-drift, abs=1e-12)
    for z_back, xy_shift in ((0.015, (0.0, 0.0)), (0.040, (0.030, 0.0)), (0.040, (0.0, -0.030))):
        back = _bounce_clear(walker, z_back, xy_shift)
        assert np.isnan(walker.felt_toes["right"]).all(), (z_back, xy_shift)
        assert walker._odometry_correction(back, "right") is None
    never = WalkingController(landing=LandingParams(reland_tolerance=0.0))
    _bounce_clear(never, 0.043)
    assert np.isnan(never.felt_toes["right"]).all()
    with pytest.raises(InvalidParameterError, match="reland_tolerance"):
        LandingParams(reland_tolerance=-0.001)
    with pytest.raises(InvalidParameterError, match="reland_drift"):
        LandingParams(reland_drift=-0.001)


def test_a_relanded_foot_takes_the_drift_its_most_toes_agree_on(walker):
    """After the flight three toes come down 8 mm high in the odometry (its drift) and the
    fourth 6 mm low: it slipped off an edge, 14 mm below where it bore. Each change is
    within reland_drift (12 mm), but the drift is common to the toes that came down where
    they bore: the three that agree within slip_tolerance (3 mm) take their felt heights
    back (0.040 m), and the fourth is felt anew through them at 0.034 - 0.008 = 0.026 m,
    the lower level. Two toes against two: the pair with the smaller change wins (-4 mm
    against +8 mm), the other pair is felt anew at 0.048 + 0.004 = 0.052 m.
    """
    back = _bounce_clear(walker, [0.048, 0.048, 0.048, 0.034])
    np.testing.assert_allclose(walker.felt_toes["right"], [0.040, 0.040, 0.040, 0.026], atol=1e-12)
    assert walker._odometry_correction(back, "right") == pytest.approx(-0.008, abs=1e-12)
    _bounce_clear(walker, [0.048, 0.048, 0.036, 0.036])
    np.testing.assert_allclose(walker.felt_toes["right"], [0.052, 0.052, 0.040, 0.040], atol=1e-12)


def test_a_lone_toe_relands_within_12_mm_and_toes_that_agree_within_the_pair_bounds(walker):
    """Seeds 190 and 165 of the 4 cm fields with the stance reference, in numbers. A stance
    foot felt at 0.040 m on four toes bounces clear; its two front toes come down together
    14 mm low in the odometry (its drift through the flight):
    beyond reland_drift (12 mm) but within reland_pair_drift (20 mm) for two toes that
    agree, so both take their felt heights back and the foot's offset is the drift (+14
    mm). The same foot with only its rear-left toe down, 14.5 mm low (it slid down a
    riser), takes nothing back: a lone toe that far from where it bore has moved (taken
    back, it would have been felt 14.5 mm high). 10 mm low, a lone toe is taken back.
    Two toes 20 mm aside in x (the drift of a flight whose held foot bounced, seed 4),
    within reland_pair_tolerance (25 mm), are taken back; a lone one is not."""
    from walking.landing import LandingParams

    p = walker.landing_params
    assert (p.reland_drift, p.reland_pair_drift) == pytest.approx((0.012, 0.020))
    assert (p.reland_tolerance, p.reland_pair_tolerance) == pytest.approx((0.012, 0.025))
    cases = [  # (loads, toe heights after the flight, xy shift, toes taken back)
        ([100.0, 100.0, 0.0, 0.0], 0.026, (0.0, 0.0), [True, True, False, False]),
        ([0.0, 0.0, 100.0, 0.0], 0.0255, (0.0, 0.0), [False] * 4),
        ([0.0, 0.0, 100.0, 0.0], 0.030, (0.0, 0.0), [False, False, True, False]),
        ([100.0, 100.0, 0.0, 0.0], 0.040, (-0.020, 0.0), [True, True, False, False]),
        ([100.0, 0.0, 0.0, 0.0], 0.040, (-0.020, 0.0), [False] * 4),
    ]
    for loads, z_back, xy_shift, taken in cases:
        _fly(walker)
        back = _stance_estimate(loads, [z_back] * 4)
        back.contacts["right"][:, :2] += xy_shift
        walker._fill_felt_toes(back, "right")
        np.testing.assert_array_equal(np.isfinite(walker.felt_toes["right"]), taken)
        if any(taken):
            np.testing.assert_allclose(walker.felt_toes["right"][taken], 0.040, atol=1e-12)
            assert walker._toe_offset["right"] == pytest.approx(0.040 - z_back, abs=1e-12)
    with pytest.raises(InvalidParameterError, match="reland_pair_drift"):
        LandingParams(reland_pair_drift=-0.001)
    with pytest.raises(InvalidParameterError, match="reland_pair_tolerance"):
        LandingParams(reland_pair_tolerance=-0.001)


def test_a_landing_foot_that_bounces_off_forgets_the_toes_it_felt(walker):
    """A landing foot felt in double support on its front-left toe (0.0 m, the lower level)
    and its rear-right toe on a step's corner (0.038 m) bounces off: with no toe bearing
    (under refeel_force) for four 5 ms periods its felt toes are kept (refeel_delay 20 ms,
    as a support foot's); a fifth forgets both, and with under two toes left the whole
    candidate goes, so that the next snapshot with two bearing toes is taken whatever its
    load imbalance. Of three felt toes, one that stops bearing goes alone."""
    candidate = np.array([0.0, np.nan, np.nan, 0.038])
    walker._felt_candidate, walker._felt_imbalance = candidate.copy(), 10.0
    walker._landing_unloaded = np.zeros(4)
    off = _stance_estimate([0.0] * 4, [0.05] * 4)
    for _ in range(4):
        walker._forget_candidate_toes(off, "right")
    np.testing.assert_array_equal(walker._felt_candidate, candidate)
    walker._forget_candidate_toes(off, "right")
    assert walker._felt_candidate is None and walker._felt_imbalance == np.inf
    walker._felt_candidate, walker._felt_imbalance = np.array([0.0, 0.0, np.nan, 0.038]), 10.0
    walker._landing_unloaded = np.zeros(4)
    for _ in range(5):
        walker._forget_candidate_toes(
            _stance_estimate([100.0, 100.0, 0.0, 0.0], [0.0] * 4), "right"
        )
    np.testing.assert_array_equal(walker._felt_candidate, [0.0, 0.0, np.nan, np.nan])
    assert walker._felt_imbalance == 10.0


def test_a_landing_is_recorded_with_the_toes_its_foot_feels_as_its_support_starts(walker):
    """A right foot felt at 0.040 m on four toes in double support (odometry 0.046 m: an
    offset of -6 mm) starts its single support with its front-left toe slid 12 mm down off
    the edge (odometry 0.034 m). Its landing's record is completed once the stance foot is
    felt that period: the slid toe re-felt through the three that stood still, at
    0.034 - 0.006 = 0.028 m, and the felt height their equal-load mean, 0.037 m (the
    snapshot's toes alone recorded 0.040 m there). A landing whose toes stood still keeps
    the snapshot's toes."""
    from types import SimpleNamespace

    from walking.landing import LandingRecord

    def end_landing(z):
        rec = LandingRecord(
            side="right", start_time=0.0, planned_touchdown_time=0.2, predicted_height=0.0
        )
        walker._landing = SimpleNamespace(record=rec, x2=0.0)
        walker._frozen = True  # held already: no freeze, which needs a plan
        walker._felt_candidate = np.full(4, 0.040)
        walker._felt_forces = np.full(4, 100.0)
        walker._felt_offset = -0.006
        estimate = _stance_estimate([100.0] * 4, z)
        ended = walker._new_single_support("right", estimate)
        assert ended is rec
        snapshot = rec.felt_toes.copy()
        walker._feel_support_feet(estimate, "right", "right", None, ended)
        return rec, snapshot

    rec, snapshot = end_landing([0.034, 0.046, 0.046, 0.046])
    np.testing.assert_allclose(snapshot, [0.040] * 4, atol=1e-12)
    np.testing.assert_allclose(rec.felt_toes, [0.028, 0.040, 0.040, 0.040], atol=1e-12)
    assert rec.felt_height == pytest.approx(0.037, abs=1e-12)
    assert walker._landing is None
    rec, _ = end_landing([0.046] * 4)
    np.testing.assert_allclose(rec.felt_toes, [0.040] * 4, atol=1e-12)
    assert rec.felt_height == pytest.approx(0.040, abs=1e-12)


def test_a_support_toe_that_slides_while_bearing_is_felt_anew(walker):
    """A foot straddles a step's edge: front toes felt on the top (0.040 m), rear toes on
    the lower level (0.000 m), the odometry 2 mm high (offset felt - z = -2 mm). The front
    left toe slides 12 mm down the riser, still bearing: its offset (+10 mm) is 12 mm
    from the foot's (the -2 mm that its other three toes agree on), beyond slip_tolerance,
    so it is felt anew at 0.030 - 0.002 = 0.028 m; the others keep theirs. A drift common
    to all toes (1 mm) re-feels none. Of two toes that disagree, the one nearer the last
    offset is kept; so it is of a pair sliding together against the other pair (a median
    of four would fall between them, 6 mm from each, and re-feel all four). Of three
    toes, a pair that slid down together (front toes off a foothold's front edge) is felt
    anew against the third that stood still (``_foot_offset``: the lowest offset)."""
    tol = walker.landing_params.slip_tolerance
    assert tol < 0.012
    walker._toe_offset["right"] = -0.002
    walker.felt_toes["right"] = np.array([0.040, 0.040, 0.000, 0.000])
    forces = [100.0, 100.0, 200.0, 200.0]
    walker._fill_felt_toes(_stance_estimate(forces, [0.030, 0.042, 0.002, 0.002]), "right")
    np.testing.assert_allclose(walker.felt_toes["right"], [0.028, 0.040, 0.0, 0.0], atol=1e-12)
    expected = (100.0 * 0.028 + 100.0 * 0.040) / 600.0
    assert walker.felt["right"] == pytest.approx(expected, abs=1e-12)
    assert walker._toe_offset["right"] == pytest.approx(-0.002, abs=1e-12)
    # A drift of the odometry moves every toe alike: nothing is re-felt.
    walker._fill_felt_toes(_stance_estimate(forces, [0.031, 0.043, 0.003, 0.003]), "right")
    np.testing.assert_allclose(walker.felt_toes["right"], [0.028, 0.040, 0.0, 0.0], atol=1e-12)
    assert walker._toe_offset["right"] == pytest.approx(-0.003, abs=1e-12)
    # Two toes bear: the front right one slid 12 mm, the rear left one stood still.
    walker.felt_toes["right"] = np.array([np.nan, 0.040, 0.000, np.nan])
    two = _stance_estimate([0.0, 100.0, 200.0, 0.0], [0.0, 0.031, 0.003, 0.0])
    walker._fill_felt_toes(two, "right")
    np.testing.assert_allclose(walker.felt_toes["right"][1:3], [0.028, 0.0], atol=1e-12)
    # The two front toes slide 12 mm down together; the heels stand still (offset -3 mm).
    walker.felt_toes["right"] = np.array([0.040, 0.040, 0.000, 0.000])
    pair = _stance_estimate(forces, [0.031, 0.031, 0.003, 0.003])
    walker._fill_felt_toes(pair, "right")
    np.testing.assert_allclose(walker.felt_toes["right"], [0.028, 0.028, 0.0, 0.0], atol=1e-12)
    assert walker._toe_offset["right"] == pytest.approx(-0.003, abs=1e-12)
    # Three bear, and the front pair slid 12 mm down together (offsets +9 mm against the
    # heel's -3 mm): the heel stood still, and the pair is felt anew at 0.031 - 0.003 =
    # 0.028 m. (The offset most toes agree on, the rule before, kept the pair's and
    # re-felt the heel 12 mm high, at 0.012 m: seed 128 of the 4 cm fields with the stance
    # reference, before its 24th landing, felt 7 mm high to the course's end.)
    walker.felt_toes["right"] = np.array([0.040, 0.040, 0.000, np.nan])
    three = _stance_estimate([100.0, 100.0, 200.0, 0.0], [0.031, 0.031, 0.003, 0.0])
    walker._fill_felt_toes(three, "right")
    np.testing.assert_allclose(walker.felt_toes["right"][:3], [0.028, 0.028, 0.000], atol=1e-12)
    assert walker._toe_offset["right"] == pytest.approx(-0.003, abs=1e-12)


def test_a_toe_rolling_over_a_corner_does_not_carry_the_foot_offset(walker):
    """Seed 42 of the 4 cm fields, its 13th landing, in numbers: a foot stands on one level
    (every toe felt at 0.020 m, the odometry 4 mm low: offset +4 mm). Its front-left toe,
    bearing most of the load, rolls over a corner; the estimator's base follows it, so in
    the odometry that toe stays put (offset +4 mm, the last one) and the three that stand
    still rise 3.5 mm together (offsets +0.5 mm). Three toes agree: their offset is the
    foot's, and the rolling toe is felt anew at 0.016 + 0.0005 = 0.0165 m. (The nearest
    offset alone kept +4 mm and re-felt the three at 0.0235 m, 3.5 mm above their ground.)
    """
    walker._toe_offset["right"] = 0.004
    walker.felt_toes["right"] = np.full(4, 0.020)
    rolled = _stance_estimate([200.0, 40.0, 60.0, 60.0], [0.016, 0.0195, 0.0195, 0.0195])
    walker._fill_felt_toes(rolled, "right")
    np.testing.assert_allclose(walker.felt_toes["right"], [0.0165, 0.020, 0.020, 0.020], atol=1e-12)
    assert walker._toe_offset["right"] == pytest.approx(0.0005, abs=1e-12)


def test_of_two_toes_that_disagree_the_one_that_slid_down_is_felt_anew(walker):
    """Seed 19 of the 4 cm fields with the stance reference, before its 57th landing, in
    numbers: a left stance foot bears on toe 1, on a foothold's corner (felt 0.1240 m), and
    toe 2 on the level below (felt 0.1123 m). Toe 1 slides down off the corner with most of
    the load; the odometry follows it, so toe 1 keeps the last offset (+15.1 mm) and toe 2,
    standing still, appears to rise: its offset falls to +11.4 mm. Neither agrees with the
    other; a bearing toe slides down, never up, so the lower offset is the foot's: toe 2
    keeps its height and toe 1 is felt anew at 0.1089 + 0.0114 = 0.1203 m, 3.7 mm down.
    (The offset nearest the last, the rule before, re-felt toe 2 at 0.1009 + 0.0151 =
    0.1160 m, 3.7 mm high, and every later landing was measured against it: 3.1 mm on the
    field.)"""
    walker._reset_toe_memory("right")
    walker._toe_offset["right"] = 0.0151
    walker.felt_toes["right"] = np.array([np.nan, 0.1240, 0.1123, np.nan])
    sliding = _stance_estimate([0.0, 159.0, 109.0, 0.0], [0.0, 0.1089, 0.1009, 0.0])
    walker._fill_felt_toes(sliding, "right")
    np.testing.assert_allclose(walker.felt_toes["right"][1:3], [0.1203, 0.1123], atol=1e-12)
    assert walker._toe_offset["right"] == pytest.approx(0.0114, abs=1e-12)


def test_a_lone_toe_that_slid_does_not_carry_the_foot_offset(walker):
    """Seed 28 of the 4 cm fields with the stance reference, its 49th landing, in numbers:
    the right foot's landing was felt on toes 0 and 3 (0.13075 and 0.12738 m) with the
    stance foot's offset, +12.6 mm. By the support's start toe 0 bears no more, and toe 3,
    the lone bearing felt toe, has slid 13.1 mm down a riser; toes 1 and 2 bear newly.
    No two toes agree and toe 3's offset (+25.7 mm) is 13.1 mm above the last: the last is
    kept, toe 3 is felt anew at 0.10168 + 0.0126 = 0.11428 m, and toes 1 and 2 at their
    height plus 12.6 mm. (Taking toe 3's offset felt every later toe 13.1 mm high, for the
    rest of the course.) A lone toe within slip_tolerance of the last moves the offset
    with the drift, and so does one below it (a bearing toe does not rise: the odometry
    moved); a lone toe that re-landed after a flight takes its own offset, the flight's
    drift (10 mm here), as before."""
    walker._reset_toe_memory("right")
    walker._toe_offset["right"] = 0.0126
    walker.felt_toes["right"] = np.array([0.13075, np.nan, np.nan, 0.12738])
    slid = _stance_estimate([0.0, 100.0, 100.0, 200.0], [0.1180, 0.1182, 0.0845, 0.10168])
    walker._fill_felt_toes(slid, "right")
    np.testing.assert_allclose(
        walker.felt_toes["right"], [0.13075, 0.1308, 0.0971, 0.11428], atol=1e-12
    )
    assert walker._toe_offset["right"] == pytest.approx(0.0126, abs=1e-12)
    # The same toe 2 mm off the last offset (drift, within slip_tolerance) sets it.
    walker._reset_toe_memory("right")
    walker._toe_offset["right"] = 0.0126
    walker.felt_toes["right"] = np.array([0.13075, np.nan, np.nan, 0.12738])
    drifted = _stance_estimate([0.0, 0.0, 0.0, 200.0], [0.1180, 0.1182, 0.0845, 0.11278])
    walker._fill_felt_toes(drifted, "right")
    assert walker._toe_offset["right"] == pytest.approx(0.0146, abs=1e-12)
    np.testing.assert_allclose(walker.felt_toes["right"][[0, 3]], [0.13075, 0.12738], atol=1e-12)
    # A lone toe 4 mm below the last offset (the odometry followed a toe that slid off a
    # corner and unloaded): it stood still, and its offset is the foot's.
    walker._reset_toe_memory("right")
    walker._toe_offset["right"] = 0.0151
    walker.felt_toes["right"] = np.array([np.nan, np.nan, 0.1123, np.nan])
    walker._fill_felt_toes(
        _stance_estimate([0.0, 0.0, 116.0, 0.0], [0.0, 0.0, 0.1013, 0.0]), "right"
    )
    assert walker._toe_offset["right"] == pytest.approx(0.0110, abs=1e-12)
    assert walker.felt_toes["right"][2] == pytest.approx(0.1123, abs=1e-12)
    # A lone toe that re-landed 10 mm high in the odometry after a flight: its offset.
    _fly(walker)
    walker._fill_felt_toes(_stance_estimate([100.0, 0.0, 0.0, 0.0], [0.050] * 4), "right")
    assert walker.felt_toes["right"][0] == pytest.approx(0.040, abs=1e-12)
    assert walker._toe_offset["right"] == pytest.approx(-0.010, abs=1e-12)


@settings(max_examples=200, deadline=None)
@given(
    offsets=st.lists(st.floats(-0.02, 0.02, allow_nan=False), min_size=1, max_size=4),
    last=st.floats(-0.02, 0.02, allow_nan=False),
    drift=st.floats(-0.01, 0.01, allow_nan=False),
)
def test_the_foot_offset_is_a_toe_offset_that_moves_with_the_drift(offsets, last, drift):
    """Invariants of ``_foot_offset``: the result is one of the toes' offsets, within the
    tolerance of the lowest (a bearing toe slides down, so the toes that stood still have
    the lowest offsets), and of those the one nearest the last offset; a drift common to
    every toe and to the last offset moves it by that drift (up to rounding, where two
    toes tie). With ``keep_last`` it is the same, except that where no two toes agree and
    all are more than the tolerance above the last offset it is the last offset."""
    from walking.controller import _foot_offset

    tol = 0.003
    o = np.array(offsets)
    result = _foot_offset(o, last, tol)
    assert result in o
    assert result <= o.min() + tol
    lowest = o[o <= o.min() + tol]
    assert abs(result - last) == pytest.approx(np.min(np.abs(lowest - last)), abs=1e-15)

    def agree(x: float) -> int:
        return int(np.sum(np.abs(o - x) <= tol))

    # keep_last: the last offset where no two toes agree and all are above it.
    kept = _foot_offset(o, last, tol, keep_last=True)
    alone = max(agree(x) for x in o) == 1 and np.min(o - last) > tol
    assert kept == (last if alone else result)
    if np.ptp(o) <= tol:
        assert abs(result - last) == pytest.approx(np.min(np.abs(o - last)), abs=1e-15)
    # Toes whose agreement counts change under rounding are left out of the drift check.
    margins = np.abs(np.abs(o[:, None] - o[None, :]) - tol)
    gaps = np.abs(np.abs(o - last)[:, None] - np.abs(o - last)[None, :])
    np.fill_diagonal(gaps, np.inf)
    if margins.min() > 1e-9 and gaps.min() > 1e-9:
        shifted = _foot_offset(o + drift, last + drift, tol)
        assert shifted == pytest.approx(result + drift, abs=1e-12)


def _toe_heights(walker, roll: float, pitch: float) -> np.ndarray:
    """Toe heights [m] of a foot tilted by (roll, pitch) [rad], exact rotation R_x R_y."""
    from walking.controller import _tilt_matrix

    xy = walker._toe_xy
    points = np.column_stack([xy, np.zeros(len(xy))])
    return (points @ _tilt_matrix(np.array([roll, pitch])).T)[:, 2]


def test_a_foot_on_a_diagonal_at_one_height_is_held_flat(walker):
    """Two diagonal toes (fl, rr) at one height: rolling about that diagonal keeps them
    there, so the orientation the compliant ankle left (a 0.17 rad roll) says nothing of
    the ground; the least-roll tilt that keeps them is flat (no roll, no pitch)."""
    loaded = np.array([True, False, False, True])
    tilt = walker._contact_tilt(np.zeros(4), loaded, pitch=0.0)
    np.testing.assert_allclose(tilt, [0.0, 0.0], atol=1e-12)
    # From a measured pitch of -0.09 rad: the nearest tilt that keeps the two toes level,
    # a few milliradians from flat instead of the 0.17 rad roll.
    tilt = walker._contact_tilt(np.zeros(4), loaded, pitch=-0.09)
    xy = walker._toe_xy
    level = (xy[0, 1] - xy[3, 1]) * tilt[0] - (xy[0, 0] - xy[3, 0]) * tilt[1]
    assert level == pytest.approx(0.0, abs=1e-12)
    assert np.all(np.abs(tilt) < 0.005)


def test_a_straddle_on_a_diagonal_is_a_pitch(walker):
    """Front toe fl 40 mm above rear toe rr (a step edge between them, across the foot):
    the tilt kept reproduces that difference, almost all of it as pitch; with a stiffer
    roll weight the roll tends to zero and the pitch to -0.04 / (x_fl - x_rr)."""
    loaded = np.array([True, False, False, True])
    heights = np.array([0.04, np.nan, np.nan, 0.0])
    xy = walker._toe_xy
    tilt = walker._contact_tilt(heights, loaded, pitch=0.0)
    # Linearised height difference y·roll − x·pitch, as the method's model.
    difference = (xy[0, 1] - xy[3, 1]) * tilt[0] - (xy[0, 0] - xy[3, 0]) * tilt[1]
    assert difference == pytest.approx(0.04, abs=1e-12)
    assert abs(tilt[0]) < 0.2 * abs(tilt[1])
    from walking import WalkingController

    stiff = WalkingController(landing=LandingParams(roll_weight=1e6))
    tilt = stiff._contact_tilt(heights, loaded, pitch=0.0)
    assert tilt[0] == pytest.approx(0.0, abs=1e-6)
    assert tilt[1] == pytest.approx(-0.04 / (xy[0, 0] - xy[3, 0]), abs=1e-6)


def test_a_foot_on_three_toes_keeps_their_plane(walker):
    """Three toes fix a plane: the tilt is theirs, whatever the prior (source: toe heights
    of an exactly rotated foot, roll 0.05 rad, pitch -0.1 rad; the method is linear in
    the tilt, hence the 1e-3 rad tolerance)."""
    heights = _toe_heights(walker, 0.05, -0.1)
    tilt = walker._contact_tilt(heights, np.array([True, True, True, False]), pitch=0.3)
    np.testing.assert_allclose(tilt, [0.05, -0.1], atol=1e-3)


def test_two_front_toes_keep_the_measured_pitch(walker):
    """Only the front toes bear (the heels hang over a lower level): their height
    difference fixes the roll (here none); the pitch stays the measured one."""
    tilt = walker._contact_tilt(np.zeros(4), np.array([True, True, False, False]), pitch=-0.2)
    np.testing.assert_allclose(tilt, [0.0, -0.2], atol=1e-12)
