"""Straightforward per-landing simulations with ``scipy.integrate.solve_ivp``.

These are deliberately simple and independent of the vectorised matrix-exponential
simulator in :mod:`pcfs.landing.simulate`: they serve as its cross-check in the tests and
as the baseline of ``benchmarks/bench_landing_sweep.py``.

* :func:`simulate_landing_ivp` — the same sampled loop (controller every ``T``, ZOH,
  force filter, unilateral ground), one ``solve_ivp`` call per control period.
* :func:`simulate_continuous_loop` — the *continuous* PI/PID loop of the paper's analysis
  (no sampling, no filter), on a unilateral ground, started near its equilibrium.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from pcfs.errors import PcfsError
from pcfs.landing.controllers import LandingController, LandingGains
from pcfs.landing.model import FootParams, GroundParams
from pcfs.landing.scenario import LandingScenario

__all__ = ["ContinuousRun", "IvpLanding", "simulate_continuous_loop", "simulate_landing_ivp"]


@dataclass
class IvpLanding:
    """Result of :func:`simulate_landing_ivp`, sampled at the control instants."""

    t: NDArray  # control instants [s]
    sole: NDArray  # x1 [m]
    spring_top: NDArray  # applied x2 [m]
    spring_force: NDArray  # F [N]
    peak_ground_force: float  # max ground reaction over the solver's steps [N]


def simulate_landing_ivp(
    controller: LandingController,
    scenario: LandingScenario,
    foot: FootParams,
    ground: GroundParams,
) -> IvpLanding:
    """Simulate one sampled landing, one ``solve_ivp`` (LSODA) call per control period."""
    if scenario.noise_std or scenario.delay_periods:
        raise PcfsError("the solve_ivp reference supports neither noise nor delay")
    m, kf, l2, g = foot.mass, foot.spring_stiffness, foot.spring_length, foot.gravity
    kg, cg, zg = ground.stiffness, ground.damping, ground.height
    wc = scenario.filter_cutoff

    def rhs(_t: float, y: NDArray, x2: float) -> NDArray:
        x1, v1, ff = y
        f = kf * (l2 - (x2 - x1))
        push = kg * (zg - x1) - cg * v1
        contact = push if (x1 < zg and push > 0.0) else 0.0
        return np.array([v1, (contact - f) / m - g, wc * (f - ff)])

    x2 = float(scenario.spring_top_ref(0.0, foot))
    y = np.array([x2 - l2 - foot.weight / kf, 0.0, -foot.weight])
    controller.reset(())
    n_periods = int(round(scenario.duration / scenario.period))
    t_all, x1_all, x2_all, f_all = [], [], [], []
    peak = 0.0
    for k in range(n_periods):
        t_k = k * scenario.period
        x2r = float(scenario.spring_top_ref(t_k, foot))
        if t_k >= scenario.control_start_time - 1e-12:
            x2 = float(controller.command(y[2], float(scenario.force_ref(t_k)), x2r))
        else:
            x2 = x2r
        t_all.append(t_k)
        x1_all.append(y[0])
        x2_all.append(x2)
        f_all.append(kf * (l2 - (x2 - y[0])))
        sol = solve_ivp(
            rhs,
            (t_k, t_k + scenario.period),
            y,
            method="LSODA",
            args=(x2,),
            max_step=scenario.plant_step,
            rtol=1e-8,
            atol=1e-10,
        )
        x1s, v1s = sol.y[0], sol.y[1]
        push = kg * (zg - x1s) - cg * v1s
        peak = max(peak, float(np.max(np.where(x1s < zg, np.maximum(push, 0.0), 0.0))))
        y = sol.y[:, -1]
    return IvpLanding(np.array(t_all), np.array(x1_all), np.array(x2_all), np.array(f_all), peak)


@dataclass
class ContinuousRun:
    """Result of :func:`simulate_continuous_loop`."""

    t: NDArray  # time [s]
    sole: NDArray  # x1 [m]
    force_error: NDArray  # F - F_r [N]
    lost_contact: bool  # the sole left the ground at some point


def simulate_continuous_loop(
    foot: FootParams,
    gains: LandingGains,
    ground: GroundParams,
    force_ref: float = 20.0,
    perturbation: float = 1.0e-4,
    duration: float = 3.0,
) -> ContinuousRun:
    """Simulate the continuous PI/PID landing loop from its equilibrium on ``ground``.

    The controller is the continuous law of the analysis,
    ``x2 = x2r + K_P e + K_I ∫e + K_D ė`` with ``e = F - F_r`` (no sampling, no filter),
    and ``x2r`` is constant (the end of the landing). The sole starts at its static
    contact height plus ``perturbation`` [m]. With ``K_D > 0`` the derivative makes the
    force a state: ``ė = (K_f (l2 - x2r - K_P e - K_I q + x1) - F) / (K_f K_D)``.
    """
    m, kf, l2, g = foot.mass, foot.spring_stiffness, foot.spring_length, foot.gravity
    kg, cg, zg = ground.stiffness, ground.damping, ground.height
    kp, ki, kd = gains.kp, gains.ki, gains.kd
    x1_eq = zg - (force_ref + foot.weight) / kg
    x2r = x1_eq + l2 - force_ref / kf  # the equilibrium command with zero integral

    def ground_push(x1: float, v1: float) -> float:
        push = kg * (zg - x1) - cg * v1
        return push if (x1 < zg and push > 0.0) else 0.0

    if kd == 0.0:

        def error(x1: float, q: float) -> float:
            # e = K_f (l2 - x2r - K_P e - K_I q + x1) - F_r, solved for e
            return (kf * (l2 - x2r - ki * q + x1) - force_ref) / (1.0 + kp * kf)

        def rhs(_t: float, y: NDArray) -> NDArray:
            x1, v1, q = y
            e = error(x1, q)
            return np.array([v1, (ground_push(x1, v1) - (e + force_ref)) / m - g, e])

        y0 = np.array([x1_eq + perturbation, 0.0, 0.0])
    else:

        def rhs(_t: float, y: NDArray) -> NDArray:
            x1, v1, e, q = y
            f = e + force_ref
            de = (kf * (l2 - x2r - kp * e - ki * q + x1) - f) / (kf * kd)
            return np.array([v1, (ground_push(x1, v1) - f) / m - g, de, e])

        y0 = np.array([x1_eq + perturbation, 0.0, 0.0, 0.0])
    sol = solve_ivp(
        rhs,
        (0.0, duration),
        y0,
        method="LSODA",
        max_step=1e-3,
        rtol=1e-8,
        atol=1e-12,
        dense_output=False,
    )
    x1 = sol.y[0]
    e = (
        sol.y[2]
        if kd != 0.0
        else np.array([error(a, b) for a, b in zip(x1, sol.y[2], strict=True)])
    )
    return ContinuousRun(sol.t, x1, e, bool(np.any(x1 >= zg)))
