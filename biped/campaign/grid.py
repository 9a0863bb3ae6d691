"""The conditions of a campaign's grid, and the key a results row is known by.

A :class:`Condition` is one cell of the grid (terrain, step height, landing controller,
feet, sensor noise, and the course and gait options). Its :meth:`Condition.key` names every
value that differs from :data:`KEYLESS` (the defaults before the defaults revision), so a
results file written by an older revision resumes with the conditions it ran.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from walking import GaitParams

__all__ = ["COURSE_FIELDS", "FEET", "KEYLESS", "LANDINGS", "Condition"]

#: Landing controllers a campaign may compare (``off``: no landing control).
LANDINGS = ("pi", "pid", "compliance", "off")
#: Feet a campaign may compare.
FEET = ("pcfs", "rigid")
#: The condition fields that fix the course: conditions equal in them walk the same terrain
#: for each seed (their controllers, feet or sensor noise differ, the ground does not).
COURSE_FIELDS = ("terrain", "height_m", "run_m", "stairs_count", "gap_m", "distance_m")
#: The landing options and gait values a condition's key leaves out: the defaults before
#: the defaults revision (which made the stance reference, a 0.1 m/s touchdown rate, a 50 N
#: contact force and a 0 rise ratio the defaults). A key names every other value, so a
#: results file written before that revision resumes with the conditions it ran.
KEYLESS: dict[str, float] = {
    "stance_reference": False,
    "touchdown_rate": math.inf,  # [m/s]
    "foot_rise_ratio": 0.2,  # [-]
    "contact_force": 60.0,  # [N]
    "single_support": 0.4,  # [s]
}


@dataclass(frozen=True)
class Condition:
    """One cell of the campaign grid."""

    terrain: str  # one of biped.terrain.TERRAINS, or several joined by "+"
    height: float  # step height, or largest foothold difference [m]
    landing: str  # one of LANDINGS
    feet: str  # one of FEET
    noise: float  # sensor noise scale passed to run_course [-]
    run: float | None = None  # stair / foothold / soft plate length [m]; None: the default
    count: int | None = None  # how many stairs; None: the default
    com_observer: str = "kinematic"  # the stabilizer's CoM (walking.COM_OBSERVERS)
    gap: float | None = None  # level ground between a combination's parts [m]; None: default
    # The landing options and the gait, each None for its default (the landing's: a landing
    # that plans has the stance reference, a touchdown rate and a contact force, off none
    # of them), resolved to its value when the condition is made:
    # LandingParams.stance_reference (only with a landing that plans: never with off)
    stance_reference: bool | None = None
    # LandingParams.touchdown_rate [m/s] (inf: not limited; always inf with off)
    touchdown_rate: float | None = None
    foot_rise_ratio: float | None = None  # GaitParams.foot_rise_ratio [-]
    contact_force: float | None = None  # LandingParams.contact_force [N] (off: None)
    single_support: float | None = None  # GaitParams.single_support_duration [s]
    # Where the terrain (a combination's first part) starts [m]; None: the default
    # (biped.terrain.DEFAULT_DISTANCE), left out of the key
    distance: float | None = None

    def __post_init__(self) -> None:
        # The walking package is imported only for a default to resolve (it imports placo).
        set_ = object.__setattr__  # frozen: the defaults resolved once, here
        plans = self.landing != "off"
        unresolved = self.stance_reference is None or self.touchdown_rate is None
        if unresolved or (plans and self.contact_force is None):
            from walking.landing import LandingParams

            # Every landing that plans has the same defaults; off has no landing options.
            default = LandingParams(mode="pi" if plans else "off")
            if self.stance_reference is None:
                set_(self, "stance_reference", default.stance_reference)
            if self.touchdown_rate is None:
                set_(self, "touchdown_rate", float(default.touchdown_rate))
            if plans and self.contact_force is None:
                set_(self, "contact_force", float(default.contact_force))
        if self.foot_rise_ratio is None or self.single_support is None:
            from walking import GaitParams

            gait = GaitParams()
            if self.foot_rise_ratio is None:
                set_(self, "foot_rise_ratio", float(gait.foot_rise_ratio))
            if self.single_support is None:
                set_(self, "single_support", float(gait.single_support_duration))

    def key(self) -> str:
        """A stable text key (floats by ``repr``, so a JSON round trip keeps it).

        It names a run, count, gap, CoM observer, landing option or gait value only where
        it differs from :data:`KEYLESS` (the kinematic CoM, no stance reference, no
        touchdown rate, a 60 N contact force, placo's 0.2 rise ratio, a 0.4 s single
        support: the defaults before the defaults revision), so a condition keeps the key it
        had before they were campaign options or changed their defaults, and older results
        files resume with the conditions they ran.
        """
        key = (
            f"terrain={self.terrain};height_m={float(self.height)!r};landing={self.landing};"
            f"feet={self.feet};noise={float(self.noise)!r}"
        )
        if self.run is not None:
            key += f";run_m={float(self.run)!r}"
        if self.count is not None:
            key += f";stairs_count={int(self.count)}"
        if self.com_observer != "kinematic":
            key += f";com_observer={self.com_observer}"
        if self.gap is not None:
            key += f";gap_m={float(self.gap)!r}"
        if self.distance is not None:
            key += f";distance_m={float(self.distance)!r}"
        if self.stance_reference:
            key += ";stance_reference=true"
        if self.touchdown_rate != KEYLESS["touchdown_rate"]:
            key += f";touchdown_rate_m_per_s={float(self.touchdown_rate)!r}"
        if self.foot_rise_ratio != KEYLESS["foot_rise_ratio"]:
            key += f";foot_rise_ratio={float(self.foot_rise_ratio)!r}"
        if self.contact_force is not None and self.contact_force != KEYLESS["contact_force"]:
            key += f";contact_force_N={float(self.contact_force)!r}"
        if self.single_support != KEYLESS["single_support"]:
            key += f";single_support_s={float(self.single_support)!r}"
        return key

    def fields(self) -> dict[str, object]:
        """The condition as the JSON fields of a results row or summary entry."""
        return {
            "terrain": self.terrain,
            "height_m": float(self.height),
            "landing": self.landing,
            "feet": self.feet,
            "noise": float(self.noise),
            "run_m": None if self.run is None else float(self.run),
            "stairs_count": None if self.count is None else int(self.count),
            "com_observer": self.com_observer,
            "gap_m": None if self.gap is None else float(self.gap),
            "distance_m": None if self.distance is None else float(self.distance),
            "stance_reference": bool(self.stance_reference),
            # null: not limited (JSON has no inf)
            "touchdown_rate_m_per_s": (
                None if math.isinf(self.touchdown_rate) else float(self.touchdown_rate)
            ),
            "foot_rise_ratio": float(self.foot_rise_ratio),
            "contact_force_N": None if self.contact_force is None else float(self.contact_force),
            "single_support_s": float(self.single_support),
        }

    def gait(self) -> GaitParams:
        """The :class:`walking.GaitParams` of the condition's walk.

        Its rise ratio and single support, the gait's defaults otherwise.
        """
        from walking import GaitParams

        return GaitParams.with_options(
            foot_rise_ratio=self.foot_rise_ratio, single_support=self.single_support
        )

    @classmethod
    def from_fields(cls, row: Mapping[str, Any]) -> Condition:
        """The condition of a results row (the inverse of :meth:`fields`).

        A row written before the defaults revision leaves out or nulls the values it ran
        with by default then: they are read as :data:`KEYLESS`'s.
        """
        plans = str(row["landing"]) != "off"
        force = row.get("contact_force_N")
        return cls(
            terrain=str(row["terrain"]),
            height=float(row["height_m"]),
            landing=str(row["landing"]),
            feet=str(row["feet"]),
            noise=float(row["noise"]),
            run=None if row.get("run_m") is None else float(row["run_m"]),
            count=None if row.get("stairs_count") is None else int(row["stairs_count"]),
            com_observer=str(row.get("com_observer") or "kinematic"),
            gap=None if row.get("gap_m") is None else float(row["gap_m"]),
            distance=None if row.get("distance_m") is None else float(row["distance_m"]),
            stance_reference=bool(row.get("stance_reference", KEYLESS["stance_reference"])),
            touchdown_rate=or_default(row.get("touchdown_rate_m_per_s"), KEYLESS["touchdown_rate"]),
            foot_rise_ratio=or_default(row.get("foot_rise_ratio"), KEYLESS["foot_rise_ratio"]),
            contact_force=(
                (KEYLESS["contact_force"] if force is None else float(force)) if plans else None
            ),
            single_support=or_default(row.get("single_support_s"), KEYLESS["single_support"]),
        )


def or_default(value: object, default: float) -> float:
    """``value`` as a float, or ``default`` where it is None."""
    return default if value is None else float(value)


def sort_key(c: Condition) -> tuple:
    """The order of the conditions that only a results file names (in a summary)."""
    run = -1.0 if c.run is None else c.run
    count = -1 if c.count is None else c.count
    gap = -1.0 if c.gap is None else c.gap
    return (
        c.terrain,
        run,
        count,
        gap,
        -1.0 if c.distance is None else c.distance,
        c.height,
        c.landing,
        c.stance_reference,
        c.touchdown_rate,
        c.foot_rise_ratio,
        -1.0 if c.contact_force is None else c.contact_force,
        c.single_support,
        c.feet,
        c.noise,
        c.com_observer,
    )
