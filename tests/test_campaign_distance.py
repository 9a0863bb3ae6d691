"""Where a campaign's terrain starts (``--distance``, ``--distances``), the height ladders of
its summary (``max_height_at_90_m``) and ``--episode-timeout`` on the command line."""

from __future__ import annotations

import json

import pytest
from campaign_doubles import LEGACY_ROW, fake_episode, rows_of

from biped.campaign import (
    COURSE_FIELDS,
    RESULTS_FILE,
    CampaignSpec,
    Condition,
    main_for_tests,
    paired_comparisons,
)
from biped.campaign.episode import (
    MIN_EPISODE_TIMEOUT,
    TIMEOUT_FACTOR,
    default_episode_timeout,
)
from biped.campaign.stats import height_ladders, wilson_interval
from pcfs.errors import InvalidParameterError


def test_distance_is_in_the_key_only_where_given():
    """A default condition keeps the key it had before distances were an option (so older
    results files resume as before); a given distance is named, and is a course field."""
    default = Condition("random-steps", 0.04, "pi", "pcfs", 0.0)
    moved = Condition("random-steps", 0.04, "pi", "pcfs", 0.0, distance=1.3)
    assert "distance" not in default.key() and default.fields()["distance_m"] is None
    assert moved.key() == default.key().replace(
        ";stance_reference", ";distance_m=1.3;stance_reference"
    )
    assert Condition.from_fields(moved.fields()) == moved
    assert Condition.from_fields(default.fields()) == default
    assert Condition.from_fields(dict(LEGACY_ROW)).distance is None  # a row without the field
    assert "distance_m" in COURSE_FIELDS


def test_distances_are_a_grid_axis_and_courses_pair_by_distance():
    spec = CampaignSpec(heights=(0.02,), distances=(1.0, 1.2), landings=("pi", "off"))
    cells = [(c.distance, c.landing) for c in spec.conditions()]
    assert cells == [(1.0, "pi"), (1.0, "off"), (1.2, "pi"), (1.2, "off")]
    rows = [
        {"key": c.key(), "seed": s, "success": True, **c.fields()}
        for c in spec.conditions()
        for s in (0, 1)
    ]
    pairs = paired_comparisons(rows, spec.conditions())
    # pi and off pair on each distance's course; nothing pairs across distances
    assert [(p["course"]["distance_m"], list(p["differs"])) for p in pairs] == [
        (1.0, ["landing"]),
        (1.2, ["landing"]),
    ]
    assert [c.distance for c in CampaignSpec(heights=(0.02,)).conditions()] == [None]


@pytest.mark.parametrize(
    "distances, fragment",
    [
        ((0.2,), r"terrain distance \[m\]: 0.2 \(must be in \[0.3, 20\]\)"),
        ((1.0, 25.0), "25.0"),
        ((1.0, 1.0), "distinct"),
        ((), "at least one value"),
        ((float("nan"),), "nan"),
    ],
)
def test_spec_refuses_bad_distances(distances, fragment):
    with pytest.raises(InvalidParameterError, match=fragment):
        CampaignSpec(heights=(0.02,), distances=distances)


def test_cli_distance_and_distances_reach_rows_and_table(tmp_path, capsys):
    argv = ["--heights", "0.02", "--episodes", "2", "--workers", "1", "--json"]
    one = ["--distance", "2", "--out", str(tmp_path / "one")]
    assert main_for_tests([*argv, *one], episode_fn=fake_episode) == 0
    capsys.readouterr()
    assert {r["distance_m"] for r in rows_of(tmp_path / "one").values()} == {2.0}
    sweep = ["--distances", "1.0:1.2:0.1", "--out", str(tmp_path / "sweep")]
    assert main_for_tests([*argv, *sweep], episode_fn=fake_episode) == 0
    summary = json.loads(capsys.readouterr().out)
    assert [e["distance_m"] for e in summary["conditions"]] == [1.0, 1.1, 1.2]
    assert summary["episodes_run"] == 6
    table = (tmp_path / "sweep" / "summary.md").read_text()
    assert "| random-steps, from 1.1 m | 2 | pi | pcfs |" in table
    default = ["--out", str(tmp_path / "default")]
    assert main_for_tests([*argv, *default], episode_fn=fake_episode) == 0
    capsys.readouterr()
    assert {r["distance_m"] for r in rows_of(tmp_path / "default").values()} == {None}


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["--distance", "0.2"], "argument --distance: invalid terrain distance [m]: 0.2"),
        (["--distance", "21"], "argument --distance: invalid terrain distance [m]: 21.0"),
        (["--distances", "1.0,30"], "argument --distances: invalid terrain distance [m]: 30.0"),
        (["--distances", "1.2:1.0:0.1"], "argument --distances: ladder stop '1.0' < start"),
        (["--distance", "1", "--distances", "1,2"], "not allowed with argument --distance"),
        (["--episode-timeout", "0"], "argument --episode-timeout: invalid episode timeout"),
        (["--episode-timeout", "-5"], "argument --episode-timeout: invalid episode timeout"),
        (["--episode-timeout", "nan"], "argument --episode-timeout: invalid episode timeout"),
        (["--episode-timeout", "abc"], "argument --episode-timeout: invalid float value"),
    ],
)
def test_cli_bad_distances_and_timeouts_are_one_line_and_exit_2(tmp_path, capsys, argv, fragment):
    out = tmp_path / "out"
    argv = ["--heights", "0.02", *argv, "--out", str(out)]
    assert main_for_tests(argv, episode_fn=fake_episode) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert fragment in line, line
    assert not out.exists()


def test_default_episode_timeout_is_twenty_times_the_simulated_time():
    """20 x ``duration``, or 20 x run_course's duration of the course (1 + goal / (0.6 vx)
    at vx = 0.2 m/s), at least 60 s."""
    from biped.episodes import course_duration
    from biped.terrain import make_terrain

    condition = Condition("random-steps", 0.04, "pi", "pcfs", 0.0)
    assert (TIMEOUT_FACTOR, MIN_EPISODE_TIMEOUT) == (20.0, 60.0)
    assert default_episode_timeout(condition, 10.0) == 200.0
    assert default_episode_timeout(condition, 1.0) == 60.0  # the floor
    goal = make_terrain("random-steps", 0.04).goal_x
    expected = 20.0 * course_duration(goal, 0.2)
    assert default_episode_timeout(condition, None) == pytest.approx(expected, rel=1e-12)
    moved = Condition("random-steps", 0.04, "pi", "pcfs", 0.0, distance=5.0)
    assert default_episode_timeout(moved, None) > default_episode_timeout(condition, None)


def _entry(landing, height, successes, episodes=10):
    low, high = wilson_interval(successes, episodes)
    condition = Condition("random-steps", height, landing, "pcfs", 0.0)
    return {
        **condition.fields(),
        "episodes": episodes,
        "successes": successes,
        "success_rate": successes / episodes,
        "ci95_low": low,
        "ci95_high": high,
        "median_peak_impact_N": 100.0,
        "failure_causes": {},
    }


def test_height_ladder_is_the_largest_height_at_90_percent():
    """pi: 10, 9, 8, 9 of 10 at 2, 3, 4, 5 cm: 5 cm is the largest height at >= 90 % (the
    heights above a failing one count), 4 cm the first below; off: 8 of 10 at 2 cm, none."""
    entries = [_entry("pi", h, s) for h, s in ((0.03, 9), (0.02, 10), (0.05, 9), (0.04, 8))]
    entries += [_entry("off", 0.02, 8), _entry("off", 0.03, 0)]
    entries.append({**_entry("off", 0.04, 0), "episodes": 0})  # no rows: left out
    pi, off = height_ladders(entries)
    assert (pi["landing"], pi["max_height_at_90_m"], pi["first_height_below_90_m"]) == (
        "pi",
        0.05,
        0.04,
    )
    assert [p["height_m"] for p in pi["heights"]] == [0.02, 0.03, 0.04, 0.05]
    assert pi["heights"][1]["successes"] == 9 and pi["threshold"] == 0.9
    assert pi["heights"][1]["ci95_low"] == wilson_interval(9, 10)[0]
    assert "height_m" not in pi and "episodes" not in pi
    assert (off["max_height_at_90_m"], off["first_height_below_90_m"]) == (None, 0.02)
    assert len(off["heights"]) == 2
    # Exactly 90 % counts: 9 of 10.
    (ladder,) = height_ladders([_entry("pi", 0.02, 9)])
    assert ladder["max_height_at_90_m"] == 0.02 and ladder["first_height_below_90_m"] is None
    with pytest.raises(InvalidParameterError, match="threshold"):
        height_ladders(entries, threshold=0.0)


def test_cli_summary_has_the_ladders(tmp_path, capsys):
    argv = ["--heights", "0.0:0.04:0.02", "--seeds", "100000-100009", "--landing", "pi,off"]
    argv += ["--workers", "1", "--json", "--out", str(tmp_path)]
    assert main_for_tests(argv, episode_fn=fake_episode) == 0
    summary = json.loads(capsys.readouterr().out)
    ladders = summary["ladders"]
    assert [lad["landing"] for lad in ladders] == ["pi", "off"]
    for ladder in ladders:
        points = ladder["heights"]
        assert [p["height_m"] for p in points] == [0.0, 0.02, 0.04]
        rates = {p["height_m"]: p["success_rate"] for p in points}
        passed = [h for h, r in rates.items() if r >= 0.9]
        assert ladder["max_height_at_90_m"] == (max(passed) if passed else None)
        assert sum(p["episodes"] for p in points) == 30
    assert json.loads((tmp_path / "summary.json").read_text())["ladders"] == ladders
    table = (tmp_path / "summary.md").read_text()
    assert "| max height at 90 % [cm] |" in table and "| random-steps | off | pcfs | 0 |" in table
    assert (tmp_path / "success_rate.png").stat().st_size > 0
    assert (tmp_path / RESULTS_FILE).exists()
