"""The walking controller: plan, land, stabilize, whole-body IK, joint targets.

Each control step::

    estimate ──► planner.update (re-anchor, replan) ──► targets(τ)
             ├─► landing phase (swing foot height from its springs, felt ground) ──┐
             └─► stabilizer (DCM) ──► CoM command ──────────────────────────────► WholeBodyIK

``τ`` is the plan's clock: it follows the simulation time but waits at a planned
touchdown until the landing foot's force has converged (:mod:`walking.clock`). The felt
ground the landings are planned onto is :mod:`walking.felt_ground`'s.
"""

from __future__ import annotations

import math
import time
from collections import defaultdict

import numpy as np
from numpy.typing import NDArray

from walking.clock import PlanClock
from walking.felt_ground import FeltGround, loaded_toes
from walking.foot_tilt import contact_tilt, measured_tilt, retilt, tilt_matrix
from walking.gait import GaitParams, WalkCommand
from walking.landing import FootLanding, LandingParams, LandingRecord
from walking.observer import ComObserver
from walking.planner import PlannedTargets, WalkPlanner
from walking.robot import RobotDescription
from walking.stabilizer import DcmStabilizer
from walking.state import RobotEstimate, Snapshot

__all__ = ["WalkingController"]

_OTHER = {"left": "right", "right": "left"}


def _smoothstep(x: float) -> float:
    x = min(1.0, max(0.0, x))
    return x * x * (3.0 - 2.0 * x)


class WalkingController:
    """Walks a biped on a command, landing each swing foot under force control.

    Args:
        robot: The robot (the G1's: :func:`biped.robot.g1_robot`).
        gait: Gait parameters.
        stabilizer: DCM stabilizer (``gain=0``: open loop).
        dt: Control period [s].
        landing: Landing phase (``mode="off"``: the flat-ground walk, no force control).
    """

    def __init__(
        self,
        robot: RobotDescription,
        gait: GaitParams = GaitParams(),
        stabilizer: DcmStabilizer = DcmStabilizer(),
        dt: float = 0.005,
        landing: LandingParams = LandingParams(),
    ) -> None:
        self.robot, self.gait, self.stabilizer, self.dt = robot, gait, stabilizer, dt
        self.landing_params = landing
        self.ik = robot.whole_body_ik(dt)
        self.planner = WalkPlanner(self.ik.robot, gait)
        self.weight = float(self.ik.robot.total_mass()) * 9.81  # [N]
        self.targets: PlannedTargets | None = None
        self.c_cmd = np.zeros(3)
        self.observer = (
            None
            if stabilizer.com_observer is None
            else ComObserver(self.planner.omega, dt, stabilizer.com_observer)
        )
        self.clock = PlanClock(self.planner, landing, dt)  # the plan's clock τ
        self.landings: list[LandingRecord] = []
        self._landing: FootLanding | None = None
        self._support: str | None = None
        self._ground0 = 0.0  # start ground height (mean contact height) [m]
        self._frame_above_ground = 0.0  # foot frame over its contacts, standing [m]
        sides = robot.foot_sides
        self.offset = {side: 0.0 for side in sides}  # stance command offsets [m]
        # The felt ground under each toe and foot, in the frame of the first stance.
        self.ground = FeltGround(landing, dt, sides, len(robot.toes))
        # Foot tilts about the sole centre (roll, pitch) [rad]: frozen at the stance, and
        # the landing foot's current one.
        self.tilt = {side: np.zeros(2) for side in sides}
        # Servo stiffness scale per joint (joint_names order), asked of the robot.
        self.servo_scale = np.ones(len(robot.joint_names))
        self._frozen = False  # the landing foot is held (force control ended)
        self._joint_index = {name: i for i, name in enumerate(robot.joint_names)}
        self._com_height = 0.0  # CoM height offset following the felt ground [m]
        self._front = robot.front_mask  # front toes (toe order)
        self._toe_xy = robot.toe_xy_array  # about the sole centre, foot frame [m]
        self.timings: dict[str, float] = defaultdict(float)  # wall time per stage [s]

    def start(self, snapshot: Snapshot, estimate: RobotEstimate, command: WalkCommand) -> NDArray:
        """Start walking from the current (standing) state; returns the joint targets."""
        joints = snapshot.joints(self.robot.joint_names)
        self.ik.reset(estimate.p_world_base, estimate.quat_world_base, joints)
        self.clock.start(snapshot.time)
        self.planner.start(
            command, estimate.T_world_feet["left"], estimate.T_world_feet["right"], snapshot.time
        )
        sides = self.robot.foot_sides
        heights = self.ground.start(estimate)
        self._ground0 = 0.5 * (heights["left"] + heights["right"])
        # The plan is planar: each foot's height is an offset on it, first where it stands.
        self.offset = {side: float(estimate.T_world_feet[side][2, 3]) for side in sides}
        self._frame_above_ground = float(
            np.mean([self.offset[side] - heights[side] for side in sides])
        )
        # Start the CoM height where it is and lower it to the walking height smoothly: a
        # step in the command drops the robot into free fall for tens of milliseconds.
        com_z = float(self.planner.trajectory.get_p_world_CoM(self.clock.tau)[2])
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

    # ---------------------------------------------------------------------- one step
    def step(self, snapshot: Snapshot, estimate: RobotEstimate, advance: bool = True) -> NDArray:
        """One control step; returns the joint targets (``robot.joint_names`` order) [rad]."""
        start = time.perf_counter()
        if advance:
            self.clock.advance(self._landing)
        tau = self.clock.tau
        omega = self.planner.omega
        dcm_error = None
        p_com, v_com = self._com_state(estimate)
        if self.targets is not None:
            plan = self.targets
            dcm_error = (p_com[:2] + v_com[:2] / omega) - (
                plan.p_world_CoM[:2] + plan.v_world_CoM[:2] / omega
            )
        if tau - self.clock.last_wait < self.landing_params.adjust_hold:
            # The plan waited for a landing: its DCM lags the robot's by the wait, which is
            # no push to step against.
            dcm_error = None
        self.planner.update(tau, estimate.T_world_feet, dcm_error)
        self.targets = target = self.planner.targets(tau)
        planned = time.perf_counter()
        T_left, T_right = self._land(snapshot.time, estimate, target)
        self.c_cmd = self.stabilizer.com_command(
            target.p_world_CoM, target.v_world_CoM, p_com, v_com, self.planner.omega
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
        tau = self.clock.tau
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
        progress, t1 = self.clock.progress(support)
        share = _smoothstep(progress) if support == "both" else 0.0
        if stance is not None and support != "both":
            swing = _OTHER[stance]
            if self._landing is None and progress >= p.start_fraction:
                record = LandingRecord(
                    side=swing,
                    start_time=t,
                    planned_touchdown_time=t + (t1 - tau),
                    predicted_height=self.ground.felt[stance],
                )
                self.landings.append(record)
                self._landing = FootLanding(p, self.dt, record, estimate.load(swing))
        if p.enabled and stance is not None:
            self.tilt[stance] = retilt(
                self.tilt[stance],
                measured_tilt(T[stance], estimate.T_world_feet[stance]),
                loaded_toes(estimate, stance),
                self._front,
                p,
                self.dt,
            )
        # Heights: stance feet at their frozen offsets, the swing foot from its lift-off
        # offset to the predicted ground, then under force control.
        z_cmd = {}
        tilt = {side: self.tilt[side].copy() for side in self.robot.foot_sides}
        for side in self.robot.foot_sides:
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
                past = self.clock.past_touchdown(support)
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
                        conformed = bool(np.all(loaded_toes(estimate, swing, 5.0)))
                        late = t - landing.record.touchdown_time >= p.conform_time
                        if past and landing.supporting and (conformed or late):
                            self._freeze(swing, estimate, T[swing], x2)
                            tilt[swing] = self.tilt[swing]
            else:
                z_cmd[swing] = z_ref
        corrections = self._feel_support_feet(estimate, support, stance, landing, ended)
        # The felt ground: in double support, the landing foot's toes measured against the
        # stance foot's, from the same kinematic snapshot (FeltGround.feel_landing).
        if support == "both" and landing is not None and stance is not None:
            # The stance foot is a support foot here.
            self.ground.feel_landing(estimate, landing.record.side, stance, corrections[stance])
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
                felt_new = self.ground.candidate_height()
                h_new = h if felt_new is None else felt_new
            h = (1 - share) * h + share * h_new
        a = 1.0 - math.exp(-self.dt / p.com_height_time_constant)
        self._com_height += a * (h - self._com_height)
        for side in self.robot.foot_sides:
            T[side][2, 3] = z_cmd[side]
            if p.enabled:
                T[side][:3, :3] = T[side][:3, :3] @ tilt_matrix(tilt[side])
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

        A landing that ended this period (its foot's single support began) is recorded
        with what its foot feels then, once felt here (:meth:`FeltGround.feel_supports`).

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
        sides = [
            side
            for side in self.robot.foot_sides
            if not (landing is not None and side == landing.record.side)
            and not (stance is not None and support != "both" and side != stance)  # swing
        ]
        corrections = self.ground.feel_supports(estimate, sides)
        if ended is not None:
            ended.felt_toes = self.ground.felt_toes[ended.side].copy()
            ended.felt_height = self.ground.felt[ended.side]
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
        return self.ground.felt[side]

    def _freeze(self, side: str, estimate: RobotEstimate, T_plan: NDArray, x2: float) -> None:
        """End the force control of a landed foot: hold its height and its orientation.

        The foot's orientation as it conformed becomes its stance orientation, and the
        ankle stiffens again around it.
        """
        self.offset[side] = x2 - float(T_plan[2, 3])
        tilt = measured_tilt(T_plan, estimate.T_world_feet[side])
        loaded = loaded_toes(estimate, side, 5.0)
        if 2 <= int(loaded.sum()) < len(self.robot.toes):
            heights = estimate.contacts[side][:, 2]
            roll_weight = self.landing_params.roll_weight
            tilt = contact_tilt(self._toe_xy, heights, loaded, tilt[1], roll_weight)
        p_max = self.landing_params.max_tilt
        self.tilt[side] = np.clip(tilt, -p_max, p_max)
        self._set_ankle_scale(side, 1.0)
        self._frozen = True

    def _set_ankle_scale(self, side: str, scale: float) -> None:
        """Ask for ``scale`` times the nominal stiffness of a foot's ankle servos."""
        for name in self.robot.ankle_joints[side]:
            self.servo_scale[self._joint_index[name]] = scale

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
            rec.felt_height, rec.felt_toes = self.ground.landed(estimate, stance)
            rec.p_world_foot = estimate.contacts[stance].mean(axis=0)
            if self.landing_params.enabled:
                self.ground.stand_on_landing(stance, rec.felt_height)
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
            self.ground.clear_candidate()
        elif landing is not None:  # a landing that never ended (should not happen)
            self._landing = None
        return ended
