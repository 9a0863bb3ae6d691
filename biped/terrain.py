"""Seeded terrains built into the MuJoCo scene, never passed to the controller.

A terrain is a set of axis-aligned blocks standing on the floor (``z = 0``): steps up
(blocks) or down (the floor raised everywhere else, so that the robot starts on a
platform); ramps (slopes); and soft patches: plates on vertical springs of stiffness
``K_g`` and damping ``C_g`` (the foot issue's ground), set in a raised platform.
``height_at`` gives the true unloaded ground height, for scoring only; ``goal_x`` is where
a course counts as crossed.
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
    "DEFAULT_RUNS",
    "DEFAULT_STAIRS",
    "MAX_HEIGHT",
    "MAX_STAIRS",
    "RUN_RANGE",
    "TERRAINS",
    "Block",
    "Ramp",
    "SoftPatch",
    "Terrain",
    "check_run",
    "check_stairs_count",
    "make_terrain",
]

#: Half-width of every terrain block across the walking direction [m].
HALF_WIDTH = 1.0


@dataclass(frozen=True)
class Block:
    """A box from ``x0`` to ``x1`` (across the whole walking lane), top at ``height``."""

    x0: float  # [m]
    x1: float  # [m]
    height: float  # top surface [m]


@dataclass(frozen=True)
class Ramp:
    """A slope rising from ``(x0, 0)`` at ``angle`` over ``length`` (horizontal)."""

    x0: float  # [m]
    length: float  # [m]
    angle: float  # [rad]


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
                heights.append((x - r.x0) * math.tan(r.angle))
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
            top = np.array([ramp.x0 + 0.5 * ramp.length, 0.0, 0.5 * ramp.length * s / c])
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
    return Terrain("step-up", (Block(distance, distance + 20.0, height),), goal_x=distance + 1.0)


def _step_down(height: float, distance: float, **_: float) -> Terrain:
    # A platform from behind the start to `distance`, then the floor.
    return Terrain("step-down", (Block(-5.0, distance, height),), goal_x=distance + 1.0)


def _slope(height: float, distance: float, angle: float = 0.1, **_: float) -> Terrain:
    """A ramp rising at ``angle`` [rad] by ``height`` (default 0.1 m), then a plateau."""
    rise = height if height > 0 else 0.1
    length = rise / math.tan(angle)
    return Terrain(
        "slope",
        (Block(distance + length, distance + length + 20.0, rise),),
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
    blocks = (Block(-5.0, distance, base), Block(end, end + 20.0, base))
    return Terrain("soft", blocks, soft=plates, goal_x=end + GOAL_MARGIN)


def _stairs(
    height: float,
    distance: float,
    run: float = DEFAULT_RUNS["stairs"],
    count: int = DEFAULT_STAIRS,
    **_: float,
) -> Terrain:
    blocks = tuple(
        Block(distance + i * run, distance + 20.0, (i + 1) * height) for i in range(int(count))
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
    blocks.append(Block(x, x + 20.0, level))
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


def make_terrain(
    name: str,
    height: float = 0.04,
    distance: float = 1.175,
    seed: int = 0,
    angle: float = math.radians(10.0),
    stiffness: float = 2.0e4,
    damping: float = 200.0,
    run: float | None = None,
    count: int | None = None,
) -> Terrain:
    """A named terrain.

    Args:
        name: One of :data:`TERRAINS`.
        height: Step height, or the largest difference between neighbouring footholds, or
            the rise of a slope, or how far soft plates stand above their platform [m],
            at most :data:`MAX_HEIGHT`.
        distance: Where the terrain starts, ahead of the robot [m].
        seed: Seed of the random terrains (an integer >= 0).
        angle: Slope angle [rad].
        stiffness: Soft ground K_g, per plate [N/m].
        damping: Soft ground C_g, per plate [N s/m].
        run: Length along x of each stair, foothold or soft plate [m], in
            :data:`RUN_RANGE`; None: the terrain's :data:`DEFAULT_RUNS` entry. Only for
            the terrains of :data:`DEFAULT_RUNS`.
        count: How many stairs (1 to :data:`MAX_STAIRS`); None: :data:`DEFAULT_STAIRS`.
            Only for ``stairs``.

    Raises:
        InvalidParameterError: An unknown name or a value out of its range (the message
            names it), or a ``run`` for a terrain without pieces.
    """
    if name not in TERRAINS:
        raise InvalidParameterError("terrain", name, f"one of {', '.join(TERRAINS)}")
    check_non_negative("terrain height [m]", height)
    check_at_most("terrain height [m]", height, MAX_HEIGHT)
    check_seed("terrain seed", seed)
    check_positive("terrain distance [m]", check_finite("terrain distance [m]", distance))
    if not 0.0 < angle < math.radians(30.0):
        raise InvalidParameterError("slope angle [deg]", math.degrees(angle), "in (0, 30)")
    check_positive("soft ground stiffness [N/m]", check_finite("stiffness", stiffness))
    check_non_negative("soft ground damping [N s/m]", damping)
    options = {}
    if run is not None:
        if name not in DEFAULT_RUNS:
            raise InvalidParameterError(
                "run [m]", run, f"left out: only {', '.join(DEFAULT_RUNS)} have one"
            )
        options["run"] = check_run(run)
    if count is not None:
        if name != "stairs":
            raise InvalidParameterError("stairs count", count, "left out: only stairs have one")
        options["count"] = check_stairs_count(count)
    return TERRAINS[name](
        height=height,
        distance=distance,
        seed=seed,
        angle=angle,
        stiffness=stiffness,
        damping=damping,
        **options,
    )
