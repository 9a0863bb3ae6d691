"""Seeded terrains built into the MuJoCo scene, never passed to the controller.

A terrain is a set of axis-aligned blocks standing on the floor (``z = 0``): steps up
(blocks) or down (the floor raised everywhere else, so that the robot starts on a
platform). ``height_at`` gives the true ground height, for scoring only.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from pcfs.errors import InvalidParameterError, check_finite, check_non_negative, check_positive

__all__ = ["TERRAINS", "Block", "Terrain", "make_terrain"]

#: Half-width of every terrain block across the walking direction [m].
HALF_WIDTH = 1.0


@dataclass(frozen=True)
class Block:
    """A box from ``x0`` to ``x1`` (across the whole walking lane), top at ``height``."""

    x0: float  # [m]
    x1: float  # [m]
    height: float  # top surface [m]


@dataclass(frozen=True)
class Terrain:
    """Blocks on the floor; ``base`` raises everything (step-down courses start high)."""

    name: str
    blocks: tuple[Block, ...] = ()

    def height_at(self, x: float) -> float:
        """True ground height under ``x`` [m] (the highest block there, else 0)."""
        heights = [b.height for b in self.blocks if b.x0 <= x < b.x1]
        return max(heights, default=0.0)

    def add_to(self, spec: mujoco.MjSpec) -> None:
        """Add the blocks to a scene spec as ``terrain_<i>`` box geoms."""
        for i, block in enumerate(self.blocks):
            if block.height <= 0.0:
                continue
            spec.worldbody.add_geom(
                name=f"terrain_{i}",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[0.5 * (block.x1 - block.x0), HALF_WIDTH, 0.5 * block.height],
                pos=[0.5 * (block.x0 + block.x1), 0.0, 0.5 * block.height],
                contype=1,
                conaffinity=0,
                rgba=[0.55, 0.5, 0.45, 1.0],
            )


def _flat(**_: float) -> Terrain:
    return Terrain("flat")


def _step_up(height: float, distance: float, **_: float) -> Terrain:
    return Terrain("step-up", (Block(distance, distance + 20.0, height),))


def _step_down(height: float, distance: float, **_: float) -> Terrain:
    # A platform from behind the start to `distance`, then the floor.
    return Terrain("step-down", (Block(-5.0, distance, height),))


def _stairs(
    height: float, distance: float, run: float = 0.3, count: int = 5, **_: float
) -> Terrain:
    blocks = tuple(
        Block(distance + i * run, distance + 20.0, (i + 1) * height) for i in range(int(count))
    )
    return Terrain("stairs", blocks)


def _random_steps(
    height: float,
    distance: float,
    seed: int = 0,
    run: float = 0.25,
    length: float = 5.0,
    **_: float,
) -> Terrain:
    """Footholds ``run`` long, each within ±height of the previous one (never below 0)."""
    rng = np.random.default_rng(seed)
    level = 0.0
    blocks = []
    x = distance
    while x < distance + length:
        level = max(0.0, level + rng.uniform(-height, height))
        blocks.append(Block(x, x + run, level))
        x += run
    return Terrain("random-steps", tuple(blocks))


TERRAINS = {
    "flat": _flat,
    "step-up": _step_up,
    "step-down": _step_down,
    "stairs": _stairs,
    "random-steps": _random_steps,
}


def make_terrain(name: str, height: float = 0.04, distance: float = 1.0, seed: int = 0) -> Terrain:
    """A named terrain.

    Args:
        name: One of :data:`TERRAINS`.
        height: Step height, or the largest difference between neighbouring footholds [m].
        distance: Where the terrain starts, ahead of the robot [m].
        seed: Seed of the random terrains.
    """
    if name not in TERRAINS:
        raise InvalidParameterError("terrain", name, f"one of {', '.join(TERRAINS)}")
    check_non_negative("terrain height [m]", height)
    check_positive("terrain distance [m]", check_finite("terrain distance [m]", distance))
    return TERRAINS[name](height=height, distance=distance, seed=seed)
