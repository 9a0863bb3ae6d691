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
    default_run,
    make_terrain,
    part_seed,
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


# ----------------------------------------------------------------- combined courses


def _part_profile(name: str, height: float, start: float, x: float, **kw) -> float:
    """A standalone terrain's ground at ``x``, relative to its ground before ``start`` [m]."""
    part = make_terrain(name, height, distance=start, **kw)
    return part.height_at(x) - part.height_at(start - 1e-6)


def test_combination_chains_the_parts_gap_apart():
    """``step-up+slope+stairs``: each part starts ``gap`` after the previous one's last
    change, at the height where that one ended (summed by hand from the parts alone)."""
    import math

    h, gap, d = 0.03, 0.6, 1.0
    course = make_terrain("step-up+slope+stairs", h, distance=d, gap=gap)
    slope_x0 = d + gap  # the step's last change is its edge at d
    slope_len = h / math.tan(math.radians(10.0))
    stairs_x0 = slope_x0 + slope_len + gap
    for x, expected in [
        (0.5, 0.0),
        (d + 0.1, h),
        (slope_x0 - 0.01, h),
        (
            slope_x0 + 0.5 * slope_len,
            h + _part_profile("slope", h, slope_x0, slope_x0 + 0.5 * slope_len),
        ),
        (stairs_x0 - 0.01, 2 * h),
        (stairs_x0 + 0.3 * 2 + 0.1, 2 * h + 3 * h),
        (stairs_x0 + 0.3 * DEFAULT_STAIRS + 5.0, 2 * h + DEFAULT_STAIRS * h),
    ]:
        assert course.height_at(x) == pytest.approx(expected, abs=1e-12), x
    assert course.goal_x == pytest.approx(stairs_x0 + 0.3 * DEFAULT_STAIRS + 1.0, abs=1e-12)
    assert course.name == "step-up+slope+stairs"


def test_combination_of_up_and_down_is_the_demo_block():
    """A step up, then down 0.8 m on: one 0.8 m block, the demo's course."""
    course = make_terrain("step-up+step-down", 0.04, distance=1.175, gap=0.8)
    assert len(course.blocks) == 1
    block = course.blocks[0]
    assert (block.x0, block.x1, block.height) == pytest.approx((1.175, 1.975, 0.04), abs=1e-12)


def test_combination_that_goes_below_the_start_is_raised():
    """Down 4 cm twice: the whole course is raised 8 cm, so the robot starts on a platform
    and no ground lies under the floor."""
    course = make_terrain("step-down+step-down", 0.04, distance=1.0, gap=0.5)
    assert course.height_at(0.0) == pytest.approx(0.08, abs=1e-12)
    assert course.height_at(1.2) == pytest.approx(0.04, abs=1e-12)
    assert course.height_at(2.0) == pytest.approx(0.0, abs=1e-12)
    assert min(b.height for b in course.blocks) > 0.0


def test_combination_fields_take_their_own_seeds():
    """The first random field of a combination is the standalone field of ``seed``; the
    second is the field of ``part_seed(seed, 1)``, raised to where the first one ended,
    and not the field of seed + 1 (which ``biped stress`` walks as another episode)."""
    course = make_terrain("random-steps+random-steps", 0.04, seed=3, gap=0.5)
    first = make_terrain("random-steps", 0.04, seed=3)
    end = first.goal_x - 1.0
    assert part_seed(3, 0) == 3 and part_seed(3, 1) not in (3, 4)
    second = make_terrain("random-steps", 0.04, seed=part_seed(3, 1), distance=end + 0.5)
    rise = first.height_at(end + 1e-6)
    for x in np.arange(0.0, end, 0.05) + 0.01:
        assert course.height_at(x) == pytest.approx(first.height_at(x), abs=1e-12)
    for x in np.arange(end + 0.5, second.goal_x, 0.05) + 0.01:
        assert course.height_at(x) == pytest.approx(rise + second.height_at(x), abs=1e-12)
    next_seed = make_terrain("random-steps", 0.04, seed=4, distance=end + 0.5)
    assert [b.height for b in next_seed.blocks] != [b.height for b in second.blocks]


def test_long_stairs_reach_their_plateau():
    """Stairs longer than the plateau (six 2 m runs): the ground stays at the top after
    the last stair, alone and in a combination 10 m before the next part (no hole down
    to the floor, and the next part starts at the stairs' top)."""
    stairs = make_terrain("stairs", 0.04, distance=1.0, run=2.0, count=6)
    assert stairs.height_at(1.0 + 12.0 + 15.0) == pytest.approx(0.24, abs=1e-12)
    course = make_terrain("stairs+step-up", 0.04, distance=1.0, run=2.0, count=6, gap=10.0)
    for x in (14.0, 20.0, 22.5):
        assert course.height_at(x) == pytest.approx(0.24, abs=1e-12), x
    assert course.height_at(23.5) == pytest.approx(0.28, abs=1e-12)
    assert all(b.x1 > b.x0 for b in course.blocks)


@pytest.mark.parametrize(
    "name",
    [
        "slope+stairs",
        "step-up+slope",
        "step-down+slope",
        "random-steps+soft+step-up",
        "stairs+step-down",
    ],
)
def test_combined_scene_surface_is_the_true_ground(name):
    """A ray cast down onto the compiled scene meets the ground at ``height_at`` (an
    independent computation: MuJoCo's geometry against the terrain's own formula), 1 cm
    away from every edge, within 1e-6 m; and the scene stands without warnings."""
    course = make_terrain(name, 0.04, seed=2)
    model = compile_scene(terrain=course)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    edges = sorted(
        {b.x0 for b in course.blocks}
        | {b.x1 for b in course.blocks}
        | {q.x0 for q in course.soft}
        | {q.x1 for q in course.soft}
        | {r.x0 + r.length for r in course.ramps}
        | {r.x0 for r in course.ramps}
    )
    geom_id = np.zeros(1, dtype=np.int32)
    checked = 0
    for x in np.arange(0.3, course.goal_x, 0.037):
        if min(abs(x - e) for e in edges) < 0.01:
            continue
        top = 2.0
        dist = mujoco.mj_ray(
            model, data, np.array([x, 0.6, top]), np.array([0.0, 0.0, -1.0]), None, 1, -1, geom_id
        )
        assert dist > 0.0, x
        assert top - dist == pytest.approx(course.height_at(x), abs=1e-6), x
        checked += 1
    assert checked > 50
    mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
    mujoco.mj_step(model, data, nstep=500)
    assert warning_counts(data) == {}
    assert data.qpos[2] == pytest.approx(0.76 + course.height_at(0.0), abs=0.02)


@pytest.mark.parametrize(
    "name, kwargs, fragment",
    [
        ("step-up+hills", {}, "'hills'"),
        ("step-up+", {}, "''"),
        ("flat+step-up", {}, "gaps are level"),
        ("step-up+step-down", {"run": 0.3}, "only stairs"),
        ("step-up+random-steps", {"count": 3}, "only stairs have one"),
        ("step-up+step-down", {"gap": -0.1}, "gap"),
        ("step-up+step-down", {"gap": float("nan")}, "gap"),
        ("step-up+step-down", {"gap": True}, "gap [m]: True"),
        ("stairs", {"gap": 0.5}, "only combinations have one"),
    ],
)
def test_bad_combination_names_the_bad_value(name, kwargs, fragment):
    with pytest.raises(InvalidParameterError) as error:
        make_terrain(name, 0.04, **kwargs)
    assert fragment in str(error.value)


def test_combination_passes_run_and_count_to_the_parts_that_have_them():
    course = make_terrain("stairs+random-steps", 0.02, run=0.4, count=2, distance=1.0, gap=0.5)
    stairs_end = 1.0 + 2 * 0.4
    assert course.height_at(stairs_end - 0.01) == pytest.approx(0.04, abs=1e-12)
    # The field's footholds (the part's base and its last foothold's plateau are longer).
    field = [b for b in course.blocks if b.x0 >= stairs_end + 0.5 - 1e-9 and b.x1 - b.x0 < 1.0]
    assert len(field) == 13  # ceil(5 m / 0.4 m)
    assert {round(b.x1 - b.x0, 9) for b in field} == {0.4}
    assert default_run("stairs+random-steps") is None
    assert default_run("step-up+random-steps+soft") == 0.25
    assert default_run("step-up+step-down") is None


def test_distance_is_where_the_terrain_starts_and_is_bounded():
    """The first part starts at ``distance``, within DISTANCE_RANGE (0.3 m to 20 m)."""
    from biped.terrain import DEFAULT_DISTANCE, DISTANCE_RANGE, check_distance

    assert DISTANCE_RANGE == (0.3, 20.0) and DEFAULT_DISTANCE == 1.175
    assert make_terrain("step-up", 0.04).blocks[0].x0 == DEFAULT_DISTANCE
    for distance in DISTANCE_RANGE:
        assert make_terrain("step-up", 0.04, distance=distance).blocks[0].x0 == distance
    first = make_terrain("step-up+stairs", 0.04, distance=2.5).blocks[0]
    assert (first.x0, first.height) == (2.5, 0.04)
    for bad, fragment in ((0.29, "0.29"), (20.5, "20.5"), (float("nan"), "nan"), (True, "True")):
        with pytest.raises(InvalidParameterError, match="terrain distance") as error:
            check_distance(bad)
        assert fragment in str(error.value)
    with pytest.raises(InvalidParameterError, match=r"0\.2 \(must be in \[0\.3, 20\]\)"):
        make_terrain("random-steps", 0.04, distance=0.2)
