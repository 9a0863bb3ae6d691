"""State estimation from the sensing snapshot: base pose, CoM, ZMP from the springs.

* Orientation: the IMU's.
* Position: leg kinematics from the loaded toes. A toe that carries load is taken as not
  moving; its contact point's world position (its *anchor*) is fixed when it becomes
  loaded (above ``toe_load_on``) and kept until its load falls below ``toe_load_off``
  (hysteresis: a foot that unloads for an instant, e.g. when the robot lowers itself, keeps
  its anchors). The base follows as ``anchor - (contact relative to the base)``, the toes'
  measured compression included, load-weighted over the anchored toes. Per toe rather than
  per foot, so that a foot rolling onto its front toes does not drag the estimate.
  The ground gives under a toe's load (``ground_compliance``): the anchor is the ground's
  unloaded surface, and a toe's contact sits under it by the compliance times its load.
  Without this, a toe felt lightly loaded reads higher than the same ground under a
  heavily loaded toe, and the felt ground creeps up landing after landing.
* CoM: placo's, at the estimated state; its velocity by a filtered finite difference.
* ZMP: :mod:`pcfs.zmp` over the eight toes, their loads from the spring displacements.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from biped.g1 import FOOT_SIDES, JOINT_NAMES, TOES, PcfsFootParams
from biped.kinematics import load_placo_robot, placo_frame, set_placo_state
from pcfs.errors import InvalidParameterError, check_non_negative, check_positive
from pcfs.landing import LowPassFilter
from pcfs.zmp import center_of_pressure, combined_zmp, contact_loads
from walking.state import RobotEstimate, Snapshot

__all__ = ["RobotEstimate", "StateEstimator"]


def _robust_mean(steps: NDArray, weights: NDArray, tolerance: float) -> NDArray:
    """Weighted mean of the rows of ``steps`` within ``tolerance`` of their weighted median.

    The median is taken per axis; rows farther than ``tolerance`` (Euclidean) from it are
    left out (all are kept if that would leave none).
    """
    median = np.array([_weighted_median(steps[:, k], weights) for k in range(steps.shape[1])])
    keep = np.linalg.norm(steps - median, axis=1) <= tolerance
    if not keep.any():
        keep[:] = True
    return np.average(steps[keep], axis=0, weights=weights[keep])


def _weighted_median(values: NDArray, weights: NDArray) -> float:
    """The value at half the total weight (the lower one on a tie)."""
    order = np.argsort(values)
    cumulative = np.cumsum(weights[order])
    return float(values[order][np.searchsorted(cumulative, 0.5 * cumulative[-1])])


class StateEstimator:
    """Estimates the base, CoM and ZMP from :class:`Snapshot` s only.

    Args:
        foot: The PCFS foot parameters (toe stiffness, damping, mass).
        dt: Update period [s].
        min_load: Load above which a foot counts as on the ground (ZMP) [N].
        com_velocity_cutoff: Filter of the CoM velocity [rad/s].
        toe_load_on: Load that anchors a toe [N].
        toe_load_off: Load below which a toe loses its anchor [N].
        slip_tolerance: An anchored toe whose motion in one update differs from the
            others' (their weighted median) by more than this is slipping, and is left
            out of that update [m].
        ground_compliance: How far the ground gives under a toe, per newton of its load
            [m/N]. The default is the scenes' rigid ground (MuJoCo contacts with a 4 ms
            time constant) as measured under the toes of a walking G1: the median of
            penetration over normal force, 3.6e-6 m/N (0.36 mm under a 100 N toe).
        hold_foot: With no toe anchored (a foot bouncing off as the other lifts, or both
            in flight), move the base so that the foot that bore the most at the last
            anchored update stays still, rather than the base (False: the base stands
            still). Over sixteen unknown steps of ±4 cm (the spring-ZMP observer, a 20 ms
            ``refeel_delay``), three landings felt 12 to 15 mm off after such a bounce with
            the base held; with the foot held, 2.5 to 2.7 mm.
    """

    def __init__(
        self,
        foot: PcfsFootParams = PcfsFootParams(),
        dt: float = 0.001,
        min_load: float = 30.0,
        com_velocity_cutoff: float = 60.0,
        toe_load_on: float = 15.0,
        toe_load_off: float = 6.0,
        slip_tolerance: float = 1.0e-3,
        ground_compliance: float = 3.6e-6,
        hold_foot: bool = True,
    ) -> None:
        self.foot = foot
        self.dt = check_positive("estimator dt [s]", dt)
        self.min_load = check_non_negative("min_load [N]", min_load)
        self.toe_load_off = check_non_negative("toe_load_off [N]", toe_load_off)
        self.toe_load_on = check_positive("toe_load_on [N]", toe_load_on)
        if self.toe_load_on < self.toe_load_off:
            raise InvalidParameterError(
                "toe_load_on [N]", toe_load_on, f">= toe_load_off ({toe_load_off!r} N)"
            )
        self.slip_tolerance = check_positive("slip_tolerance [m]", slip_tolerance)
        self.ground_compliance = check_non_negative("ground_compliance [m/N]", ground_compliance)
        if not isinstance(hold_foot, bool):
            raise InvalidParameterError("hold_foot", hold_foot, "True or False")
        self.hold_foot = hold_foot
        cutoff = check_positive("com_velocity_cutoff [rad/s]", com_velocity_cutoff)
        self.robot = load_placo_robot(foot)
        self._velocity = LowPassFilter(cutoff, dt, np.zeros(3))
        self._anchored = self._no_anchors()
        self._last_relative: dict[str, NDArray] | None = None
        self._p_base = np.zeros(3)
        self._last_com: NDArray | None = None
        self._last_feet: dict[str, NDArray] | None = None  # feet frames relative to the base
        self._held_side: str | None = None  # the foot that bore most at the last anchored update
        self.estimate: RobotEstimate | None = None

    def reset(self, snapshot: Snapshot, p_world_base: NDArray) -> RobotEstimate:
        """Start from a known base position (the odometry origin) [m]."""
        self._p_base = np.asarray(p_world_base, dtype=float).copy()
        self._anchored = self._no_anchors()
        self._last_relative = None
        self._last_com = None
        self._last_feet = None
        self._held_side = None
        self._velocity.output = np.zeros(3)
        return self.update(snapshot)

    @staticmethod
    def _no_anchors() -> dict[str, NDArray]:
        return {side: np.zeros(len(TOES), dtype=bool) for side in FOOT_SIDES}

    def _relative_contacts(self, snapshot: Snapshot) -> dict[str, NDArray]:
        """Toe sphere centres relative to the base origin, world axes, compression included.

        Also keeps the feet frames relative to the base (``self._relative_feet``).
        """
        set_placo_state(self.robot, np.zeros(3), snapshot.orientation, snapshot.joints(JOINT_NAMES))
        self._relative_feet = {side: placo_frame(self.robot, f"{side}_foot") for side in FOOT_SIDES}
        out = {}
        for i, side in enumerate(FOOT_SIDES):
            points = []
            for j, toe in enumerate(TOES):
                frame = placo_frame(self.robot, f"{side}_toe_{toe}")
                # A compressed toe (d > 0) has slid up the foot by d from its rest frame; the
                # point kept is the centre of its contact sphere, whose height over the
                # ground does not change as the foot tilts and the sphere rolls.
                d = snapshot.toe_displacements[i, j] + self.foot.toe_radius
                points.append(frame[:3, 3] + frame[:3, 2] * d)
            out[side] = np.array(points)
        return out

    def update(self, snapshot: Snapshot) -> RobotEstimate:
        """Fold in one snapshot; returns the new estimate."""
        relative = self._relative_contacts(snapshot)
        preload = self.foot.toe_mass * 9.81
        loads = {
            side: contact_loads(
                snapshot.toe_displacements[i],
                self.foot.toe_stiffness,
                preload,
                snapshot.toe_rates[i],
                self.foot.toe_damping,
            )
            for i, side in enumerate(FOOT_SIDES)
        }
        # The ground's unloaded surface under each toe, relative to the base: the contact
        # point raised by the ground's give under the toe's load.
        for side in FOOT_SIDES:
            relative[side][:, 2] += self.ground_compliance * np.maximum(loads[side], 0.0)
        steps, weights = [], []
        last = self._last_relative
        for side in FOOT_SIDES:
            anchored = self._anchored[side]
            for j in range(len(TOES)):
                load = loads[side][j]
                if anchored[j] and load < self.toe_load_off:
                    anchored[j] = False
                elif anchored[j] and last is not None:
                    # An anchored toe stands still: the base moved by minus its motion
                    # relative to the base.
                    steps.append(last[side][j] - relative[side][j])
                    weights.append(max(load, 1e-3))
                elif not anchored[j] and load >= self.toe_load_on:
                    anchored[j] = True  # from the next update on
        if steps:
            self._p_base = self._p_base + _robust_mean(
                np.array(steps), np.array(weights), self.slip_tolerance
            )
            self._held_side = max(FOOT_SIDES, key=lambda side: float(np.sum(loads[side])))
        elif self.hold_foot and self._held_side is not None and self._last_feet is not None:
            # No toe anchored: the foot that bore last stands still instead of the base.
            side = self._held_side
            self._p_base = self._p_base + (
                self._last_feet[side][:3, 3] - self._relative_feet[side][:3, 3]
            )
        self._last_feet = self._relative_feet  # rebuilt, never changed in place, each update
        self._last_relative = relative
        p_base = self._p_base
        # CoM at the estimated state (the placo state has the base at the origin).
        com = np.asarray(self.robot.com_world()) + p_base
        if self._last_com is not None:
            self._velocity.update((com - self._last_com) / self.dt)
        self._last_com = com
        # Contact points on the unloaded ground: under the sphere centres by one radius.
        down = np.array([0.0, 0.0, self.foot.toe_radius])
        contacts = {side: relative[side] + p_base - down for side in FOOT_SIDES}
        feet_poses = {}
        for side in FOOT_SIDES:
            pose = self._relative_feet[side].copy()
            pose[:3, 3] += p_base
            feet_poses[side] = pose
        feet = {
            side: center_of_pressure(contacts[side], loads[side], self.min_load / 4)
            for side in FOOT_SIDES
        }
        zmp = combined_zmp(feet.values(), self.min_load)
        self.estimate = RobotEstimate(
            time=snapshot.time,
            p_world_base=p_base.copy(),
            quat_world_base=snapshot.orientation.copy(),
            p_world_com=com,
            v_world_com=self._velocity.output.copy(),
            zmp=zmp.point,
            feet=feet,
            contacts=contacts,
            T_world_feet=feet_poses,
        )
        return self.estimate
