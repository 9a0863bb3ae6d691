"""Episodes: a robot, a controller and a scenario, run to a result of figures."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from biped.balance import BalanceGains, StandingBalance
from biped.estimation import StateEstimator
from biped.model import BipedModelParams
from biped.sim import BipedSim, Push
from pcfs.errors import check_non_negative, check_positive

__all__ = ["StandResult", "run_stand"]


@dataclass
class StandResult:
    """Figures of a standing episode (SI units)."""

    fell: bool
    fall_time_s: float | None
    max_tilt_deg: float
    zmp_error_rms_m: float | None
    zmp_error_max_m: float | None
    base_position_error_m: float  # RMS, estimate against truth
    base_position_error_max_m: float
    sim_time_s: float
    wall_time_s: float
    diverged: bool
    log: dict[str, np.ndarray] = field(default_factory=dict, repr=False)

    @property
    def rtf(self) -> float:
        """Real-time factor: simulated over wall-clock time."""
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else float("inf")

    def metrics(self) -> dict[str, object]:
        """JSON-ready figures (the keys of ``biped stand --json``)."""
        return {
            "fell": self.fell,
            "fall_time_s": self.fall_time_s,
            "max_tilt_deg": self.max_tilt_deg,
            "zmp_error_rms_m": self.zmp_error_rms_m,
            "zmp_error_max_m": self.zmp_error_max_m,
            "base_position_error_m": self.base_position_error_m,
            "base_position_error_max_m": self.base_position_error_max_m,
            "sim_time_s": self.sim_time_s,
            "wall_time_s": self.wall_time_s,
            "rtf": self.rtf,
            "diverged": self.diverged,
        }


def run_stand(
    duration: float = 10.0,
    push: Push | None = None,
    gains: BalanceGains = BalanceGains(),
    params: BipedModelParams = BipedModelParams(),
    control_dt: float = 0.005,
    settle: float = 0.5,
    frame_callback: Callable[[BipedSim], None] | None = None,
    progress: Callable[[float], None] | None = None,
) -> StandResult:
    """Stand for ``duration`` seconds, optionally pushed; score against MuJoCo's truth.

    Args:
        duration: Simulated time [s].
        push: A push on the pelvis, or None.
        gains: Balance gains (``enabled=False``: no feedback).
        params: Model parameters.
        control_dt: Control period, a multiple of the physics step [s].
        settle: Time before the ZMP error is scored [s].
        frame_callback: Called every control step (e.g. to render video frames).
        progress: Called with the fraction done, now and then.
    """
    check_positive("duration [s]", duration)
    check_non_negative("settle [s]", settle)
    sim = BipedSim(params)
    if push is not None:
        sim.pushes.append(push)
    n_sub = max(1, int(round(control_dt / params.timestep)))
    dt = n_sub * params.timestep
    estimator = StateEstimator(params.foot, dt)
    controller = StandingBalance(params, gains, dt)
    snapshot = sim.reader.read(sim.data)
    estimate = estimator.reset(snapshot, sim.truth.base_position(sim.data))
    targets = controller.start(snapshot, estimate)
    n_steps = int(round(duration / dt))
    zmp_err, base_err, tilts = [], [], []
    log = {
        k: np.full(n_steps, np.nan)
        for k in ("t", "zmp_x", "zmp_y", "cop_x", "cop_y", "com_x", "com_y", "cmd_x", "cmd_y")
    }
    fell, fall_time, diverged = False, None, False
    wall = time.perf_counter()
    for k in range(n_steps):
        snapshot = sim.step(targets, n_sub)
        estimate = estimator.update(snapshot)
        targets = controller.step(estimate)
        if frame_callback is not None:
            frame_callback(sim)
        t = sim.time
        truth_base = sim.truth.base_position(sim.data)
        base_err.append(float(np.linalg.norm(estimate.p_world_base - truth_base)))
        tilts.append(sim.truth.tilt_deg(sim.data))
        cop = sim.truth.cop(sim.data)
        log["t"][k] = t
        log["com_x"][k], log["com_y"][k] = estimate.p_world_com[:2]
        log["cmd_x"][k], log["cmd_y"][k] = controller.c_cmd[:2]
        if cop is not None and estimate.zmp is not None:
            log["zmp_x"][k], log["zmp_y"][k] = estimate.zmp[:2]
            log["cop_x"][k], log["cop_y"][k] = cop[:2]
            if t >= settle:
                zmp_err.append(float(np.linalg.norm(estimate.zmp[:2] - cop[:2])))
        if sim.diverged():
            diverged, fell, fall_time = True, True, t
            break
        if sim.truth.fallen(sim.data):
            fell, fall_time = True, t
            break
        if progress is not None and k % 200 == 0:
            progress(k / n_steps)
    wall = time.perf_counter() - wall
    zmp = np.array(zmp_err)
    base = np.array(base_err)
    return StandResult(
        fell=fell,
        fall_time_s=fall_time,
        max_tilt_deg=float(max(tilts)),
        zmp_error_rms_m=float(np.sqrt(np.mean(zmp**2))) if zmp.size else None,
        zmp_error_max_m=float(zmp.max()) if zmp.size else None,
        base_position_error_m=float(np.sqrt(np.mean(base**2))),
        base_position_error_max_m=float(base.max()),
        sim_time_s=sim.time,
        wall_time_s=wall,
        diverged=diverged,
        log=log,
    )
