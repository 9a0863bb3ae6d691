"""biped.campaign.episode: classifying a walk, the real episode and its options."""

from __future__ import annotations

import math
from dataclasses import replace
from types import SimpleNamespace

import pytest
from campaign_doubles import (
    rows_of,
    without_wall_clock,
)

import biped.episodes  # required: an import error fails these tests, never skips them
from biped.campaign import (
    CampaignSpec,
    Condition,
    classify,
    run_campaign,
)
from walking import WALKING_OBSERVER_GAINS


def test_run_episode_passes_the_run_on(monkeypatch):
    import biped.episodes
    from biped.campaign import run_episode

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


@pytest.mark.slow
def test_real_episodes_are_deterministic(tmp_path, scheduler):
    assert callable(biped.episodes.run_course)  # what run_episode walks
    spec = CampaignSpec(heights=(0.02,), episodes=2, landings=("pi", "off"), duration=3.0)
    first = run_campaign(spec, tmp_path / "a", scheduler=scheduler)
    second = run_campaign(spec, tmp_path / "b", scheduler=scheduler)
    assert first["failed_to_run"] == second["failed_to_run"] == 0
    a, b = rows_of(tmp_path / "a"), rows_of(tmp_path / "b")
    assert len(a) == 4 and without_wall_clock(a) == without_wall_clock(b)
    # A missing or null sim_time_s fails (KeyError, TypeError): it must be there, finite.
    assert all(math.isfinite(r["metrics"]["sim_time_s"]) for r in a.values())
