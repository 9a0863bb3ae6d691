"""Tests of pcfs.stability against hand-typed coefficients and independent computations.

The reference polynomials are those of the continuous landing loop of the PCFS
landing-control paper (International Journal of Advanced Robotic Systems,
doi:10.5772/7238), typed by hand as listed in the docstring of :mod:`pcfs.stability`.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st

from pcfs.landing import (
    FootParams,
    GroundParams,
    LandingGains,
    LandingScenario,
    PIDController,
    simulate_landings,
)
from pcfs.landing.reference import simulate_continuous_loop
from pcfs.stability import (
    GroundGrid,
    analyze,
    continuous_poles,
    find_destabilising_ground,
    hurwitz_stable,
    lienard_chipart_cubic,
    max_real_pole,
    pi_polynomial,
    pid_polynomial,
    sampled_closed_loop,
    sampled_poles_from_transfer_function,
    sampled_spectral_radius,
    symbolic_final_values,
    symbolic_polynomials,
)

FOOT = FootParams()
GAINS = LandingGains()
PI_GAINS = LandingGains(kd=0.0)

log_kg = st.floats(2.0, 8.0).map(lambda x: 10.0**x)
log_cg = st.floats(-1.0, 5.0).map(lambda x: 10.0**x)
log_kp = st.floats(-7.0, -3.0).map(lambda x: 10.0**x)
log_ki = st.floats(-5.0, -1.0).map(lambda x: 10.0**x)

S, M, KF, KG, CG, KP, KI, KD = sp.symbols("s m K_f K_g C_g K_P K_I K_D", positive=True)


def _typed_pi():
    """The PI loop's a0..a3, typed by hand (pcfs.stability docstring)."""
    p = 1 + KP * KF
    return [M * p, CG * p + M * KI * KF, KG * p + KF + CG * KI * KF, KG * KI * KF]


def _typed_pid():
    """The PID loop's b0..b4, typed by hand (pcfs.stability docstring)."""
    p = 1 + KP * KF
    return [
        KD * KF * M,
        CG * KD * KF + M * p,
        CG * p + KD * KF * KG + KI * KF * M,
        CG * KI * KF + KG * p + KF,
        KF * KG * KI,
    ]


def _symbols_of(expr):
    return {str(x): x for x in expr.free_symbols}


def _as_test_symbols(expr):
    names = _symbols_of(expr)
    return expr.subs(
        {
            names[k]: v
            for k, v in {
                "s": S,
                "m": M,
                "K_f": KF,
                "K_g": KG,
                "C_g": CG,
                "K_P": KP,
                "K_I": KI,
                "K_D": KD,
            }.items()
            if k in names
        }
    )


@pytest.mark.parametrize("name, typed", [("pi", _typed_pi), ("pid", _typed_pid)])
def test_derived_polynomials_match_the_typed_ones(name, typed):
    derived = sp.Poly(_as_test_symbols(symbolic_polynomials()[name]), S)
    coefficients = typed()
    expected = sp.Poly(
        sum(c * S ** (len(coefficients) - 1 - i) for i, c in enumerate(coefficients)), S
    )
    # Same polynomial up to a constant factor: compare after normalising the leading term.
    ratio = sp.simplify(derived.LC() / expected.LC())
    assert sp.expand(derived.as_expr() - ratio * expected.as_expr()) == 0


def test_hurwitz_minor_matches_the_typed_one():
    a0, a1, a2, a3 = _typed_pi()
    p = 1 + KP * KF
    expected = (
        CG * KG * p**2 + CG * KF * p + CG**2 * KI * KF * p + M * KI * KF**2 + M * CG * KI**2 * KF**2
    )
    assert sp.expand(a1 * a2 - a0 * a3 - expected) == 0


def test_transfer_function_matches_the_typed_one():
    transfer = _as_test_symbols(symbolic_polynomials()["pi_transfer"])
    a = _typed_pi()
    expected = KG * ((1 + KP * KF) * S + KI * KF) / (a[0] * S**3 + a[1] * S**2 + a[2] * S + a[3])
    assert sp.simplify(transfer - expected) == 0


def test_final_values_for_a_constant_h():
    """By the final-value theorem on the PI loop: Δx1 -> h, Δx2 -> h, ΔF -> 0."""
    assert symbolic_final_values() == {"dx1": 1, "dx2": 1, "dF": 0}


@given(kg=log_kg, cg=log_cg)
def test_numeric_polynomials_equal_the_symbolic_ones(kg, cg):
    values = {
        M: FOOT.mass,
        KF: FOOT.spring_stiffness,
        KG: kg,
        CG: cg,
        KP: GAINS.kp,
        KI: GAINS.ki,
        KD: GAINS.kd,
    }
    np.testing.assert_allclose(
        pi_polynomial(FOOT, GAINS, kg, cg), [float(c.subs(values)) for c in _typed_pi()], rtol=1e-12
    )
    np.testing.assert_allclose(
        pid_polynomial(FOOT, GAINS, kg, cg),
        [float(c.subs(values)) for c in _typed_pid()],
        rtol=1e-12,
    )


@given(kg=log_kg, cg=log_cg, kp=log_kp, ki=log_ki, kd=st.sampled_from([0.0, 1e-7, 1e-6, 1e-5]))
def test_roots_equal_state_space_eigenvalues(kg, cg, kp, ki, kd):
    """Two independent pole computations: polynomial roots vs. eigenvalues of the state
    matrix built from the equations of motion."""
    gains = LandingGains(kp=kp, ki=ki, kd=kd)
    roots = np.sort_complex(continuous_poles(FOOT, gains, kg, cg, "roots"))
    eig = np.sort_complex(continuous_poles(FOOT, gains, kg, cg, "eig"))
    scale = np.abs(eig).max()
    np.testing.assert_allclose(roots, eig, rtol=1e-6, atol=1e-7 * scale)


@given(kg=log_kg, cg=log_cg, kp=st.one_of(st.just(0.0), log_kp), ki=log_ki)
def test_pi_is_stable_on_any_ground(kg, cg, kp, ki):
    gains = LandingGains(kp=kp, ki=ki, kd=0.0)
    assert hurwitz_stable(pi_polynomial(FOOT, gains, kg, cg))
    assert lienard_chipart_cubic(pi_polynomial(FOOT, gains, kg, cg))
    assert max_real_pole(FOOT, gains, kg, cg) < 0.0


def test_hurwitz_on_known_polynomials():
    assert hurwitz_stable(np.poly([-1, -2, -3]).real)
    assert not hurwitz_stable([1, 1, 1, 10])  # a1 a2 - a0 a3 = 1 - 10 < 0
    assert hurwitz_stable(np.poly([-1, -2, -1 + 3j, -1 - 3j]).real)
    assert not hurwitz_stable(np.poly([-1, -2, 0.1 + 3j, 0.1 - 3j]).real)
    assert not hurwitz_stable([1, 2, -1])


def test_pid_counterexample_exists_and_is_unstable():
    ce = find_destabilising_ground(FOOT, GAINS)
    assert ce is not None and ce.max_real_pole > 0.0
    # Recomputed independently from the polynomial's roots and the Hurwitz test.
    roots = np.roots(pid_polynomial(FOOT, GAINS, ce.stiffness, ce.damping))
    assert roots.real.max() == pytest.approx(ce.max_real_pole, rel=1e-6)
    assert not hurwitz_stable(pid_polynomial(FOOT, GAINS, ce.stiffness, ce.damping))
    # By hand: with C_g -> 0, b1 b2 - b0 b3 -> m K_f (m K_I (1 + K_P K_f) - K_D K_f) < 0 here,
    # so the search must reach the low-damping edge.
    assert ce.damping < 1.0


def test_pid_counterexample_destabilises_the_simulated_loop():
    """Simulate the continuous PID loop on the returned ground: the force error grows from a
    0.1 mm perturbation until the foot bounces; the PI loop on the same ground recovers."""
    ce = find_destabilising_ground(FOOT, GAINS)
    ground = GroundParams(ce.stiffness, ce.damping)
    pid = simulate_continuous_loop(FOOT, GAINS, ground, duration=2.0)
    start = np.abs(pid.force_error[pid.t < 0.05]).max()
    assert np.abs(pid.force_error[pid.t > 1.5]).max() > 100 * start
    pi = simulate_continuous_loop(FOOT, PI_GAINS, ground, duration=2.0)
    assert np.abs(pi.force_error[pi.t > 1.5]).max() < 0.05 * np.abs(pi.force_error).max()
    assert not pi.lost_contact


def test_no_counterexample_for_the_pi_loop():
    assert find_destabilising_ground(FOOT, PI_GAINS) is None


@pytest.mark.parametrize("kg, cg", [(5e4, 100.0), (1e8, 0.1), (1e2, 1e5), (1e6, 10.0), (3e3, 0.5)])
@pytest.mark.parametrize("delay", [0, 1, 3])
@pytest.mark.parametrize("kd", [0.0, 1e-6])
def test_sampled_poles_two_ways(kg, cg, delay, kd):
    """State-space closed loop vs. roots of the ZOH-discretised transfer functions."""
    gains = LandingGains(kd=kd)
    eig = np.linalg.eigvals(sampled_closed_loop(FOOT, gains, kg, cg, delay=delay))
    roots = sampled_poles_from_transfer_function(FOOT, gains, kg, cg, delay=delay)
    assert np.abs(eig).max() == pytest.approx(np.abs(roots).max(), rel=1e-8)
    big_eig = np.sort_complex(eig[np.abs(eig) > 1e-3])
    big_roots = np.sort_complex(roots[np.abs(roots) > 1e-3])
    np.testing.assert_allclose(big_eig, big_roots, atol=1e-6)


def test_sampled_analysis_predicts_the_simulation():
    """Where the sampled analysis says unstable (loop gain K_f (K_P + K_I T) >> 1 on stiff
    ground) the simulated landing does not converge; at the default gains it does."""
    hot = LandingGains(kp=2e-4, ki=0.15, kd=0.0)
    assert sampled_spectral_radius(FOOT, hot, 5e4, 100.0) > 1.0
    controller = PIDController(kp=hot.kp, ki=hot.ki, kd=0.0)
    assert not simulate_landings(controller, LandingScenario()).converged[0]
    assert sampled_spectral_radius(FOOT, PI_GAINS, 5e4, 100.0) < 1.0


def test_analyze_default_gains():
    report = analyze()
    result = report.as_dict()
    assert result["grid"]["shape"] == [50, 50]
    assert result["pi_robust"] is True
    assert result["pi_worst_real_pole"] < 0.0
    assert result["pid_counterexample"] is not None
    assert result["sampled_stable_fraction"] == 1.0
    assert result["sampled_max_spectral_radius"] < 1.0
    # Delay degrades the sampled loop: the same gains lose grounds with a 2-period delay.
    delayed = analyze(delay=2).as_dict()
    assert delayed["sampled_stable_fraction"] < 1.0


def test_grid_validation():
    with pytest.raises(ValueError, match="n_stiffness"):
        GroundGrid.log(0, 10)
