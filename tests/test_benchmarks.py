"""The benchmark scripts' bookkeeping: classifications, counts, options, and their checks."""

from __future__ import annotations

import json
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest


@pytest.fixture
def benchmarks_on_path(monkeypatch):
    """The benchmark scripts' folder on ``sys.path``, as when they run (they import _options)."""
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
    from _options import LandingOptions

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
    from _options import LandingOptions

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

    from _options import field_parser, paired_tasks, parse_field_args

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

    from _options import check_counts

    parser = argparse.ArgumentParser(prog="bench")
    check_counts(parser, argparse.Namespace(episodes=1, workers=2), "episodes", "workers")
    with pytest.raises(SystemExit) as exit_info:
        check_counts(parser, argparse.Namespace(episodes=0, workers=2), "episodes", "workers")
    assert exit_info.value.code == 2
    assert "--episodes must be >= 1, got 0" in capsys.readouterr().err


def test_record_walks_compares_every_figure_but_the_wall_clock(benchmarks_on_path):
    """benchmarks/record_walks.py: wall-clock keys are left out at any depth, the rest kept
    exactly (a last-bit difference in a figure counts)."""
    import record_walks

    row = {
        "peak_impact_N": 270.78586125166703,
        "wall_time_s": 4.36,
        "rtf": 3.06,
        "versions": {"mujoco": "4.1.0"},
        "metrics": {"distance_m": 2.175, "wall_clock_s": 1.0},
    }
    assert record_walks._figures(row) == {
        "peak_impact_N": 270.78586125166703,
        "metrics": {"distance_m": 2.175},
    }
    nudged = dict(row, peak_impact_N=np.nextafter(270.78586125166703, 1e9))
    assert record_walks._figures(nudged) != record_walks._figures(row)
    assert set(record_walks.EPISODES) >= {"step_up", "step_down", "flat", "stand_push"}
