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
from biped.sensing import SensorNoise
from biped.sim import BipedSim, Push
from biped.terrain import make_terrain
from biped.truth import GroundContacts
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

#: The impact of a touchdown: the largest ground force in this window after it [s].
IMPACT_WINDOW = 0.05
#: Vertical force through non-toe contacts that counts as standing on an unsensed one [N].
UNSENSED_FORCE = 50.0
#: A touchdown ends a flight of at least this long [s] (shorter: a toe chattering).
MIN_FLIGHT = 0.1
#: A landing meets ground the plan did not predict when the true ground under it is more
#: than this far above or below the plan's height [m] (the unknown-step tests' 1 cm).
SURPRISE_TOLERANCE = 0.01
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
    unsensed_contact_time_s: float | None  # over UNSENSED_FORCE through non-toe contacts [s]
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
    impacts = _ImpactMonitor()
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
            contacts, on_unsensed = _score_step(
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
    scored = impacts.finish(walker.landings) if score else dict.fromkeys(_SCORED)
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


#: The keys of :meth:`_ImpactMonitor.finish`.
_SCORED = (
    "rows",
    "landings",
    "peak_impact_N",
    "max_landing_height_error_m",
    "mean_force_convergence_s",
)


def _score_step(
    k: int,
    sim: BipedSim,
    estimate,
    walker: WalkingController,
    walking: bool,
    base: np.ndarray,
    figures: tuple,
    impacts: _ImpactMonitor,
) -> tuple[GroundContacts, bool]:
    """Score control step ``k`` of :func:`run_walk` against MuJoCo.

    Fills row ``k`` of the log and the per-step lists of ``figures`` (log, base errors,
    tilts, ZMP errors), folds the contacts into the impact monitor.

    Returns:
        This instant's ground contacts, and whether over :data:`UNSENSED_FORCE` went
        through non-toe contacts.
    """
    log, base_err, tilts, zmp_err = figures
    t = sim.time
    base_err.append(float(np.linalg.norm(estimate.p_world_base - base)))
    tilts.append(sim.truth.tilt_deg(sim.data))
    contacts = sim.truth.contacts(sim.data)
    cop = contacts.cop()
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
    impacts.update(t, contacts, walker.landings)
    return contacts, contacts.unsensed_force() > UNSENSED_FORCE


class _ImpactMonitor:
    """Scores the landings against MuJoCo: impact peaks, true ground under the felt one."""

    def __init__(self) -> None:
        self._loaded = {"left": True, "right": True}  # both feet start on the ground
        self._lift = {"left": 0.0, "right": 0.0}  # last lift-off [s]
        self._touchdowns: dict[str, list[list[float]]] = {"left": [], "right": []}
        self._true_height: dict[int, float | None] = {}
        self._toe_error: dict[int, float | None] = {}
        self._toe_normal_z: dict[int, list[float | None]] = {}
        self._seen = 0  # landing records looked at so far
        self._pending: list[int] = []  # those not yet ended (no felt height)

    def update(self, t: float, contacts: GroundContacts, landings: list) -> None:
        """Fold in this step's ground contacts; score landings that have just ended."""
        feet = contacts.feet()
        for side, (force, _) in feet.items():
            # A touchdown ends a swing: at least MIN_FLIGHT in the air (not a toe chattering).
            if not self._loaded[side] and force > 2.0 and t - self._lift[side] >= MIN_FLIGHT:
                self._touchdowns[side].append([t, force])  # [time, peak]
            elif self._touchdowns[side] and t - self._touchdowns[side][-1][0] <= IMPACT_WINDOW:
                self._touchdowns[side][-1][1] = max(self._touchdowns[side][-1][1], force)
            loaded = force > 2.0
            if self._loaded[side] and not loaded:
                self._lift[side] = t
            self._loaded[side] = loaded
        self._pending.extend(range(self._seen, len(landings)))
        self._seen = len(landings)
        ended = [i for i in self._pending if landings[i].felt_height is not None]
        if not ended:
            return
        toe_heights = contacts.toe_heights()
        normals_z = contacts.toe_normals_z()
        for i in ended:
            rec = landings[i]
            self._true_height[i] = feet[rec.side][1]
            if rec.felt_toes is not None:
                both = np.isfinite(toe_heights[rec.side]) & np.isfinite(rec.felt_toes)
                errors = rec.felt_toes[both] - toe_heights[rec.side][both]
                self._toe_error[i] = float(np.max(np.abs(errors))) if both.any() else None
            self._toe_normal_z[i] = [
                float(n) if np.isfinite(n) else None for n in normals_z[rec.side]
            ]
        self._pending = [i for i in self._pending if i not in ended]

    def finish(self, landings: list) -> dict[str, object]:
        rows, errors, convergence = [], [], []
        # Every true touchdown of a swing foot is a landing, whether or not the landing
        # phase saw it (without force control a foot may touch down after the plan's
        # double support).
        touchdowns = [(t, p) for side in self._touchdowns.values() for t, p in side]
        peaks = [p for _, p in touchdowns]
        for i, rec in enumerate(landings):
            if rec.touchdown_time is None and rec.felt_height is None:
                continue
            # The true touchdown of this landing: the first after the landing started.
            peak, t_true = None, None
            for t, p in self._touchdowns[rec.side]:
                if t >= rec.start_time - 1e-9:
                    peak, t_true = p, t
                    break
            true_h = self._true_height.get(i)
            # The felt ground against the true one, toe by toe (a foot on an edge feels two
            # heights): the worst toe that is both felt and touching.
            err = self._toe_error.get(i)
            if err is not None:
                errors.append(err)
            if rec.convergence_time is not None:
                convergence.append(rec.convergence_time)
            rows.append(
                {
                    "side": rec.side,
                    "start_time_s": rec.start_time,
                    "planned_touchdown_time_s": rec.planned_touchdown_time,
                    "touchdown_time_s": rec.touchdown_time,
                    "true_touchdown_time_s": t_true,
                    "converged_time_s": rec.converged_time,
                    "waited_s": rec.waited,
                    "predicted_height_m": rec.predicted_height,
                    "felt_height_m": rec.felt_height,
                    "true_height_m": true_h,
                    "height_error_m": err,  # worst felt toe against its true contact
                    # per toe, its contact normal's vertical part when scored (1 level
                    # ground, near 0 a riser; None not touching)
                    "toe_contact_normal_z": self._toe_normal_z.get(i),
                    "felt_toes_m": None if rec.felt_toes is None else rec.felt_toes.tolist(),
                    "peak_impact_N": peak,
                    "x_m": None if rec.p_world_foot is None else float(rec.p_world_foot[0]),
                    "trace": rec.trace,
                }
            )
        return {
            "rows": rows,
            "landings": len(touchdowns),
            "peak_impact_N": max(peaks) if peaks else None,
            "max_landing_height_error_m": max(errors) if errors else None,
            "mean_force_convergence_s": float(np.mean(convergence)) if convergence else None,
        }


def split_landing_peaks(
    landing_log: list[dict[str, object]], tolerance: float = SURPRISE_TOLERANCE
) -> tuple[list[float], list[float]]:
    """Touchdown peaks of a walk's landings, by whether the plan predicted their ground.

    A landing of :attr:`WalkResult.landing_log` whose true ground differs from its
    predicted height by more than ``tolerance`` met ground the plan did not predict
    (an unknown step); one within it landed on predicted ground. Landings with no true
    height or no scored peak (no touchdown seen) are in neither list.

    Args:
        landing_log: The rows of :attr:`WalkResult.landing_log`.
        tolerance: Height difference that makes a landing unpredicted [m], >= 0.

    Returns:
        ``(unpredicted, predicted)``: the two lists of ``peak_impact_N`` [N], in the
        log's order.

    Raises:
        InvalidParameterError: If ``tolerance`` is negative or not finite.
    """
    tolerance = check_non_negative("tolerance [m]", tolerance)
    unpredicted: list[float] = []
    predicted: list[float] = []
    for row in landing_log:
        true_h, peak = row["true_height_m"], row["peak_impact_N"]
        if true_h is None or peak is None:
            continue
        surprise = abs(float(true_h) - float(row["predicted_height_m"])) > tolerance
        (unpredicted if surprise else predicted).append(float(peak))
    return unpredicted, predicted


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
