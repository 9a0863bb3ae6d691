"""Episodes: a robot, a controller and a scenario, run to a result of figures."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, fields

import numpy as np

from biped.balance import BalanceGains, StandingBalance
from biped.estimation import StateEstimator
from biped.model import BipedModelParams, compile_scene, default_com_observer
from biped.robot import g1_robot
from biped.scoring import (
    IMPACT_WINDOW,
    SCORED_KEYS,
    SURPRISE_TOLERANCE,
    ImpactMonitor,
    score_step,
    split_landing_peaks,
)
from biped.sensing import SensorNoise
from biped.sim import BipedSim, Push
from biped.terrain import make_terrain
from pcfs.errors import check_at_most, check_non_negative, check_positive
from walking import DcmStabilizer, GaitParams, WalkCommand, WalkingController
from walking.frames import quat_yaw
from walking.landing import LandingParams

__all__ = [
    "IMPACT_WINDOW",
    "MAX_DURATION",
    "StandResult",
    "SURPRISE_TOLERANCE",
    "WalkResult",
    "course_duration",
    "run_course",
    "run_stand",
    "run_walk",
    "split_landing_peaks",
]

#: The longest episode simulated [s]: an hour (its log is kept in memory, preallocated).
MAX_DURATION = 3600.0


def _check_duration(duration: float) -> float:
    check_positive("duration [s]", duration)
    return float(check_at_most("duration [s]", duration, MAX_DURATION))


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
        out = {
            f.name: getattr(self, f.name)
            for f in fields(self)
            if f.name not in ("log", "landing_log")
        }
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
    _check_duration(duration)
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
        contacts = sim.truth.contacts(sim.data)
        cop = contacts.cop()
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
        if sim.truth.fallen(sim.data, contacts=contacts):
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
    max_tilt_deg: float | None  # None: not scored (run_walk's score=False)
    base_position_error_m: float | None  # RMS; None: not scored
    turned_rad: float  # total yaw turned (unwrapped) [rad]
    diverged: bool
    crossed: bool  # past the terrain's goal (flat: walked the whole time) without falling
    landing: str  # landing mode
    feet: str  # pcfs or rigid
    landings: int | None  # touchdowns of a swing foot (from MuJoCo's contacts); None: not scored
    peak_impact_N: float | None  # max ground force within IMPACT_WINDOW of a touchdown
    max_landing_height_error_m: float | None  # felt against true ground, worst landing
    mean_force_convergence_s: float | None  # touchdown to |F - F_r| < tolerance, mean
    waited_s: float  # total time the plan waited for landings
    unsensed_contact_time_s: float | None  # over scoring.UNSENSED_FORCE off the toes [s]
    log: dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    landing_log: list[dict[str, object]] = field(default_factory=list, repr=False)


def run_walk(
    command=None,
    duration: float = 30.0,
    terrain=None,
    push: Push | None = None,
    gait=None,
    stabilizer=None,
    params: BipedModelParams | None = None,
    control_dt: float = 0.005,
    stand_time: float = 0.3,
    frame_callback: Callable[[BipedSim], None] | None = None,
    progress: Callable[[float], None] | None = None,
    timings: dict[str, float] | None = None,
    landing="pi",
    feet: str = "pcfs",
    noise: float = 0.0,
    seed: int = 0,
    stop_at_goal: bool = True,
    score: bool = True,
) -> WalkResult:
    """Stand ``stand_time`` seconds, then walk on ``command`` until ``duration``.

    Args:
        command: :class:`walking.WalkCommand` (default 0.2 m/s forward).
        duration: Simulated time [s].
        terrain: A :class:`biped.terrain.Terrain` built into the scene (default: flat);
            the controller is not told about it.
        push: A push on the pelvis, or None.
        gait: :class:`walking.GaitParams`.
        stabilizer: :class:`walking.DcmStabilizer` (default: its defaults, with the CoM
            source of ``feet``, :func:`biped.model.default_com_observer`).
        params: Model parameters (default: those of ``feet``).
        control_dt: Control period [s].
        stand_time: Standing before the first step [s].
        frame_callback: Called every control step.
        progress: Called with the fraction done.
        timings: If given, filled with the wall time per stage [s] (physics, estimation,
            planning, stabilizer_and_ik, scoring).
        landing: Landing mode (``pi``, ``pid``, ``compliance``, ``off``) or a
            :class:`walking.landing.LandingParams`.
        feet: ``pcfs`` or ``rigid`` (:meth:`BipedModelParams.for_feet`).
        noise: Sensor noise scale (0: exact sensors; 1: :class:`biped.sensing.SensorNoise`).
        seed: Seed of the sensor noise.
        stop_at_goal: End the episode once the base is past the terrain's goal.
        score: Score the walk against MuJoCo's truth (its contact forces, the log, the
            landings). False: the outcome only (fell and when, diverged, crossed,
            distance, steps, turn, waits), the same walk; the scoring figures are None
            and the log empty (a campaign that needs only the outcome runs faster).
    """
    command = WalkCommand() if command is None else command
    gait = GaitParams() if gait is None else gait
    if stabilizer is None:
        stabilizer = DcmStabilizer.with_com_observer(default_com_observer(feet))
    landing = LandingParams(mode=landing) if isinstance(landing, str) else landing
    params = BipedModelParams.for_feet(feet) if params is None else params
    _check_duration(duration)
    check_non_negative("sensor noise scale", noise)
    model = None if terrain is None else compile_scene(params, terrain)
    sim = BipedSim(params, model, SensorNoise(scale=noise) if noise > 0 else None, seed)
    if push is not None:
        sim.pushes.append(push)
    n_sub = max(1, int(round(control_dt / params.timestep)))
    dt = n_sub * params.timestep
    estimator = StateEstimator(params.foot, dt)
    snapshot = sim.reader.read(sim.data)
    estimate = estimator.reset(snapshot, sim.truth.base_position(sim.data))
    stand = StandingBalance(params, BalanceGains(), dt)
    targets = stand.start(snapshot, estimate)
    walker = WalkingController(g1_robot(params), gait, stabilizer, dt, landing)
    goal_x = None if terrain is None else terrain.goal_x
    crossed = False
    impacts = ImpactMonitor()
    start_xy = sim.truth.base_position(sim.data)[:2].copy()
    n_steps = int(round(duration / dt))
    zmp_err, base_err, tilts = [], [], []
    unsensed = 0.0  # time standing partly on an unsensed (non-toe) contact [s]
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
    log = {k: np.full(n_steps if score else 0, np.nan) for k in keys}
    fell, fall_time, diverged, walking = False, None, False, False
    yaw, last_yaw = 0.0, quat_yaw(sim.data.qpos[3:7])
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
        now_yaw = quat_yaw(sim.data.qpos[3:7])
        yaw += (now_yaw - last_yaw + np.pi) % (2 * np.pi) - np.pi  # unwrapped turn
        last_yaw = now_yaw
        if not walking and snapshot.time >= stand_time:
            targets = walker.start(snapshot, estimate, command)
            walking = True
        elif walking:
            targets = walker.step(snapshot, estimate)
            sim.set_servo_scale(walker.servo_scale)
        else:
            targets = stand.step(estimate)
        if frame_callback is not None:
            frame_callback(sim)
        t3 = time.perf_counter()
        t = sim.time
        base = sim.truth.base_position(sim.data)
        if not score:
            contacts = None  # sim.truth.fallen reads only which geoms touch
        else:
            figures = (log, base_err, tilts, zmp_err)
            contacts, on_unsensed = score_step(
                k, sim, estimate, walker, walking, base, figures, impacts
            )
            if on_unsensed:
                unsensed += dt
        if sim.diverged():
            diverged, fell, fall_time = True, True, t
            break
        if sim.truth.fallen(sim.data, contacts=contacts):
            fell, fall_time = True, t
            break
        stage["scoring"] += time.perf_counter() - t3
        if goal_x is not None and base[0] >= goal_x:
            crossed = True
            if stop_at_goal:
                break
        if progress is not None and k % 100 == 0:
            progress(k / n_steps)
    wall = time.perf_counter() - wall
    if timings is not None:
        timings.update(stage)
        timings.update(walker.timings)
    zmp, base = np.array(zmp_err), np.array(base_err)
    if goal_x is None:
        crossed = not fell
    scored = impacts.finish(walker.landings) if score else dict.fromkeys(SCORED_KEYS)
    return WalkResult(
        fell=fell,
        fall_time_s=fall_time,
        distance_m=float(np.linalg.norm(sim.truth.base_position(sim.data)[:2] - start_xy)),
        steps=walker.planner.steps,
        sim_time_s=sim.time,
        wall_time_s=wall,
        zmp_error_rms_m=float(np.sqrt(np.mean(zmp**2))) if zmp.size else None,
        max_tilt_deg=float(max(tilts)) if tilts else None,
        base_position_error_m=float(np.sqrt(np.mean(base**2))) if base.size else None,
        turned_rad=float(yaw),
        diverged=diverged,
        crossed=bool(crossed and not fell),
        landing=landing.mode,
        feet=feet,
        landings=scored["landings"],
        peak_impact_N=scored["peak_impact_N"],
        max_landing_height_error_m=scored["max_landing_height_error_m"],
        mean_force_convergence_s=scored["mean_force_convergence_s"],
        waited_s=float(sum(r.waited for r in walker.landings)),
        unsensed_contact_time_s=unsensed if score else None,
        log=log,
        landing_log=scored["rows"] or [],
    )


def course_duration(goal_x: float, vx: float) -> float:
    """Long enough to reach a course's goal at 60 % of the forward speed command [s].

    ``1 + goal_x / (0.6 vx)``: the walks slow down where the plan waits for a landing.

    Args:
        goal_x: Where the course is crossed [m].
        vx: Forward speed command, > 0 [m/s].
    """
    return 1.0 + goal_x / (0.6 * vx)


def run_course(
    terrain: str,
    height: float,
    seed: int = 0,
    landing: str = "pi",
    feet: str = "pcfs",
    noise: float = 0.0,
    duration: float | None = None,
    vx: float = 0.2,
    distance: float | None = None,
    run: float | None = None,
    count: int | None = None,
    gap: float | None = None,
    **kwargs,
) -> WalkResult:
    """Walk a named terrain course at ``vx`` until its goal (the episode of ``biped stress``).

    Args:
        terrain: A name of :data:`biped.terrain.TERRAINS`, or a combination of them
            (``step-up+stairs``, its parts :data:`biped.terrain.DEFAULT_GAP` apart).
        height: Its ``--height`` [m].
        seed: Seed of the terrain and of the sensor noise.
        landing: Landing mode.
        feet: ``pcfs`` or ``rigid``.
        noise: Sensor noise scale.
        duration: Time limit [s]; default: :func:`course_duration` of the goal.
        vx: Forward speed command [m/s].
        distance: Where the terrain starts [m] (default: :func:`make_terrain`'s).
        run: Length of each stair, foothold or soft plate [m] (default: the terrain's).
        count: How many stairs (default: five).
        gap: Level ground between a combination's parts [m] (default:
            :data:`biped.terrain.DEFAULT_GAP`; only for a combination).
        **kwargs: Passed on to :func:`run_walk`.
    """
    options = {} if distance is None else {"distance": distance}
    course = make_terrain(
        terrain, height=height, seed=seed, run=run, count=count, gap=gap, **options
    )
    if duration is None:
        duration = course_duration(course.goal_x if course.goal_x is not None else 3.0, vx)
    return run_walk(
        command=WalkCommand(vx=vx),
        duration=duration,
        terrain=course,
        landing=landing,
        feet=feet,
        noise=noise,
        seed=seed,
        **kwargs,
    )
