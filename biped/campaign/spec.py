"""What a campaign runs: :class:`CampaignSpec`, the grid of conditions and their seeds."""

from __future__ import annotations

import itertools
import numbers
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from biped.campaign.grid import FEET, LANDINGS, Condition
from pcfs.errors import InvalidParameterError, check_at_most, check_finite

__all__ = ["CampaignSpec"]


def _check_names(name: str, values: Sequence[str], allowed: Iterable[str]) -> tuple[str, ...]:
    allowed = tuple(allowed)
    values = tuple(values)
    if not values:
        raise InvalidParameterError(name, values, "at least one value")
    for value in values:
        if value not in allowed:
            raise InvalidParameterError(name, value, f"one of {', '.join(allowed)}")
    if len(set(values)) != len(values):
        raise InvalidParameterError(name, ",".join(values), "distinct values")
    return values


def _check_levels(name: str, values: Sequence[float]) -> tuple[float, ...]:
    values = tuple(values)
    if not values:
        raise InvalidParameterError(name, values, "at least one value")
    out = []
    for value in values:
        value = check_finite(name, value)
        if value < 0.0:
            raise InvalidParameterError(name, value, ">= 0")
        out.append(value)
    if len(set(out)) != len(out):
        raise InvalidParameterError(name, ",".join(map(repr, out)), "distinct values")
    return tuple(out)


def _check_seeds(values: Sequence[int]) -> tuple[int, ...]:
    values = tuple(values)
    if not values:
        raise InvalidParameterError("seeds", values, "at least one seed")
    for value in values:
        if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
            raise InvalidParameterError("seeds", value, "an integer >= 0")
    seen: set[int] = set()
    for value in values:
        if value in seen:
            raise InvalidParameterError("seeds", value, "given once (distinct seeds)")
        seen.add(value)
    return tuple(int(v) for v in values)


@dataclass(frozen=True)
class CampaignSpec:
    """What a campaign runs: the grid of conditions and the seeds of each.

    Raises:
        InvalidParameterError: On an unknown name, a negative or non-finite level, a
            repeated value, ``episodes < 1``, a negative or repeated seed, no seeds, or
            ``duration <= 0``; the message names it.
    """

    heights: tuple[float, ...]  # step heights [m]
    episodes: int = 20  # seeds 0 .. episodes-1 per condition (with seeds: their count)
    terrains: tuple[str, ...] = ("random-steps",)
    landings: tuple[str, ...] = ("pi",)
    feet: tuple[str, ...] = ("pcfs",)
    noises: tuple[float, ...] = (0.0,)  # sensor noise levels (see Condition.noise)
    duration: float | None = None  # simulated time per episode [s]; None: run_course's
    run: float | None = None  # stair / foothold / soft plate length [m]; None: each default
    count: int | None = None  # how many stairs; None: the default
    # The stabilizer's CoM sources (walking.COM_OBSERVERS); None: each feet's default
    # (biped.model.DEFAULT_COM_OBSERVERS: zmp on PCFS feet, kinematic on rigid ones).
    com_observers: tuple[str, ...] | None = None
    gap: float | None = None  # level ground between a combination's parts [m]; None: 0.8
    # LandingParams.stance_reference for the landings that plan (every one but off);
    # None: the landing's default (on)
    stance_reference: bool | None = None
    # LandingParams.touchdown_rate for the landings that plan [m/s]; None: the landing's
    # default (walking.landing.DEFAULT_TOUCHDOWN_RATE); inf: not limited
    touchdown_rate: float | None = None
    # GaitParams.foot_rise_ratio of every walk, off's too [-]; None: the gait's default
    foot_rise_ratio: float | None = None
    # LandingParams.contact_force for the landings that plan [N]; None: its default
    contact_force: float | None = None
    # GaitParams.single_support_duration of every walk, off's too [s]; None: its default
    single_support: float | None = None
    # The seeds of each condition, in order (integers >= 0, distinct); None: 0 ..
    # episodes-1. Given, they set episodes to their count.
    seeds: tuple[int, ...] | None = None
    # Where the terrain (a combination's first part) starts, a grid axis [m]; None: the
    # default (biped.terrain.DEFAULT_DISTANCE), which the conditions' keys leave out
    distances: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        from biped.terrain import (
            DEFAULT_RUNS,
            MAX_HEIGHT,
            check_distance,
            check_gap,
            check_run,
            check_stairs_count,
            check_terrain_name,
            terrain_parts,
        )

        set_ = object.__setattr__  # frozen: normalise the fields once, here
        for name in self.terrains:  # each one named in its error, combinations too
            check_terrain_name(name)
        set_(self, "terrains", _check_names("terrain", self.terrains, self.terrains))
        parts = {part for name in self.terrains for part in terrain_parts(name)}
        set_(self, "heights", _check_levels("step height [m]", self.heights))
        for height in self.heights:
            check_at_most("step height [m]", height, MAX_HEIGHT)
        set_(self, "landings", _check_names("landing", self.landings, LANDINGS))
        set_(self, "feet", _check_names("feet", self.feet, FEET))
        set_(self, "noises", _check_levels("noise", self.noises))
        if self.com_observers is not None:
            from walking import COM_OBSERVERS

            observers = _check_names("CoM observer", self.com_observers, COM_OBSERVERS)
            set_(self, "com_observers", observers)
        if self.distances is not None:
            distances = _check_levels("terrain distance [m]", self.distances)
            set_(self, "distances", tuple(check_distance(d) for d in distances))
        if self.seeds is not None:
            set_(self, "seeds", _check_seeds(self.seeds))
            set_(self, "episodes", len(self.seeds))
        if isinstance(self.episodes, bool) or not isinstance(self.episodes, int):
            raise InvalidParameterError("episodes", self.episodes, "an integer >= 1")
        if self.episodes < 1:
            raise InvalidParameterError("episodes", self.episodes, ">= 1")
        if self.duration is not None:
            from biped.episodes import MAX_DURATION

            duration = check_finite("duration [s]", self.duration)
            if not 0.0 < duration <= MAX_DURATION:
                raise InvalidParameterError("duration [s]", duration, f"in (0, {MAX_DURATION:g}]")
            set_(self, "duration", duration)
        if self.run is not None:
            run = check_run(self.run)
            if not parts & set(DEFAULT_RUNS):
                raise InvalidParameterError(
                    "run [m]", run, f"left out: only {', '.join(DEFAULT_RUNS)} have one"
                )
            set_(self, "run", run)
        if self.count is not None:
            if "stairs" not in parts:
                raise InvalidParameterError(
                    "stairs count", self.count, "left out: only stairs have one"
                )
            set_(self, "count", check_stairs_count(self.count))
        if self.gap is not None:
            gap = check_gap(self.gap)
            if not any(len(terrain_parts(name)) > 1 for name in self.terrains):
                raise InvalidParameterError(
                    "gap [m]", gap, "left out: only combined terrains (a+b) have one"
                )
            set_(self, "gap", gap)
        if self.stance_reference is not None or self.touchdown_rate is not None:
            # The landing options' own checks (a bool, a rate > 0), on a landing that plans
            # (only when given: walking imports placo).
            from walking.landing import LandingParams

            given = LandingParams(
                stance_reference=self.stance_reference, touchdown_rate=self.touchdown_rate
            )
            if self.touchdown_rate is not None:
                set_(self, "touchdown_rate", float(given.touchdown_rate))
        if self.stance_reference and set(self.landings) == {"off"}:
            raise InvalidParameterError(
                "stance_reference", True, "False when every landing is off (off plans no landing)"
            )
        if self.touchdown_rate is not None and set(self.landings) == {"off"}:
            raise InvalidParameterError(
                "touchdown_rate [m/s]", self.touchdown_rate, "left out when every landing is off"
            )
        if self.contact_force is not None:
            from walking.landing import LandingParams

            if set(self.landings) == {"off"}:
                raise InvalidParameterError(
                    "contact_force [N]", self.contact_force, "left out when every landing is off"
                )
            force = float(LandingParams(contact_force=self.contact_force).contact_force)
            set_(self, "contact_force", force)
        if self.foot_rise_ratio is not None:
            # GaitParams' own check; imported only when the option is given (walking
            # imports placo, which a default campaign's spec does without).
            from walking import GaitParams

            ratio = float(GaitParams(foot_rise_ratio=self.foot_rise_ratio).foot_rise_ratio)
            set_(self, "foot_rise_ratio", ratio)
        if self.single_support is not None:
            from walking import GaitParams

            duration = float(
                GaitParams(single_support_duration=self.single_support).single_support_duration
            )
            set_(self, "single_support", duration)

    def conditions(self) -> list[Condition]:
        """The grid: terrain, height, distance, landing, feet, noise, CoM observer.

        The terrain outermost, the CoM observer innermost.

        ``run`` goes to the terrains that have one (:data:`biped.terrain.DEFAULT_RUNS`),
        ``count`` to the stairs, ``gap`` to the combinations, ``stance_reference`` and
        ``touchdown_rate`` and ``contact_force`` to the landings that plan (not ``off``, which
        stays the walk
        without landing control), ``foot_rise_ratio`` and ``single_support`` to every walk;
        without ``com_observers``, each feet's CoM source
        (:func:`biped.model.default_com_observer`).
        """
        from biped.model import default_com_observer
        from biped.terrain import DEFAULT_RUNS, terrain_parts

        distances = (None,) if self.distances is None else self.distances
        grid = itertools.product(
            self.terrains, self.heights, distances, self.landings, self.feet, self.noises
        )
        return [
            Condition(
                terrain,
                height,
                landing,
                feet,
                noise,
                run=self.run if set(terrain_parts(terrain)) & set(DEFAULT_RUNS) else None,
                count=self.count if "stairs" in terrain_parts(terrain) else None,
                com_observer=observer,
                gap=self.gap if len(terrain_parts(terrain)) > 1 else None,
                stance_reference=self.stance_reference if landing != "off" else False,
                touchdown_rate=self.touchdown_rate if landing != "off" else None,
                foot_rise_ratio=self.foot_rise_ratio,
                contact_force=self.contact_force if landing != "off" else None,
                single_support=self.single_support,
                distance=distance,
            )
            for terrain, height, distance, landing, feet, noise in grid
            for observer in (
                (default_com_observer(feet),) if self.com_observers is None else self.com_observers
            )
        ]

    def tasks(self) -> list[tuple[Condition, int]]:
        """Every (condition, seed) of the campaign, seed outermost.

        Seed by seed, every condition: a campaign stopped early (or interrupted) has about
        as many seeds of each condition, and a resume completes them.
        """
        conditions = self.conditions()
        return [(c, seed) for seed in self.seed_values() for c in conditions]

    def seed_values(self) -> tuple[int, ...]:
        """The seeds of each condition: ``seeds``, or ``0 .. episodes-1``."""
        return self.seeds if self.seeds is not None else tuple(range(self.episodes))
