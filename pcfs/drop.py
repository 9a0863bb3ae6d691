"""Drop tests of the MuJoCo PCFS feet under the landing controllers of :mod:`pcfs.landing`.

The spring top follows the controller's command (zero-order hold, every ``T``); the
controller reads the simulated spring-force sensor through the 100 rad/s filter, run at
the physics rate. The protocol, references and metrics are those of the 1-DOF model
(:class:`pcfs.landing.LandingScenario`), so the two can be laid side by side. MuJoCo's own
contact forces are used only to score (peak force, touchdown, ZMP error).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from pcfs.errors import PcfsError
from pcfs.landing import FootParams, LandingController, LandingScenario, LowPassFilter
from pcfs.mujoco_foot import DropRig, FootModelParams, RigGround
from pcfs.zmp import center_of_pressure, contact_loads

__all__ = ["DropResult", "DropTrace", "landing_foot", "run_drop"]

#: Smallest load at which a centre of pressure is scored [N].
ZMP_MIN_LOAD = 5.0
#: Length of the landing over which the ZMP error is scored, from touchdown [s].
ZMP_WINDOW = 1.0
#: A flight after touchdown longer than this counts as bouncing off (a control period) [s].
BOUNCE_FLIGHT = 0.010


def _longest_run(flags: NDArray, mask: NDArray) -> int:
    """Length of the longest run of ``flags & mask``."""
    best = current = 0
    for flag in flags & mask:
        current = current + 1 if flag else 0
        best = max(best, current)
    return best


def landing_foot(params: FootModelParams) -> FootParams:
    """The 1-DOF foot with the MuJoCo foot's mass and spring (for the references)."""
    return FootParams(
        mass=params.sole_mass,
        spring_stiffness=params.spring_stiffness,
        spring_length=params.spring_length,
    )


@dataclass
class DropTrace:
    """Time series of a drop test, one sample per physics step (SI units)."""

    t: NDArray  # [s]
    sole: NDArray  # sole origin height x1 [m]
    spring_top: NDArray  # x2 [m]
    spring_top_ref: NDArray  # x2r [m]
    spring_force: NDArray  # F [N]
    measured_force: NDArray  # filtered F fed to the controller [N]
    ground_force: NDArray  # total vertical ground reaction (MuJoCo) [N]
    force_ref: NDArray  # F_r [N]
    cop_estimate: NDArray  # CoP from the springs, xy [m] (nan when unloaded)
    cop_true: NDArray  # CoP from MuJoCo's contact forces, xy [m] (nan when unloaded)
    period_time: NDArray  # end of each control period [s]
    period_cop_estimate: NDArray  # CoP of the period's spring loads, xy [m]
    period_cop_true: NDArray  # CoP of the period's contact forces, xy [m]


@dataclass
class DropResult:
    """Figures of one drop test; ``None`` where a figure does not exist."""

    kind: str
    touchdown_time_s: float | None
    peak_force_N: float
    force_10ms_after_touchdown_N: float | None
    final_position_error_m: float
    final_force_error_N: float
    final_ground_force_N: float
    settling_time_s: float | None
    zmp_error_rms_m: float | None  # control-rate CoPs over the landing
    zmp_error_rms_raw_m: float | None  # per physics step over the landing
    longest_flight_after_touchdown_s: float | None
    zmp_error_static_m: float | None
    contacts_loaded: list[bool]
    lost_contact_after_touchdown: bool
    stable: bool
    converged: bool
    warnings: dict[str, int]
    trace: DropTrace | None = field(default=None, repr=False)

    def metrics(self) -> dict[str, object]:
        """JSON-ready figures (the keys of ``pcfs drop --json``)."""
        return {
            "foot": self.kind,
            "touchdown_time_s": self.touchdown_time_s,
            "peak_force_N": self.peak_force_N,
            "force_10ms_after_touchdown_N": self.force_10ms_after_touchdown_N,
            "final_position_error_m": self.final_position_error_m,
            "final_force_error_N": self.final_force_error_N,
            "final_ground_force_N": self.final_ground_force_N,
            "settling_time_s": self.settling_time_s,
            "zmp_error_rms_m": self.zmp_error_rms_m,
            "zmp_error_rms_raw_m": self.zmp_error_rms_raw_m,
            "longest_flight_after_touchdown_s": self.longest_flight_after_touchdown_s,
            "bounced_off": bool((self.longest_flight_after_touchdown_s or 0.0) > BOUNCE_FLIGHT),
            "zmp_error_static_m": self.zmp_error_static_m,
            "contacts_loaded": self.contacts_loaded,
            "all_contacts_loaded": all(self.contacts_loaded),
            "lost_contact_after_touchdown": self.lost_contact_after_touchdown,
            "stable": self.stable,
            "converged": self.converged,
            "mujoco_warnings": self.warnings,
        }


def _finite_or_none(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def run_drop(
    controller: LandingController,
    scenario: LandingScenario = LandingScenario(),
    kind: str = "3d",
    params: FootModelParams = FootModelParams(),
    rig: RigGround = RigGround(),
    record: bool = True,
) -> DropResult:
    """Drop a MuJoCo PCFS foot onto its ground under ``controller``.

    Args:
        controller: Landing controller; period must equal ``scenario.period``.
        scenario: Protocol (``h``, references, period, filter, noise, delay).
        kind: ``"2d"``, ``"3d"`` or ``"rigid"``.
        params: Foot model parameters.
        rig: Ground of the rig (stiffness, damping, tilt, step edge).
        record: Keep the time series.
    """
    if not np.isclose(controller.period, scenario.period):
        raise PcfsError(
            f"controller period {controller.period} s differs from scenario "
            f"period {scenario.period} s"
        )
    sim = DropRig(kind, params, rig, scenario.start_height)
    foot = landing_foot(params)
    dt = sim.timestep
    n_sub = int(round(scenario.period / dt))
    if not np.isclose(n_sub * dt, scenario.period):
        raise PcfsError(
            f"control period {scenario.period} s is not a multiple of the {dt} s physics step"
        )
    n_periods = int(round(scenario.duration / scenario.period))
    sensor_every = max(1, int(round(1.0 / (scenario.sensor_rate * dt))))
    rng = np.random.default_rng(scenario.seed)
    # The predicted ground is -h below... i.e. the references of the 1-DOF scenario.
    force_filter = LowPassFilter(scenario.filter_cutoff, dt, sim.spring_force())
    controller.reset(())
    x2_0 = float(scenario.spring_top_ref(0.0, foot))
    pending: deque[float] = deque([x2_0] * scenario.delay_periods)
    preload = params.toe_mass * 9.81
    stiffness = sim.contact_stiffness()
    window_start = scenario.duration - scenario.final_window
    previous_start = window_start - scenario.final_window

    n = n_periods * n_sub
    rec = {k: np.full(n, np.nan) for k in ("t", "x1", "x2", "x2r", "f", "fm", "g", "fr")}
    cop_est = np.full((n, 2), np.nan)
    cop_true = np.full((n, 2), np.nan)
    # Control-rate CoPs: from the loads accumulated over each control period.
    period_est = np.full((n_periods, 2), np.nan)
    period_true = np.full((n_periods, 2), np.nan)
    period_time = np.full(n_periods, np.nan)
    touchdown = np.nan
    force_10ms = np.nan
    lost_contact = False
    last_outside = np.nan
    f_win, x_win, f_prev = [], [], []
    noise = 0.0
    step = 0
    for k in range(n_periods):
        t_k = k * scenario.period
        x2r = float(scenario.spring_top_ref(t_k, foot))
        f_r = float(scenario.force_ref(t_k))
        if t_k >= scenario.control_start_time - 1e-12:
            command = float(controller.command(force_filter.output, f_r, x2r))
        else:
            command = x2r
        if scenario.delay_periods:
            pending.append(command)
            command = pending.popleft()
        sim.set_spring_top(command)
        f_now = sim.spring_force()
        if np.isfinite(touchdown):
            outside = abs(f_now - f_r) > scenario.settle_band or sim.ground_reaction() <= 0.0
            if outside:
                last_outside = t_k
        if previous_start - 1e-12 <= t_k < window_start - 1e-12:
            f_prev.append(f_now)
        elif t_k >= window_start - 1e-12:
            f_win.append(f_now)
            x_win.append(sim.sole_height())
        moment_est, load_est = np.zeros(3), 0.0
        moment_true, load_true = np.zeros(3), 0.0
        for _ in range(n_sub):
            sim.step()
            t = sim.time
            f = sim.spring_force()
            if scenario.noise_std > 0.0 and step % sensor_every == 0:
                noise = scenario.noise_std * float(rng.standard_normal())
            force_filter.update(f + noise)
            g = sim.ground_reaction()
            if g > 0.0 and np.isnan(touchdown):
                touchdown = t
            elif g <= 0.0 and np.isfinite(touchdown):
                lost_contact = True
            if np.isnan(force_10ms) and t >= touchdown + 0.010 - 1e-9:
                force_10ms = f
            if kind != "rigid" and np.isfinite(touchdown):
                points = sim.contact_points()
                loads = contact_loads(
                    sim.contact_displacements(),
                    stiffness,
                    preload,
                    sim.contact_rates(),
                    sim.contact_damping(),
                )
                true_loads, true_points = sim.contact_loads_true()
                moment_est += loads @ points
                load_est += loads.sum()
                moment_true += true_loads @ true_points
                load_true += true_loads.sum()
                est = center_of_pressure(points, loads, ZMP_MIN_LOAD)
                truth = center_of_pressure(true_points, true_loads, ZMP_MIN_LOAD)
                if est.loaded and truth.loaded:
                    cop_est[step] = est.point[:2]
                    cop_true[step] = truth.point[:2]
            rec["t"][step], rec["x1"][step], rec["x2"][step] = t, sim.sole_height(), command
            rec["x2r"][step], rec["f"][step], rec["fm"][step] = x2r, f, float(force_filter.output)
            rec["g"][step], rec["fr"][step] = g, float(scenario.force_ref(t))
            step += 1
        period_time[k] = sim.time
        if min(load_est, load_true) >= ZMP_MIN_LOAD * n_sub:
            period_est[k] = moment_est[:2] / load_est
            period_true[k] = moment_true[:2] / load_true
        if not np.isfinite(sim.data.qpos).all():
            break

    warnings = sim.warnings()
    finite = bool(np.isfinite(sim.data.qpos).all()) and not warnings
    fr_end = float(scenario.force_ref(scenario.duration))
    f_end = sim.spring_force()
    cos_tilt = float(np.cos(np.radians(rig.tilt_deg)))
    sinkage = (fr_end + params.sole_mass * 9.81) * cos_tilt / rig.ground.stiffness
    gaps = sim.surface_gaps(sinkage)
    loads, _ = sim.contact_loads_true()
    f_win, f_prev, x_win = np.array(f_win), np.array(f_prev), np.array(x_win)
    swing = np.ptp(f_win) if len(f_win) else np.inf
    swing_before = np.ptp(f_prev) if len(f_prev) else np.inf
    converged = finite and swing <= 2 * scenario.settle_band and np.ptp(x_win) <= 1e-3
    stable = finite and (converged or swing <= 1.1 * swing_before + 0.1)
    settled = np.isfinite(touchdown) and not (last_outside >= window_start)
    if settled:
        settling = 0.0 if np.isnan(last_outside) else last_outside + scenario.period - touchdown
    else:
        settling = np.nan
    # ZMP error over the landing (touchdown to touchdown + 1 s), at the control rate and
    # per physics step; and at rest at the end.
    landing = (period_time > touchdown) & (period_time <= touchdown + ZMP_WINDOW)
    landing &= np.isfinite(period_est[:, 0])
    errors = np.linalg.norm(period_est[landing] - period_true[landing], axis=1)
    zmp_rms = float(np.sqrt(np.mean(errors**2))) if errors.size else np.nan
    raw_valid = np.isfinite(cop_est[:, 0]) & (rec["t"] > touchdown)
    raw_valid &= rec["t"] <= touchdown + ZMP_WINDOW
    raw = np.linalg.norm(cop_est[raw_valid] - cop_true[raw_valid], axis=1)
    zmp_raw = float(np.sqrt(np.mean(raw**2))) if raw.size else np.nan
    last = step - 1
    zmp_static = (
        float(np.linalg.norm(cop_est[last] - cop_true[last]))
        if last >= 0 and np.isfinite(cop_est[last, 0])
        else np.nan
    )
    flight = _longest_run(rec["g"][:step] <= 0.0, rec["t"][:step] > touchdown) * dt
    trace = None
    if record:
        trace = DropTrace(
            t=rec["t"],
            sole=rec["x1"],
            spring_top=rec["x2"],
            spring_top_ref=rec["x2r"],
            spring_force=rec["f"],
            measured_force=rec["fm"],
            ground_force=rec["g"],
            force_ref=rec["fr"],
            cop_estimate=cop_est,
            cop_true=cop_true,
            period_time=period_time,
            period_cop_estimate=period_est,
            period_cop_true=period_true,
        )
    return DropResult(
        kind=kind,
        touchdown_time_s=_finite_or_none(touchdown),
        peak_force_N=float(np.nanmax(rec["g"])),
        force_10ms_after_touchdown_N=_finite_or_none(force_10ms),
        final_position_error_m=float(np.max(np.abs(gaps))),
        final_force_error_N=abs(f_end - fr_end),
        final_ground_force_N=sim.ground_reaction(),
        settling_time_s=_finite_or_none(settling),
        zmp_error_rms_m=None if kind == "rigid" else _finite_or_none(zmp_rms),
        zmp_error_rms_raw_m=None if kind == "rigid" else _finite_or_none(zmp_raw),
        longest_flight_after_touchdown_s=flight if np.isfinite(touchdown) else None,
        zmp_error_static_m=None if kind == "rigid" else _finite_or_none(zmp_static),
        contacts_loaded=[bool(x > 0.5) for x in loads],
        lost_contact_after_touchdown=lost_contact,
        stable=bool(stable),
        converged=bool(converged),
        warnings=warnings,
        trace=trace,
    )
