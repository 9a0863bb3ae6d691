"""``biped stress --seeds`` and the height ladder ``--heights start:stop:step``."""

from __future__ import annotations

import argparse
import json

import pytest
from campaign_doubles import always_dies_episode, fake_episode, rows_of, without_wall_clock

from biped.campaign import CampaignSpec, main_for_tests
from biped.campaign.ranges import format_seeds, ladder, parse_heights, parse_seeds
from biped.campaign.store import RESULTS_FILE
from pcfs.errors import InvalidParameterError


@pytest.mark.parametrize(
    "text, seeds",
    [
        ("100000-100004", [100000, 100001, 100002, 100003, 100004]),
        ("3,7,11", [3, 7, 11]),
        ("1-3,9", [1, 2, 3, 9]),
        ("5", [5]),
        ("4-4", [4]),
        (" 2 - 3 , 0 ", [2, 3, 0]),  # spaces around the parts; the order as given
    ],
)
def test_seed_ranges_and_lists(text, seeds):
    assert parse_seeds(text) == seeds
    assert parse_seeds(format_seeds(seeds)) == seeds


def test_format_seeds_joins_consecutive_seeds_into_ranges():
    assert format_seeds(range(100000, 100040)) == "100000-100039"
    assert format_seeds((0, 1, 2, 5, 7, 8)) == "0-2,5,7-8"
    assert format_seeds((3,)) == "3"


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("5-2", "'5-2' runs backwards"),
        ("a-b", "not a seed: 'a'"),
        ("-3", "negative seed '-3'"),
        ("", "empty seed"),
        ("3,,4", "empty seed"),
        ("1.5", "not a seed: '1.5'"),
        ("1-3,2", "seed 2 given twice"),
    ],
)
def test_bad_seeds_name_the_value(text, fragment):
    with pytest.raises(argparse.ArgumentTypeError, match=fragment):
        parse_seeds(text)


def test_ladder_includes_its_stop_and_has_clean_values():
    # The values are the decimal ones (repr 0.07, not 0.07000000000000001): results keys
    # hold heights by repr.
    heights = parse_heights("0.02:0.10:0.01")
    assert heights == [0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.1]
    assert [repr(h) for h in heights][5] == "0.07"
    # The stop counts within step/1000: 0.04 is kept for a stop of 0.039999 (a tenth of
    # the tolerance short of it), left out for one of 0.0398 (a fiftieth of a step short).
    assert ladder("0.02", "0.04", "0.01") == [0.02, 0.03, 0.04]
    assert ladder("0.02", "0.039999", "0.01") == [0.02, 0.03, 0.04]
    assert ladder("0.02", "0.0398", "0.01") == [0.02, 0.03]
    assert ladder("0.05", "0.05", "0.01") == [0.05]
    assert parse_heights("0.01,0.03") == [0.01, 0.03]  # a list as before


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("0.02:0.10:0", "step '0'"),
        ("0.02:0.10:-0.01", "step '-0.01'"),
        ("0.10:0.02:0.01", "stop '0.02' < start"),
        ("a:0.1:0.01", "not a number: 'a'"),
        ("0.02:0.1", "start:stop:step"),
        ("0:inf:0.01", "not a finite number: 'inf'"),
        ("0:1:0.00001", "100001 values"),
    ],
)
def test_bad_ladders_name_the_value(text, fragment):
    with pytest.raises(argparse.ArgumentTypeError, match=fragment):
        parse_heights(text)


@pytest.mark.parametrize(
    "seeds, fragment",
    [((), "at least one seed"), ((1, -2), "-2"), ((1, 1), "distinct"), ((1.0,), "1.0")],
)
def test_spec_refuses_bad_seeds(seeds, fragment):
    with pytest.raises(InvalidParameterError, match=fragment):
        CampaignSpec(heights=(0.02,), seeds=seeds)


def test_spec_seeds_set_the_episodes():
    spec = CampaignSpec(heights=(0.02,), seeds=(100000, 100001, 7))
    assert spec.episodes == 3 and spec.seed_values() == (100000, 100001, 7)
    assert [s for _, s in spec.tasks()] == [100000, 100001, 7]
    assert CampaignSpec(heights=(0.02,), episodes=3).seed_values() == (0, 1, 2)


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["--seeds", "5-2"], "argument --seeds: seed range '5-2' runs backwards"),
        (["--seeds", "a-b"], "argument --seeds: not a seed: 'a'"),
        (["--seeds", "-3"], "argument --seeds: negative seed '-3'"),
        (["--seeds", ""], "argument --seeds: empty seed"),
        (["--seeds", "1,2", "--episodes", "2"], "not allowed with argument --seeds"),
        (["--heights", "0.02:0.10:0"], "argument --heights: ladder step '0'"),
        (["--heights", "0.10:0.02:0.01"], "argument --heights: ladder stop '0.02' < start"),
    ],
)
def test_cli_bad_seeds_and_ladders_are_one_line_and_exit_2(tmp_path, capsys, argv, fragment):
    out = tmp_path / "out"
    assert main_for_tests([*argv, "--out", str(out)], episode_fn=fake_episode) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert fragment in line, line
    assert not out.exists()  # nothing written


def test_cli_seeds_and_ladder_run_and_resume(tmp_path, capsys):
    base = ["--workers", "1", "--json", "--landing", "pi,off"]
    argv = [*base, "--heights", "0.02:0.04:0.01", "--seeds", "100000-100001,7"]
    assert main_for_tests([*argv, "--out", str(tmp_path)], episode_fn=fake_episode) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["seeds"] == "100000-100001,7" and summary["episodes_per_condition"] == 3
    assert summary["episodes_run"] == 3 * 2 * 3
    rows = rows_of(tmp_path)
    assert {r["seed"] for r in rows.values()} == {100000, 100001, 7}
    assert sorted({r["height_m"] for r in rows.values()}) == [0.02, 0.03, 0.04]
    assert sum("height_m=0.03;" in key for key, _ in rows) == 2 * 3  # a clean key
    # A resume with the same seeds reruns nothing; one with more runs only the new seeds.
    resume = [*argv, "--resume", "--out", str(tmp_path)]
    assert main_for_tests(resume, episode_fn=always_dies_episode) == 0
    assert json.loads(capsys.readouterr().out)["episodes_run"] == 0
    more = [*base, "--heights", "0.02:0.04:0.01", "--seeds", "100000-100002,7"]
    assert main_for_tests([*more, "--resume", "--out", str(tmp_path)], fake_episode) == 0
    assert json.loads(capsys.readouterr().out)["episodes_run"] == 3 * 2
    assert {r["seed"] for r in rows_of(tmp_path).values()} == {100000, 100001, 100002, 7}


def test_cli_episodes_is_seeds_from_zero(tmp_path, capsys):
    """``--episodes 3`` and ``--seeds 0-2`` make the same rows (keys, seeds, outcomes), and
    either resumes the other's results with nothing to run."""
    argv = ["--heights", "0.02", "--workers", "1", "--json"]
    by_episodes, by_seeds = tmp_path / "episodes", tmp_path / "seeds"
    assert main_for_tests([*argv, "--episodes", "3", "--out", str(by_episodes)], fake_episode) == 0
    assert main_for_tests([*argv, "--seeds", "0-2", "--out", str(by_seeds)], fake_episode) == 0
    capsys.readouterr()
    episodes_rows = without_wall_clock(rows_of(by_episodes))
    assert episodes_rows == without_wall_clock(rows_of(by_seeds))
    assert {seed for _, seed in episodes_rows} == {0, 1, 2}
    resume = [*argv, "--seeds", "0-2", "--resume", "--out", str(by_episodes)]
    assert main_for_tests(resume, episode_fn=always_dies_episode) == 0
    assert json.loads(capsys.readouterr().out)["episodes_run"] == 0
    assert (by_episodes / RESULTS_FILE).exists()
