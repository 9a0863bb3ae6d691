"""Episodes: a robot, a controller and a scenario, run to a result of figures."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, fields

import numpy as np

from biped.balance import BalanceGains, StandingBalance
from biped.estimation import StateEstimator
from biped.model import BipedModelParams, compile_scene
from biped.sim import BipedSim, Push
from pcfs.errors import check_non_negative, check_positive

__all__ = ["StandResult", "WalkResult", "run_stand", "run_walk"]


class _Figures:
    """The figures of an episode: its dataclass fields (but the log) and the RTF."""

    sim_time_s: float
    wall_time_s: float

    @property
    def rtf(self) -> float:
        """Real-time factor: simulated over wall-clock time."""
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else float("inf")

    def metrics(self) -> dict[str, object]:
        """JSON-ready figures (the keys of ``biped stand|walk --json``)."""
        out = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "log"}
        out["rtf"] = self.rtf
        return out


@dataclass
class StandResult(_Figures):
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


@dataclass
class WalkResult(_Figures):
    """Figures of a walking episode (SI units)."""

    fell: bool
    fall_time_s: float | None
    distance_m: float  # true horizontal base travel
    steps: int
    sim_time_s: float
    wall_time_s: float
    zmp_error_rms_m: float | None  # spring ZMP vs MuJoCo CoP, single support, pelvis frame
    max_tilt_deg: float
    base_position_error_m: float  # RMS
    turned_rad: float  # total yaw turned (unwrapped) [rad]
    diverged: bool
    log: dict[str, np.ndarray] = field(default_factory=dict, repr=False)


def _yaw(quat: np.ndarray) -> float:
    w, x, y, z = quat
    return float(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def run_walk(
    command=None,
    duration: float = 30.0,
    terrain=None,
    push: Push | None = None,
    gait=None,
    stabilizer=None,
    params: BipedModelParams = BipedModelParams(),
    control_dt: float = 0.005,
    stand_time: float = 0.3,
    frame_callback: Callable[[BipedSim], None] | None = None,
    progress: Callable[[float], None] | None = None,
    timings: dict[str, float] | None = None,
) -> WalkResult:
    """Stand ``stand_time`` seconds, then walk on ``command`` until ``duration``.

    Args:
        command: :class:`walking.WalkCommand` (default 0.2 m/s forward).
        duration: Simulated time [s].
        terrain: A :class:`biped.terrain.Terrain` built into the scene (default: flat);
            the controller is not told about it.
        push: A push on the pelvis, or None.
        gait: :class:`walking.GaitParams`.
        stabilizer: :class:`walking.DcmStabilizer`.
        params: Model parameters.
        control_dt: Control period [s].
        stand_time: Standing before the first step [s].
        frame_callback: Called every control step.
        progress: Called with the fraction done.
        timings: If given, filled with the wall time per stage [s] (physics, estimation,
            planning, stabilizer_and_ik, scoring).
    """
    from walking import DcmStabilizer, GaitParams, WalkCommand, WalkingController

    command = WalkCommand() if command is None else command
    gait = GaitParams() if gait is None else gait
    stabilizer = DcmStabilizer() if stabilizer is None else stabilizer
    check_positive("duration [s]", duration)
    model = None if terrain is None else compile_scene(params, terrain)
    sim = BipedSim(params, model)
    if push is not None:
        sim.pushes.append(push)
    n_sub = max(1, int(round(control_dt / params.timestep)))
    dt = n_sub * params.timestep
    estimator = StateEstimator(params.foot, dt)
    snapshot = sim.reader.read(sim.data)
    estimate = estimator.reset(snapshot, sim.truth.base_position(sim.data))
    stand = StandingBalance(params, BalanceGains(), dt)
    targets = stand.start(snapshot, estimate)
    walker = WalkingController(params, gait, stabilizer, dt)
    start_xy = sim.truth.base_position(sim.data)[:2].copy()
    n_steps = int(round(duration / dt))
    zmp_err, base_err, tilts = [], [], []
    keys = (
        "t",
        "zmp_x",
        "zmp_y",
        "cop_x",
        "cop_y",
        "plan_zmp_x",
        "plan_zmp_y",
        "com_x",
        "com_y",
        "plan_com_x",
        "plan_com_y",
        "base_x",
        "base_y",
    )
    log = {k: np.full(n_steps, np.nan) for k in keys}
    fell, fall_time, diverged, walking = False, None, False, False
    yaw, last_yaw = 0.0, _yaw(sim.data.qpos[3:7])
    stage = {"physics": 0.0, "estimation": 0.0, "scoring": 0.0}
    wall = time.perf_counter()
    for k in range(n_steps):
        t0 = time.perf_counter()
        snapshot = sim.step(targets, n_sub)
        t1 = time.perf_counter()
        estimate = estimator.update(snapshot)
        t2 = time.perf_counter()
        stage["physics"] += t1 - t0
        stage["estimation"] += t2 - t1
        now_yaw = _yaw(sim.data.qpos[3:7])
        yaw += (now_yaw - last_yaw + np.pi) % (2 * np.pi) - np.pi  # unwrapped turn
        last_yaw = now_yaw
        if not walking and snapshot.time >= stand_time:
            targets = walker.start(snapshot, estimate, command)
            walking = True
        elif walking:
            targets = walker.step(snapshot, estimate)
        else:
            targets = stand.step(estimate)
        if frame_callback is not None:
            frame_callback(sim)
        t3 = time.perf_counter()
        t = sim.time
        base = sim.truth.base_position(sim.data)
        base_err.append(float(np.linalg.norm(estimate.p_world_base - base)))
        tilts.append(sim.truth.tilt_deg(sim.data))
        cop = sim.truth.cop(sim.data)
        log["t"][k] = t
        log["base_x"][k], log["base_y"][k] = base[:2]
        log["com_x"][k], log["com_y"][k] = estimate.p_world_com[:2]
        if walking:
            plan = walker.targets
            log["plan_zmp_x"][k], log["plan_zmp_y"][k] = plan.p_world_ZMP[:2]
            log["plan_com_x"][k], log["plan_com_y"][k] = plan.p_world_CoM[:2]
        if cop is not None and estimate.zmp is not None:
            log["zmp_x"][k], log["zmp_y"][k] = estimate.zmp[:2]
            log["cop_x"][k], log["cop_y"][k] = cop[:2]
            if walking and walker.targets.support != "both":
                # Relative to the pelvis (estimated vs true): odometry drift left out.
                relative_est = estimate.zmp[:2] - estimate.p_world_base[:2]
                relative_true = cop[:2] - base[:2]
                zmp_err.append(float(np.linalg.norm(relative_est - relative_true)))
        if sim.diverged():
            diverged, fell, fall_time = True, True, t
            break
        if sim.truth.fallen(sim.data):
            fell, fall_time = True, t
            break
        stage["scoring"] += time.perf_counter() - t3
        if progress is not None and k % 100 == 0:
            progress(k / n_steps)
    wall = time.perf_counter() - wall
    if timings is not None:
        timings.update(stage)
        timings.update(walker.timings)
    zmp, base = np.array(zmp_err), np.array(base_err)
    return WalkResult(
        fell=fell,
        fall_time_s=fall_time,
        distance_m=float(np.linalg.norm(sim.truth.base_position(sim.data)[:2] - start_xy)),
        steps=walker.planner.steps,
        sim_time_s=sim.time,
        wall_time_s=wall,
        zmp_error_rms_m=float(np.sqrt(np.mean(zmp**2))) if zmp.size else None,
        max_tilt_deg=float(max(tilts)),
        base_position_error_m=float(np.sqrt(np.mean(base**2))),
        turned_rad=float(yaw),
        diverged=diverged,
        log=log,
    )
