"""The felt ground: each toe's ground as the PCFS springs felt it, against odometry drift.

The walking controller never sees the terrain. Each support foot's toes are *felt*: a
toe that bears where its foot's other toes are known is given their offset ``felt − z``
(felt ground minus the odometry's contact height; the odometry's drift is common to the
foot), so the felt ground stays the ground the toes stand on while the odometry drifts.
A landing foot is felt in double support against the stance foot, from the same
kinematic snapshot (its *candidate*), and becomes a support foot's felt toes when its
single support starts. :class:`FeltGround` keeps that bookkeeping: which toes are felt
and where, each foot's offset, the toes that stopped bearing, slid or re-landed, and
the odometry correction that the landing foot is measured with.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
from numpy.typing import NDArray

from walking.landing import LandingParams
from walking.state import RobotEstimate

__all__ = ["FeltGround", "loaded_toes"]


def loaded_toes(estimate: RobotEstimate, side: str, min_toe_load: float = 10.0) -> NDArray:
    """Which toes of a foot carry at least ``min_toe_load`` [N] (bool, toe order)."""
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
    through which the odometry drifts (:meth:`FeltGround._relanded_toes`).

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
    """Load-weighted mean of ``heights`` [m] over ``mask`` (None: under two toes)."""
    mask = mask & np.isfinite(heights)
    if int(mask.sum()) < 2:
        return None
    return _average(heights[mask], np.maximum(forces[mask], 1e-6))


def _average(values: NDArray, weights: NDArray) -> float:
    """``np.average(values, weights=weights)`` of 1-D arrays, without its checks (same bits)."""
    return float(np.multiply(values, weights).sum() / weights.sum())


class FeltGround:
    """The ground under each toe of a biped's feet, as felt by their springs.

    Heights are in the frame of the first stance (:meth:`start`), NaN where a toe is not
    felt.

    Args:
        params: The landing phase's parameters (its re-feeling and re-landing fields).
        dt: Control period [s].
        sides: The feet.
        toe_count: Toes per foot.

    Attributes:
        felt: Per foot, its felt height (load-weighted over its felt toes) [m].
        felt_toes: Per foot, the felt ground under each toe [m].
        toe_offset: Per support foot, the offset ``felt − z`` of its toes that stand
            still [m].
        correction: Felt minus odometry height, the last support foot's [m].
        candidate: The landing foot's toes felt in double support [m] (None: none yet).
    """

    def __init__(
        self, params: LandingParams, dt: float, sides: Iterable[str], toe_count: int
    ) -> None:
        self.params, self.dt = params, dt
        self.sides, self.toe_count = tuple(sides), int(toe_count)
        n = self.toe_count
        self.felt = {side: 0.0 for side in self.sides}
        self.felt_toes = {side: np.full(n, np.nan) for side in self.sides}
        self.toe_offset = {side: 0.0 for side in self.sides}
        self.correction = 0.0
        self.candidate: NDArray | None = None
        self.candidate_imbalance = math.inf  # load difference of the feet at that moment [N]
        self.candidate_forces = np.ones(n)  # the landing toes' loads at that moment [N]
        self.candidate_offset = 0.0  # the odometry correction they were felt with [m]
        # How long each toe of the landing foot has been below refeel_force [s].
        self._candidate_unloaded = np.zeros(n)
        # Per support foot, how long each toe has been below refeel_force [s].
        self._unloaded = {side: np.zeros(n) for side in self.sides}
        # Per support foot, each toe's felt height and odometry contact point when it last
        # bore, kept after it is forgotten (NaN: none since the foot landed) [m].
        self._last_felt = {side: np.full(n, np.nan) for side in self.sides}
        self._last_contact = {side: np.full((n, 3), np.nan) for side in self.sides}

    # ------------------------------------------------------------------ standing start
    def start(self, estimate: RobotEstimate) -> dict[str, float]:
        """Feel both feet where they stand: every toe at its odometry height.

        Returns:
            Per foot, its height (load-weighted over its loaded toes; the toes' mean
            when under two bear) [m], also its felt height.
        """
        heights = {}
        for side in self.sides:
            z = estimate.contacts[side][:, 2].copy()
            self.felt_toes[side] = z
            self.toe_offset[side] = 0.0
            self.reset_toe_memory(side)
            h = _weighted_height(z, estimate.feet[side].forces, loaded_toes(estimate, side))
            heights[side] = float(z.mean()) if h is None else h
        self.felt = dict(heights)
        return heights

    def reset_toe_memory(self, side: str) -> None:
        """A foot that starts standing where it landed: no toe unloaded, none bore before."""
        n = self.toe_count
        self._unloaded[side] = np.zeros(n)
        self._last_felt[side] = np.full(n, np.nan)
        self._last_contact[side] = np.full((n, 3), np.nan)

    # ------------------------------------------------------------------ support feet
    def feel_supports(
        self, estimate: RobotEstimate, sides: Iterable[str]
    ) -> dict[str, float | None]:
        """Feel this period's support feet (:meth:`feel_support_toes`).

        Stance toes that touch down after their foot landed (it rolled onto them), or that
        slid, are felt through the foot's toes already felt, from the same snapshot. A
        landing that ended this period is recorded with what its foot feels here: the toes
        felt in double support, and those that slid since (off an edge) or began to bear
        re-felt, as a support foot's are every period. The toes felt in double support
        alone were the ground at the moment the two loads were closest; a toe that slid
        off an edge after it kept its old height in the record, though not in the felt
        ground (11.8, 16.4 and 16.2 mm high on seeds 39, 78 and 107 of the 4 cm fields
        with the stance reference). A toe that slid down a riser and touches it is re-felt
        at its sphere's bottom, about one radius under the riser contact.

        Args:
            estimate: The robot's estimate.
            sides: The support feet.

        Returns:
            Per support foot, its odometry correction from this snapshot [m] (None: no
            loaded toe felt); the last that has one becomes :attr:`correction`.
        """
        corrections: dict[str, float | None] = {}
        for side in sides:
            self.feel_support_toes(estimate, side)
            corrections[side] = self.odometry_correction(estimate, side)
            if corrections[side] is not None:
                self.correction = corrections[side]
        return corrections

    def feel_support_toes(self, estimate: RobotEstimate, side: str) -> None:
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
        loaded = loaded_toes(estimate, side)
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
            forces: The foot's toe loads (toe order) [N].
            known: Its bearing toes already felt.
            new: Its bearing toes not felt.
            keep_last: Keep the foot's last offset when no two known toes agree and all
                sit above it (:func:`_foot_offset`); not for toes that re-landed.
        """
        felt = self.felt_toes[side]
        z = estimate.contacts[side][:, 2]
        offsets = felt[known] - z[known]
        offset = _foot_offset(offsets, self.toe_offset[side], self.params.slip_tolerance, keep_last)
        self.toe_offset[side] = offset
        slipped = np.zeros_like(known)
        slipped[known] = np.abs(offsets - offset) > self.params.slip_tolerance
        refelt = new | slipped
        if not refelt.any():
            return
        felt[refelt] = z[refelt] + offset
        if self.params.enabled:
            height = _weighted_height(felt, forces, np.isfinite(felt))
            if height is not None:
                self.felt[side] = height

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
            The toes that re-landed (bool, toe order).
        """
        p = self.params
        none = np.zeros(self.toe_count, dtype=bool)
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

    def odometry_correction(self, estimate: RobotEstimate, side: str) -> float | None:
        """Felt minus estimated height of a support foot's loaded, felt toes [m].

        Load-weighted; None when none of its loaded toes has been felt. Added to the
        odometry's heights it gives the felt ground's: its drift cancels.
        """
        loaded = loaded_toes(estimate, side) & np.isfinite(self.felt_toes[side])
        if not loaded.any():
            return None
        forces = np.asarray(estimate.feet[side].forces, dtype=float)
        return _average(
            self.felt_toes[side][loaded] - estimate.contacts[side][loaded, 2],
            np.maximum(forces[loaded], 1e-6),
        )

    def _unloaded_toes(self, forces: NDArray, unloaded: NDArray) -> tuple[NDArray, NDArray]:
        """The toes' times below ``refeel_force`` [s], and which are past ``refeel_delay``.

        Args:
            forces: The toes' loads (toe order) [N].
            unloaded: Their times below ``refeel_force`` until the last period [s].

        Returns:
            The times updated by this period, and the toes to forget (all of them at once
            when ``refeel_delay`` is 0; the tolerance keeps a delay of n periods n periods
            long despite the float sum).
        """
        p = self.params
        below = forces < p.refeel_force
        unloaded = np.where(below, unloaded + self.dt, 0.0)
        return unloaded, below & (unloaded > p.refeel_delay + 1e-9)

    # ------------------------------------------------------------------ the landing foot
    def feel_landing(
        self, estimate: RobotEstimate, side: str, stance: str, correction: float | None
    ) -> None:
        """Feel the landing foot in double support against the stance foot.

        Its toes' odometry heights with the stance foot's correction from the same
        snapshot (its drift cancels), kept where the two loads are closest: what the
        estimator's ground give leaves out (and the toes' model errors) then presses both
        feet in alike. Its toes that stopped bearing are forgotten first
        (:meth:`forget_candidate_toes`).

        Args:
            estimate: The robot's estimate.
            side: The landing foot.
            stance: The stance foot.
            correction: The stance foot's odometry correction this period [m] (None:
                none of its loaded toes felt; the candidate is left as it is).
        """
        self.forget_candidate_toes(estimate, side)
        land_loaded = loaded_toes(estimate, side)
        if correction is not None and land_loaded.sum() >= 2:
            imbalance = abs(estimate.load(side) - estimate.load(stance))
            if self.candidate is None or imbalance <= self.candidate_imbalance:
                toes = np.where(land_loaded, estimate.contacts[side][:, 2] + correction, np.nan)
                self.candidate = toes
                self.candidate_imbalance = imbalance
                self.candidate_offset = correction
                self.candidate_forces = np.asarray(estimate.feet[side].forces, dtype=float)

    def forget_candidate_toes(self, estimate: RobotEstimate, side: str) -> None:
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
        self._candidate_unloaded, gone = self._unloaded_toes(forces, self._candidate_unloaded)
        if self.candidate is None or not gone.any():
            return
        self.candidate = np.where(gone, np.nan, self.candidate)
        if int(np.isfinite(self.candidate).sum()) < 2:
            self.candidate, self.candidate_imbalance = None, math.inf
            self._candidate_unloaded = np.zeros(self.toe_count)

    def candidate_height(self) -> float | None:
        """The landing foot's felt height from its candidate toes (load-weighted) [m]."""
        if self.candidate is None:
            return None
        return _weighted_height(self.candidate, self.candidate_forces, np.isfinite(self.candidate))

    def landed(self, estimate: RobotEstimate, side: str) -> tuple[float, NDArray]:
        """The felt height [m] and toes [m] of a landing whose foot's support starts.

        Its candidate's; with none (the feet were never both loaded), the odometry's
        heights of its loaded toes corrected as the last support foot's were, which then
        become the candidate.
        """
        felt = self.candidate_height()
        if felt is None:  # never both feet loaded: the odometry's height, corrected
            z = estimate.contacts[side][:, 2] + self.correction  # as the last support foot's
            loaded = loaded_toes(estimate, side)
            felt = _weighted_height(z, estimate.feet[side].forces, loaded)
            self.candidate = np.where(loaded, z, np.nan)
            self.candidate_offset = self.correction
            felt = float(z.mean()) if felt is None else felt
        return felt, self.candidate.copy()

    def stand_on_landing(self, side: str, height: float) -> None:
        """The landed foot becomes a support foot: its candidate toes are its felt toes.

        Args:
            side: The landed foot.
            height: Its felt height (:meth:`landed`) [m].
        """
        self.felt[side] = height
        self.felt_toes[side] = self.candidate.copy()
        self.toe_offset[side] = self.candidate_offset
        self.reset_toe_memory(side)

    def clear_candidate(self) -> None:
        """The landing ended: no candidate, no toe of the next landing foot unloaded."""
        self.candidate, self.candidate_imbalance = None, math.inf
        self._candidate_unloaded = np.zeros(self.toe_count)
