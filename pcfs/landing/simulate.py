"""Vectorised simulation of the sampled landing loop.

The plant (sole, foot spring, unilateral ground, analog force filter) is piecewise
linear, so each plant step is integrated *exactly* by the matrix exponential of the
mode it starts in (free flight or contact). The step is at most ``plant_step``
(0.1 ms by default) and divides the control period. The controller runs every ``T``
with a zero-order hold on ``x2`` and an optional delay of whole periods; it reads the
filtered force, into which seeded white sensor noise (held at ``sensor_rate``) is fed.

Many landings (grounds, deviations ``h``) run at once as one NumPy batch.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from pcfs.errors import PcfsError
from pcfs.landing.controllers import LandingController
from pcfs.landing.model import DEFAULT_GROUND, FootParams
from pcfs.landing.scenario import LandingScenario

__all__ = ["LandingBatch", "LandingTrace", "plant_transition", "simulate_landings"]

# Augmented plant state: [x1, v1, F_filtered, x2, noise, 1]; the last three are held.
_N_STATE = 3
_N_AUG = 6


def _plant_matrix(
    foot: FootParams, stiffness: NDArray, damping: NDArray, cutoff: float
) -> NDArray[np.float64]:
    """Continuous-time matrix of the augmented plant, batched over grounds ``(B, 6, 6)``.

    ``stiffness = damping = 0`` gives free flight. The ground level is ``z = 0``.
    """
    m, kf, l2 = foot.mass, foot.spring_stiffness, foot.spring_length
    batch = np.broadcast(stiffness, damping).shape
    a = np.zeros(batch + (_N_AUG, _N_AUG))
    a[..., 0, 1] = 1.0
    a[..., 1, 0] = -(kf + stiffness) / m
    a[..., 1, 1] = -damping / m
    a[..., 1, 3] = kf / m
    a[..., 1, 5] = -(kf * l2) / m - foot.gravity
    a[..., 2, 0] = cutoff * kf
    a[..., 2, 2] = -cutoff
    a[..., 2, 3] = -cutoff * kf
    a[..., 2, 4] = cutoff
    a[..., 2, 5] = cutoff * kf * l2
    return a


def plant_transition(
    foot: FootParams, stiffness: ArrayLike, damping: ArrayLike, cutoff: float, dt: float
) -> NDArray[np.float64]:
    """Exact transition ``exp(A dt)`` of the augmented plant in one contact mode.

    Args:
        foot: Foot parameters.
        stiffness: Ground stiffness K_g [N/m] (0 for free flight), any shape ``S``.
        damping: Ground damping C_g [N s/m], broadcastable with ``stiffness``.
        cutoff: Force filter cut-off [rad/s].
        dt: Step [s].

    Returns:
        Array of shape ``S + (6, 6)`` acting on ``[x1, v1, F_f, x2, noise, 1]``.
    """
    a = _plant_matrix(foot, np.asarray(stiffness, float), np.asarray(damping, float), cutoff)
    return scipy.linalg.expm(a * dt)


@dataclass
class LandingTrace:
    """Time series of a batch of landings, each array ``(n_samples, B)``; SI units."""

    t: NDArray  # time [s], shape (n_samples,)
    sole: NDArray  # x1: sole height [m]
    spring_top: NDArray  # x2: applied spring-top position [m]
    spring_top_ref: NDArray  # x2r [m]
    spring_force: NDArray  # F: true spring force [N]
    measured_force: NDArray  # filtered (and noisy) force the controller reads [N]
    ground_force: NDArray  # ground reaction [N]
    force_ref: NDArray  # F_r [N], shape (n_samples,)


@dataclass
class LandingBatch:
    """Outcome of a batch of landings (arrays of shape ``(B,)``), SI units.

    ``nan`` marks a quantity that does not exist (no touchdown, never settled).
    """

    stiffness: NDArray  # K_g [N/m]
    damping: NDArray  # C_g [N s/m]
    h: NDArray  # actual minus predicted ground [m]
    touchdown_time: NDArray  # first contact [s]
    peak_ground_force: NDArray  # max ground reaction over the run [N]
    force_10ms_after_touchdown: NDArray  # spring force 10 ms after first contact [N]
    final_position_error: NDArray  # |x1(end) - static contact height| [m]
    final_force_error: NDArray  # |F(end) - F_r(end)| [N]
    final_sole: NDArray  # x1(end) [m]
    final_spring_top: NDArray  # x2(end) [m]
    final_force: NDArray  # F(end) [N]
    final_ground_force: NDArray  # ground reaction at the end [N]
    settling_time: NDArray  # time after touchdown to stay within the force band [s]
    stable: NDArray  # finite, and the force swing does not grow at the end [bool]
    converged: NDArray  # force and sole constant over the final window [bool]
    trace: LandingTrace | None = field(default=None, repr=False)

    def __len__(self) -> int:
        return len(self.touchdown_time)

    def metrics(self, index: int = 0) -> dict[str, float | bool | None]:
        """The figures of one landing as a JSON-ready dict (``None`` for ``nan``)."""

        def value(array: NDArray) -> float | None:
            x = float(array[index])
            return None if not np.isfinite(x) else x

        return {
            "touchdown_time_s": value(self.touchdown_time),
            "peak_force_N": value(self.peak_ground_force),
            "force_10ms_after_touchdown_N": value(self.force_10ms_after_touchdown),
            "final_position_error_m": value(self.final_position_error),
            "final_force_error_N": value(self.final_force_error),
            "final_ground_force_N": value(self.final_ground_force),
            "settling_time_s": value(self.settling_time),
            "stable": bool(self.stable[index]),
            "converged": bool(self.converged[index]),
        }


def simulate_landings(
    controller: LandingController,
    scenario: LandingScenario = LandingScenario(),
    foot: FootParams = FootParams(),
    ground_stiffness: ArrayLike = DEFAULT_GROUND.stiffness,
    ground_damping: ArrayLike = DEFAULT_GROUND.damping,
    h: ArrayLike | None = None,
    record: bool = False,
) -> LandingBatch:
    """Simulate a batch of landings with one controller law.

    ``ground_stiffness``, ``ground_damping`` and ``h`` broadcast to one batch of
    landings. The controller is reset for the batch and must be elementwise
    (all :mod:`pcfs.landing.controllers` are).

    Args:
        controller: Landing controller; its period must equal ``scenario.period``.
        scenario: Protocol, sampling and sensing.
        foot: Foot parameters.
        ground_stiffness: K_g [N/m].
        ground_damping: C_g [N s/m].
        h: Actual minus predicted ground [m]; defaults to ``scenario.h``.
        record: Keep the time series (every plant step) in :attr:`LandingBatch.trace`.

    Returns:
        The batch's metrics (and traces if ``record``).
    """
    if not np.isclose(controller.period, scenario.period):
        raise PcfsError(
            f"controller period {controller.period} s differs from scenario period "
            f"{scenario.period} s"
        )
    h = scenario.h if h is None else h
    kg, cg, hh = np.broadcast_arrays(
        np.asarray(ground_stiffness, float),
        np.asarray(ground_damping, float),
        np.asarray(h, float),
    )
    kg, cg, hh = kg.ravel().copy(), cg.ravel().copy(), hh.ravel().copy()
    if np.any(kg <= 0) or np.any(cg < 0) or not np.all(np.isfinite(np.r_[kg, cg, hh])):
        raise PcfsError("ground stiffness must be > 0 and damping >= 0, all finite")
    batch = kg.size

    period = scenario.period
    n_sub = int(np.ceil(period / scenario.plant_step - 1e-9))
    dt = period / n_sub
    n_periods = int(round(scenario.duration / period))
    sensor_every = max(1, int(round(1.0 / (scenario.sensor_rate * dt))))

    uniform_ground = np.all(kg == kg[0]) and np.all(cg == cg[0])
    phi_free = plant_transition(foot, 0.0, 0.0, scenario.filter_cutoff, dt)[None]
    if uniform_ground:
        phi_contact = plant_transition(foot, kg[0], cg[0], scenario.filter_cutoff, dt)[None]
    else:
        phi_contact = plant_transition(foot, kg, cg, scenario.filter_cutoff, dt)
    a_free, b_free = phi_free[:, :_N_STATE, :_N_STATE], phi_free[:, :_N_STATE, _N_STATE:]
    a_cont, b_cont = phi_contact[:, :_N_STATE, :_N_STATE], phi_contact[:, :_N_STATE, _N_STATE:]

    kf, l2 = foot.spring_stiffness, foot.spring_length
    # Initial state: the sole hangs at rest from its spring, the filter has settled.
    x2_0 = scenario.spring_top_ref(0.0, foot, hh)
    state = np.empty((batch, _N_STATE))
    state[:, 0] = x2_0 - l2 - foot.weight / kf
    state[:, 1] = 0.0
    state[:, 2] = -foot.weight
    noise = np.zeros(batch)
    rng = np.random.default_rng(scenario.seed)

    controller.reset((batch,))
    pending: deque[NDArray] = deque([x2_0.copy()] * scenario.delay_periods)
    t_control = scenario.control_start_time

    nan = np.full(batch, np.nan)
    touchdown, force_10ms = nan.copy(), nan.copy()
    peak = np.zeros(batch)
    last_outside = nan.copy()
    window_start = scenario.duration - scenario.final_window
    previous_start = window_start - scenario.final_window
    f_min, f_max = np.full(batch, np.inf), np.full(batch, -np.inf)
    x_min, x_max = f_min.copy(), f_max.copy()
    f_min_prev, f_max_prev = f_min.copy(), f_max.copy()

    if record:
        n_samples = n_periods * n_sub + 1
        rec = {k: np.empty((n_samples, batch)) for k in ("x1", "x2", "x2r", "f", "fm", "g")}
        rec_t = np.arange(n_samples) * dt

    x2 = x2_0
    step = 0
    for k in range(n_periods):
        t_k = k * period
        x2r_k = scenario.spring_top_ref(t_k, foot, hh)
        fr_k = float(scenario.force_ref(t_k))
        if t_k >= t_control - 1e-12:
            command = controller.command(state[:, 2], fr_k, x2r_k)
        else:
            command = x2r_k
        if scenario.delay_periods:
            pending.append(np.asarray(command, float))
            x2 = pending.popleft()
        else:
            x2 = np.asarray(command, float)
        x2 = np.broadcast_to(x2, (batch,))

        # Control-instant bookkeeping on the true spring force.
        f_true = kf * (l2 - x2 + state[:, 0])
        touched = np.isfinite(touchdown)
        outside = touched & ((np.abs(f_true - fr_k) > scenario.settle_band) | (state[:, 0] >= 0.0))
        last_outside = np.where(outside, t_k, last_outside)
        if previous_start - 1e-12 <= t_k < window_start - 1e-12:
            f_min_prev, f_max_prev = np.minimum(f_min_prev, f_true), np.maximum(f_max_prev, f_true)
        elif t_k >= window_start - 1e-12:
            f_min, f_max = np.minimum(f_min, f_true), np.maximum(f_max, f_true)
            x_min, x_max = np.minimum(x_min, state[:, 0]), np.maximum(x_max, state[:, 0])

        held = np.stack([x2, noise, np.ones(batch)], axis=1)
        off_free = np.einsum("bij,bj->bi", b_free, held)
        off_cont = np.einsum("bij,bj->bi", b_cont, held)
        for j in range(n_sub):
            t = t_k + j * dt
            if scenario.noise_std > 0.0 and step % sensor_every == 0:
                noise = scenario.noise_std * rng.standard_normal(batch)
                held[:, 1] = noise
                off_free = np.einsum("bij,bj->bi", b_free, held)
                off_cont = np.einsum("bij,bj->bi", b_cont, held)
            x1, v1 = state[:, 0], state[:, 1]
            push = -kg * x1 - cg * v1
            contact = (x1 < 0.0) & (push > 0.0)
            g = np.where(contact, push, 0.0)
            np.maximum(peak, g, out=peak)
            new_td = contact & np.isnan(touchdown)
            if new_td.any():
                touchdown[new_td] = t
            due = np.isnan(force_10ms) & (t >= touchdown + 0.010 - 1e-9)
            if due.any():
                force_10ms[due] = kf * (l2 - x2[due] + x1[due])
            if record:
                rec["x1"][step], rec["x2"][step], rec["g"][step] = x1, x2, g
                rec["f"][step] = kf * (l2 - x2 + x1)
                rec["fm"][step] = state[:, 2]
                rec["x2r"][step] = scenario.spring_top_ref(t, foot, hh)
            free_next = np.einsum("bij,bj->bi", a_free, state) + off_free
            cont_next = np.einsum("bij,bj->bi", a_cont, state) + off_cont
            state = np.where(contact[:, None], cont_next, free_next)
            step += 1

    t_end = n_periods * period
    x1_end = state[:, 0]
    f_end = kf * (l2 - x2 + x1_end)
    g_end = np.where(x1_end < 0.0, np.maximum(-kg * x1_end - cg * state[:, 1], 0.0), 0.0)
    fr_end = float(scenario.force_ref(t_end))
    x1_static = scenario.static_contact_height(foot, kg)
    finite = np.all(np.isfinite(state), axis=1)
    converged = finite & (f_max - f_min <= 2.0 * scenario.settle_band) & (x_max - x_min <= 1.0e-3)
    # Not growing: the force swing of the last window is no larger than the one before.
    swing, swing_before = f_max - f_min, f_max_prev - f_min_prev
    bounded = finite & (converged | (swing <= 1.1 * swing_before + 0.1))
    settled = np.isfinite(touchdown) & ~(last_outside >= window_start)
    settling = np.where(
        settled,
        np.where(np.isnan(last_outside), 0.0, last_outside + period - touchdown),
        np.nan,
    )
    trace = None
    if record:
        for key in rec:
            rec[key][-1] = rec[key][-2]
        rec["x1"][-1] = x1_end
        trace = LandingTrace(
            t=rec_t,
            sole=rec["x1"],
            spring_top=rec["x2"],
            spring_top_ref=rec["x2r"],
            spring_force=rec["f"],
            measured_force=rec["fm"],
            ground_force=rec["g"],
            force_ref=scenario.force_ref(rec_t),
        )
    return LandingBatch(
        stiffness=kg,
        damping=cg,
        h=hh,
        touchdown_time=touchdown,
        peak_ground_force=peak,
        force_10ms_after_touchdown=force_10ms,
        final_position_error=np.abs(x1_end - x1_static),
        final_force_error=np.abs(f_end - fr_end),
        final_sole=x1_end,
        final_spring_top=x2.copy(),
        final_force=f_end,
        final_ground_force=g_end,
        settling_time=settling,
        stable=bounded,
        converged=converged,
        trace=trace,
    )
