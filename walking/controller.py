"""The walking controller: plan, land, stabilize, whole-body IK, joint targets.

Each control step::

    estimate ──► planner.update (re-anchor, replan) ──► targets(τ)
             ├─► landing phase (swing foot height from its springs, felt ground) ──┐
             └─► stabilizer (DCM) ──► CoM command ──────────────────────────────► WholeBodyIK

``τ`` is the plan's clock: it follows the simulation time but waits at a planned
touchdown until the landing foot's force has converged (:mod:`walking.landing`).
"""

from __future__ import annotations

import math
import time
from collections import defaultdict

import numpy as np
from numpy.typing import NDArray

from biped.estimation import RobotEstimate
from biped.g1 import FOOT_SIDES, JOINT_NAMES, TOES
from biped.model import BipedModelParams, stand_posture
from biped.sensing import Snapshot
from biped.wbc import WholeBodyIK
from walking.gait import GaitParams, WalkCommand
from walking.landing import FootLanding, LandingParams, LandingRecord
from walking.observer import ComObserver
from walking.planner import PlannedTargets, WalkPlanner
from walking.stabilizer import DcmStabilizer

__all__ = ["WalkingController"]

_OTHER = {"left": "right", "right": "left"}
_FRONT = np.array([toe.startswith("f") for toe in TOES])  # front toes (TOES order)


def _tilt_matrix(tilt: NDArray) -> NDArray:
    """Rotation of a roll then a pitch, in the foot frame: ``R_x(roll) R_y(pitch)``."""
    cr, sr = math.cos(tilt[0]), math.sin(tilt[0])
    cp, sp = math.cos(tilt[1]), math.sin(tilt[1])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    return rx @ ry


def _loaded_toes(estimate: RobotEstimate, side: str, min_toe_load: float = 10.0) -> NDArray:
    """Which toes of a foot carry at least ``min_toe_load`` [N] (bool, ``TOES`` order)."""
    return np.asarray(estimate.feet[side].forces, dtype=float) > min_toe_load


def _foot_offset(offsets: NDArray, last: float, tolerance: float, keep_last: bool = False) -> float:
    """The offset ``felt − z`` shared by a support foot's toes that stand still [m].

    The odometry's drift is common to the foot, so the toes that stand still have offsets
    that agree. A bearing toe slides down off a corner or a riser; it does not climb. A
    toe that slid down has the higher offset whichever toe the odometry followed: in the
    odometry it sinks, or, when it bore most of the load and the estimator's base followed
    it, it stays put while the toes that stand still appear to rise. So the offset is the
    lowest group's: of the toes within ``tolerance`` of the lowest offset, the one nearest
    the foot's last offset ``last`` (the toes that stood still share it, up to a fraction
    of a millimetre of drift a step).

    The rules before it: the nearest offset alone followed a toe that rolled over a corner
    while it bore most of the load, and re-felt the three that stood still 3.6 mm high
    (seed 42 of the 4 cm fields, its 13th landing); the offset most toes agree on (of
    equal groups the lowest) followed a pair of front toes that slid 4.8 and 5.9 mm down
    together, off the edge they stood on, and re-felt the rear toe that stood still 7 mm
    high, for the rest of the course (seed 128 with the stance reference, before its 24th
    landing); of two toes, the nearest offset followed the one sliding off a corner with
    the load (seed 19 with the stance reference, before its 57th landing).

    With ``keep_last``, toes of which no two agree and all sit more than ``tolerance``
    above the last offset have all slid down: the last offset is kept. A foot's last
    offset is its own of the period before, or, at the start of its support, the one its
    landing was felt with; the odometry drifts a fraction of a millimetre in that time.
    Without it a lone bearing toe that slid down a step's riser between the landing's felt
    snapshot and the support's start carried its slide into the foot's offset, and every
    toe felt after it sat that far high (13 mm on seed 28 of the 4 cm fields with the
    stance reference, its 49th landing, for the rest of the course). Not after a flight,
    through which the odometry drifts (:meth:`WalkingController._relanded_toes`).

    Args:
        offsets: The offsets of the foot's bearing, felt toes [m].
        last: The foot's last offset [m].
        tolerance: ``LandingParams.slip_tolerance`` [m].
        keep_last: Keep ``last`` when no two toes agree and all are above it.
    """
    if keep_last and float(np.min(offsets - last)) > tolerance:
        agree = np.sum(np.abs(offsets[:, None] - offsets[None, :]) <= tolerance, axis=1)
        if agree.max() == 1:
            return float(last)
    candidates = offsets[offsets <= offsets.min() + tolerance]  # the lowest group
    return float(candidates[np.argmin(np.abs(candidates - last))])


def _weighted_height(heights: NDArray, forces: NDArray, mask: NDArray) -> float | None:
    """Load-weighted mean of ``heights`` over ``mask`` (None: under two toes)."""
    mask = mask & np.isfinite(heights)
    if int(mask.sum()) < 2:
        return None
    return float(np.average(heights[mask], weights=np.maximum(forces[mask], 1e-6)))


def _smoothstep(x: float) -> float:
    x = min(1.0, max(0.0, x))
    return x * x * (3.0 - 2.0 * x)


class WalkingController:
    """Walks the G1 on a command, landing each swing foot under force control.

    Args:
        params: Robot model parameters.
        gait: Gait parameters.
        stabilizer: DCM stabilizer (``gain=0``: open loop).
        dt: Control period [s].
        landing: Landing phase (``mode="off"``: the flat-ground walk, no force control).
    """

    def __init__(
        self,
        params: BipedModelParams = BipedModelParams(),
        gait: GaitParams = GaitParams(),
        stabilizer: DcmStabilizer = DcmStabilizer(),
        dt: float = 0.005,
        landing: LandingParams = LandingParams(),
    ) -> None:
        self.params, self.gait, self.stabilizer, self.dt = params, gait, stabilizer, dt
        self.landing_params = landing
        self.ik = WholeBodyIK(params.foot, dt, stand_posture(params))
        self.planner = WalkPlanner(self.ik.robot, gait)
        self.weight = float(self.ik.robot.total_mass()) * 9.81  # [N]
        self.targets: PlannedTargets | None = None
        self.c_cmd = np.zeros(3)
        self.observer = (
            None
            if stabilizer.com_observer is None
            else ComObserver(self.planner.omega, dt, stabilizer.com_observer)
        )
        self.tau = 0.0  # the plan's clock [s]
        self._last_wait = -math.inf  # when the plan's clock last waited (τ) [s]
        self.landings: list[LandingRecord] = []
        self._landing: FootLanding | None = None
        self._support: str | None = None
        # The current support ("both" or a side) and the τ it started at [s].
        self._part: tuple[str, float] | None = None
        self._ground0 = 0.0  # start ground height (mean contact height) [m]
        self._frame_above_ground = 0.0  # foot frame over its contacts, standing [m]
        self.offset = {side: 0.0 for side in FOOT_SIDES}  # stance command offsets [m]
        self.felt = {side: 0.0 for side in FOOT_SIDES}  # felt ground heights [m]
        # Foot tilts about the sole centre (roll, pitch) [rad]: frozen at the stance, and
        # the landing foot's current one.
        self.tilt = {side: np.zeros(2) for side in FOOT_SIDES}
        # Felt ground under each toe, in the frame of the first stance (NaN: not felt) [m].
        self.felt_toes = {side: np.full(len(TOES), np.nan) for side in FOOT_SIDES}
        self._felt_candidate: NDArray | None = None  # felt toes of the landing foot [m]
        self._felt_imbalance = math.inf  # load difference of the feet at that moment [N]
        self._felt_forces = np.ones(len(TOES))  # the landing toes' loads at that moment [N]
        self._felt_offset = 0.0  # the odometry correction they were felt with [m]
        # How long each toe of the landing foot has been below refeel_force [s].
        self._landing_unloaded = np.zeros(len(TOES))
        self._correction = 0.0  # felt minus odometry height, last support foot's [m]
        # Per support foot, the offset felt − z of its toes that stand still [m].
        self._toe_offset = {side: 0.0 for side in FOOT_SIDES}
        # Per support foot, how long each toe has been below refeel_force [s].
        self._unloaded = {side: np.zeros(len(TOES)) for side in FOOT_SIDES}
        # Per support foot, each toe's felt height and odometry contact point when it last
        # bore, kept after it is forgotten (NaN: none since the foot landed) [m].
        self._last_felt = {side: np.full(len(TOES), np.nan) for side in FOOT_SIDES}
        self._last_contact = {side: np.full((len(TOES), 3), np.nan) for side in FOOT_SIDES}
        # Servo stiffness scale per joint (JOINT_NAMES order), asked of the robot.
        self.servo_scale = np.ones(len(JOINT_NAMES))
        self._frozen = False  # the landing foot is held (force control ended)
        self._joint_index = {name: i for i, name in enumerate(JOINT_NAMES)}
        self._com_height = 0.0  # CoM height offset following the felt ground [m]
        # Toe positions about the sole centre, foot frame (TOES order, x and y) [m].
        toes = params.foot.toe_positions()
        self._toe_xy = np.array([toes[t][:2] for t in TOES]) - params.foot.sole_center()[:2]
        self.timings: dict[str, float] = defaultdict(float)  # wall time per stage [s]

    def start(self, snapshot: Snapshot, estimate: RobotEstimate, command: WalkCommand) -> NDArray:
        """Start walking from the current (standing) state; returns the joint targets."""
        self.ik.reset(estimate.p_world_base, estimate.quat_world_base, snapshot.joints())
        self.tau = snapshot.time
        self._part = None
        self.planner.start(
            command, estimate.T_world_feet["left"], estimate.T_world_feet["right"], self.tau
        )
        heights = {}
        for side in FOOT_SIDES:
            z = estimate.contacts[side][:, 2].copy()
            self.felt_toes[side] = z
            self._toe_offset[side] = 0.0
            self._reset_toe_memory(side)
            h = _weighted_height(z, estimate.feet[side].forces, _loaded_toes(estimate, side))
            heights[side] = float(z.mean()) if h is None else h
        self._ground0 = 0.5 * (heights["left"] + heights["right"])
        self.felt = dict(heights)
        # The plan is planar: each foot's height is an offset on it, first where it stands.
        self.offset = {side: float(estimate.T_world_feet[side][2, 3]) for side in FOOT_SIDES}
        self._frame_above_ground = float(
            np.mean([self.offset[side] - heights[side] for side in FOOT_SIDES])
        )
        # Start the CoM height where it is and lower it to the walking height smoothly: a
        # step in the command drops the robot into free fall for tens of milliseconds.
        com_z = float(self.planner.trajectory.get_p_world_CoM(self.tau)[2])
        self._com_height = float(estimate.p_world_com[2]) - com_z
        if self.observer is not None:
            self.observer.reset(estimate.p_world_com, estimate.v_world_com)
        return self.step(snapshot, estimate, advance=False)

    def _com_state(self, estimate: RobotEstimate) -> tuple[NDArray, NDArray]:
        """CoM [m] and CoM velocity [m/s] for the stabilizer: the estimator's, or observed."""
        if self.observer is None:
            return estimate.p_world_com, estimate.v_world_com
        c_hat, v_hat = self.observer.update(estimate.p_world_com, estimate.zmp)
        p_com, v_com = estimate.p_world_com.copy(), estimate.v_world_com.copy()
        p_com[:2], v_com[:2] = c_hat, v_hat
        return p_com, v_com

    # ----------------------------------------------------------------- the plan's clock
    def _advance_clock(self) -> None:
        """τ += dt, unless the landing foot has not found the ground at its planned touchdown."""
        landing = self._landing
        if landing is not None and self.landing_params.enabled:
            # Touchdown (and the weight transfer after it) waits for the foot to find the
            # ground.
            hold = self._at_touchdown() and not landing.supporting
            if hold and landing.record.waited < self.landing_params.max_wait:
                landing.record.waited += self.dt
                self._last_wait = self.tau
                return
        self.tau += self.dt

    def _at_touchdown(self) -> bool:
        """τ is the last of a single support: the clock's next step enters the double one."""
        traj = self.planner.trajectory
        return not traj.support_is_both(self.tau) and traj.support_is_both(self.tau + self.dt)

    # ---------------------------------------------------------------------- one step
    def step(self, snapshot: Snapshot, estimate: RobotEstimate, advance: bool = True) -> NDArray:
        """One control step; returns the joint targets (``JOINT_NAMES`` order) [rad]."""
        start = time.perf_counter()
        if advance:
            self._advance_clock()
        tau = self.tau
        omega = self.planner.omega
        dcm_error = None
        p_com, v_com = self._com_state(estimate)
        if self.targets is not None:
            plan = self.targets
            dcm_error = (p_com[:2] + v_com[:2] / omega) - (
                plan.p_world_CoM[:2] + plan.v_world_CoM[:2] / omega
            )
        if tau - self._last_wait < self.landing_params.adjust_hold:
            # The plan waited for a landing: its DCM lags the robot's by the wait, which is
            # no push to step against.
            dcm_error = None
        self.planner.update(tau, estimate.T_world_feet, dcm_error)
        self.targets = target = self.planner.targets(tau)
        planned = time.perf_counter()
        T_left, T_right = self._land(snapshot.time, estimate, target)
        self.c_cmd = self.stabilizer.com_command(
            target.p_world_CoM,
            target.v_world_CoM,
            p_com,
            v_com,
            self.planner.omega,
        )
        self.c_cmd[2] += self._com_height
        joints = self.ik.solve(T_left, T_right, self.c_cmd, target.R_world_trunk)
        self.timings["planning"] += planned - start
        self.timings["stabilizer_and_ik"] += time.perf_counter() - planned
        return joints

    def _land(
        self, t: float, estimate: RobotEstimate, target: PlannedTargets
    ) -> tuple[NDArray, NDArray]:
        """The landing phase: feet targets with their heights, the CoM height offset."""
        p = self.landing_params
        tau = self.tau
        support = target.support
        T = {"left": target.T_world_left.copy(), "right": target.T_world_right.copy()}
        ended = None  # the record of a landing that ends this period
        if support != "both" and support != self._support:
            ended = self._new_single_support(support, estimate)
        if support != "both":
            self._support = support
        stance = self._support
        # Progress through the current support: the swing in single support; in double
        # support, the planned share of the weight on the landing foot, from 0 at its start
        # to 1 when the other foot lifts (smoothly).
        progress, t1 = self._progress(support)
        share = _smoothstep(progress) if support == "both" else 0.0
        if stance is not None and support != "both":
            swing = _OTHER[stance]
            if self._landing is None and progress >= p.start_fraction:
                record = LandingRecord(
                    side=swing,
                    start_time=t,
                    planned_touchdown_time=t + (t1 - tau),
                    predicted_height=self.felt[stance],
                )
                self.landings.append(record)
                self._landing = FootLanding(p, self.dt, record, estimate.load(swing))
        if p.enabled and stance is not None:
            self._retilt(stance, estimate, T[stance])
        # Heights: stance feet at their frozen offsets, the swing foot from its lift-off
        # offset to the predicted ground, then under force control.
        z_cmd = {}
        tilt = {side: self.tilt[side].copy() for side in FOOT_SIDES}
        for side in FOOT_SIDES:
            z_cmd[side] = T[side][2, 3] + self.offset[side]
        landing = self._landing
        if stance is not None and (support != "both" or landing is not None):
            swing = _OTHER[stance]
            sigma = _smoothstep(progress) if support != "both" else 1.0
            if p.enabled:
                # From where it lifted off to the predicted ground: the stance foot's.
                predicted = self._support_height(stance, z_cmd) + self._frame_above_ground
                z_ref = T[swing][2, 3] + (1 - sigma) * self.offset[swing] + sigma * predicted
                tilt[swing] = (1 - sigma) * self.tilt[swing]
            else:
                z_ref = T[swing][2, 3] + self.offset[swing]  # the flat ground of the start
            if landing is not None:
                past = self._past_touchdown(support)
                x2 = landing.step(t, estimate.load(swing), z_ref, past, share, self.weight)
                if not p.enabled:
                    z_cmd[swing] = z_ref
                elif self._frozen:
                    # Landed: held where it landed, as it conformed; the plan shifts the
                    # weight onto it by position, as on flat ground.
                    z_cmd[swing] = T[swing][2, 3] + self.offset[swing]
                    tilt[swing] = self.tilt[swing]
                else:
                    z_cmd[swing] = x2
                    if landing.record.touchdown_time is not None:
                        # A compliant ankle lets the foot conform to the ground.
                        self._set_ankle_scale(swing, p.ankle_compliance)
                        conformed = bool(np.all(_loaded_toes(estimate, swing, 5.0)))
                        late = t - landing.record.touchdown_time >= p.conform_time
                        if past and landing.supporting and (conformed or late):
                            self._freeze(swing, estimate, T[swing], x2)
                            tilt[swing] = self.tilt[swing]
            else:
                z_cmd[swing] = z_ref
        corrections = self._feel_support_feet(estimate, support, stance, landing, ended)
        # The felt ground: in double support, the landing foot's toes measured against the
        # stance foot's, from the same kinematic snapshot: the stance toes' felt heights
        # correct the odometry's height (its drift cancels), and the landing toes' heights
        # follow with the same correction.
        if support == "both" and landing is not None and stance is not None:
            side = landing.record.side
            correction = corrections[stance]  # the stance foot is a support foot here
            self._forget_candidate_toes(estimate, side)
            land_loaded = _loaded_toes(estimate, side)
            if correction is not None and land_loaded.sum() >= 2:
                # Kept where the two loads are closest: what the estimator's ground give
                # leaves out (and the toes' model errors) then presses both feet in alike.
                imbalance = abs(estimate.load(side) - estimate.load(stance))
                if self._felt_candidate is None or imbalance <= self._felt_imbalance:
                    toes = np.where(land_loaded, estimate.contacts[side][:, 2] + correction, np.nan)
                    self._felt_candidate = toes
                    self._felt_imbalance = imbalance
                    self._felt_offset = correction
                    self._felt_forces = np.asarray(estimate.feet[side].forces, dtype=float)
        # CoM height: follows the felt ground under the support (weighted in double support).
        # (placo plans the CoM at the walking height above z = 0 wherever the feet are.)
        h = self._support_height(stance, z_cmd) if p.enabled and stance else self._ground0
        if (
            p.enabled
            and support == "both"
            and landing is not None
            and landing.record.touchdown_time
        ):
            if p.stance_reference:
                # The landing foot's command: its force control's output until it freezes.
                h_new = self._support_height(landing.record.side, z_cmd)
            else:
                felt_new = self._felt_height(self._felt_candidate)
                h_new = h if felt_new is None else felt_new
            h = (1 - share) * h + share * h_new
        a = 1.0 - math.exp(-self.dt / p.com_height_time_constant)
        self._com_height += a * (h - self._com_height)
        for side in FOOT_SIDES:
            T[side][2, 3] = z_cmd[side]
            if p.enabled:
                T[side][:3, :3] = T[side][:3, :3] @ _tilt_matrix(tilt[side])
        return T["left"], T["right"]

    def _feel_support_feet(
        self,
        estimate: RobotEstimate,
        support: str,
        stance: str | None,
        landing: FootLanding | None,
        ended: LandingRecord | None = None,
    ) -> dict[str, float | None]:
        """Feel this period's support feet; complete the record of a landing that ended.

        Stance toes that touch down after their foot landed (it rolled onto them), or that
        slid, are felt through the foot's toes already felt, from the same snapshot
        (:meth:`_fill_felt_toes`). A landing that ended this period (its foot's single
        support began) is recorded with what its foot feels then, once felt here: the toes
        felt in double support, and those that slid since (off an edge) or began to bear
        re-felt, as a support foot's are every period. The toes felt in double support
        alone were the ground at the moment the two loads were closest; a toe that slid
        off an edge after it kept its old height in the record, though not in the felt
        ground (11.8, 16.4 and 16.2 mm high on seeds 39, 78 and 107 of the 4 cm fields
        with the stance reference). A toe that slid down a riser and touches it is re-felt
        at its sphere's bottom, about one radius under the riser contact.

        Args:
            estimate: The robot's estimate.
            support: The plan's support (``left``, ``right`` or ``both``).
            stance: The current stance foot (None before the first single support).
            landing: The landing under way, if any (its foot is not a support foot).
            ended: The record of a landing that ended this period
                (:meth:`_new_single_support`), completed here; None: none ended.

        Returns:
            Per support foot, its odometry correction from this snapshot [m] (None: no
            loaded toe felt).
        """
        corrections: dict[str, float | None] = {}
        for side in FOOT_SIDES:
            if landing is not None and side == landing.record.side:
                continue
            if stance is not None and support != "both" and side != stance:
                continue  # the swing foot
            self._fill_felt_toes(estimate, side)
            corrections[side] = self._odometry_correction(estimate, side)
            if corrections[side] is not None:
                self._correction = corrections[side]
        if ended is not None:
            ended.felt_toes = self.felt_toes[ended.side].copy()
            ended.felt_height = self.felt[ended.side]
        return corrections

    def _support_height(self, side: str, z_cmd: dict[str, float]) -> float:
        """The ground under a support foot that the swing and the CoM height plan from [m].

        Its felt height; with ``LandingParams.stance_reference``, the ground its command
        stands for: ``z_cmd - frame + stance_depth``. The body stands where that command
        puts it, so a landed foot frozen 5 mm above its felt ground (its force control
        lifted it) lowers the whole robot by 5 mm against the felt ground, and a swing
        planned onto the felt ground meets it earlier in its descent, faster.

        Args:
            side: The support foot.
            z_cmd: This step's foot frame height commands [m].
        """
        p = self.landing_params
        if p.stance_reference:
            return z_cmd[side] - self._frame_above_ground + p.stance_depth
        return self.felt[side]

    def _past_touchdown(self, support: str) -> bool:
        """The plan's clock has reached the landing's planned touchdown.

        In double support, or at the last τ of the single support (:meth:`_at_touchdown`).
        That τ is where the clock holds while it waits for the landing
        (:meth:`_advance_clock`), so the waiting foot searches for the ground. It is the
        part's end or, since placo's part times carry rounding (2.0399999 for 2.04), one
        control period short of it; compared with the end (``τ + T/2 >= end``), a clock
        waiting there never reached the touchdown, ``F_r`` stayed at zero and the waiting
        foot followed its reference in the air.
        """
        return support == "both" or self._at_touchdown()

    def _progress(self, support: str) -> tuple[float, float]:
        """Progress through the current support [-] and the τ at which it ends [s].

        ``(τ - t_start) / (t_end - t_start)`` from the τ at which the support began: a
        replan (a step adjustment mid-swing) starts a new placo part at the τ of the
        replan, but the swing goes on from where it lifted off. Measured from the new part
        instead, the progress fell back to 0, and with it the swing foot's height and
        tilt references jumped back to the lift-off's for one part.
        """
        traj = self.planner.trajectory
        if self._part is None or self._part[0] != support:
            self._part = (support, float(traj.get_part_t_start(self.tau)))
        t0, t1 = self._part[1], float(traj.get_part_t_end(self.tau))
        return (self.tau - t0) / max(t1 - t0, 1e-9), t1

    def _freeze(self, side: str, estimate: RobotEstimate, T_plan: NDArray, x2: float) -> None:
        """End the force control of a landed foot: hold its height and its orientation.

        The foot's orientation as it conformed becomes its stance orientation, and the
        ankle stiffens again around it.
        """
        self.offset[side] = x2 - float(T_plan[2, 3])
        tilt = self._measured_tilt(side, estimate, T_plan)
        loaded = _loaded_toes(estimate, side, 5.0)
        if 2 <= int(loaded.sum()) < len(TOES):
            tilt = self._contact_tilt(estimate.contacts[side][:, 2], loaded, tilt[1])
        p_max = self.landing_params.max_tilt
        self.tilt[side] = np.clip(tilt, -p_max, p_max)
        self._set_ankle_scale(side, 1.0)
        self._frozen = True

    def _contact_tilt(self, heights: NDArray, loaded: NDArray, pitch: float) -> NDArray:
        """The foot tilt that keeps its loaded toes where they stand, and least roll.

        A foot that did not conform on all four toes sits on two or three: rolled about a
        diagonal, say, by the compliant ankle, with a toe of each side in the air. Its
        orientation then says little about the ground's. Small tilts ``t = (roll, pitch)``
        move a toe at ``(x, y)`` about the sole centre by ``y·roll − x·pitch``; the tilt
        kept is the one that reproduces the loaded toes' height differences ``A t = b``
        nearest, in the metric ``W = diag(roll_weight, 1)``, to no roll and the measured
        pitch ``t₀``: ``t = t₀ + W⁻¹Aᵀ(A W⁻¹Aᵀ)⁺(b − A t₀)``. The ground is taken level across
        the foot unless its toes say otherwise.

        Args:
            heights: Contact heights of the toes (``TOES`` order) [m].
            loaded: Which toes bear.
            pitch: The foot's measured pitch [rad].
        """
        index = np.flatnonzero(loaded)
        ref, rest = index[0], index[1:]
        xy = self._toe_xy
        A = np.column_stack([xy[rest, 1] - xy[ref, 1], -(xy[rest, 0] - xy[ref, 0])])
        b = heights[rest] - heights[ref]
        t0 = np.array([0.0, pitch])
        w_inv = np.diag([1.0 / self.landing_params.roll_weight, 1.0])
        gain = w_inv @ A.T @ np.linalg.pinv(A @ w_inv @ A.T)
        return t0 + gain @ (b - A @ t0)

    def _set_ankle_scale(self, side: str, scale: float) -> None:
        """Ask for ``scale`` times the nominal stiffness of a foot's ankle servos."""
        for joint in ("ankle_pitch", "ankle_roll"):
            self.servo_scale[self._joint_index[f"{side}_{joint}_joint"]] = scale

    def _measured_tilt(self, side: str, estimate: RobotEstimate, T_plan: NDArray) -> NDArray:
        """The foot's measured (roll, pitch) from the plan's orientation [rad]."""
        R = T_plan[:3, :3].T @ estimate.T_world_feet[side][:3, :3]
        return np.array([math.atan2(R[2, 1], R[1, 1]), math.atan2(R[0, 2], R[0, 0])])

    def _retilt(self, side: str, estimate: RobotEstimate, T_plan: NDArray) -> None:
        """A stance foot whose ground moved under it takes the ground's tilt.

        A toe that slips off a step edge turns the whole foot, and with it the stiff leg
        and the trunk. Once all four toes bear on the ground again, the foot's measured
        orientation is the ground's: the held tilt follows it (beyond
        ``retilt_threshold``, with ``retilt_time_constant``), so that the whole-body IK
        turns the ankle and the trunk stands upright again. A foot that bears on a front
        and a rear toe, not on all four, has the ground's pitch under it but may be
        rolling about its loaded toes: only its pitch follows. (The front toes of a foot
        that straddled a rise slide off its corner and the foot turns flat on the lower
        level; with its fourth toe a few millimetres short of bearing, the held pitch
        stayed 9.7° nose-up and the whole robot turned forward by as much.)
        """
        p = self.landing_params
        loaded = _loaded_toes(estimate, side)
        all_four = bool(np.all(loaded))
        if not all_four and not (loaded[_FRONT].any() and loaded[~_FRONT].any()):
            return
        error = self._measured_tilt(side, estimate, T_plan) - self.tilt[side]
        if not all_four:
            error[0] = 0.0  # pitch only
        if float(np.max(np.abs(error))) <= p.retilt_threshold:
            return
        a = 1.0 - math.exp(-self.dt / p.retilt_time_constant)
        self.tilt[side] = np.clip(self.tilt[side] + a * error, -p.max_tilt, p.max_tilt)

    def _fill_felt_toes(self, estimate: RobotEstimate, side: str) -> None:
        """Feel the newly loaded toes of a support foot against its toes already felt.

        A toe that stops bearing (below ``refeel_force`` for longer than ``refeel_delay``:
        it lifted, or slipped off a step edge) is forgotten, and felt anew when it bears
        again: the felt ground stays the ground the toes stand on. Without this a toe that
        slipped down keeps its old, higher felt height, the next landing is measured
        against it, and the felt ground ratchets upward over a course. The foot's felt
        height (the next landing's prediction) then includes the toes felt anew.

        A toe that moves against the ground while it bears (it slides down a step's riser,
        or rolls over a corner) is felt anew too. Every toe that stands still on the ground
        has the same offset ``felt − z`` (the odometry's drift, common to the foot), and a
        toe that slid down has a higher one: the foot's offset is the lowest group's, of it
        the one nearest the foot's last offset; a lone toe that sits above the last offset
        by more than ``slip_tolerance`` keeps the last (:func:`_foot_offset`). A toe whose
        own offset is more than ``slip_tolerance`` from the foot's is re-felt with it. (A
        median of the toes' offsets, tried first, is fooled by a pair of toes sliding
        together: of four it falls between the pair and the rest.) Without this a toe that
        slid on a corner kept its felt height, and every toe felt after it, and every later
        landing, inherited its error.
        """
        felt = self.felt_toes[side]
        forces = np.asarray(estimate.feet[side].forces, dtype=float)
        # Forgotten once below refeel_force for longer than refeel_delay.
        self._unloaded[side], gone = self._unloaded_toes(forces, self._unloaded[side])
        felt[gone] = np.nan
        loaded = _loaded_toes(estimate, side)
        known = loaded & np.isfinite(felt)
        relanded = not known.any()
        if relanded:
            known = self._relanded_toes(estimate, side, loaded)
        if known.any():
            self._refeel_toes(
                estimate, side, forces, known, loaded & ~np.isfinite(felt), not relanded
            )
        # Where each bearing, felt toe stands now, for a re-landing after a bounce.
        bearing = loaded & np.isfinite(felt)
        self._last_felt[side][bearing] = felt[bearing]
        self._last_contact[side][bearing] = estimate.contacts[side][bearing]

    def _refeel_toes(
        self,
        estimate: RobotEstimate,
        side: str,
        forces: NDArray,
        known: NDArray,
        new: NDArray,
        keep_last: bool,
    ) -> None:
        """Feel a support foot's new and slipped toes with its offset (its known toes').

        Args:
            estimate: The robot's estimate.
            side: The support foot.
            forces: The foot's toe loads (``TOES`` order) [N].
            known: Its bearing toes already felt.
            new: Its bearing toes not felt.
            keep_last: Keep the foot's last offset when no two known toes agree and all
                sit above it (:func:`_foot_offset`); not for toes that re-landed.
        """
        felt = self.felt_toes[side]
        z = estimate.contacts[side][:, 2]
        offsets = felt[known] - z[known]
        offset = _foot_offset(
            offsets, self._toe_offset[side], self.landing_params.slip_tolerance, keep_last
        )
        self._toe_offset[side] = offset
        slipped = np.zeros_like(known)
        slipped[known] = np.abs(offsets - offset) > self.landing_params.slip_tolerance
        refelt = new | slipped
        if not refelt.any():
            return
        felt[refelt] = z[refelt] + offset
        if self.landing_params.enabled:
            height = _weighted_height(felt, forces, np.isfinite(felt))
            if height is not None:
                self.felt[side] = height

    def _reset_toe_memory(self, side: str) -> None:
        """A foot that starts standing where it landed: no toe unloaded, none bore before."""
        self._unloaded[side] = np.zeros(len(TOES))
        self._last_felt[side] = np.full(len(TOES), np.nan)
        self._last_contact[side] = np.full((len(TOES), 3), np.nan)

    def _relanded_toes(self, estimate: RobotEstimate, side: str, loaded: NDArray) -> NDArray:
        """Toes of a support foot with no felt toe left that bear where they last bore.

        A stance foot can bounce clear of the ground (both feet are in the air for tens of
        milliseconds after a hard landing), or roll off the corner it stood across: all its
        toes are forgotten, and with no felt toe it cannot be felt again, nor can the next
        landing be measured against it; the odometry, which drifts through such a flight,
        then carries the felt ground on. A toe that comes down where it last bore, as the
        odometry saw it, is on the ground it was felt on: it takes its felt height back,
        and with it the foot's offset is measured anew, so the drift of the flight cancels.
        The drift is common to the toes that came down where they bore: the largest group
        of toes whose height changes agree within ``slip_tolerance`` is taken (of equal
        groups, the one with the least change); a toe outside it (it slipped off an edge)
        is felt anew through them. Restored in ``felt_toes``.

        "Where it last bore": a lone toe within ``reland_tolerance`` of that point in x and
        y and ``reland_drift`` in height (12 mm each); two or more toes that agree, within
        ``reland_pair_tolerance`` (25 mm) and ``reland_pair_drift`` (20 mm). The odometry
        drifts more than 12 mm through some flights (14 mm in height; 20 mm in x when the
        held foot bounced off the ground: seeds 148, 190, 4 and 59 of the 4 cm fields with
        the stance reference), and a foot that re-lands brings its toes down together, with
        the same drift; a lone toe that far from where it bore has more often slid there
        (seeds 35 and 165: 17.7 and 14.5 mm down a riser, taken back with 20 mm for every
        toe).

        Returns:
            The toes that re-landed (bool, ``TOES`` order).
        """
        p = self.landing_params
        none = np.zeros(len(TOES), dtype=bool)
        if p.reland_tolerance <= 0 or not p.enabled:
            return none
        step = estimate.contacts[side] - self._last_contact[side]
        dxy = np.nan_to_num(np.max(np.abs(step[:, :2]), axis=1), nan=np.inf)
        dz = np.nan_to_num(step[:, 2], nan=np.inf)
        candidates = loaded & np.isfinite(self._last_felt[side])
        candidates &= (dxy <= p.reland_pair_tolerance) & (np.abs(dz) <= p.reland_pair_drift)
        near = (dxy <= p.reland_tolerance) & (np.abs(dz) <= p.reland_drift)
        groups = [
            candidates & (np.abs(dz - dz[j]) <= p.slip_tolerance)
            for j in np.flatnonzero(candidates)
        ]
        # A lone toe within the single toe's bounds; two or more that agree, the pair's.
        groups = [g for g in groups if g.sum() >= 2 or (g & near).any()]
        if not groups:
            return none
        back = max(groups, key=lambda g: (int(g.sum()), -float(np.abs(dz[g]).mean())))
        self.felt_toes[side][back] = self._last_felt[side][back]
        return back

    def _odometry_correction(self, estimate: RobotEstimate, side: str) -> float | None:
        """Felt minus estimated height of a support foot's loaded, felt toes [m].

        Load-weighted; None when none of its loaded toes has been felt. Added to the
        odometry's heights it gives the felt ground's: its drift cancels.
        """
        loaded = _loaded_toes(estimate, side) & np.isfinite(self.felt_toes[side])
        if not loaded.any():
            return None
        forces = np.asarray(estimate.feet[side].forces, dtype=float)
        return float(
            np.average(
                self.felt_toes[side][loaded] - estimate.contacts[side][loaded, 2],
                weights=np.maximum(forces[loaded], 1e-6),
            )
        )

    def _forget_candidate_toes(self, estimate: RobotEstimate, side: str) -> None:
        """Forget the landing foot's felt toes that stopped bearing (as a support foot's).

        A landing foot can bounce off what it first touched: its rear toes on a step's
        corner, say, then, after a flight, on the lower level. The toes felt on the corner
        are not where the foot stands; kept, they became its felt toes, and every later
        height was measured against them (the −4 cm course felt 38 mm off with an 8 cm
        swing apex). A toe below ``refeel_force`` for longer than ``refeel_delay`` is
        dropped from the candidate; a candidate left with under two toes is dropped whole,
        and the next snapshot with two bearing toes is taken instead.
        """
        forces = np.asarray(estimate.feet[side].forces, dtype=float)
        self._landing_unloaded, gone = self._unloaded_toes(forces, self._landing_unloaded)
        if self._felt_candidate is None or not gone.any():
            return
        self._felt_candidate = np.where(gone, np.nan, self._felt_candidate)
        if int(np.isfinite(self._felt_candidate).sum()) < 2:
            self._felt_candidate, self._felt_imbalance = None, math.inf
            self._landing_unloaded = np.zeros(len(TOES))

    def _unloaded_toes(self, forces: NDArray, unloaded: NDArray) -> tuple[NDArray, NDArray]:
        """The toes' times below ``refeel_force`` [s], and which are past ``refeel_delay``.

        Args:
            forces: The toes' loads (``TOES`` order) [N].
            unloaded: Their times below ``refeel_force`` until the last period [s].

        Returns:
            The times updated by this period, and the toes to forget (all of them at once
            when ``refeel_delay`` is 0; the tolerance keeps a delay of n periods n periods
            long despite the float sum).
        """
        p = self.landing_params
        below = forces < p.refeel_force
        unloaded = np.where(below, unloaded + self.dt, 0.0)
        return unloaded, below & (unloaded > p.refeel_delay + 1e-9)

    def _felt_height(self, toes: NDArray | None) -> float | None:
        """The felt height of a foot from its felt toes (load-weighted)."""
        if toes is None:
            return None
        return _weighted_height(toes, self._felt_forces, np.isfinite(toes))

    def _new_single_support(self, stance: str, estimate: RobotEstimate) -> LandingRecord | None:
        """A new single support on ``stance``: the landing (if any) of that foot ends.

        Returns:
            The ended landing's record, for :meth:`_feel_support_feet` to complete once the
            stance foot is felt this period (None: none ended, or the landing phase is off,
            whose record keeps the double support's snapshot).
        """
        landing = self._landing
        ended = None
        if landing is not None and landing.record.side == stance:
            rec = landing.record
            contacts = estimate.contacts[stance]
            felt = self._felt_height(self._felt_candidate)
            if felt is None:  # never both feet loaded: the odometry's height, corrected
                z = contacts[:, 2] + self._correction  # as the last support foot's was
                loaded = _loaded_toes(estimate, stance)
                felt = _weighted_height(z, estimate.feet[stance].forces, loaded)
                self._felt_candidate = np.where(loaded, z, np.nan)
                self._felt_offset = self._correction
                felt = float(z.mean()) if felt is None else felt
            rec.felt_height = felt
            rec.felt_toes = self._felt_candidate.copy()
            rec.p_world_foot = contacts.mean(axis=0)
            if self.landing_params.enabled:
                self.felt[stance] = rec.felt_height
                self.felt_toes[stance] = self._felt_candidate.copy()
                self._toe_offset[stance] = self._felt_offset
                self._reset_toe_memory(stance)
                ended = rec
                if not self._frozen:
                    T = (
                        self.targets.T_world_left
                        if stance == "left"
                        else self.targets.T_world_right
                    )
                    self._freeze(stance, estimate, T, landing.x2)
            self._landing = None
            self._frozen = False
            self._felt_candidate, self._felt_imbalance = None, math.inf
            self._landing_unloaded = np.zeros(len(TOES))
        elif landing is not None:  # a landing that never ended (should not happen)
            self._landing = None
        return ended
