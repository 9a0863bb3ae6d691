"""Tests of pcfs.landing: model, controllers, scenario, simulation.

Sources: the 1-DOF landing model of the PCFS landing-control paper (International Journal
of Advanced Robotic Systems, doi:10.5772/7238), the issue's numbers, and static equilibria
derived by hand in each test's docstring.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given
from hypothesis import strategies as st

from pcfs.errors import InvalidParameterError, PcfsError, UnknownControllerError
from pcfs.landing import (
    CONTROLLERS,
    DEFAULT_GAINS,
    DEFAULT_GROUND,
    ComplianceController,
    FootParams,
    GroundParams,
    LandingGains,
    LandingScenario,
    PIController,
    PIDController,
    PositionController,
    ground_force,
    make_controller,
    plant_transition,
    simulate_landings,
    spring_force,
)
from pcfs.landing.reference import simulate_landing_ivp
from pcfs.landing.simulate import _plant_matrix

FOOT = FootParams()
SCENARIO = LandingScenario()
PAPER_H = (0.04, 0.02, -0.02, -0.04)

finite = st.floats(-1e3, 1e3, allow_nan=False)


# ----------------------------------------------------------------------------- model


def test_spring_force_sign_and_value():
    # F = K_f (l2 - (x2 - x1)): 1 mm of compression at 5000 N/m is +5 N.
    assert spring_force(0.0, FOOT.spring_length - 1e-3, FOOT) == pytest.approx(5.0, abs=1e-9)
    assert spring_force(0.0, FOOT.spring_length + 1e-3, FOOT) == pytest.approx(-5.0, abs=1e-9)


@given(x1=st.floats(-0.1, 0.1), v1=st.floats(-5, 5), kg=st.floats(1e2, 1e8), cg=st.floats(0, 1e5))
def test_ground_never_pulls(x1, v1, kg, cg):
    force = ground_force(x1, v1, kg, cg)
    assert force >= 0.0
    if x1 >= 0.0:
        assert force == 0.0


def test_parameter_validation_names_the_value():
    with pytest.raises(InvalidParameterError, match=r"foot mass \[kg\]: -1"):
        FootParams(mass=-1.0)
    with pytest.raises(InvalidParameterError, match="nan"):
        GroundParams(stiffness=float("nan"), damping=1.0)
    with pytest.raises(InvalidParameterError, match="kp"):
        LandingGains(kp=-1e-5)
    with pytest.raises(InvalidParameterError, match="period"):
        PIController(period=0.0)
    with pytest.raises(InvalidParameterError, match="delay"):
        LandingScenario(delay_periods=-1)
    with pytest.raises(InvalidParameterError, match="h"):
        LandingScenario(h=-0.2)  # predicted ground above the foot's start
    with pytest.raises(InvalidParameterError, match=r"noise seed: -1 \(must be an integer"):
        LandingScenario(seed=-1)  # numpy's own error was a traceback on the command line
    with pytest.raises(InvalidParameterError, match=r"duration \[s\]: 61.0 \(must be <= 60"):
        LandingScenario(duration=61.0)


def test_unknown_controller_lists_the_known_ones():
    with pytest.raises(UnknownControllerError) as info:
        make_controller("lqr")
    message = str(info.value)
    for name in CONTROLLERS:
        assert name in message
    assert isinstance(info.value, PcfsError)


# ----------------------------------------------------------------------- controllers


@given(force=finite, x2r=st.floats(-1, 1), name=st.sampled_from(sorted(CONTROLLERS)))
def test_controllers_are_zero_at_zero_error(force, x2r, name):
    controller = make_controller(name)
    for _ in range(3):
        assert controller.command(force, force, x2r) == pytest.approx(x2r, abs=1e-12)


@given(error=st.floats(-50, 50), steps=st.integers(1, 50))
def test_pi_integral_of_a_constant_error(error, steps):
    """x2 - x2r = K_P e + K_I (n T e) after n samples of a constant error (backward sum)."""
    controller = PIController(kp=2e-5, ki=5e-3, period=0.01)
    for _ in range(steps):
        out = controller.command(20.0 + error, 20.0, 0.0)
    expected = 2e-5 * error + 5e-3 * steps * 0.01 * error
    assert out == pytest.approx(expected, rel=1e-12, abs=1e-15)


def test_pid_derivative_of_a_step():
    """A step of the error by 1 N adds K_D * 1 N / T once, then only the P and I parts."""
    controller = PIDController(kp=0.0, ki=0.0, kd=1e-6, period=0.01)
    assert controller.command(0.0, 0.0, 0.0) == 0.0
    assert controller.command(1.0, 0.0, 0.0) == pytest.approx(1e-6 / 0.01)
    assert controller.command(1.0, 0.0, 0.0) == pytest.approx(0.0)


def test_compliance_and_position_laws():
    assert ComplianceController(kc=2e4).command(30.0, 20.0, 0.1) == pytest.approx(0.1 + 10 / 2e4)
    assert PositionController().command(30.0, 20.0, 0.1) == pytest.approx(0.1)


def test_integral_reach_limit():
    controller = PIController(kp=0.0, ki=1e-2, integral_limit=0.03)
    for _ in range(1000):
        out = controller.command(-100.0, 0.0, 0.0)
    assert out == pytest.approx(-0.03)


def test_controllers_work_elementwise():
    controller = PIController()
    controller.reset((3,))
    out = controller.command(np.array([0.0, 10.0, 20.0]), 10.0, np.zeros(3))
    assert out.shape == (3,)
    assert out[1] == 0.0 and out[0] < 0.0 < out[2]


# -------------------------------------------------------------------------- scenario


def test_scenario_references():
    s = LandingScenario(h=0.04)
    assert s.sole_ref(0.0) == pytest.approx(0.10)
    assert s.sole_ref(s.descent_duration) == pytest.approx(-0.04)
    assert s.sole_ref(s.control_start_time) == pytest.approx(0.5 * (0.10 - 0.04))  # midpoint
    assert s.force_ref(s.descent_duration) == 0.0
    assert s.force_ref(s.descent_duration + 0.1) == pytest.approx(10.0)
    assert s.force_ref(10.0) == pytest.approx(20.0)
    # x2r from the spring equation: pressing with F_r on the predicted ground.
    t_end = 10.0
    assert spring_force(s.sole_ref(t_end), s.spring_top_ref(t_end, FOOT), FOOT) == pytest.approx(
        20.0
    )


# ------------------------------------------------------------------------- integrator


def test_plant_transition_is_the_exponential_of_the_dynamics():
    """Central differences: (exp(A dt) - exp(-A dt)) / (2 dt) = A + O((|A| dt)^2), and the
    semigroup property exp(A dt)^2 = exp(2 A dt)."""
    a = _plant_matrix(FOOT, np.array(5e4), np.array(100.0), 100.0)
    dt = 1e-6
    forward = plant_transition(FOOT, 5e4, 100.0, 100.0, dt)
    backward = scipy.linalg.expm(-a * dt)
    scale = np.abs(a).max()
    np.testing.assert_allclose((forward - backward) / (2 * dt), a, rtol=1e-5, atol=1e-6 * scale)
    phi1 = plant_transition(FOOT, 5e4, 100.0, 100.0, 1e-4)
    phi2 = plant_transition(FOOT, 5e4, 100.0, 100.0, 2e-4)
    np.testing.assert_allclose(phi1 @ phi1, phi2, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(scipy.linalg.expm(a * 1e-4), phi1, rtol=1e-12, atol=1e-14)


def test_hanging_foot_is_an_equilibrium_of_free_flight():
    """Hanging at rest: x1 = x2 - l2 - m g / K_f, F = -m g; exp(A dt) leaves it unchanged."""
    x2 = 0.2
    z = np.array(
        [
            x2 - FOOT.spring_length - FOOT.weight / FOOT.spring_stiffness,
            0,
            -FOOT.weight,
            x2,
            0.0,
            1.0,
        ]
    )
    phi = plant_transition(FOOT, 0.0, 0.0, 100.0, 1e-3)
    np.testing.assert_allclose(phi @ z, z, atol=1e-12)


# ------------------------------------------------------------------- paper's numbers


@pytest.fixture(scope="module")
def pi_paper():
    return simulate_landings(PIController(), SCENARIO, h=np.array(PAPER_H))


def test_pi_meets_the_issue_numbers(pi_paper):
    """Issue numbers: |Δx1| <= 0.5 mm, |ΔF| <= 0.2 N, settled <= 1 s, peak(+4) <= 2x final."""
    assert np.all(np.isfinite(pi_paper.touchdown_time))
    assert np.all(pi_paper.final_position_error <= 0.5e-3)
    assert np.all(pi_paper.final_force_error <= 0.2)
    assert np.all(pi_paper.settling_time <= 1.0)
    assert np.all(pi_paper.stable) and np.all(pi_paper.converged)
    final_ground = SCENARIO.force_ref_max + FOOT.weight
    assert pi_paper.final_ground_force == pytest.approx(final_ground, abs=0.05)
    assert pi_paper.peak_ground_force[0] <= 2.0 * final_ground


def test_final_values_match_the_final_value_theorem(pi_paper):
    """Final-value theorem on the PI loop: Δx1 -> h, Δx2 -> h, ΔF -> 0, with x1r, x2r the
    equilibrium on the predicted ground (sinkage s = (F_r + m g) / K_g included)."""
    s = (SCENARIO.force_ref_max + FOOT.weight) / DEFAULT_GROUND.stiffness
    h = np.array(PAPER_H)
    x1r = -h - s
    x2r = SCENARIO.spring_top_ref(10.0, FOOT, h) - s
    np.testing.assert_allclose(pi_paper.final_sole - x1r, h, atol=1e-5)
    np.testing.assert_allclose(pi_paper.final_spring_top - x2r, h, atol=1e-5)
    np.testing.assert_allclose(pi_paper.final_force, SCENARIO.force_ref_max, atol=1e-3)


def test_force_10ms_after_touchdown_is_of_the_papers_order(pi_paper):
    """Paper, Fig. 7(c): about 8.2 N 10 ms after touchdown at h = +2 cm, with gains it does
    not state. Ours must be of that order (within a factor 2)."""
    assert 4.1 <= pi_paper.force_10ms_after_touchdown[1] <= 16.4


def _static_force(h, kc=None, ground=DEFAULT_GROUND):
    """Static spring force on the actual ground with x2 = x2r + (F - F_r)/K_c (K_c = inf:
    position control). With x1 = -(F + m g)/K_g and x1r = -h:
    F (1 + K_f/K_g + K_f/K_c) = F_r (1 + K_f/K_c) + K_f h - K_f m g / K_g."""
    kf, kg, fr = FOOT.spring_stiffness, ground.stiffness, SCENARIO.force_ref_max
    c = 0.0 if kc is None else kf / kc
    return (fr * (1 + c) + kf * h - kf * FOOT.weight / kg) / (1 + kf / kg + c)


@pytest.mark.parametrize("h", [0.04, 0.02])
def test_position_baseline_presses_far_too_hard_when_early(h):
    batch = simulate_landings(PositionController(), SCENARIO, h=h)
    assert batch.final_force[0] == pytest.approx(_static_force(h), abs=0.05)
    assert batch.final_force_error[0] > 40.0


@pytest.mark.parametrize("h", [-0.02, -0.04])
def test_position_and_compliance_never_touch_when_late(h):
    for controller in (PositionController(), ComplianceController()):
        batch = simulate_landings(controller, SCENARIO, h=h)
        assert np.isnan(batch.touchdown_time[0])
        assert batch.final_position_error[0] > 0.01


def test_compliance_leaves_the_static_force_error():
    kc = DEFAULT_GAINS.kc
    batch = simulate_landings(ComplianceController(kc=kc), SCENARIO, h=0.02)
    assert batch.final_force[0] == pytest.approx(_static_force(0.02, kc), abs=0.05)
    assert batch.final_force_error[0] > 10.0


# -------------------------------------------------------------------- the simulator


@pytest.mark.parametrize("h", [0.04, -0.04])
def test_vectorised_simulator_matches_solve_ivp(h):
    """Two independent integrations of the same sampled loop agree."""
    scenario = LandingScenario(h=h, duration=2.0)
    ref = simulate_landing_ivp(PIController(), scenario, FOOT, DEFAULT_GROUND)
    batch = simulate_landings(PIController(), scenario, record=True)
    tr = batch.trace
    idx = np.searchsorted(tr.t, ref.t - 1e-12)
    np.testing.assert_allclose(tr.sole[idx, 0], ref.sole, atol=5e-5)
    np.testing.assert_allclose(tr.spring_force[idx, 0], ref.spring_force, atol=0.2)
    assert batch.peak_ground_force[0] == pytest.approx(ref.peak_ground_force, rel=0.01)


def test_a_batch_equals_its_members():
    h = np.array([0.03, -0.01])
    kg = np.array([2e4, 1e6])
    cg = np.array([50.0, 10.0])
    batch = simulate_landings(PIController(), SCENARIO, ground_stiffness=kg, ground_damping=cg, h=h)
    for i in range(2):
        one = simulate_landings(
            PIController(), SCENARIO, ground_stiffness=kg[i], ground_damping=cg[i], h=h[i]
        )
        assert batch.metrics(i) == pytest.approx(one.metrics())


def test_noise_is_seeded():
    noisy = LandingScenario(noise_std=1.0, seed=3)
    a = simulate_landings(PIController(), noisy)
    b = simulate_landings(PIController(), noisy)
    c = simulate_landings(PIController(), LandingScenario(noise_std=1.0, seed=4))
    assert a.metrics() == b.metrics()
    assert a.final_force[0] != c.final_force[0]
    # 1 N of white noise at 1 kHz, filtered at 100 rad/s, still lands on the ground.
    assert a.final_position_error[0] < 1e-3 and a.final_force_error[0] < 1.0


def test_delay_of_one_period_still_lands():
    batch = simulate_landings(PIController(), LandingScenario(delay_periods=1), h=np.array(PAPER_H))
    assert np.all(batch.final_force_error < 0.2)
    assert np.all(batch.final_position_error < 0.5e-3)


def test_mismatched_period_is_an_error():
    with pytest.raises(PcfsError, match="period"):
        simulate_landings(PIController(period=0.005), SCENARIO)


def test_low_pass_filter_step_response():
    """Exact discretisation: the step response is 1 - exp(-w_c t) at every sample."""
    from pcfs.landing import LowPassFilter

    f = LowPassFilter(cutoff=100.0, dt=2.5e-4, initial=0.0)
    out = [float(f.update(1.0)) for _ in range(400)]
    t = 2.5e-4 * np.arange(1, 401)
    np.testing.assert_allclose(out, 1.0 - np.exp(-100.0 * t), rtol=1e-12)
