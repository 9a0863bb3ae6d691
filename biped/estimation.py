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

import math

import numpy as np
from numpy.typing import NDArray

from biped.g1 import FOOT_SIDES, JOINT_NAMES, TOES, PcfsFootParams
from biped.kinematics import PlacoState, load_placo_robot, placo_frame
from pcfs.errors import InvalidParameterError, check_non_negative, check_positive
from pcfs.landing import LowPassFilter
from pcfs.zmp import CopEstimate
from walking.state import RobotEstimate, Snapshot

__all__ = ["RobotEstimate", "StateEstimator"]


def _robust_mean(steps: NDArray, weights: NDArray, tolerance: float) -> NDArray:
    """Weighted mean of the rows of ``steps`` within ``tolerance`` of their weighted median.

    The median is taken per axis; rows farther than ``tolerance`` (Euclidean) from it are
    left out (all are kept if that would leave none).

    On plain floats (a few toes: NumPy's call overhead was most of its cost), in the order
    of operations of the NumPy formulation, so that it gives the same bits:
    ``np.average(steps[keep], axis=0, weights=weights[keep])`` sums each column row by row
    and the weights pairwise (NumPy's pairwise sum, which differs from a running sum from
    eight terms on); the per-axis median is ``_weighted_median``'s.
    """
    rows = steps.tolist()
    w = weights.tolist()
    median = [_weighted_median([r[k] for r in rows], w) for k in range(3)]
    mx, my, mz = median
    keep = [
        math.sqrt((x - mx) * (x - mx) + (y - my) * (y - my) + (z - mz) * (z - mz)) <= tolerance
        for x, y, z in rows
    ]
    if not any(keep):
        keep = [True] * len(rows)
    kept = [(r, wi) for r, wi, k in zip(rows, w, keep, strict=True) if k]
    scale = _numpy_sum([wi for _, wi in kept])
    (x0, y0, z0), w0 = kept[0]
    sx, sy, sz = x0 * w0, y0 * w0, z0 * w0
    for (x, y, z), wi in kept[1:]:
        sx += x * wi
        sy += y * wi
        sz += z * wi
    return np.array([sx / scale, sy / scale, sz / scale])


def _numpy_sum(values: list[float]) -> float:
    """``np.sum`` of a 1-D float64 array of at most 15 values, bit for bit.

    NumPy sums fewer than eight values one after the other, and from eight on in eight
    running partial sums combined pairwise.
    """
    n = len(values)
    if n < 8:
        total = 0.0
        for v in values:
            total += v
        return total
    if n >= 16:
        return float(np.sum(values))
    r = values[:8]
    total = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    for v in values[8:]:
        total += v
    return total


def _weighted_median(values: list[float], weights: list[float]) -> float:
    """The value at half the total weight (the lower one on a tie).

    ``values[order][searchsorted(cumsum(weights[order]), half the total)]``, ``order``
    sorting the values (stably).
    """
    order = sorted(range(len(values)), key=values.__getitem__)
    cumulative = []
    total = 0.0
    for i in order:
        total += weights[i]
        cumulative.append(total)
    half = 0.5 * total
    for i, c in zip(order, cumulative, strict=True):
        if c >= half:
            return values[i]
    return values[order[-1]]  # a NaN weight: searchsorted's end, clipped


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
        self._kinematics = PlacoState(self.robot, JOINT_NAMES)
        self._foot_frames = {side: f"{side}_foot" for side in FOOT_SIDES}
        self._toe_frames = [f"{side}_toe_{toe}" for side in FOOT_SIDES for toe in TOES]
        for name in (*self._foot_frames.values(), *self._toe_frames):
            placo_frame(self.robot, name)  # raises if the URDF lacks it
        self._down = np.array([0.0, 0.0, foot.toe_radius])
        self._preload = foot.toe_mass * 9.81  # a toe's weight below its spring [N]
        check_positive("toe stiffness [N/m]", foot.toe_stiffness)
        self._velocity = LowPassFilter(cutoff, dt, np.zeros(3))
        self._anchored = self._no_anchors()
        self._last_relative: NDArray | None = None  # (side, toe, 3) [m]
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
    def _no_anchors() -> NDArray:
        return np.zeros((len(FOOT_SIDES), len(TOES)), dtype=bool)  # (side, toe)

    def _relative_contacts(self, snapshot: Snapshot) -> NDArray:
        """Toe sphere centres relative to the base origin, world axes, compression included.

        Returns:
            ``(side, toe, 3)`` [m] (``FOOT_SIDES`` × ``TOES``). Also keeps the feet frames
            relative to the base (``self._relative_feet``).
        """
        self._kinematics.set_state(snapshot.orientation, snapshot.joint_positions)
        robot = self.robot
        self._relative_feet = {
            side: np.asarray(robot.get_T_world_frame(name))
            for side, name in self._foot_frames.items()
        }
        frames = np.array([robot.get_T_world_frame(name) for name in self._toe_frames])
        frames = frames.reshape(len(FOOT_SIDES), len(TOES), 4, 4)
        # A compressed toe (d > 0) has slid up the foot by d from its rest frame; the point
        # kept is the centre of its contact sphere, whose height over the ground does not
        # change as the foot tilts and the sphere rolls.
        d = snapshot.toe_displacements + self.foot.toe_radius
        return frames[:, :, :3, 3] + frames[:, :, :3, 2] * d[:, :, None]

    def update(self, snapshot: Snapshot) -> RobotEstimate:
        """Fold in one snapshot; returns the new estimate."""
        relative = self._relative_contacts(snapshot)
        # The toes' loads, (side, toe) [N]: pcfs.zmp.contact_loads's arithmetic, inline.
        foot = self.foot
        loads = foot.toe_stiffness * snapshot.toe_displacements + self._preload
        loads = np.maximum(loads + foot.toe_damping * snapshot.toe_rates, 0.0)
        if not np.isfinite(loads).all():
            raise InvalidParameterError("contact forces [N]", loads, "finite and >= 0")
        # The ground's unloaded surface under each toe, relative to the base: the contact
        # point raised by the ground's give under the toe's load.
        relative[:, :, 2] += self.ground_compliance * np.maximum(loads, 0.0)
        anchored = self._anchored
        last = self._last_relative
        # Per toe: an anchored one under toe_load_off loses its anchor; an anchored one
        # stands still, and the base moved by minus its motion relative to the base; one
        # not anchored at toe_load_on or more is anchored from the next update on.
        lost = anchored & (loads < self.toe_load_off)
        still = anchored & ~lost
        self._anchored = (anchored & ~lost) | (~anchored & (loads >= self.toe_load_on))
        if last is not None and still.any():
            steps = last[still] - relative[still]  # (side, toe) order
            weights = np.maximum(loads[still], 1e-3)
            self._p_base = self._p_base + _robust_mean(steps, weights, self.slip_tolerance)
            left, right = (_numpy_sum(row) for row in loads.tolist())
            self._held_side = FOOT_SIDES[1] if right > left else FOOT_SIDES[0]  # max()'s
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
        points = relative + p_base - self._down
        contacts = dict(zip(FOOT_SIDES, points, strict=True))
        feet_poses = {}
        for side in FOOT_SIDES:
            pose = self._relative_feet[side].copy()
            pose[:3, 3] += p_base
            feet_poses[side] = pose
        feet = {
            side: _center_of_pressure(contacts[side], loads[i], self.min_load / 4)
            for i, side in enumerate(FOOT_SIDES)
        }
        zmp = _center_of_pressure(points.reshape(-1, 3), loads.reshape(-1), self.min_load)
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


def _center_of_pressure(points: NDArray, forces: NDArray, min_load: float) -> CopEstimate:
    """:func:`pcfs.zmp.center_of_pressure` of ``(n, 3)`` points and their ``(n,)`` loads.

    The same arithmetic, without its checks of the inputs (the loads here are finite and
    non-negative by construction, checked once an update).
    """
    load = float(forces.sum())
    if load < min_load or load <= 0.0:
        return CopEstimate(None, load, points, forces)
    return CopEstimate((forces[:, None] * points).sum(axis=0) / load, load, points, forces)
