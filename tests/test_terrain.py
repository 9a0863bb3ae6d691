"""Terrains: seeded, built into the scene, and the ground under the start."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from biped.model import compile_scene
from biped.terrain import TERRAINS, make_terrain
from pcfs.errors import InvalidParameterError
from pcfs.mujoco_foot import warning_counts


def test_step_heights():
    up = make_terrain("step-up", 0.04, distance=1.0)
    assert up.height_at(0.5) == 0.0 and up.height_at(1.5) == pytest.approx(0.04)
    down = make_terrain("step-down", 0.04, distance=1.0)
    assert down.height_at(0.0) == pytest.approx(0.04) and down.height_at(1.5) == 0.0
    stairs = make_terrain("stairs", 0.03, distance=1.0)
    assert stairs.height_at(1.0 + 2 * 0.3 + 0.1) == pytest.approx(0.09)


def test_random_steps_are_seeded_and_bounded():
    a = make_terrain("random-steps", 0.04, seed=3)
    b = make_terrain("random-steps", 0.04, seed=3)
    c = make_terrain("random-steps", 0.04, seed=4)
    assert a == b and a != c
    heights = np.array([0.0] + [block.height for block in a.blocks])
    assert np.all(np.abs(np.diff(heights)) <= 0.04 + 1e-12)
    assert np.all(heights >= 0.0)


@pytest.mark.parametrize("name", sorted(TERRAINS))
def test_every_terrain_scene_stands_without_warnings(name):
    """The stand keyframe is on the ground under the start, whatever the terrain."""
    model = compile_scene(terrain=make_terrain(name, 0.04, seed=1))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
    mujoco.mj_step(model, data, nstep=1000)
    assert warning_counts(data) == {}
    ground = make_terrain(name, 0.04, seed=1).height_at(0.0)
    assert data.qpos[2] == pytest.approx(0.76 + ground, abs=0.02)


def test_unknown_terrain_lists_the_known_ones():
    with pytest.raises(InvalidParameterError, match="random-steps"):
        make_terrain("hills")
