"""Seeded terrains built into the MuJoCo scene, never passed to the controller.

A terrain is a set of axis-aligned blocks standing on the floor (``z = 0``): steps up
(blocks) or down (the floor raised everywhere else, so that the robot starts on a
platform); ramps (slopes); and soft patches: plates on vertical springs of stiffness
``K_g`` and damping ``C_g`` (the foot issue's ground), set in a raised platform.
``height_at`` gives the true unloaded ground height, for scoring only; ``goal_x`` is where
a course counts as crossed.

Terrains combine: ``make_terrain("step-up+slope+stairs")`` walks the parts one after the
other, :data:`DEFAULT_GAP` of level ground between them, each part starting at the height
where the previous one ended (the whole course raised so that nothing lies below the
floor).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import mujoco
import numpy as np

from pcfs.errors import (
    InvalidParameterError,
    check_at_most,
    check_finite,
    check_non_negative,
    check_positive,
    check_seed,
)

__all__ = [
    "COMBINE",
    "DEFAULT_DISTANCE",
    "DEFAULT_GAP",
    "DEFAULT_RUNS",
    "DEFAULT_STAIRS",
    "DISTANCE_RANGE",
    "GAP_RANGE",
    "MAX_HEIGHT",
    "MAX_STAIRS",
    "RUN_RANGE",
    "TERRAINS",
    "Block",
    "Ramp",
    "SoftPatch",
    "Terrain",
    "check_distance",
    "check_gap",
    "check_run",
    "check_stairs_count",
    "check_terrain_name",
    "default_run",
    "make_terrain",
    "part_seed",
    "terrain_parts",
]

#: Half-width of every terrain block across the walking direction [m].
HALF_WIDTH = 1.0
#: How far the level ground after a course's last change reaches [m].
_PLATEAU = 20.0


@dataclass(frozen=True)
class Block:
    """A box from ``x0`` to ``x1`` (across the whole walking lane), top at ``height``."""

    x0: float  # [m]
    x1: float  # [m]
    height: float  # top surface [m]


@dataclass(frozen=True)
class Ramp:
    """A slope rising from ``(x0, z0)`` at ``angle`` over ``length`` (horizontal)."""

    x0: float  # [m]
    length: float  # [m]
    angle: float  # [rad]
    z0: float = 0.0  # height of its foot [m]


@dataclass(frozen=True)
class SoftPatch:
    """A plate from ``x0`` to ``x1``, top at ``height`` unloaded, on a vertical spring."""

    x0: float  # [m]
    x1: float  # [m]
    height: float  # unloaded top surface [m]
    stiffness: float  # K_g [N/m]
    damping: float  # C_g [N s/m]
    mass: float = 1.0  # plate [kg]


@dataclass(frozen=True)
class Terrain:
    """Blocks, ramps and soft plates on the floor."""

    name: str
    blocks: tuple[Block, ...] = ()
    ramps: tuple[Ramp, ...] = ()
    soft: tuple[SoftPatch, ...] = ()
    goal_x: float | None = None  # crossed once the base is past this [m]

    def height_at(self, x: float) -> float:
        """True unloaded ground height under ``x`` [m] (the highest surface there, else 0)."""
        heights = [b.height for b in self.blocks if b.x0 <= x < b.x1]
        heights += [p.height for p in self.soft if p.x0 <= x < p.x1]
        for r in self.ramps:
            if r.x0 <= x < r.x0 + r.length:
                heights.append(r.z0 + (x - r.x0) * math.tan(r.angle))
        return max(heights, default=0.0)

    def add_to(
        self,
        spec: mujoco.MjSpec,
        solref: tuple[float, float] = (0.004, 1.0),
        friction: float = 1.0,
    ) -> None:
        """Add the terrain to a scene spec: ``terrain_<i>`` geoms, ``terrain_soft_<i>`` plates.

        Args:
            spec: The scene.
            solref: Contact time constant [s] and damping ratio [-] of every terrain
                surface: the floor's, so that a step is as hard as the ground (MuJoCo's
                default, 0.02 s, would let the toes sink millimetres into it).
            friction: Sliding friction coefficient [-] (the floor's).
        """
        rgba = [0.55, 0.5, 0.45, 1.0]
        contact = {
            "contype": 1,
            "conaffinity": 0,
            "solref": list(solref),
            "friction": [friction, 0.005, 0.0001],
        }
        for i, block in enumerate(self.blocks):
            if block.height <= 0.0:
                continue
            spec.worldbody.add_geom(
                name=f"terrain_{i}",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[0.5 * (block.x1 - block.x0), HALF_WIDTH, 0.5 * block.height],
                pos=[0.5 * (block.x0 + block.x1), 0.0, 0.5 * block.height],
                **contact,
                rgba=rgba,
            )
        thickness = 0.2  # ramp slab [m]
        for i, ramp in enumerate(self.ramps):
            c, s = math.cos(ramp.angle), math.sin(ramp.angle)
            top = np.array([ramp.x0 + 0.5 * ramp.length, 0.0, ramp.z0 + 0.5 * ramp.length * s / c])
            center = top - 0.5 * thickness * np.array([-s, 0.0, c])
            spec.worldbody.add_geom(
                name=f"terrain_ramp_{i}",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[0.5 * ramp.length / c, HALF_WIDTH, 0.5 * thickness],
                pos=center.tolist(),
                quat=[math.cos(-0.5 * ramp.angle), 0.0, math.sin(-0.5 * ramp.angle), 0.0],
                **contact,
                rgba=rgba,
            )
        for i, patch in enumerate(self.soft):
            half = 0.025  # plate half-thickness [m]
            body = spec.worldbody.add_body(
                name=f"terrain_soft_{i}",
                pos=[0.5 * (patch.x0 + patch.x1), 0.0, patch.height - half],
            )
            body.add_joint(
                name=f"terrain_soft_{i}_z",
                type=mujoco.mjtJoint.mjJNT_SLIDE,
                axis=[0.0, 0.0, 1.0],
                stiffness=[patch.stiffness, 0.0, 0.0],
                damping=[patch.damping, 0.0, 0.0],
                # The spring's rest is raised by the plate's own sag: the unloaded top
                # sits at `height`.
                springref=patch.mass * 9.81 / patch.stiffness,
                range=[-(patch.height - 2 * half - 0.005), 0.05],
                limited=mujoco.mjtLimited.mjLIMITED_TRUE,
            )
            body.add_geom(
                name=f"terrain_soft_{i}_plate",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[0.5 * (patch.x1 - patch.x0) - 0.002, HALF_WIDTH, half],
                mass=patch.mass,
                **contact,
                rgba=[0.45, 0.55, 0.4, 1.0],
            )


#: Walking past the last change of the ground by this much counts as crossing it [m].
GOAL_MARGIN = 1.0
#: The terrains made of pieces along x, and each one's default piece length [m]: a stair's
#: run, a random-steps foothold's length, a soft plate's length.
DEFAULT_RUNS = {"stairs": 0.3, "random-steps": 0.25, "soft": 0.25}
#: The highest step, foothold difference or rise :func:`make_terrain` accepts [m] (the
#: G1's legs are about 0.6 m long).
MAX_HEIGHT = 1.0
#: The range of piece lengths :func:`make_terrain` accepts [m].
RUN_RANGE = (0.05, 2.0)
#: How many stairs a flight has by default, and at most.
DEFAULT_STAIRS, MAX_STAIRS = 5, 50


def check_run(run: float) -> float:
    """``run`` as a float, if it is a piece length in :data:`RUN_RANGE` [m].

    Raises:
        InvalidParameterError: A length that is not finite or out of the range.
    """
    low, high = RUN_RANGE
    if not low <= check_finite("run [m]", run) <= high:
        raise InvalidParameterError("run [m]", run, f"in [{low:g}, {high:g}]")
    return float(run)


#: Where a terrain starts by default, ahead of the robot [m].
DEFAULT_DISTANCE = 1.175
#: Where a terrain (a combination's first part) may start [m]: from 0.3 m, clear of the
#: feet the robot starts on, to 20 m (the course's 20 m plateau follows it).
DISTANCE_RANGE = (0.3, 20.0)


def check_distance(distance: float) -> float:
    """``distance`` as a float, if it is where a terrain starts, in :data:`DISTANCE_RANGE`.

    Raises:
        InvalidParameterError: A distance that is not a finite number or out of the range
            [m].
    """
    low, high = DISTANCE_RANGE
    name = "terrain distance [m]"
    if isinstance(distance, bool) or not low <= check_finite(name, distance) <= high:
        raise InvalidParameterError(name, distance, f"in [{low:g}, {high:g}]")
    return float(distance)


def check_gap(gap: float) -> float:
    """``gap`` as a float, if it is a combination's gap in :data:`GAP_RANGE` [m].

    Raises:
        InvalidParameterError: A gap that is not a finite number or out of the range.
    """
    low, high = GAP_RANGE
    if isinstance(gap, bool) or not low <= check_finite("gap [m]", gap) <= high:
        raise InvalidParameterError("gap [m]", gap, f"in [{low:g}, {high:g}]")
    return float(gap)


def check_stairs_count(count: int) -> int:
    """``count`` as an int, if it is a number of stairs from 1 to :data:`MAX_STAIRS`.

    Raises:
        InvalidParameterError: Not an integer, or out of the range.
    """
    integral = isinstance(count, numbers.Integral) and not isinstance(count, bool)
    if not integral or not 1 <= count <= MAX_STAIRS:
        raise InvalidParameterError("stairs count", count, f"an integer in [1, {MAX_STAIRS}]")
    return int(count)


def _flat(**_: float) -> Terrain:
    return Terrain("flat")


def _step_up(height: float, distance: float, **_: float) -> Terrain:
    return Terrain(
        "step-up", (Block(distance, distance + _PLATEAU, height),), goal_x=distance + 1.0
    )


def _step_down(height: float, distance: float, **_: float) -> Terrain:
    # A platform from behind the start to `distance`, then the floor.
    return Terrain("step-down", (Block(-5.0, distance, height),), goal_x=distance + 1.0)


def _slope(height: float, distance: float, angle: float = 0.1, **_: float) -> Terrain:
    """A ramp rising at ``angle`` [rad] by ``height`` (default 0.1 m), then a plateau."""
    rise = height if height > 0 else 0.1
    length = rise / math.tan(angle)
    return Terrain(
        "slope",
        (Block(distance + length, distance + length + _PLATEAU, rise),),
        (Ramp(distance, length, angle),),
        goal_x=distance + length + GOAL_MARGIN,
    )


def _soft(
    height: float,
    distance: float,
    stiffness: float = 2.0e4,
    damping: float = 200.0,
    run: float = DEFAULT_RUNS["soft"],
    length: float = 2.0,
    **_: float,
) -> Terrain:
    """A platform 0.1 m high with ``length`` of soft plates (``run`` long) set into it.

    ``height`` raises the plates' unloaded top above the platform (0: flush).
    """
    base = 0.1
    count = int(round(length / run))
    plates = tuple(
        SoftPatch(distance + i * run, distance + (i + 1) * run, base + height, stiffness, damping)
        for i in range(count)
    )
    end = distance + count * run
    blocks = (Block(-5.0, distance, base), Block(end, end + _PLATEAU, base))
    return Terrain("soft", blocks, soft=plates, goal_x=end + GOAL_MARGIN)


def _stairs(
    height: float,
    distance: float,
    run: float = DEFAULT_RUNS["stairs"],
    count: int = DEFAULT_STAIRS,
    **_: float,
) -> Terrain:
    blocks = tuple(
        Block(distance + i * run, distance + int(count) * run + _PLATEAU, (i + 1) * height)
        for i in range(int(count))
    )
    return Terrain("stairs", blocks, goal_x=distance + int(count) * run + GOAL_MARGIN)


def _random_steps(
    height: float,
    distance: float,
    seed: int = 0,
    run: float = DEFAULT_RUNS["random-steps"],
    length: float = 5.0,
    **_: float,
) -> Terrain:
    """Footholds ``run`` long, each within ±height of the previous one (never below 0).

    Beyond the field the ground stays at the last foothold's height: no edge anywhere
    differs by more than ``height``.
    """
    rng = np.random.default_rng(seed)
    level = 0.0
    blocks = []
    x = distance
    while x < distance + length:
        level = max(0.0, level + rng.uniform(-height, height))
        blocks.append(Block(x, x + run, level))
        x += run
    blocks.append(Block(x, x + _PLATEAU, level))
    return Terrain("random-steps", tuple(blocks), goal_x=x + GOAL_MARGIN)


TERRAINS = {
    "flat": _flat,
    "step-up": _step_up,
    "step-down": _step_down,
    "stairs": _stairs,
    "random-steps": _random_steps,
    "slope": _slope,
    "soft": _soft,
}

#: Joins the parts of a combined course's name: ``step-up+stairs``.
COMBINE = "+"
#: Level ground between the parts of a combined course [m] (a stride and a half at
#: 0.2 m/s), and the range :func:`make_terrain` accepts.
DEFAULT_GAP, GAP_RANGE = 0.8, (0.0, 10.0)


def terrain_parts(name: str) -> tuple[str, ...]:
    """The terrains a course name walks, in order: ``("stairs",)``, ``("step-up", "slope")``."""
    return tuple(name.split(COMBINE))


def check_terrain_name(name: str) -> str:
    """``name``, if it is one of :data:`TERRAINS` or a combination of them.

    A combination joins two or more terrains other than ``flat`` with :data:`COMBINE`
    (``step-up+step-down``); a terrain may come back (``step-up+step-down+step-up``).

    Raises:
        InvalidParameterError: Not a string, an unknown part (the message names it), or
            ``flat`` or an empty part in a combination.
    """
    if not isinstance(name, str):
        raise InvalidParameterError("terrain", name, f"one of {', '.join(TERRAINS)}")
    parts = terrain_parts(name)
    for part in parts:
        if part not in TERRAINS:
            what = "terrain" if len(parts) == 1 else f"terrain {part!r} of {name!r}"
            raise InvalidParameterError(
                what, part, f"one of {', '.join(TERRAINS)}, or several joined by {COMBINE!r}"
            )
        if part == "flat" and len(parts) > 1:
            raise InvalidParameterError(
                f"terrain {part!r} of {name!r}", part, "left out: the gaps are level ground"
            )
    return name


def part_seed(seed: int, k: int) -> int:
    """The seed of a combination's k-th ``random-steps`` part (from 0).

    ``seed`` for the first; for the others one drawn from ``(seed, k)`` by
    :class:`numpy.random.SeedSequence`, so that no part is another seed's first field.
    """
    if k == 0:
        return seed
    return int(np.random.SeedSequence((seed, k)).generate_state(1)[0])


def default_run(name: str) -> float | None:
    """The piece length a course name walks by default [m]: its parts' one default run.

    None when no part has pieces (:data:`DEFAULT_RUNS`) or the parts' defaults differ.
    """
    runs = {DEFAULT_RUNS[p] for p in terrain_parts(name) if p in DEFAULT_RUNS}
    return runs.pop() if len(runs) == 1 else None


def _clip(block: Block, x0: float, x1: float, dz: float) -> Block | None:
    """``block`` cut to ``[x0, x1)`` and raised by ``dz`` [m]; None if nothing is left."""
    lo, hi = max(block.x0, x0), min(block.x1, x1)
    return Block(lo, hi, block.height + dz) if hi > lo else None


def _combined(name: str, parts: list[tuple[Terrain, float]], gap: float) -> Terrain:
    """Parts, each with where it was built to start [m], ``gap`` apart, chained.

    Each part keeps its own ground from its start to the next part's start (the last: its
    plateau), raised so that it starts at the height where the previous part ended;
    every part's floor (``z = 0`` in the part) becomes a block at that raised height.
    Then the whole course is raised so that its lowest ground is at or above the floor.
    """
    level = 0.0  # where the previous part ended, before the lift [m]
    pieces: list[tuple[Terrain, float, float, float]] = []  # part, x0, x1, raise [m]
    for i, (part, x0) in enumerate(parts):
        end = part.goal_x - GOAL_MARGIN  # its last change [m]
        x1 = end + gap if i + 1 < len(parts) else end + _PLATEAU
        before = part.height_at(x0 - 1e-6)
        pieces.append((part, x0, x1, level - before))
        level += part.height_at(end + 1e-6) - before
    lift = max(0.0, -min(raise_by for *_, raise_by in pieces))
    first = pieces[0][1]
    blocks = [Block(-5.0, first, lift)] if lift > 0.0 else []
    ramps, soft = [], []
    for part, x0, x1, raise_by in pieces:
        dz = raise_by + lift
        if dz > 0.0:
            blocks.append(Block(x0, x1, dz))
        blocks += [b for b in (_clip(b, x0, x1, dz) for b in part.blocks) if b is not None]
        ramps += [Ramp(r.x0, r.length, r.angle, r.z0 + dz) for r in part.ramps]
        soft += [
            SoftPatch(q.x0, q.x1, q.height + dz, q.stiffness, q.damping, q.mass) for q in part.soft
        ]
    goal_x = parts[-1][0].goal_x
    return Terrain(name, tuple(blocks), tuple(ramps), tuple(soft), goal_x=goal_x)


def make_terrain(
    name: str,
    height: float = 0.04,
    distance: float = DEFAULT_DISTANCE,
    seed: int = 0,
    angle: float = math.radians(10.0),
    stiffness: float = 2.0e4,
    damping: float = 200.0,
    run: float | None = None,
    count: int | None = None,
    gap: float | None = None,
) -> Terrain:
    """A named terrain, or a combination of them (``step-up+slope``).

    A combination builds its parts one after the other, each ``gap`` after the previous
    one's last change and starting at the height where that one ended; every part gets
    the same options, the stairs' ``count`` and the pieces' ``run`` (to the parts that
    have them). Its first ``random-steps`` part is the field of ``seed``; the k-th after it
    (k >= 1) is the field of a seed drawn from ``(seed, k)`` (:func:`part_seed`), so that no
    part is the field of another seed's course.

    Args:
        name: One of :data:`TERRAINS`, or several of them but ``flat`` joined by
            :data:`COMBINE`.
        height: Step height, or the largest difference between neighbouring footholds, or
            the rise of a slope, or how far soft plates stand above their platform [m],
            at most :data:`MAX_HEIGHT`.
        distance: Where the terrain (a combination's first part) starts, ahead of the
            robot [m], in :data:`DISTANCE_RANGE`.
        seed: Seed of the random terrains (an integer >= 0).
        angle: Slope angle [rad].
        stiffness: Soft ground K_g, per plate [N/m].
        damping: Soft ground C_g, per plate [N s/m].
        run: Length along x of each stair, foothold or soft plate [m], in
            :data:`RUN_RANGE`; None: the terrain's :data:`DEFAULT_RUNS` entry. Only for
            the terrains of :data:`DEFAULT_RUNS`.
        count: How many stairs (1 to :data:`MAX_STAIRS`); None: :data:`DEFAULT_STAIRS`.
            Only for ``stairs``.
        gap: Level ground between the parts of a combination [m], in :data:`GAP_RANGE`;
            None: :data:`DEFAULT_GAP`. Only for combinations.

    Raises:
        InvalidParameterError: An unknown name or a value out of its range (the message
            names it), a ``run`` for a terrain without pieces, a ``count`` without
            stairs, or a ``gap`` for a single terrain.
    """
    parts = terrain_parts(check_terrain_name(name))
    check_non_negative("terrain height [m]", height)
    check_at_most("terrain height [m]", height, MAX_HEIGHT)
    check_seed("terrain seed", seed)
    distance = check_distance(distance)
    if not 0.0 < angle < math.radians(30.0):
        raise InvalidParameterError("slope angle [deg]", math.degrees(angle), "in (0, 30)")
    check_positive("soft ground stiffness [N/m]", check_finite("stiffness", stiffness))
    check_non_negative("soft ground damping [N s/m]", damping)
    if gap is None:
        gap = DEFAULT_GAP
    elif len(parts) == 1:
        raise InvalidParameterError("gap [m]", gap, "left out: only combinations have one")
    gap = check_gap(gap)
    if run is not None:
        if not set(parts) & set(DEFAULT_RUNS):
            raise InvalidParameterError(
                "run [m]", run, f"left out: only {', '.join(DEFAULT_RUNS)} have one"
            )
        run = check_run(run)
    if count is not None:
        if "stairs" not in parts:
            raise InvalidParameterError("stairs count", count, "left out: only stairs have one")
        count = check_stairs_count(count)
    built: list[tuple[Terrain, float]] = []
    start, fields = distance, 0
    for part in parts:
        options: dict[str, float | int] = {}
        if run is not None and part in DEFAULT_RUNS:
            options["run"] = run
        if count is not None and part == "stairs":
            options["count"] = count
        terrain = TERRAINS[part](
            height=height,
            distance=start,
            seed=part_seed(seed, fields),
            angle=angle,
            stiffness=stiffness,
            damping=damping,
            **options,
        )
        fields += part == "random-steps"
        built.append((terrain, start))
        if terrain.goal_x is not None:
            start = terrain.goal_x - GOAL_MARGIN + gap
    if len(built) == 1:
        return built[0][0]
    return _combined(name, built, gap)
