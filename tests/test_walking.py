"""The walking package: gait, commands, stabilizer, planner, landing phase, and walks."""

from __future__ import annotations

import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from biped.episodes import run_walk
from biped.kinematics import load_placo_robot
from biped.robot import g1_robot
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
    WalkingController,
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
    is another walk than the kinematic one (the observer is in the loop: the two CoM
    paths part by 15.2 mm in x and the distances by 13.0 mm, measured; a rounding
    difference alone stays under a micrometre over 4 s, hence the 5 mm bounds). On PCFS
    feet it is run_walk's default: the same walk as the observer named."""
    observed = run_walk(
        WalkCommand(0.2),
        duration=4.0,
        stabilizer=DcmStabilizer(com_observer=WALKING_OBSERVER_GAINS),
    )
    kinematic = run_walk(WalkCommand(0.2), duration=4.0, stabilizer=DcmStabilizer())
    default = run_walk(WalkCommand(0.2), duration=4.0)
    assert not observed.fell and observed.distance_m > 0.5
    assert abs(observed.distance_m - kinematic.distance_m) > 0.005
    assert np.nanmax(np.abs(observed.log["com_x"] - kinematic.log["com_x"])) > 0.005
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
    felt = WalkingController(g1_robot(), landing=LandingParams(stance_reference=False))
    felt.ground.felt["left"] = 0.031
    felt._frame_above_ground = 0.040
    z_cmd = {"left": 0.080, "right": 0.200}
    assert felt._support_height("left", z_cmd) == 0.031
    params = LandingParams(stance_reference=True, stance_depth=0.004)
    command = WalkingController(g1_robot(), landing=params)
    command.ground.felt["left"] = 0.031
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
    walker = WalkingController(g1_robot())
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
    walker.clock.tau = k * dt
    expected = ((k * dt - t_lift) / (t_end - t_lift), t_end)
    assert walker.clock.progress(side) == pytest.approx(expected)
    mid = round((t_lift + 0.7 * (t_end - t_lift)) / dt) * dt
    assert walker.planner._replan(mid)
    assert walker.planner.trajectory.get_part_t_start(mid) == pytest.approx(mid)  # new part
    walker.clock.tau = mid
    progress, end = walker.clock.progress(side)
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
        walker.clock.tau = k * dt
        assert walker.clock.past_touchdown(side)
        walker.clock.tau = (k - 1) * dt
        assert not walker.clock.past_touchdown(side)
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
    walker.clock.tau = (k - 1) * dt
    for _ in range(4):
        walker.clock.advance(walker._landing)
    assert walker.clock.tau == pytest.approx(k * dt) and record.waited == pytest.approx(3 * dt)
    # F = 0 against the ramp to search_force: x2 = -K_P F_r - K_I T sum(F_r).
    p = LandingParams()
    f_ref, x2 = [], 0.0
    for j in range(20):
        x2 = walker._landing.step(j * dt, 0.0, 0.0, walker.clock.past_touchdown(side), 0.0, 330.0)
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


def _stance_estimate(forces, z):
    """A stand-in estimate of the right foot: toe loads [N], contact heights [m]."""
    contacts = np.zeros((4, 3))
    contacts[:, 2] = z
    foot = SimpleNamespace(forces=np.asarray(forces, dtype=float))
    return SimpleNamespace(feet={"right": foot}, contacts={"right": contacts})


def test_a_landing_is_recorded_with_the_toes_its_foot_feels_as_its_support_starts():
    """A right foot felt at 0.040 m on four toes in double support (odometry 0.046 m: an
    offset of -6 mm) starts its single support with its front-left toe slid 12 mm down off
    the edge (odometry 0.034 m). Its landing's record is completed once the stance foot is
    felt that period: the slid toe re-felt through the three that stood still, at
    0.034 - 0.006 = 0.028 m, and the felt height their equal-load mean, 0.037 m (the
    snapshot's toes alone recorded 0.040 m there). A landing whose toes stood still keeps
    the snapshot's toes."""
    walker = WalkingController(g1_robot())

    def end_landing(z):
        rec = LandingRecord(
            side="right", start_time=0.0, planned_touchdown_time=0.2, predicted_height=0.0
        )
        walker._landing = SimpleNamespace(record=rec, x2=0.0)
        walker._frozen = True  # held already: no freeze, which needs a plan
        walker.ground.candidate = np.full(4, 0.040)
        walker.ground.candidate_forces = np.full(4, 100.0)
        walker.ground.candidate_offset = -0.006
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
