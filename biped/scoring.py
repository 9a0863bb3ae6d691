"""Scoring a walk against MuJoCo's truth: impact peaks, the felt ground against the true one.

Only :mod:`biped.episodes` calls it, once a control step; nothing here reaches the
controller.
"""

from __future__ import annotations

import numpy as np

from biped.sim import BipedSim
from biped.truth import GroundContacts
from pcfs.errors import check_non_negative
from walking import WalkingController

__all__ = [
    "IMPACT_WINDOW",
    "MIN_FLIGHT",
    "SCORED_KEYS",
    "SURPRISE_TOLERANCE",
    "UNSENSED_FORCE",
    "ImpactMonitor",
    "score_step",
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

#: The keys of :meth:`ImpactMonitor.finish`.
SCORED_KEYS = (
    "rows",
    "landings",
    "peak_impact_N",
    "max_landing_height_error_m",
    "mean_force_convergence_s",
)


def score_step(
    k: int,
    sim: BipedSim,
    estimate,
    walker: WalkingController,
    walking: bool,
    base: np.ndarray,
    figures: tuple,
    impacts: ImpactMonitor,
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


class ImpactMonitor:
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
        """The walk's landing figures: one row a landing, the peaks, the worst felt toe.

        Returns:
            The :data:`SCORED_KEYS`: ``rows`` (the landing log), ``landings`` (true
            touchdowns), ``peak_impact_N`` [N], ``max_landing_height_error_m`` [m] and
            ``mean_force_convergence_s`` [s] (None where there is none).
        """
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
