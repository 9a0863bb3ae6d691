"""Terrains: seeded, built into the scene, and the ground under the start."""

from __future__ import annotations

import itertools

import mujoco
import numpy as np
import pytest

from biped.model import compile_scene
from biped.terrain import (
    DEFAULT_RUNS,
    DEFAULT_STAIRS,
    MAX_STAIRS,
    RUN_RANGE,
    TERRAINS,
    make_terrain,
)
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
    # No drop back to the floor after the field: the ground beyond the goal is the last
    # foothold's, and the blocks tile the course without gaps.
    assert a.height_at(a.goal_x) == pytest.approx(a.blocks[-2].height)
    assert all(b0.x1 == pytest.approx(b1.x0) for b0, b1 in itertools.pairwise(a.blocks))


def test_run_sets_the_length_of_each_piece():
    """``run`` is each stair's run, each foothold's and each soft plate's length; left
    out, it is the terrain's default (the figures of the README were walked on those)."""
    assert DEFAULT_RUNS == {"stairs": 0.3, "random-steps": 0.25, "soft": 0.25}
    for name, default in DEFAULT_RUNS.items():
        for run, expected in ((None, default), (0.4, 0.4)):
            terrain = make_terrain(name, 0.04, distance=1.0, seed=2, run=run)
            pieces = terrain.soft if name == "soft" else terrain.blocks
            if name == "random-steps":
                pieces = pieces[:-1]  # the last block is the ground beyond the field
            if name == "soft":
                assert len(pieces) == round(2.0 / expected)  # 2 m of plates
            lengths = [piece.x1 - piece.x0 for piece in pieces]
            if name == "stairs":  # each stair's block runs on: the runs are the offsets
                lengths = [b.x0 - a.x0 for a, b in itertools.pairwise(pieces)]
            assert np.allclose(lengths, expected, atol=1e-12), (name, run)
    # The same seed gives the same heights, whatever the run.
    a = make_terrain("random-steps", 0.04, seed=5)
    b = make_terrain("random-steps", 0.04, seed=5, run=0.5)
    n = len(b.blocks) - 1
    assert [x.height for x in a.blocks[:n]] == [x.height for x in b.blocks[:n]]


def test_stairs_count():
    """``count`` stairs, each ``height`` above the last, and the goal 1 m past the top."""
    stairs = make_terrain("stairs", 0.03, distance=1.0, count=3)
    assert [b.height for b in stairs.blocks] == pytest.approx([0.03, 0.06, 0.09], abs=1e-12)
    assert stairs.goal_x == pytest.approx(1.0 + 3 * 0.3 + 1.0, abs=1e-12)
    assert len(make_terrain("stairs", 0.03).blocks) == DEFAULT_STAIRS == 5
    for bad in (0, MAX_STAIRS + 1, 2.5, True):
        with pytest.raises(InvalidParameterError, match="stairs count"):
            make_terrain("stairs", 0.03, count=bad)
    with pytest.raises(InvalidParameterError, match="only stairs have one"):
        make_terrain("random-steps", 0.03, count=3)


def test_seed_and_height_are_checked():
    """A seed is an integer >= 0 (numpy's generator refuses a negative one with a
    traceback of its own); a height is at most 1 m (the G1's legs are about 0.6 m)."""
    import numpy as np

    from pcfs.errors import check_seed

    assert check_seed("seed", np.int64(3)) == 3 and check_seed("seed", 0) == 0
    for bad in (-1, 1.5, True, "3", None):
        with pytest.raises(InvalidParameterError, match="an integer >= 0"):
            check_seed("seed", bad)
    with pytest.raises(InvalidParameterError, match=r"terrain seed: -1 \(must be"):
        make_terrain("random-steps", 0.04, seed=-1)
    with pytest.raises(InvalidParameterError, match=r"1\.5 \(must be <= 1\)"):
        make_terrain("step-up", 1.5)
    assert make_terrain("step-up", 1.0).blocks[0].height == 1.0


@pytest.mark.parametrize(
    "name, run, fragment",
    [
        ("random-steps", RUN_RANGE[0] / 2, "0.025"),
        ("stairs", RUN_RANGE[1] + 1.0, "3.0"),
        ("soft", float("nan"), "nan"),
        ("step-up", 0.3, "only stairs, random-steps, soft"),
    ],
)
def test_bad_run_names_the_value(name, run, fragment):
    with pytest.raises(InvalidParameterError, match="run") as error:
        make_terrain(name, 0.04, run=run)
    assert fragment in str(error.value)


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


def test_slope_and_soft_ground():
    import math

    slope = make_terrain("slope", 0.1, distance=1.0, angle=math.radians(10.0))
    assert slope.height_at(1.0 + 0.2) == pytest.approx(0.2 * math.tan(math.radians(10.0)))
    assert slope.height_at(5.0) == pytest.approx(0.1)
    soft = make_terrain("soft", 0.0, distance=1.0, stiffness=2e4)
    assert soft.height_at(0.0) == pytest.approx(0.1) and soft.height_at(1.1) == pytest.approx(0.1)
    assert all(p.stiffness == 2e4 for p in soft.soft)
    with pytest.raises(InvalidParameterError, match="stiffness"):
        make_terrain("soft", 0.0, stiffness=-1.0)


def test_soft_plate_sinks_by_weight_over_stiffness():
    """A 10 kg box on a soft plate sinks m g / K_g (the plate's own weight is pre-loaded
    into its spring), within 2 %."""
    import mujoco as mj

    terrain = make_terrain("soft", 0.0, distance=1.0, stiffness=2e4, damping=500.0)
    spec = mj.MjSpec()
    terrain.add_to(spec)
    box = spec.worldbody.add_body(name="box", pos=[1.125, 0.0, 0.16])
    box.add_freejoint()
    box.add_geom(type=mj.mjtGeom.mjGEOM_BOX, size=[0.05, 0.05, 0.05], mass=10.0, contype=0)
    model = spec.compile()
    data = mj.MjData(model)
    mj.mj_step(model, data, nstep=3000)
    sink = -data.qpos[model.joint("terrain_soft_0_z").qposadr[0]]
    assert sink == pytest.approx(10.0 * 9.81 / 2e4, rel=0.02)


@pytest.mark.parametrize("name", ["step-up", "slope", "soft"])
def test_terrain_surfaces_are_as_hard_as_the_floor(name):
    """Every terrain geom has the floor's contact time constant and friction (MuJoCo's
    default 20 ms contacts would let the toes sink into a step more than into the floor)."""
    from biped.model import BipedModelParams

    params = BipedModelParams()
    model = compile_scene(params, make_terrain(name, 0.04))
    floor = model.geom("floor").id
    terrain = [i for i in range(model.ngeom) if model.geom(i).name.startswith("terrain")]
    assert terrain
    for i in terrain:
        np.testing.assert_allclose(model.geom_solref[i], params.contact_solref, atol=1e-12)
        np.testing.assert_allclose(model.geom_friction[i], model.geom_friction[floor], atol=1e-12)
