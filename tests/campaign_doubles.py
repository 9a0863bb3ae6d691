"""Test doubles of the campaign tests: episode functions, and the results' helpers.

The episode functions travel to the dask workers by value (this module is registered with
cloudpickle), so the workers need not import it.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path
from types import MappingProxyType, SimpleNamespace

import cloudpickle
import numpy as np

from biped.campaign import RESULTS_FILE, CampaignSpec, EpisodeOutcome, classify, load_results
from pcfs.errors import InvalidParameterError

cloudpickle.register_pickle_by_value(sys.modules[__name__])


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


SPEC = CampaignSpec(heights=(0.0, 0.04), episodes=6, landings=("pi", "off"))
#: What a default condition's key names since the defaults revision (the values that differ
#: from biped.campaign.KEYLESS, the defaults before it): a landing that plans, and off.
DEFAULT_PI_KEY = ";stance_reference=true;touchdown_rate_m_per_s=0.1;foot_rise_ratio=0.0"
DEFAULT_PI_KEY += ";contact_force_N=50.0"
DEFAULT_OFF_KEY = ";foot_rise_ratio=0.0"
#: A results row written before the landing options and the gait were in the rows.
LEGACY_ROW = MappingProxyType(
    {"terrain": "random-steps", "height_m": 0.04, "landing": "pi", "feet": "pcfs", "noise": 0.0}
)


def rows_of(path):
    return {(r["key"], r["seed"]): r for r in load_results(Path(path) / RESULTS_FILE)}


def without_wall_clock(rows):
    return {k: {f: v for f, v in r.items() if f != "wall_clock"} for k, r in rows.items()}


def slower_first(index: int) -> int:
    """Sleeps longer for the earlier tasks, so that they finish last [s]."""
    time.sleep(0.2 * (2 - index))
    return index


def fails_on_two(task: int) -> int:
    """A task function whose task 2 raises."""
    if task == 2:
        raise InvalidParameterError("thing", task, "not 2")
    return 10 * task


def slow_on_three_episode(condition, seed, duration):
    """Seed 3 hangs (sleeps 10 min, as an episode stuck in a loop); the rest are fake."""
    if seed == 3:
        time.sleep(600.0)
    return fake_episode(condition, seed, duration)


def sleepy_episode(condition, seed, duration):
    """The fake episode after 0.4 s of wall-clock time (so that a worker can be killed in a
    campaign)."""
    time.sleep(0.4)
    return fake_episode(condition, seed, duration)
