"""``biped stress``: campaign grid, results file, faults on a local dask cluster, summary."""

from __future__ import annotations

import functools
import json
import math
import os
import sys
import time
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import cloudpickle
import numpy as np
import pytest

import biped.stress as stress_module
from biped.errors import BipedError
from biped.stress import (
    RESULTS_FILE,
    Z95,
    CampaignSpec,
    Condition,
    EpisodeOutcome,
    classify,
    load_results,
    local_cluster,
    main_for_tests,
    mcnemar_exact_p,
    paired_comparisons,
    run_campaign,
    summarize,
    wilson_interval,
)
from biped.stress import _label as condition_label
from biped.stress import _landing_label as landing_label
from pcfs.errors import InvalidParameterError
from walking import WALKING_OBSERVER_GAINS

distributed = pytest.importorskip("distributed")

# The episode functions below travel to the dask workers by value.
cloudpickle.register_pickle_by_value(sys.modules[__name__])


# --------------------------------------------------------------------------- test doubles


def fake_episode(condition, seed, duration):
    """Deterministic in (condition, seed): higher steps fail more often."""
    rng = np.random.default_rng([seed, int(round(1e4 * condition.height))])
    u = rng.uniform()
    if u < 10 * condition.height:
        outcome = "fell"
    elif u > 0.95:
        outcome = "not_crossed"
    else:
        outcome = "crossed"
    metrics = {
        "peak_impact_N": float(100 + 1000 * condition.height + rng.normal()),
        "steps": np.int64(seed + 3),
        "wall_time_s": float(rng.uniform()) + os.getpid(),  # wall clock: kept aside
        "rtf": 1.0 / (1 + os.getpid()),
    }
    return EpisodeOutcome(outcome, None if outcome == "crossed" else outcome, metrics)


def diverging_episode(condition, seed, duration):
    """Seeds 1 and 3 diverge (MuJoCo NaN), the rest cross."""
    result = SimpleNamespace(
        diverged=seed in (1, 3),
        fell=seed in (1, 3),
        crossed=seed not in (1, 3),
        peak_impact_N=None if seed in (1, 3) else 50.0 + seed,
        metrics=lambda: {"sim_time_s": 2.0, "wall_time_s": 0.1, "rtf": 20.0},
    )
    return classify(result)


def raising_episode(condition, seed, duration):
    """Seed 2 is a runner error (the episode function raises)."""
    if seed == 2:
        raise InvalidParameterError("thing", seed, "not 2")
    return fake_episode(condition, seed, duration)


def dies_once_episode(marker_dir, condition, seed, duration):
    """Kills its own worker process the first time it runs seed 1 or 4."""
    marker = Path(marker_dir) / f"died-{seed}"
    if seed in (1, 4) and not marker.exists():
        marker.touch()
        time.sleep(0.2)  # dies mid-episode, as a segfault or the OOM killer would
        os._exit(17)
    return fake_episode(condition, seed, duration)


def always_dies_episode(condition, seed, duration):
    os._exit(3)


# --------------------------------------------------------------------------- fixtures


@pytest.fixture(scope="module")
def scheduler():
    """A local cluster of 2 worker processes, one thread each, for the whole module."""
    with local_cluster(2) as cluster:
        yield cluster.scheduler_address


SPEC = CampaignSpec(heights=(0.0, 0.04), episodes=6, landings=("pi", "off"))
#: What a default condition's key names since the defaults revision (the values that differ
#: from biped.stress.KEYLESS, the defaults before it): a landing that plans, and off.
DEFAULT_PI_KEY = ";stance_reference=true;touchdown_rate_m_per_s=0.1;foot_rise_ratio=0.0"
DEFAULT_PI_KEY += ";contact_force_N=50.0"
DEFAULT_OFF_KEY = ";foot_rise_ratio=0.0"
#: A results row written before the landing options and the gait were in the rows.
LEGACY_ROW = {"terrain": "random-steps", "height_m": 0.04, "landing": "pi", "feet": "pcfs"}
LEGACY_ROW["noise"] = 0.0


def rows_of(path):
    return {(r["key"], r["seed"]): r for r in load_results(Path(path) / RESULTS_FILE)}


def without_wall_clock(rows):
    return {k: {f: v for f, v in r.items() if f != "wall_clock"} for k, r in rows.items()}


# --------------------------------------------------------------------------- statistics


def test_wilson_interval_hand_value():
    low, high = wilson_interval(8, 10, 1.96)
    assert low == pytest.approx(0.4902, abs=1e-4) and high == pytest.approx(0.9433, abs=1e-4)


@pytest.mark.parametrize("successes, n", [(0, 1), (0, 20), (7, 20), (19, 20), (20, 20), (3, 7)])
def test_wilson_interval_is_the_score_test_inversion(successes, n):
    # Independent route: the bounds are the p where (phat - p)^2 = z^2 p (1 - p) / n.
    phat, z2 = successes / n, Z95**2
    roots = np.sort(np.roots([1 + z2 / n, -(2 * phat + z2 / n), phat**2]).real)
    low, high = wilson_interval(successes, n)
    assert low == pytest.approx(roots[0], abs=1e-9) and high == pytest.approx(roots[1], abs=1e-9)
    assert 0.0 <= low <= phat <= high <= 1.0


@pytest.mark.parametrize("successes, n", [(0, 0), (3, 2), (-1, 5)])
def test_wilson_interval_rejects_bad_counts(successes, n):
    with pytest.raises(InvalidParameterError):
        wilson_interval(successes, n)


# --------------------------------------------------------------------------- spec, classify


def test_grid_and_keys():
    spec = CampaignSpec(
        heights=(0.01, 0.02), episodes=3, landings=("pi", "off"), feet=("pcfs", "rigid")
    )
    conditions = spec.conditions()
    assert len(conditions) == 8 and len(spec.tasks()) == 24
    assert len({c.key() for c in conditions}) == 8
    c = conditions[0]
    assert Condition.from_fields(json.loads(json.dumps(c.fields()))).key() == c.key()


def test_run_keys_and_conditions():
    """A campaign without ``run`` keeps the keys of the results files written before runs
    were an option (so they resume), and a row written then reads as the condition it ran
    (the defaults of its time, :data:`biped.stress.KEYLESS`); a ``run`` goes to the terrains
    that have one."""
    plain = "terrain=random-steps;height_m=0.04;landing=pi;feet=pcfs;noise=0.0"
    old = Condition(
        "random-steps", 0.04, "pi", "pcfs", 0.0, stance_reference=False, touchdown_rate=math.inf
    )
    old = replace(old, foot_rise_ratio=0.2, contact_force=60.0)
    assert old.key() == plain
    assert Condition.from_fields(LEGACY_ROW) == old  # a row written without run_m
    default = Condition("random-steps", 0.04, "pi", "pcfs", 0.0)
    assert default.key() == plain + DEFAULT_PI_KEY
    assert Condition.from_fields(json.loads(json.dumps(default.fields()))) == default
    spec = CampaignSpec(
        heights=(0.04,), terrains=("flat", "random-steps"), run=0.35, com_observers=("kinematic",)
    )
    flat, field = spec.conditions()
    assert flat.run is None and field.run == 0.35
    assert field.key() == plain + ";run_m=0.35" + DEFAULT_PI_KEY
    assert Condition.from_fields(json.loads(json.dumps(field.fields()))) == field
    spec = CampaignSpec(heights=(0.02,), terrains=("stairs", "flat"), run=0.4, count=3)
    stairs, flat = spec.conditions()
    assert (stairs.run, stairs.count, flat.run, flat.count) == (0.4, 3, None, None)
    assert stairs.key().endswith(";run_m=0.4;stairs_count=3;com_observer=zmp" + DEFAULT_PI_KEY)
    assert Condition.from_fields(json.loads(json.dumps(stairs.fields()))) == stairs


def test_combined_terrains_are_conditions():
    """A combination is a terrain of the grid: ``run`` and ``count`` go to it when one of
    its parts has them, and its key names it."""
    spec = CampaignSpec(
        heights=(0.03,), terrains=("step-up+stairs", "step-up+step-down"), run=0.4, count=2
    )
    stairs, steps = spec.conditions()
    assert (stairs.run, stairs.count, steps.run, steps.count) == (0.4, 2, None, None)
    assert stairs.key().startswith("terrain=step-up+stairs;height_m=0.03;")
    assert Condition.from_fields(json.loads(json.dumps(stairs.fields()))) == stairs


def test_gap_and_stance_reference_keys_and_conditions():
    """``gap`` goes to the combinations and ``stance_reference`` (on by default) to the
    landings that plan (``off`` stays the walk without landing control); a condition
    without the stance reference has the key of the results files written before it was
    the default, and a row written before it was an option reads as without it."""
    spec = CampaignSpec(
        heights=(0.04,),
        terrains=("step-up+step-down", "random-steps"),
        landings=("pi", "off"),
        gap=0.5,
        com_observers=("kinematic",),
    )
    combo_pi, combo_off, field_pi, field_off = spec.conditions()
    assert (combo_pi.gap, combo_off.gap, field_pi.gap, field_off.gap) == (0.5, 0.5, None, None)
    assert [c.stance_reference for c in spec.conditions()] == [True, False, True, False]
    plain = "height_m=0.04;landing={};feet=pcfs;noise=0.0"
    assert combo_pi.key() == (
        "terrain=step-up+step-down;" + plain.format("pi") + ";gap_m=0.5" + DEFAULT_PI_KEY
    )
    assert combo_off.key() == (
        "terrain=step-up+step-down;" + plain.format("off") + ";gap_m=0.5" + DEFAULT_OFF_KEY
    )
    assert field_pi.key() == "terrain=random-steps;" + plain.format("pi") + DEFAULT_PI_KEY
    assert field_off.key() == "terrain=random-steps;" + plain.format("off") + DEFAULT_OFF_KEY
    for c in spec.conditions():
        assert Condition.from_fields(json.loads(json.dumps(c.fields()))) == c
    without = CampaignSpec(heights=(0.04,), stance_reference=False).conditions()[0]
    assert without.stance_reference is False and "stance" not in without.key()
    assert Condition.from_fields(json.loads(json.dumps(without.fields()))) == without
    legacy = Condition.from_fields(LEGACY_ROW)  # written before the options
    assert (legacy.gap, legacy.stance_reference) == (None, False)
    assert landing_label(without.fields()) == "pi, no stance reference"
    assert landing_label(field_pi.fields()) == "pi"  # the defaults are not named


def test_touchdown_rate_keys_and_conditions():
    """``touchdown_rate`` goes to the landings that plan (0.1 m/s by default), in the key and
    the fields; inf is no limit (the key of the results files written before it was the
    default, the fields' null); ``off`` has none."""
    spec = CampaignSpec(heights=(0.04,), landings=("pi", "off"), touchdown_rate=0.2)
    pi, off = spec.conditions()
    assert (pi.touchdown_rate, off.touchdown_rate) == (0.2, math.inf)
    assert ";touchdown_rate_m_per_s=0.2" in pi.key() and "touchdown" not in off.key()
    assert Condition.from_fields(json.loads(json.dumps(pi.fields()))) == pi
    assert landing_label(pi.fields()) == "pi + touchdown rate 0.2 m/s"
    (default,) = CampaignSpec(heights=(0.04,)).conditions()
    assert default.touchdown_rate == 0.1  # walking.landing.DEFAULT_TOUCHDOWN_RATE
    (unlimited,) = CampaignSpec(heights=(0.04,), touchdown_rate=math.inf).conditions()
    assert unlimited.touchdown_rate == math.inf and "touchdown" not in unlimited.key()
    assert unlimited.fields()["touchdown_rate_m_per_s"] is None
    assert Condition.from_fields(json.loads(json.dumps(unlimited.fields()))) == unlimited
    assert landing_label(unlimited.fields()) == "pi, no touchdown rate"


def test_contact_force_keys_and_conditions():
    """``contact_force`` goes to the landings that plan, in the key and the fields; 60 N (the
    default before the defaults revision) keeps the old key, and an old row's null reads as
    60 N; ``off`` has none."""
    spec = CampaignSpec(heights=(0.04,), landings=("pi", "off"), contact_force=60)
    pi, off = spec.conditions()
    assert (pi.contact_force, off.contact_force) == (60.0, None)
    assert "contact" not in pi.key() and "contact" not in off.key()
    assert Condition.from_fields(json.loads(json.dumps(pi.fields()))) == pi
    (default,) = CampaignSpec(heights=(0.04,)).conditions()
    assert default.contact_force == 50.0 and default.key().endswith(";contact_force_N=50.0")
    (given,) = CampaignSpec(heights=(0.04,), contact_force=50.0).conditions()
    assert given == default  # LandingParams' default given is the default
    assert Condition.from_fields(LEGACY_ROW).contact_force == 60.0
    assert landing_label(pi.fields()) == "pi + contact force 60 N"
    assert landing_label(default.fields()) == "pi"


def test_foot_rise_ratio_keys_and_conditions():
    """``foot_rise_ratio`` goes to every walk, ``off``'s too (the same gait on both sides of
    the comparison), in the key and the fields; 0.2 (placo's, the default before the
    defaults revision) keeps the old key, and an old row's null reads as 0.2."""
    spec = CampaignSpec(heights=(0.04,), landings=("pi", "off"), foot_rise_ratio=0.2)
    pi, off = spec.conditions()
    assert (pi.foot_rise_ratio, off.foot_rise_ratio) == (0.2, 0.2)
    assert "rise" not in pi.key() and "rise" not in off.key()
    assert Condition.from_fields(json.loads(json.dumps(off.fields()))) == off
    (default,) = CampaignSpec(heights=(0.04,)).conditions()
    assert default.foot_rise_ratio == 0.0 and ";foot_rise_ratio=0.0" in default.key()
    (given,) = CampaignSpec(heights=(0.04,), foot_rise_ratio=0).conditions()
    assert given == default  # the default given is the default
    assert Condition.from_fields(LEGACY_ROW).foot_rise_ratio == 0.2
    assert isinstance(spec.foot_rise_ratio, float)
    assert condition_label(pi.fields()) == "random-steps, foot rise ratio 0.2"


def test_single_support_keys_and_conditions():
    """``single_support`` goes to every walk, ``off``'s too, in the key, the fields and the
    walk's gait; without it (or with the gait's 0.4 s) the old key."""
    spec = CampaignSpec(heights=(0.04,), landings=("pi", "off"), single_support=0.35)
    pi, off = spec.conditions()
    assert (pi.single_support, off.single_support) == (0.35, 0.35)
    assert pi.key().endswith(";single_support_s=0.35") and off.key().endswith("_s=0.35")
    assert Condition.from_fields(json.loads(json.dumps(off.fields()))) == off
    assert off.gait().single_support_duration == 0.35 and off.gait().foot_rise_ratio == 0.0
    (default,) = CampaignSpec(heights=(0.04,)).conditions()
    assert default.single_support == 0.4 and "single" not in default.key()
    assert default.gait().single_support_duration == 0.4  # GaitParams' default
    (given,) = CampaignSpec(heights=(0.04,), single_support=0.4).conditions()
    assert given == default  # the default given keeps the default's key
    assert Condition.from_fields(LEGACY_ROW).single_support == 0.4
    both = Condition("flat", 0.0, "pi", "pcfs", 0.0, foot_rise_ratio=0.0, single_support=0.3)
    assert (both.gait().foot_rise_ratio, both.gait().single_support_duration) == (0.0, 0.3)
    assert condition_label(pi.fields()) == "random-steps, single support 0.35 s"


@pytest.mark.parametrize(
    "kwargs, fragment",
    [
        ({"single_support": 0.0}, "single_support_duration: 0.0 (must be > 0)"),
        ({"single_support": float("inf")}, "single_support_duration: inf"),
        ({"foot_rise_ratio": 1.0}, "foot_rise_ratio: 1.0 (must be in [0, 1))"),
        ({"foot_rise_ratio": "0.1"}, "foot_rise_ratio: '0.1'"),
        ({"touchdown_rate": 0.0}, "touchdown_rate [m/s]: 0.0 (must be > 0 (inf: not limited))"),
        ({"touchdown_rate": float("nan")}, "touchdown_rate [m/s]: nan"),
        ({"touchdown_rate": 0.1, "landings": ("off",)}, "touchdown_rate [m/s]: 0.1"),
        ({"contact_force": 0.0}, "contact_force: 0.0 (must be > 0)"),
        ({"contact_force": 15.0}, "contact_force [N]: 15.0 (must be > converge_tolerance (20 N))"),
        (
            {"contact_force": 50.0, "landings": ("off",)},
            "contact_force [N]: 50.0 (must be left out",
        ),
        ({"gap": 0.5}, "gap [m]: 0.5 (must be left out: only combined terrains"),
        ({"gap": -1.0, "terrains": ("step-up+stairs",)}, "gap [m]: -1.0 (must be in [0, 10])"),
        ({"gap": float("nan"), "terrains": ("step-up+stairs",)}, "gap [m]: nan"),
        ({"stance_reference": True, "landings": ("off",)}, "stance_reference: True"),
        ({"stance_reference": 1}, "stance_reference: 1"),
    ],
)
def test_gap_and_stance_reference_refused(kwargs, fragment):
    with pytest.raises(InvalidParameterError) as info:
        CampaignSpec(heights=(0.04,), **kwargs)
    assert fragment in str(info.value)


def test_com_observer_keys_and_conditions():
    """The kinematic CoM keeps the old key; the observer is a grid dimension, innermost."""
    spec = CampaignSpec(heights=(0.04,), com_observers=("kinematic", "zmp"))
    kinematic, zmp = spec.conditions()
    plain = "terrain=random-steps;height_m=0.04;landing=pi;feet=pcfs;noise=0.0"
    assert kinematic.key() == plain + DEFAULT_PI_KEY
    assert zmp.key() == plain + ";com_observer=zmp" + DEFAULT_PI_KEY
    assert Condition.from_fields(json.loads(json.dumps(zmp.fields()))) == zmp
    legacy = Condition.from_fields(LEGACY_ROW)  # written before the option
    assert legacy.com_observer == "kinematic" and legacy.key() == plain
    with pytest.raises(InvalidParameterError, match="CoM observer: 'imu'"):
        CampaignSpec(heights=(0.04,), com_observers=("imu",))
    # Without com_observers, each feet's default: zmp on PCFS feet, kinematic on rigid.
    pcfs, rigid = CampaignSpec(heights=(0.04,), feet=("pcfs", "rigid")).conditions()
    assert (pcfs.com_observer, rigid.com_observer) == ("zmp", "kinematic")
    assert pcfs.key() == zmp.key()
    assert rigid.key() == kinematic.key().replace("feet=pcfs", "feet=rigid")


def test_run_episode_passes_the_run_on(monkeypatch):
    import biped.episodes
    from biped.stress import run_episode

    calls, observers, landings, gaps, rates, ratios, forces = [], [], [], [], [], [], []
    singles = []

    def fake_course(terrain, height, seed, **kwargs):
        calls.append((terrain, height, seed, kwargs["run"], kwargs["count"]))
        ratios.append(kwargs["gait"].foot_rise_ratio)
        singles.append(kwargs["gait"].single_support_duration)
        landings.append((kwargs["landing"].mode, kwargs["landing"].stance_reference))
        rates.append(kwargs["landing"].touchdown_rate)
        forces.append(kwargs["landing"].contact_force)
        gaps.append(kwargs["gap"])
        observers.append(kwargs["stabilizer"].com_observer)
        raise RuntimeError("stop here")

    monkeypatch.setattr(biped.episodes, "run_course", fake_course)
    with pytest.raises(RuntimeError, match="stop here"):
        run_episode(Condition("stairs", 0.03, "pi", "pcfs", 0.0, run=0.4, count=2), 7, None)
    with pytest.raises(RuntimeError, match="stop here"):
        run_episode(Condition("stairs", 0.03, "pi", "pcfs", 0.0), 7, None)
    assert calls == [("stairs", 0.03, 7, 0.4, 2), ("stairs", 0.03, 7, None, None)]
    with pytest.raises(RuntimeError, match="stop here"):
        run_episode(Condition("flat", 0.0, "pi", "pcfs", 0.0, com_observer="zmp"), 1, None)
    assert observers == [None, None, WALKING_OBSERVER_GAINS]
    with pytest.raises(RuntimeError, match="stop here"):
        condition = Condition("step-up+stairs", 0.03, "pid", "pcfs", 0.0, gap=0.4)
        run_episode(replace(condition, stance_reference=True), 2, None)
    assert gaps == [None, None, None, 0.4]
    assert landings == [("pi", True)] * 3 + [("pid", True)]  # the default, then given
    assert rates == [0.1] * 4  # walking.landing.DEFAULT_TOUCHDOWN_RATE
    with pytest.raises(RuntimeError, match="stop here"):
        condition = Condition("flat", 0.0, "pi", "pcfs", 0.0, stance_reference=False)
        run_episode(replace(condition, touchdown_rate=math.inf), 1, None)
    assert landings[-1] == ("pi", False) and rates[-1] == math.inf
    with pytest.raises(RuntimeError, match="stop here"):
        run_episode(Condition("flat", 0.0, "off", "pcfs", 0.0), 1, None)
    assert landings[-1] == ("off", False) and rates[-1] == math.inf  # off plans no landing
    with pytest.raises(RuntimeError, match="stop here"):
        run_episode(Condition("flat", 0.0, "pi", "pcfs", 0.0, contact_force=60.0), 1, None)
    assert set(forces[:-2]) == {50.0} and forces[-1] == 60.0  # LandingParams' default, then 60
    with pytest.raises(RuntimeError, match="stop here"):
        run_episode(Condition("flat", 0.0, "off", "pcfs", 0.0, foot_rise_ratio=0.2), 1, None)
    assert set(ratios[:-1]) == {0.0} and ratios[-1] == 0.2  # the gait's default, then 0.2
    with pytest.raises(RuntimeError, match="stop here"):
        run_episode(Condition("flat", 0.0, "off", "pcfs", 0.0, single_support=0.35), 1, None)
    assert singles[-1] == 0.35 and set(singles[:-1]) == {0.4}  # the gait's default, then 0.35


def test_cli_run_reaches_the_conditions_and_the_table(tmp_path, capsys):
    argv = ["--heights", "0.02", "--episodes", "2", "--workers", "1", "--run", "0.35"]
    assert main_for_tests([*argv, "--out", str(tmp_path)], episode_fn=fake_episode) == 0
    out = capsys.readouterr().out
    assert "| random-steps, run 0.35 m | 2 | pi |" in out
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert [e["run_m"] for e in summary["conditions"]] == [0.35]
    rows = load_results(tmp_path / RESULTS_FILE)
    assert [r["run_m"] for r in rows] == [0.35, 0.35]
    stairs = ["--terrain", "stairs", "--count", "3", "--out", str(tmp_path / "stairs")]
    assert main_for_tests([*argv, *stairs], episode_fn=fake_episode) == 0
    assert "| stairs, run 0.35 m, 3 stairs | 2 | pi |" in capsys.readouterr().out
    # The label names a CoM observer only where it is not the feet's default (zmp on PCFS).
    observed = ["--com-observer", "kinematic,zmp", "--out", str(tmp_path / "observed")]
    assert main_for_tests([*argv, *observed], episode_fn=fake_episode) == 0
    out = capsys.readouterr().out
    assert "| random-steps, run 0.35 m | 2 | pi |" in out
    assert "| random-steps, run 0.35 m, kinematic CoM observer | 2 | pi |" in out
    ratio = ["--foot-rise-ratio", "0.2", "--out", str(tmp_path / "ratio")]
    assert main_for_tests([*argv, *ratio], episode_fn=fake_episode) == 0
    assert "| random-steps, run 0.35 m, foot rise ratio 0.2 | 2 | pi |" in capsys.readouterr().out
    single = ["--single-support", "0.35", "--out", str(tmp_path / "single")]
    assert main_for_tests([*argv, *single], episode_fn=fake_episode) == 0
    out = capsys.readouterr().out
    assert "| random-steps, run 0.35 m, single support 0.35 s | 2 | pi |" in out
    rows = load_results(tmp_path / "single" / RESULTS_FILE)
    assert [r["single_support_s"] for r in rows] == [0.35, 0.35]


def test_cli_gap_and_stance_reference_reach_the_table(tmp_path, capsys):
    argv = ["--heights", "0.02", "--episodes", "2", "--workers", "1", "--json"]
    argv += ["--terrain", "step-up+step-down", "--gap", "0.5", "--no-stance-reference"]
    argv += ["--landing", "pi,off", "--touchdown-rate", "0.2", "--out", str(tmp_path)]
    assert main_for_tests(argv, episode_fn=fake_episode) == 0
    summary = json.loads(capsys.readouterr().out)
    entries = [(e["gap_m"], e["landing"], e["stance_reference"]) for e in summary["conditions"]]
    assert entries == [(0.5, "pi", False), (0.5, "off", False)]
    table = (tmp_path / "summary.md").read_text()
    assert (
        "| step-up+step-down, gap 0.5 m | 2 | pi, no stance reference + touchdown rate 0.2 m/s "
        "| pcfs |"
    ) in table
    assert "| step-up+step-down, gap 0.5 m | 2 | off | pcfs |" in table
    rows = load_results(tmp_path / RESULTS_FILE)
    assert sorted((r["landing"], r["stance_reference"], r["gap_m"]) for r in rows) == [
        ("off", False, 0.5),
        ("off", False, 0.5),
        ("pi", False, 0.5),
        ("pi", False, 0.5),
    ]
    # The defaults: the stance reference on, the landing labelled by its mode alone.
    argv = ["--heights", "0.02", "--episodes", "1", "--workers", "1", "--json"]
    assert main_for_tests([*argv, "--out", str(tmp_path / "d")], episode_fn=fake_episode) == 0
    (entry,) = json.loads(capsys.readouterr().out)["conditions"]
    assert (entry["stance_reference"], entry["touchdown_rate_m_per_s"]) == (True, 0.1)
    assert "| random-steps | 2 | pi | pcfs |" in (tmp_path / "d" / "summary.md").read_text()


@pytest.mark.parametrize(
    "kwargs, fragment",
    [
        ({"heights": (0.01, -0.02)}, "-0.02"),
        ({"heights": (float("nan"),)}, "nan"),
        ({"heights": ()}, "step height"),
        ({"heights": (0.01,), "episodes": 0}, "episodes"),
        ({"heights": (0.01,), "landings": ("pi", "magic")}, "magic"),
        ({"heights": (0.01,), "feet": ("wheels",)}, "wheels"),
        ({"heights": (0.01,), "terrains": ("lava",)}, "lava"),
        ({"heights": (0.01, 0.01)}, "distinct"),
        ({"heights": (0.01,), "duration": 0.0}, "duration"),
        ({"heights": (0.01,), "duration": 1e5}, r"100000.0 \(must be in \(0, 3600\]\)"),
        ({"heights": (0.01, 1.5)}, "1.5"),
        ({"heights": (0.01,), "run": 0.01}, "0.01"),
        ({"heights": (0.01,), "run": float("inf")}, "inf"),
        ({"heights": (0.01,), "terrains": ("flat", "step-up"), "run": 0.3}, "only stairs"),
        ({"heights": (0.01,), "terrains": ("random-steps",), "count": 3}, "only stairs"),
        ({"heights": (0.01,), "terrains": ("stairs",), "count": 0}, "stairs count: 0"),
        ({"heights": (0.01,), "terrains": ("step-up+lava",)}, "'lava'"),
        ({"heights": (0.01,), "terrains": ("step-up+step-down",), "run": 0.3}, "only stairs"),
        ({"heights": (0.01,), "terrains": ("step-up+slope",), "count": 2}, "only stairs"),
        ({"heights": (0.01,), "terrains": ("step-up+stairs",) * 2}, "distinct"),
    ],
)
def test_spec_names_the_bad_value(kwargs, fragment):
    with pytest.raises(InvalidParameterError, match=fragment):
        CampaignSpec(**kwargs)


@pytest.mark.parametrize(
    "diverged, fell, crossed, outcome",
    [
        (True, True, False, "diverged"),
        (True, False, True, "diverged"),
        (False, True, True, "fell"),
        (False, False, False, "not_crossed"),
        (False, False, True, "crossed"),
    ],
)
def test_classify(diverged, fell, crossed, outcome):
    result = SimpleNamespace(
        diverged=diverged,
        fell=fell,
        crossed=crossed,
        peak_impact_N=42.0,
        metrics=lambda: {"steps": 7},
    )
    got = classify(result)
    assert got.outcome == outcome
    assert got.cause == (None if outcome == "crossed" else outcome)
    assert got.metrics == {"steps": 7, "peak_impact_N": 42.0}


def test_summary_entries():
    c = Condition("random-steps", 0.02, "pi", "pcfs", 0.0)
    rows = [
        {
            "key": c.key(),
            **c.fields(),
            "seed": s,
            "success": s < 8,
            "outcome": "crossed" if s < 8 else "fell",
            "cause": None if s < 8 else "fell",
            "metrics": {"peak_impact_N": float(s)},
        }
        for s in range(10)
    ]
    other = Condition("random-steps", 0.06, "pi", "pcfs", 0.0)
    assert summarize(iter(rows)) == summarize(rows)  # rows are read twice
    (entry, empty) = summarize(rows, [c, other])
    assert entry["episodes"] == 10 and entry["successes"] == 8 and entry["success_rate"] == 0.8
    assert (entry["ci95_low"], entry["ci95_high"]) == wilson_interval(8, 10)
    assert entry["median_peak_impact_N"] == 4.5
    assert entry["failure_causes"] == {"fell": 2}
    assert empty["episodes"] == 0 and empty["success_rate"] is None


@pytest.mark.parametrize(
    "only_a, only_b, p",
    [
        (0, 0, 1.0),  # no discordant seed
        (0, 5, 2 / 32),  # 2 P[X = 0], X ~ B(5, 1/2)
        (1, 9, 2 * (1 + 10) / 1024),  # 2 P[X <= 1], X ~ B(10, 1/2)
        (3, 3, 1.0),  # 2 * 42 / 64 > 1
        (4, 1, 2 * (1 + 5) / 32),
    ],
)
def test_mcnemar_exact_p_hand_values(only_a, only_b, p):
    """Hand values of the doubled binomial tail (the two-sided exact McNemar test)."""
    assert mcnemar_exact_p(only_a, only_b) == pytest.approx(p, abs=1e-15)


def test_mcnemar_exact_p_against_scipy():
    """Against scipy's two-sided exact binomial test at 1/2, an independent computation,
    up to 2000 discordant seeds (past 1024, where 2**n no longer fits a float)."""
    from scipy.stats import binomtest

    for n in range(1, 31):
        for k in range(n + 1):
            expected = binomtest(k, n, 0.5).pvalue
            assert mcnemar_exact_p(k, n - k) == pytest.approx(expected, abs=1e-12)
    for k, n in ((950, 2000), (1000, 2000), (480, 1030)):
        expected = binomtest(k, n, 0.5).pvalue
        assert mcnemar_exact_p(k, n - k) == pytest.approx(expected, rel=1e-9, abs=1e-300)
    assert mcnemar_exact_p(np.int64(4), np.int64(1)) == pytest.approx(12 / 32, abs=1e-15)


@pytest.mark.parametrize(
    "only_a, only_b, name, bad",
    [
        (-1, 2, "only_a", -1),
        (1.5, 2, "only_a", 1.5),
        (True, 2, "only_a", True),
        (2, -3, "only_b", -3),
    ],
)
def test_mcnemar_exact_p_names_the_bad_count(only_a, only_b, name, bad):
    with pytest.raises(InvalidParameterError) as info:
        mcnemar_exact_p(only_a, only_b)
    assert (info.value.name, info.value.value) == (name, bad)
    assert f"invalid {name}: {bad!r} (must be an integer >= 0)" == str(info.value)


def test_paired_comparisons_count_seed_by_seed():
    """Conditions on one course pair up over their common seeds; another course does not.

    pi crosses seeds 0-7, off seeds 2-3 and 8-9 (of 0-9): both 2, only pi 6, only off 2,
    neither 0; p = 2 P[X <= 2], X ~ B(8, 1/2) = 2 * 37 / 256. rigid walked seeds 0-4 only.
    """

    def rows(condition, seeds, crossed):
        return [
            {"key": condition.key(), **condition.fields(), "seed": s, "success": s in crossed}
            for s in seeds
        ]

    pi = Condition("random-steps", 0.04, "pi", "pcfs", 0.0)
    off = Condition("random-steps", 0.04, "off", "pcfs", 0.0)
    rigid = Condition("random-steps", 0.04, "pi", "rigid", 0.0)
    other = Condition("random-steps", 0.02, "pi", "pcfs", 0.0)
    all_rows = (
        rows(pi, range(10), set(range(8)))
        + rows(off, range(10), {2, 3, 8, 9})
        + rows(rigid, range(5), {0})
        + rows(other, range(10), set(range(10)))
    )
    pairs = paired_comparisons(all_rows, [pi, off, rigid, other])
    assert [(p["a"], p["b"]) for p in pairs] == [
        (pi.key(), off.key()),
        (pi.key(), rigid.key()),
        (off.key(), rigid.key()),
    ]
    first = pairs[0]
    assert first["differs"] == {"landing": ["pi", "off"]}
    assert first["course"]["height_m"] == 0.04 and first["course"]["terrain"] == "random-steps"
    counts = (first["seeds"], first["both"], first["only_a"], first["only_b"], first["neither"])
    assert counts == (10, 2, 6, 2, 0)
    assert first["mcnemar_p"] == pytest.approx(2 * 37 / 256, abs=1e-15)
    second = pairs[1]  # pi against rigid, seeds 0-4: pi crosses all five, rigid seed 0
    assert second["differs"] == {"feet": ["pcfs", "rigid"]}
    counts = (second["seeds"], second["both"], second["only_a"], second["only_b"])
    assert counts == (5, 1, 4, 0) and second["neither"] == 0
    assert second["mcnemar_p"] == pytest.approx(2 / 16, abs=1e-15)
    third = pairs[2]  # off against rigid, seeds 0-4: off crosses 2, 3; rigid 0
    assert third["differs"] == {"landing": ["off", "pi"], "feet": ["pcfs", "rigid"]}
    counts = (third["seeds"], third["both"], third["only_a"], third["only_b"], third["neither"])
    assert counts == (5, 0, 2, 1, 2)
    # Without conditions, the rows' own (sorted) order: off before pi, pcfs before rigid.
    assert [(p["a"], p["b"]) for p in paired_comparisons(all_rows)] == [
        (off.key(), pi.key()),
        (off.key(), rigid.key()),
        (pi.key(), rigid.key()),
    ]
    # A generator works as well as a list.
    assert paired_comparisons(iter(all_rows), [pi, off, rigid, other]) == pairs


def test_paired_comparisons_name_the_landing_options_between_landings_that_plan():
    """Between two landings that plan, a landing option that differs is named (the table
    shows a touchdown rate that is not limited as inf); between pi and off, off has no
    landing options, so the landing alone is."""
    from biped.stress import _paired_table

    def rows(condition):
        return [{"key": condition.key(), **condition.fields(), "seed": 0, "success": True}]

    pi = Condition("random-steps", 0.04, "pi", "pcfs", 0.0)
    unlimited = Condition("random-steps", 0.04, "pi", "pcfs", 0.0, touchdown_rate=math.inf)
    off = Condition("random-steps", 0.04, "off", "pcfs", 0.0)
    pairs = paired_comparisons(rows(pi) + rows(unlimited) + rows(off), [pi, unlimited, off])
    assert [p["differs"] for p in pairs] == [
        {"touchdown_rate_m_per_s": [0.1, None]},
        {"landing": ["pi", "off"]},
        {"landing": ["pi", "off"]},
    ]
    table = _paired_table(pairs[:1])
    assert "| touchdown_rate_m_per_s 0.1 | touchdown_rate_m_per_s inf | 1 | 1 |" in table


def test_paired_comparisons_need_the_same_course_and_common_seeds():
    """A different foothold length is another course (no pair); two conditions on one
    course with no seed in common make no pair; of a (key, seed) given twice the first
    row counts, as in the results file."""

    def row(condition, seed, success):
        return {"key": condition.key(), **condition.fields(), "seed": seed, "success": success}

    pi = Condition("random-steps", 0.04, "pi", "pcfs", 0.0)
    longer = Condition("random-steps", 0.04, "off", "pcfs", 0.0, run=0.35)
    off = Condition("random-steps", 0.04, "off", "pcfs", 0.0)
    rows = [row(pi, 0, True), row(longer, 0, False), row(off, 1, False)]
    assert paired_comparisons(rows, [pi, longer, off]) == []
    rows += [row(off, 0, False), row(off, 0, True)]  # the second row of (off, 0) is ignored
    ((pair,),) = [paired_comparisons(rows, [pi, longer, off])]
    assert (pair["b"], pair["seeds"], pair["only_a"], pair["only_b"]) == (off.key(), 1, 1, 0)


# --------------------------------------------------------------------------- campaigns


def test_campaign_rows_summary_and_determinism(tmp_path, scheduler):
    first = run_campaign(SPEC, tmp_path / "a", episode_fn=fake_episode, scheduler=scheduler)
    second = run_campaign(SPEC, tmp_path / "b", episode_fn=fake_episode, scheduler=scheduler)
    assert first["episodes_total"] == first["episodes_run"] == 24 and first["failed_to_run"] == 0
    assert second["conditions"] == first["conditions"]
    a, b = rows_of(tmp_path / "a"), rows_of(tmp_path / "b")
    assert len(a) == 24 and a.keys() == b.keys()
    assert without_wall_clock(a) == without_wall_clock(b)
    row = next(iter(a.values()))
    assert {"wall_time_s", "rtf", "episode_s", "finished_at", "worker"} <= row["wall_clock"].keys()
    assert "wall_time_s" not in row["metrics"] and row["metrics"]["steps"] == row["seed"] + 3
    assert row["versions"]["python"] and row["versions"]["mujoco"] and row["versions"]["placo"]
    assert len(first["conditions"]) == 4
    assert sum(e["episodes"] for e in first["conditions"]) == 24
    for e in first["conditions"]:
        assert e["ci95_low"] <= e["success_rate"] <= e["ci95_high"]
    on_disk = json.loads(Path(first["summary_json"]).read_text())
    assert on_disk["conditions"] == first["conditions"]
    assert Path(first["plot"]).stat().st_size > 1000
    # pi against off at each height (the fake episode does not look at the landing)
    assert [(p["course"]["height_m"], p["differs"]) for p in first["paired"]] == [
        (h, {"landing": ["pi", "off"]}) for h in (0.0, 0.04)
    ]
    assert all(p["only_a"] == p["only_b"] == 0 and p["mcnemar_p"] == 1.0 for p in first["paired"])
    assert on_disk["paired"] == first["paired"]
    markdown = Path(first["summary_md"]).read_text()
    assert markdown.count("\n") == 2 + 4 + 5 + 2
    assert "| random-steps, 4 cm | landing pi | landing off | 6 |" in markdown


def test_diverged_episodes_are_failed_rows_not_a_crash(tmp_path, scheduler):
    spec = CampaignSpec(heights=(0.02,), episodes=5)
    summary = run_campaign(spec, tmp_path, episode_fn=diverging_episode, scheduler=scheduler)
    assert summary["failed_to_run"] == 0 and summary["episodes_total"] == 5
    rows = rows_of(tmp_path)
    diverged = sorted(r["seed"] for r in rows.values() if r["outcome"] == "diverged")
    assert diverged == [1, 3]
    assert all(
        r["cause"] == "diverged" and not r["success"] for r in rows.values() if r["seed"] in (1, 3)
    )
    (entry,) = summary["conditions"]
    assert entry["failure_causes"] == {"diverged": 2} and entry["median_peak_impact_N"] == 52.0


def test_raising_episode_is_not_written_and_resume_retries_it(tmp_path, scheduler):
    spec = CampaignSpec(heights=(0.02,), episodes=4)
    summary = run_campaign(spec, tmp_path, episode_fn=raising_episode, scheduler=scheduler)
    assert summary["failed_to_run"] == 1 and summary["episodes_total"] == 3
    (error,) = summary["errors"]
    assert error["seed"] == 2 and "InvalidParameterError" in error["error"]
    assert sorted(seed for _, seed in rows_of(tmp_path)) == [0, 1, 3]
    again = run_campaign(spec, tmp_path, resume=True, episode_fn=fake_episode, scheduler=scheduler)
    assert again["episodes_run"] == 1 and again["failed_to_run"] == 0
    assert again["episodes_total"] == 4


def test_killed_worker_loses_and_doubles_nothing(tmp_path, scheduler):
    spec = CampaignSpec(heights=(0.02,), episodes=6)
    markers = tmp_path / "markers"
    markers.mkdir()
    episode = functools.partial(dies_once_episode, str(markers))
    summary = run_campaign(spec, tmp_path / "out", episode_fn=episode, scheduler=scheduler)
    assert sorted(p.name for p in markers.iterdir()) == ["died-1", "died-4"]  # it did die
    assert summary["failed_to_run"] == 0 and summary["episodes_run"] == 6, summary["errors"]
    lines = (tmp_path / "out" / RESULTS_FILE).read_text().splitlines()
    assert sorted(json.loads(line)["seed"] for line in lines) == list(range(6))
    reference = run_campaign(spec, tmp_path / "ref", episode_fn=fake_episode, scheduler=scheduler)
    assert reference["conditions"] == summary["conditions"]


def test_episode_that_always_kills_its_worker_fails_to_run(tmp_path, scheduler):
    spec = CampaignSpec(heights=(0.02,), episodes=1)
    summary = run_campaign(spec, tmp_path, episode_fn=always_dies_episode, scheduler=scheduler)
    assert summary["failed_to_run"] == 1 and summary["episodes_total"] == 0
    assert "KilledWorker" in summary["errors"][0]["error"]


def test_resume_runs_only_missing_and_survives_a_torn_line(tmp_path, scheduler):
    small = CampaignSpec(heights=(0.0, 0.04), episodes=2, landings=("pi", "off"))
    run_campaign(small, tmp_path, episode_fn=fake_episode, scheduler=scheduler)
    before = rows_of(tmp_path)
    with open(tmp_path / RESULTS_FILE, "ab") as f:  # a crash in the middle of a row
        f.write(b'{"key": "terrain=random-steps;hei')
    summary = run_campaign(
        SPEC, tmp_path, resume=True, episode_fn=fake_episode, scheduler=scheduler
    )
    assert summary["episodes_run"] == 24 - 8 and summary["episodes_total"] == 24
    after = rows_of(tmp_path)
    assert all(after[k] == row for k, row in before.items())  # finished rows untouched
    lines = (tmp_path / RESULTS_FILE).read_bytes().splitlines()
    assert len(lines) == 24 and all(json.loads(line) for line in lines)
    nothing = run_campaign(SPEC, tmp_path, resume=True, episode_fn=always_dies_episode)
    assert nothing["episodes_run"] == 0 and nothing["executor"] == "nothing to run"
    assert nothing["episodes_total"] == 24 and nothing["conditions"] == summary["conditions"]


def test_existing_results_without_resume_are_kept(tmp_path, scheduler):
    spec = CampaignSpec(heights=(0.02,), episodes=2)
    run_campaign(spec, tmp_path, episode_fn=fake_episode, scheduler=scheduler)
    before = (tmp_path / RESULTS_FILE).read_bytes()
    with pytest.raises(BipedError, match="--resume"):
        run_campaign(spec, tmp_path, episode_fn=fake_episode, scheduler=scheduler)
    longer = CampaignSpec(heights=(0.02,), episodes=2, duration=3.0)
    with pytest.raises(BipedError, match="duration"):
        run_campaign(longer, tmp_path, resume=True, episode_fn=fake_episode, scheduler=scheduler)
    assert (tmp_path / RESULTS_FILE).read_bytes() == before


def test_a_corrupt_results_line_is_named(tmp_path):
    spec = CampaignSpec(heights=(0.02,), episodes=2)
    (tmp_path / RESULTS_FILE).write_text("not json\n{}\n")
    with pytest.raises(BipedError, match="line 1 is not JSON"):
        run_campaign(spec, tmp_path, resume=True, episode_fn=fake_episode)
    (tmp_path / RESULTS_FILE).write_text("{}\n")
    with pytest.raises(BipedError, match="line 1 is not a results row"):
        load_results(tmp_path / RESULTS_FILE)


def test_written_rows_are_deduplicated(tmp_path):
    from biped.stress import _ResultsWriter

    row = {"key": "k", "terrain": "flat", "height_m": 0.0, "landing": "pi", "feet": "pcfs"}
    row |= {"noise": 0.0, "seed": 0, "success": True}
    writer = _ResultsWriter(tmp_path / RESULTS_FILE)
    assert writer.append(row) and not writer.append(dict(row))
    writer.close()
    writer = _ResultsWriter(tmp_path / RESULTS_FILE)
    assert not writer.append(row) and len(writer.rows) == 1
    writer.close()
    assert len((tmp_path / RESULTS_FILE).read_text().splitlines()) == 1


# --------------------------------------------------------------------------- command line


def test_cli_json_on_a_local_cluster(tmp_path, capsys):
    argv = ["--heights", "0.01,0.03", "--episodes", "3", "--landing", "pi,off", "--feet"]
    argv += ["pcfs,rigid", "--noise", "0,1", "--workers", "2", "--out", str(tmp_path), "--json"]
    assert main_for_tests(argv, episode_fn=fake_episode) == 0
    captured = capsys.readouterr()
    summary = json.loads(captured.out)  # one JSON object, nothing else on stdout
    assert summary["episodes_total"] == summary["episodes_run"] == 48
    assert summary["failed_to_run"] == 0 and summary["executor"].startswith("local cluster")
    assert {"results", "plot", "conditions"} <= summary.keys()
    assert len(summary["conditions"]) == 16
    entry = summary["conditions"][0]
    keys = {"terrain", "height_m", "landing", "feet", "noise", "episodes", "successes"}
    keys |= {"success_rate", "ci95_low", "ci95_high", "median_peak_impact_N", "failure_causes"}
    assert keys <= entry.keys()
    assert "stress [" not in captured.err  # no progress bar under --json
    # A resume with nothing missing starts no cluster and runs nothing.
    assert main_for_tests(argv + ["--resume"], episode_fn=always_dies_episode) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["episodes_run"] == 0 and again["episodes_total"] == 48


def test_cli_human_table(tmp_path, capsys, scheduler):
    argv = ["--heights", "0.02", "--episodes", "2", "--scheduler", scheduler]
    assert main_for_tests(argv + ["--out", str(tmp_path)], episode_fn=fake_episode) == 0
    out = capsys.readouterr().out
    assert out.startswith("| terrain | height [cm] |") and "random-steps | 2 | pi" in out


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["--heights", "0.01,-0.02"], "-0.02"),
        (["--heights", "0.01,abc"], "abc"),
        (["--landing", "pi,magic"], "magic"),
        (["--feet", "wheels"], "wheels"),
        (["--terrain", "lava"], "lava"),
        (["--episodes", "0"], "episodes"),
        (["--workers", "0"], "workers"),
        (["--workers", "2", "--scheduler", "tcp://x:1"], "--scheduler"),
        (["--duration", "-1"], "-1"),
        (["--gap", "0.5"], "gap [m]: 0.5"),
        (["--terrain", "step-up+stairs", "--gap", "11"], "gap [m]: 11.0"),
        (["--landing", "off", "--stance-reference"], "stance_reference: True"),
        (["--touchdown-rate", "-1"], "touchdown_rate [m/s]: -1.0"),
        (["--contact-force", "10"], "contact_force [N]: 10.0"),
        (["--landing", "off", "--contact-force", "50"], "contact_force [N]: 50.0"),
        (["--foot-rise-ratio", "-0.5"], "foot_rise_ratio: -0.5"),
        (["--single-support", "0"], "single_support_duration: 0.0 (must be > 0)"),
    ],
)
def test_cli_bad_input_is_one_line_and_exit_2(tmp_path, capsys, argv, fragment):
    assert main_for_tests([*argv, "--out", str(tmp_path)], episode_fn=fake_episode) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0]
    assert not (tmp_path / RESULTS_FILE).exists()


def test_cli_out_that_is_a_file_is_one_line_and_exit_2(tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    argv = ["--heights", "0.02", "--out", str(blocker)]
    assert main_for_tests(argv, episode_fn=always_dies_episode) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line == f"biped stress: error: --out {blocker}: is a file, not a folder"


def test_cli_bad_scheduler_is_one_line_and_exit_2(tmp_path, capsys):
    argv = ["--heights", "0.02", "--scheduler", "nonsense", "--out", str(tmp_path)]
    assert main_for_tests(argv, episode_fn=fake_episode) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert "--scheduler 'nonsense'" in line


def test_cli_existing_results_need_resume(tmp_path, capsys, scheduler):
    (tmp_path / RESULTS_FILE).write_text('{"key": "k"}\n')
    argv = ["--heights", "0.02", "--scheduler", scheduler, "--out", str(tmp_path)]
    assert main_for_tests(argv, episode_fn=fake_episode) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert "--resume" in line
    assert (tmp_path / RESULTS_FILE).read_text() == '{"key": "k"}\n'


def test_cli_failed_to_run_exits_1(tmp_path, capsys, scheduler):
    argv = ["--heights", "0.02", "--episodes", "3", "--scheduler", scheduler]
    argv += ["--out", str(tmp_path), "--json"]
    assert main_for_tests(argv, episode_fn=raising_episode) == 1
    captured = capsys.readouterr()
    assert json.loads(captured.out)["failed_to_run"] == 1
    assert "--resume" in captured.err.strip().splitlines()[-1]


def loop_start_misses(monkeypatch, misses):
    """distributed's event loop misses its 10 s start ``misses`` times, then starts.

    The stand-in fails as distributed does (a bare ``AssertionError`` raised in
    ``LoopRunner._start_unlocked``) without the 10 s wait. Returns the list of calls.
    """
    from distributed.utils import LoopRunner

    real = LoopRunner._start_unlocked
    calls = []

    def _start_unlocked(self):
        calls.append(self)
        if len(calls) <= misses:
            raise AssertionError
        return real(self)

    monkeypatch.setattr(LoopRunner, "_start_unlocked", _start_unlocked)
    return calls


def test_a_client_whose_event_loop_misses_its_start_is_tried_again(
    tmp_path, scheduler, monkeypatch
):
    spec = CampaignSpec(heights=(0.02,), episodes=3)
    reference = run_campaign(spec, tmp_path / "ref", episode_fn=fake_episode, scheduler=scheduler)
    calls = loop_start_misses(monkeypatch, misses=stress_module._LOOP_START_TRIES - 1)
    summary = run_campaign(spec, tmp_path / "out", episode_fn=fake_episode, scheduler=scheduler)
    assert len(calls) == stress_module._LOOP_START_TRIES  # the last try started
    assert summary["episodes_run"] == 3 and summary["conditions"] == reference["conditions"]


def test_an_event_loop_that_never_starts_is_one_line_and_exit_2(
    tmp_path, capsys, scheduler, monkeypatch
):
    calls = loop_start_misses(monkeypatch, misses=10**6)
    argv = ["--heights", "0.02", "--episodes", "2", "--scheduler", scheduler]
    assert main_for_tests([*argv, "--out", str(tmp_path)], episode_fn=fake_episode) == 2
    assert len(calls) == stress_module._LOOP_START_TRIES
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert f"--scheduler {scheduler!r}" in line and "did not start within its 10 s" in line


def test_a_local_cluster_whose_event_loop_misses_its_start_is_tried_again(monkeypatch):
    calls = loop_start_misses(monkeypatch, misses=1)
    with local_cluster(1) as cluster:
        assert len(cluster.workers) == 1
    assert len(calls) >= 2  # the missed start, then the cluster's own (and its client's)


def test_other_assertion_errors_are_not_tried_again():
    calls = []

    def make():
        calls.append(None)
        raise AssertionError("a bug elsewhere")

    with pytest.raises(AssertionError, match="a bug elsewhere"):
        stress_module._despite_a_slow_event_loop(make, "a thing")
    assert len(calls) == 1


def test_progress_bar_shows_the_running_success_rate(monkeypatch):
    import io

    from biped.stress import CampaignProgress, _ProgressBar

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    terminal = Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    bar = _ProgressBar(True)
    bar(CampaignProgress(written=3, failed_to_run=1, total=8, successes=2))
    bar.close()
    text = terminal.getvalue()
    assert "4/8" in text and "success 67 %" in text and "1 failed to run" in text
    assert text.endswith("\n") and "#" * 15 in text
    quiet = _ProgressBar(False)  # --json
    quiet(CampaignProgress(1, 0, 2, 1))
    quiet.close()
    assert terminal.getvalue() == text


# --------------------------------------------------------------------------- real episodes


@pytest.mark.slow
def test_real_episodes_are_deterministic(tmp_path, scheduler):
    episodes = pytest.importorskip("biped.episodes")
    if not hasattr(episodes, "run_course"):
        pytest.skip("biped.episodes.run_course is not there yet")
    spec = CampaignSpec(heights=(0.02,), episodes=2, landings=("pi", "off"), duration=3.0)
    first = run_campaign(spec, tmp_path / "a", scheduler=scheduler)
    second = run_campaign(spec, tmp_path / "b", scheduler=scheduler)
    assert first["failed_to_run"] == second["failed_to_run"] == 0
    a, b = rows_of(tmp_path / "a"), rows_of(tmp_path / "b")
    assert len(a) == 4 and without_wall_clock(a) == without_wall_clock(b)
    assert all(math.isfinite(r["metrics"].get("sim_time_s", 0.0)) for r in a.values())


def test_choices_match_the_walking_stack():
    """The campaign's choices are the landing modes and feet that ``biped walk`` knows."""
    from biped.model import FEET as MODEL_FEET
    from biped.stress import FEET, LANDINGS
    from walking.landing import LANDING_MODES

    assert set(LANDINGS) == set(LANDING_MODES) and set(FEET) == set(MODEL_FEET)


@pytest.fixture
def benchmarks_on_path(monkeypatch):
    """The benchmark scripts' folder on ``sys.path``, as when they run (they import _pool)."""
    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parents[1] / "benchmarks"))


def test_fall_mode_classification(benchmarks_on_path):
    """benchmarks/bench_fall_modes.py: a tilt is lateral when the roll is the larger, else
    forward for a positive pitch (nose down); toes touching read ``x`` (TOES order), and
    a foot on one side or one end of its toes counts as on an edge, four toes do not, and the
    two diagonals are counted apart."""
    import bench_fall_modes as bench

    assert bench.direction(8.0, 2.0) == "lateral"
    assert bench.direction(-8.0, 7.9) == "lateral"
    assert bench.direction(1.0, 8.2) == "forward"
    assert bench.direction(-4.0, -8.1) == "backward"
    assert bench.pattern([0.0, math.nan, 0.04, math.nan]) == "x.x."
    assert bench.pattern([0.0] * 4) == "xxxx"
    assert {"x.x.", "..xx", "...x"} <= bench.EDGE_PATTERNS
    assert "xxxx" not in bench.EDGE_PATTERNS and "x.xx" not in bench.EDGE_PATTERNS
    # the diagonals, fl with rr and fr with rl, are lines of support apart from the edges
    assert bench.DIAGONAL_PATTERNS == {"x..x", ".xx."}
    assert not bench.DIAGONAL_PATTERNS & bench.EDGE_PATTERNS


def test_unknown_steps_positions(benchmarks_on_path):
    """benchmarks/bench_unknown_steps.py: ``--positions N`` puts the step at N distances
    evenly over one 0.2 m stride from 1.0 m; 8 gives the README's 2.5 cm apart, 16 the
    12.5 mm sweep, and no position reaches the next stride's first."""
    import bench_unknown_steps as bench

    assert bench.distances(8) == pytest.approx([1.0 + 0.025 * i for i in range(8)], abs=1e-12)
    d16 = bench.distances(16)
    assert len(d16) == 16 and d16[0] == 1.0 and d16[-1] < 1.2
    assert np.diff(d16) == pytest.approx(np.full(15, 0.0125), abs=1e-12)


def test_unknown_steps_counts_harder_unknown_landings(benchmarks_on_path):
    """benchmarks/bench_unknown_steps.py: a course counts as harder when its unknown-step
    landing's peak is over its hardest predicted one (equal is not harder); a course with
    no unknown-step landing, or none on predicted ground, is not counted."""
    import bench_unknown_steps as bench

    def row(d, unpredicted, predicted):
        return {"distance_m": d, "unpredicted_peak_N": unpredicted, "predicted_peak_N": predicted}

    rows = [
        row(1.0, 610.0, 539.0),
        row(1.0125, 365.0, 583.0),
        row(1.025, 500.0, 500.0),
        row(1.0375, None, 480.0),
        row(1.05, 700.0, None),
    ]
    assert bench.harder_than_predicted(rows) == [1.0]


def test_unknown_steps_options_reach_the_walks(benchmarks_on_path, monkeypatch):
    """benchmarks/bench_unknown_steps.py: the landing options go to every landing but off
    (off stays the walk without landing control), the rise ratio to every walk."""
    import bench_unknown_steps as bench
    from _pool import LandingOptions

    import biped.episodes

    seen = []

    def fail():
        raise RuntimeError("stop here")

    def fake_course(terrain, height, **kwargs):
        seen.append((kwargs["landing"], kwargs["gait"].foot_rise_ratio, kwargs["distance"]))
        fail()

    monkeypatch.setattr(biped.episodes, "run_course", fake_course)
    for landing in ("pi", "off"):
        with pytest.raises(RuntimeError, match="stop here"):
            options = LandingOptions(True, 0.1, 0.0)
            bench.episode(("step-up", 0.04, landing, "pcfs", 1.1, None, options))
    (pi, pi_ratio, d), (off, off_ratio, _) = seen
    assert (pi.mode, pi.stance_reference, pi.touchdown_rate, pi_ratio, d) == (
        "pi",
        True,
        0.1,
        0.0,
        1.1,
    )
    assert (off.mode, off.stance_reference, off.touchdown_rate, off_ratio) == (
        "off",
        False,
        math.inf,
        0.0,
    )
    assert pi.contact_force == off.contact_force == 50.0  # LandingParams' default
    seen.clear()
    for landing in ("pi", "off"):
        with pytest.raises(RuntimeError, match="stop here"):
            options = LandingOptions(True, 0.1, 0.0, 60.0)
            bench.episode(("step-up", 0.04, landing, "pcfs", 1.1, None, options))
    (pi, _, _), (off, _, _) = seen
    assert (pi.contact_force, off.contact_force) == (60.0, 50.0)  # off plans no landing
    gaits = []

    def gait_course(terrain, height, **kwargs):
        gaits.append(kwargs["gait"])
        fail()

    monkeypatch.setattr(biped.episodes, "run_course", gait_course)
    for landing in ("pi", "off"):
        with pytest.raises(RuntimeError, match="stop here"):
            options = LandingOptions(True, 0.1, 0.0, 50.0, 0.35)
            bench.episode(("step-up", 0.04, landing, "pcfs", 1.1, None, options))
    assert [g.single_support_duration for g in gaits] == [0.35, 0.35]  # off's walk too


def test_fall_modes_options_reach_the_walk(benchmarks_on_path, monkeypatch):
    """benchmarks/bench_fall_modes.py: the landing options go to the walk's landing and the
    rise ratio to its gait, as in ``biped stress``."""
    import bench_fall_modes as bench
    from _pool import LandingOptions

    import biped.episodes

    seen = []

    def fake_walk(**kwargs):
        seen.append((kwargs["landing"], kwargs["gait"].foot_rise_ratio, kwargs["seed"]))
        singles.append(kwargs["gait"])
        raise RuntimeError("stop here")

    singles = []
    monkeypatch.setattr(biped.episodes, "run_walk", fake_walk)
    with pytest.raises(RuntimeError, match="stop here"):
        bench.episode(("random-steps", 0.04, 3, "pi", 8.0, 60.0, LandingOptions(True, 0.1, 0.0)))
    with pytest.raises(RuntimeError, match="stop here"):
        options = LandingOptions(False, math.inf, 0.2, None, 0.35)
        bench.episode(("random-steps", 0.04, 4, "off", 8.0, 60.0, options))
    assert [s.single_support_duration for s in singles] == [0.4, 0.35]  # default, then given
    del seen[1:]
    ((landing, ratio, seed),) = seen
    assert (landing.mode, landing.stance_reference, landing.touchdown_rate) == ("pi", True, 0.1)
    assert (ratio, seed) == (0.0, 3)


@pytest.mark.parametrize(
    "argv, options, rate",
    [
        ([], (True, 0.1, 0.0, None, None), 0.1),  # the defaults
        (
            ["--no-stance-reference", "--touchdown-rate", "inf", "--foot-rise-ratio", "0.2"],
            (False, math.inf, 0.2, None, None),
            None,
        ),
        (["--contact-force", "60"], (True, 0.1, 0.0, 60.0, None), 0.1),
        (["--single-support", "0.35"], (True, 0.1, 0.0, None, 0.35), 0.1),
    ],
)
def test_fall_modes_main_passes_the_options(
    benchmarks_on_path, monkeypatch, capsys, argv, options, rate
):
    """benchmarks/bench_fall_modes.py: the command line's options reach every episode's
    task, and the JSON summary names them (an unlimited rate as null)."""
    import sys

    import bench_fall_modes as bench

    tasks_seen = []

    def fake_run(fn, tasks, workers):
        tasks_seen.extend(tasks)
        return [{"seed": t[2], "crossed": True, "fell": False} for t in tasks]

    monkeypatch.setattr(sys, "argv", ["bench_fall_modes.py", "--episodes", "2", *argv, "--json"])
    monkeypatch.setattr(bench, "run_tasks", fake_run)
    bench.main()
    summary = json.loads(capsys.readouterr().out)["summary"]
    assert [t[2] for t in tasks_seen] == [0, 1] and {t[-1] for t in tasks_seen} == {options}
    assert (summary["stance_reference"], summary["foot_rise_ratio"]) == (options[0], options[2])
    assert summary["touchdown_rate_m_per_s"] == rate and summary["crossed"] == 2
    assert summary["contact_force_N"] == options[3]
    assert summary["single_support_s"] == (0.4 if options[4] is None else options[4])


@pytest.mark.parametrize("script", ["bench_unknown_steps", "bench_fall_modes"])
@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["--foot-rise-ratio", "1"], "--foot-rise-ratio must be in [0, 1), got 1.0"),
        (["--touchdown-rate", "0"], "--touchdown-rate must be > 0, got 0.0"),
        (["--landing", "off", "--stance-reference"], "need a landing other than off"),
        (["--landing", "off", "--touchdown-rate", "0.1"], "--touchdown-rate 0.1"),
        (["--contact-force", "10"], "--contact-force: invalid contact_force [N]: 10.0"),
        (["--landing", "off", "--contact-force", "50"], "--contact-force 50.0"),
        (["--single-support", "0"], "--single-support must be > 0, got 0.0"),
        (["--single-support", "nan"], "--single-support must be > 0, got nan"),
    ],
)
def test_landing_options_bad_values_exit_2(
    benchmarks_on_path, monkeypatch, capsys, script, argv, fragment
):
    """benchmarks/bench_unknown_steps.py, bench_fall_modes.py: a bad landing option is
    refused before any walk, exit 2."""
    import importlib
    import sys

    bench = importlib.import_module(script)
    monkeypatch.setattr(sys, "argv", [f"{script}.py", *argv])
    monkeypatch.setattr(bench, "run_tasks", lambda *a: pytest.fail("walked"))
    with pytest.raises(SystemExit) as info:
        bench.main()
    assert info.value.code == 2 and fragment in capsys.readouterr().err


def test_edge_hazard_bookkeeping(benchmarks_on_path):
    """benchmarks/bench_edge_hazard.py: a terrain's edges are where its height changes
    (from the floor at 0, blocks of one height make none), their rises add up to the last
    level (a telescoping sum); the nearest edge to a set of toe spans is at distance 0
    inside a span; risks are falls over edges reached per bin of |rise|, the last bin open."""
    import bench_edge_hazard as bench

    from biped.terrain import Block, make_terrain

    step = make_terrain("step-up", height=0.04)
    assert bench.terrain_edges(step) == [(pytest.approx(step.blocks[0].x0), pytest.approx(0.04))]
    field = make_terrain("random-steps", height=0.04, seed=3)
    edges = bench.terrain_edges(field)
    assert sum(r for _, r in edges) == pytest.approx(field.blocks[-1].height, abs=1e-12)
    assert all(abs(r) <= 0.04 + 1e-12 for _, r in edges)
    flat_run = SimpleNamespace(blocks=(Block(1.0, 1.25, 0.02), Block(1.25, 1.5, 0.02)))
    assert bench.terrain_edges(flat_run) == [(1.0, 0.02)]
    gap = SimpleNamespace(blocks=(Block(1.0, 1.2, 0.03), Block(1.5, 1.7, 0.01)))
    assert bench.terrain_edges(gap) == [(1.0, 0.03), (1.5, 0.01)]  # the gap is floor

    edges = [(1.0, 0.03), (1.25, -0.02), (1.5, 0.01)]
    assert bench.nearest_edge(edges, [(1.2, 1.39)]) == (1.25, -0.02, 0.0)
    x, rise, d = bench.nearest_edge(edges, [(0.70, 0.89), (1.52, 1.71)])
    assert (x, rise) == (1.5, 0.01) and d == pytest.approx(0.02, abs=1e-12)
    assert bench.nearest_edge([], [(0.0, 0.2)]) is None

    table = bench.hazard_by_height([0.005, -0.015, 0.025, 0.035, -0.035], [-0.035], [0.01, 0.03])
    assert [b["reached"] for b in table] == [1, 2, 2]
    assert [b["reached_up"] for b in table] == [1, 1, 1]
    assert [b["falls"] for b in table] == [0, 0, 1]
    assert table[2]["risk"] == pytest.approx(0.5) and table[2]["max_m"] == math.inf
    assert bench.hazard_by_height([], [], [0.01])[0]["risk"] is None


def test_foothold_length_bookkeeping(benchmarks_on_path):
    """benchmarks/bench_foothold_length.py: a field's edges are counted on the field of
    that length (longer footholds, fewer edges; the count of bench_edge_hazard's edges),
    and a crossing rate p over n edges is a risk of 1 - p^(1/n) per edge."""
    import bench_edge_hazard
    import bench_foothold_length as bench

    from biped.terrain import make_terrain

    counts = {}
    for run in (0.25, 0.5):
        field = make_terrain("random-steps", 0.04, seed=3, run=run)
        counts[run] = bench.edges(0.04, run, 3)
        assert counts[run] == len(bench_edge_hazard.terrain_edges(field))
        assert 0.5 * (len(field.blocks) - 1) <= counts[run] <= len(field.blocks) - 1
    assert counts[0.5] < counts[0.25]
    assert bench.risk_per_edge(5, 20, 2.0) == pytest.approx(0.5, abs=1e-12)
    assert bench.risk_per_edge(20, 20, 20.0) == pytest.approx(0.0, abs=1e-12)
    assert bench.risk_per_edge(0, 20, 20.0) is None


def test_landing_wait_classification(benchmarks_on_path):
    """benchmarks/bench_landing_waits.py: a landing-log row's wait, from its trace (5 ms
    steps, planned touchdown at 0.1 s): searched when F_r rose above zero within the wait,
    lateness = true touchdown - planned touchdown, the load at the planned touchdown; no
    wait, no entry. The summary counts the long waits by late and early touchdowns."""
    import bench_landing_waits as bench

    t = [0.005 * k for k in range(60)]
    force = [0.0 if tk < 0.08 else 30.0 for tk in t]  # touched at 0.08 s

    def row(waited, true_td, f_ref):
        trace = {"t": t, "force": force, "force_ref": f_ref}
        return {
            "waited_s": waited,
            "planned_touchdown_time_s": 0.1,
            "true_touchdown_time_s": true_td,
            "trace": trace,
        }

    blind = bench.classify(row(0.08, 0.15, [0.0] * len(t)))
    assert blind["waited_s"] == 0.08 and not blind["searched"]
    assert blind["lateness_s"] == pytest.approx(0.05, abs=1e-12)
    searching = [0.0 if tk < 0.1 + 1e-9 else 250.0 for tk in t]  # the ramp's first step is 0
    late = bench.classify(row(0.08, 0.15, searching))
    assert late["searched"]
    # F_r rises only after the wait: the wait itself did not search.
    assert not bench.classify(row(0.02, 0.15, [0.0 if tk < 0.15 else 60.0 for tk in t]))["searched"]
    early = bench.classify(row(0.07, 0.08, searching))
    assert early["lateness_s"] == pytest.approx(-0.02, abs=1e-12)
    assert early["force_at_plan_N"] == 30.0
    assert bench.classify(row(0.0, 0.08, searching)) is None
    summary = bench.summarize(
        [blind, late, early, bench.classify(row(0.03, None, searching))], 0.05
    )
    assert summary["waits"] == 4 and summary["waits_without_search"] == 1
    assert summary["long_waits"] == 3
    assert summary["long_waits_late_touchdown"] == 2
    assert summary["median_lateness_s"] == pytest.approx(0.05, abs=1e-12)
    assert summary["long_waits_touched_before_plan"] == 1
    assert summary["median_force_at_plan_touched_before_N"] == 30.0
    assert summary["long_waits_never_touched"] == 0
    assert summary["median_wait_s"] == pytest.approx(0.075, abs=1e-12)


def test_paired_field_benchmarks_parse_and_pair(benchmarks_on_path, capsys, monkeypatch):
    """The field benchmarks that walk each seed twice: their options (a negative --seed0
    is a usage error, exit code 2, named) and their tasks, every seed without the change
    and then with it."""
    import sys

    from _pool import field_parser, paired_tasks, parse_field_args

    monkeypatch.setattr(sys, "argv", ["bench", "--episodes", "2", "--seed0", "5"])
    args = parse_field_args(field_parser("doc"))
    assert paired_tasks(args) == [
        (0.04, 5, False),
        (0.04, 6, False),
        (0.04, 5, True),
        (0.04, 6, True),
    ]
    monkeypatch.setattr(sys, "argv", ["bench", "--seed0", "-1"])
    with pytest.raises(SystemExit) as exit_info:
        parse_field_args(field_parser("doc"))
    assert exit_info.value.code == 2
    assert "--seed0 must be >= 0, got -1" in capsys.readouterr().err


def test_stance_reference_benchmark_summary(benchmarks_on_path):
    """benchmarks/bench_stance_reference.py's summary of one setting: crossed, the seeds
    not crossed, the worst felt toe's median and count within 5 mm (None not counted),
    the median peak."""
    import bench_stance_reference as bench

    def row(seed, crossed, error, peak):
        return {
            "seed": seed,
            "crossed": crossed,
            "max_landing_height_error_m": error,
            "peak_impact_N": peak,
        }

    rows = [row(3, True, 0.002, 600.0), row(1, False, 0.008, 900.0), row(2, True, None, 700.0)]
    summary = bench.summarize(rows)
    assert summary["episodes"] == 3 and summary["crossed"] == 2
    assert summary["not_crossed_seeds"] == [1]
    assert summary["median_worst_felt_error_m"] == pytest.approx(0.005, abs=1e-12)
    assert summary["within_5mm"] == 1
    assert summary["median_peak_impact_N"] == 700.0
    assert bench.summarize([])["median_peak_impact_N"] is None


def test_benchmark_counts_exit_with_code_2(benchmarks_on_path, capsys):
    """The benchmarks' shared count check: a count below 1 is a usage error (exit code 2,
    the option and its value named), 1 passes."""
    import argparse

    from _pool import check_counts

    parser = argparse.ArgumentParser(prog="bench")
    check_counts(parser, argparse.Namespace(episodes=1, workers=2), "episodes", "workers")
    with pytest.raises(SystemExit) as exit_info:
        check_counts(parser, argparse.Namespace(episodes=0, workers=2), "episodes", "workers")
    assert exit_info.value.code == 2
    assert "--episodes must be >= 1, got 0" in capsys.readouterr().err


def _slower_first(index: int) -> int:
    """Sleeps longer for the earlier tasks, so that they finish last [s]."""
    time.sleep(0.2 * (2 - index))
    return index


def test_benchmark_pool_returns_results_in_task_order(benchmarks_on_path, capsys):
    """The benchmarks' shared pool: results come back in the order of the tasks, not of
    completion (here the reverse of it), with one progress line per finished task."""
    from _pool import run_tasks

    assert run_tasks(_slower_first, [0, 1, 2], 2) == [0, 1, 2]
    assert "3/3 episodes" in capsys.readouterr().err
