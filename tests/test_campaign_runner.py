"""biped.campaign.runner: campaigns on a local dask cluster (faults, resume, rows)."""

from __future__ import annotations

import functools
import json
from pathlib import Path

import pytest
from campaign_doubles import (
    SPEC,
    always_dies_episode,
    dies_once_episode,
    diverging_episode,
    fake_episode,
    raising_episode,
    rows_of,
    slow_on_three_episode,
    without_wall_clock,
)

from biped.campaign import (
    RESULTS_FILE,
    CampaignSpec,
    run_campaign,
)
from biped.errors import BipedError
from pcfs.errors import InvalidParameterError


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
    # the conditions (2 + 4 lines), the height ladders (5 + 2 families), the pairs (5 + 2)
    assert markdown.count("\n") == 2 + 4 + 5 + 2 + 5 + 2
    assert "| random-steps | pi | pcfs | 0 |" in markdown  # pi's ladder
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


def test_episode_that_always_kills_its_process_fails_to_run(tmp_path, scheduler):
    """An episode whose process dies is tried in a fresh one, EPISODE_ATTEMPTS (3) times in
    all, then counted as a runner error (not written: a resume retries it)."""
    spec = CampaignSpec(heights=(0.02,), episodes=1)
    summary = run_campaign(spec, tmp_path, episode_fn=always_dies_episode, scheduler=scheduler)
    assert summary["failed_to_run"] == 1 and summary["episodes_total"] == 0
    error = summary["errors"][0]["error"]
    assert "EpisodeProcessDiedError" in error and "died 3 times (last: exit code 3)" in error


def test_episode_past_its_timeout_is_a_failed_row(tmp_path, scheduler):
    """Seed 3 hangs: killed after the 3 s limit, it is a row with outcome and cause timeout;
    every other seed is written as without a limit, and a resume reruns nothing."""
    spec = CampaignSpec(heights=(0.02,), episodes=6)
    summary = run_campaign(
        spec, tmp_path, episode_fn=slow_on_three_episode, scheduler=scheduler, episode_timeout=3.0
    )
    assert summary["failed_to_run"] == 0 and summary["episodes_run"] == 6
    assert summary["episode_timeout_s"] == 3.0
    rows = rows_of(tmp_path)
    timed_out = [r for r in rows.values() if r["seed"] == 3]
    assert [(r["outcome"], r["cause"], r["success"]) for r in timed_out] == [
        ("timeout", "timeout", False)
    ]
    assert timed_out[0]["metrics"] == {"episode_timeout_s": 3.0}
    assert timed_out[0]["wall_clock"]["episode_s"] >= 3.0
    reference = run_campaign(spec, tmp_path / "ref", episode_fn=fake_episode, scheduler=scheduler)
    expected = without_wall_clock(rows_of(tmp_path / "ref"))
    assert {k: r for k, r in without_wall_clock(rows).items() if k[1] != 3} == {
        k: r for k, r in expected.items() if k[1] != 3
    }
    assert summary["conditions"][0]["failure_causes"].get("timeout") == 1
    assert reference["failed_to_run"] == 0
    again = run_campaign(
        spec, tmp_path, resume=True, episode_fn=always_dies_episode, scheduler=scheduler
    )
    assert again["episodes_run"] == 0


@pytest.mark.parametrize("timeout", [0.0, -1.0, float("nan")])
def test_bad_episode_timeout_is_refused(tmp_path, timeout):
    with pytest.raises(InvalidParameterError, match="episode timeout"):
        run_campaign(SPEC, tmp_path, episode_fn=fake_episode, episode_timeout=timeout)
    assert not (tmp_path / RESULTS_FILE).exists()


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
