"""The walking loop's faster paths compute what the plain formulations do, bit for bit.

Each reference below is the formulation the loop used before it was made faster (NumPy
calls on a few toes, placo's joints set by name, one MuJoCo contact at a time); the
tolerance is exact equality (``np.array_equal``), since a walk is chaotic and a last-bit
difference can change its outcome.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from biped.episodes import run_walk
from biped.estimation import _robust_mean
from biped.g1 import JOINT_NAMES
from biped.kinematics import PlacoState, load_placo_robot, set_placo_state
from biped.model import compile_scene
from biped.sim import BipedSim
from biped.terrain import make_terrain
from walking import WalkCommand


def _numpy_robust_mean(steps, weights, tolerance):
    """The NumPy formulation of ``_robust_mean`` (the estimator's before)."""

    def median(values):
        order = np.argsort(values)
        cumulative = np.cumsum(weights[order])
        return float(values[order][np.searchsorted(cumulative, 0.5 * cumulative[-1])])

    m = np.array([median(steps[:, k]) for k in range(steps.shape[1])])
    keep = np.linalg.norm(steps - m, axis=1) <= tolerance
    if not keep.any():
        keep[:] = True
    return np.average(steps[keep], axis=0, weights=weights[keep])


def test_robust_mean_is_the_numpy_formulation_bit_for_bit():
    rng = np.random.default_rng(7)
    for _ in range(3000):
        n = int(rng.integers(1, 16))  # one to 15 anchored toes (eight on the G1)
        steps = rng.normal(0.0, 5e-4, (n, 3))
        if rng.random() < 0.2:
            steps[rng.integers(n)] = steps[0]  # ties
        if rng.random() < 0.05:
            steps[:] = 0.0
        weights = rng.random(n) * 300.0 + 1e-3
        expected = _numpy_robust_mean(steps, weights, 1e-3)
        assert np.array_equal(_robust_mean(steps, weights, 1e-3), expected)


def test_placo_state_sets_what_set_placo_state_sets():
    by_name, by_offset = load_placo_robot(), load_placo_robot()
    setter = PlacoState(by_offset, JOINT_NAMES)
    rng = np.random.default_rng(3)
    for _ in range(20):
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        joints = rng.normal(0.0, 0.5, len(JOINT_NAMES))
        base = rng.normal(size=3)
        set_placo_state(by_name, base, quat, dict(zip(JOINT_NAMES, joints.tolist(), strict=True)))
        setter.set_state(quat, joints, base)
        assert np.array_equal(np.asarray(by_name.state.q), np.asarray(by_offset.state.q))
        for frame in ("left_foot", "right_toe_rl", "trunk"):
            a, b = by_name.get_T_world_frame(frame), by_offset.get_T_world_frame(frame)
            assert np.array_equal(a, b)
        assert np.array_equal(by_name.com_world(), by_offset.com_world())


def _contacts_one_by_one(truth, model, data):
    """``GroundTruth.contacts`` as it was: a Python pass over MuJoCo's contacts."""
    positions, forces, normals, toes, other = [], [], [], [], False
    wrench = np.zeros(6)
    for i in range(data.ncon):
        c = data.contact[i]
        g1, g2 = int(c.geom1), int(c.geom2)
        if g1 in truth._floor:
            robot, sign = g2, 1.0
        elif g2 in truth._floor:
            robot, sign = g1, -1.0
        else:
            continue
        if robot not in truth._feet:
            other = True
        mujoco.mj_contactForce(model, data, i, wrench)
        frame = np.asarray(c.frame).reshape(3, 3)
        positions.append(np.array(c.pos))
        forces.append(sign * (frame.T @ wrench[:3]))
        normals.append(sign * frame[0])
        toes.append(truth._toe_index.get(robot))
    return np.array(positions), np.array(forces), tuple(toes), other, np.array(normals)


@pytest.mark.parametrize("terrain", [None, "random-steps"])
def test_ground_contacts_read_as_arrays_are_those_read_one_by_one(terrain):
    model = None if terrain is None else compile_scene(terrain=make_terrain(terrain, seed=1))
    sim = BipedSim(model=model)
    targets = sim.data.ctrl.copy()
    seen = 0
    for _ in range(60):
        sim.step(targets, 5)  # standing, then sagging onto more than the toes
        got = sim.truth.contacts(sim.data)
        positions, forces, toes, other, normals = _contacts_one_by_one(
            sim.truth, sim.model, sim.data
        )
        assert got.toes == toes and got.touches_above_shanks == other
        assert sim.truth.touches_above_shanks(sim.data) == other
        if toes:
            seen += 1
            assert np.array_equal(got.positions, positions)
            assert np.array_equal(got.forces, forces)
            assert np.array_equal(got.normals, normals)
    assert seen > 0


def test_steps_without_a_push_in_one_call_are_single_steps():
    one, many = BipedSim(), BipedSim()
    targets = one.data.ctrl.copy() + 0.05
    for _ in range(20):
        one.step(targets, 5)
        many.data.ctrl[:] = targets
        for _ in range(5):
            mujoco.mj_step(many.model, many.data)  # the loop of before, with no force
    assert np.array_equal(one.data.qpos, many.data.qpos)
    assert np.array_equal(one.data.qvel, many.data.qvel)


def test_an_unscored_walk_is_the_same_walk():
    scored = run_walk(WalkCommand(0.2), 2.0)
    unscored = run_walk(WalkCommand(0.2), 2.0, score=False)
    for name in ("fell", "fall_time_s", "distance_m", "steps", "turned_rad", "waited_s"):
        assert getattr(unscored, name) == getattr(scored, name), name
    assert scored.landings is not None and scored.max_tilt_deg is not None
    assert unscored.landings is None and unscored.max_tilt_deg is None
    assert unscored.log["t"].size == 0 and unscored.landing_log == []


def test_profiled_lists_the_top_functions(monkeypatch):
    """benchmarks/_profiling.py: cProfile's top functions, sorted, at most TOP of each."""
    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parents[1] / "benchmarks"))
    from _profiling import TOP, peak_rss_mib, profiled

    def work() -> float:
        return sum(np.sqrt(np.arange(1000.0)))

    result, top = profiled(work)
    assert result == work()
    assert set(top) == {"by_cumulative", "by_own"}
    for rows in top.values():
        assert 0 < len(rows) <= TOP
        assert {"function", "calls", "own_s", "cumulative_s"} == set(rows[0])
    cumulative = [r["cumulative_s"] for r in top["by_cumulative"]]
    assert cumulative == sorted(cumulative, reverse=True)
    assert peak_rss_mib() > 10.0  # a Python process with NumPy holds more than 10 MiB
