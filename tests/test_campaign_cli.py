"""``biped stress`` (biped.campaign.cli): options, tables, JSON, errors, progress."""

from __future__ import annotations

import json
import sys

import pytest
from campaign_doubles import (
    always_dies_episode,
    fake_episode,
    raising_episode,
)

from biped.campaign import (
    RESULTS_FILE,
    add_stress_parser,
    load_results,
    main_for_tests,
)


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


def test_progress_bar_shows_the_running_success_rate(monkeypatch):
    import io

    from biped.campaign import CampaignProgress, ProgressBar

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    terminal = Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    bar = ProgressBar(True)
    bar(CampaignProgress(written=3, failed_to_run=1, total=8, successes=2))
    bar.close()
    text = terminal.getvalue()
    assert "4/8" in text and "success 67 %" in text and "1 failed to run" in text
    assert text.endswith("\n") and "#" * 15 in text
    assert "[00:00<" in text  # elapsed < remaining: the ETA
    quiet = ProgressBar(False)  # --json
    quiet(CampaignProgress(1, 0, 2, 1))
    quiet.close()
    assert terminal.getvalue() == text


def _stress_parser():
    from pcfs.clitools import UsageParser

    parser = UsageParser(prog="biped")
    return add_stress_parser(parser.add_subparsers(dest="command", parser_class=UsageParser))


def test_help_is_plain_text_and_shows_every_default():
    """Every option's help says its default, in plain text (no reStructuredText)."""
    parser = _stress_parser()
    assert "`" not in parser.format_help()
    for action in parser._actions:  # argparse keeps its options there
        if action.option_strings != ["-h", "--help"]:
            assert "(default" in action.help or "(required)" in action.help, action.dest


def test_help_defaults_are_the_librarys():
    """The defaults the help states for the walking stack are walking's and biped's own
    (as of this revision; the help names them without importing walking)."""
    from biped.model import DEFAULT_COM_OBSERVERS
    from biped.terrain import DEFAULT_GAP, DEFAULT_RUNS, DEFAULT_STAIRS
    from walking import GaitParams
    from walking.landing import DEFAULT_TOUCHDOWN_RATE, LandingParams

    helps = {a.dest: a.help for a in _stress_parser()._actions}
    assert helps["touchdown_rate"].endswith(f"(default: {DEFAULT_TOUCHDOWN_RATE:g})")
    assert helps["contact_force"].endswith(f"(default: {LandingParams().contact_force:g})")
    assert helps["foot_rise_ratio"].endswith(f"(default: {GaitParams().foot_rise_ratio:g})")
    single = GaitParams().single_support_duration
    assert helps["single_support"].endswith(f"(default: {single:g})")
    assert LandingParams().stance_reference and helps["stance_reference"].endswith("(default: on)")
    assert helps["count"].endswith(f"(default: {DEFAULT_STAIRS})")
    assert helps["gap"].endswith(f"(default: {DEFAULT_GAP:g})")
    runs = ", ".join(f"{DEFAULT_RUNS[t]:g}" for t in ("stairs", "random-steps", "soft"))
    assert helps["run"].endswith(f"(default: {runs})")
    observers = "zmp on pcfs feet, kinematic on rigid"
    assert DEFAULT_COM_OBSERVERS == {"pcfs": "zmp", "rigid": "kinematic"}
    assert helps["com_observer"].endswith(f"(default: {observers})")


@pytest.mark.parametrize(
    "argv, flag",
    [
        (["--episodes", "0"], "--episodes"),
        (["--heights", "0.01,-0.02"], "--heights"),
        (["--heights", "0.01,abc"], "--heights"),
        (["--landing", "pi,magic"], "--landing"),
        (["--feet", "wheels"], "--feet"),
        (["--terrain", "lava"], "--terrain"),
        (["--terrain", "step-up+lava"], "--terrain"),
        (["--noise", "-1"], "--noise"),
        (["--workers", "0"], "--workers"),
        (["--duration", "-1"], "--duration"),
        (["--run", "0.01"], "--run"),
        (["--terrain", "stairs", "--count", "0"], "--count"),
        (["--gap", "0.5"], "--gap"),
        (["--landing", "off", "--stance-reference"], "--stance-reference"),
        (["--touchdown-rate", "-1"], "--touchdown-rate"),
        (["--contact-force", "10"], "--contact-force"),
        (["--contact-force", "0"], "--contact-force"),
        (["--foot-rise-ratio", "-0.5"], "--foot-rise-ratio"),
        (["--single-support", "0"], "--single-support"),
        (["--com-observer", "imu"], "--com-observer"),
    ],
)
def test_cli_errors_name_the_flag(tmp_path, capsys, argv, flag):
    """A bad value is one line that names its flag first, as argparse's own errors do."""
    assert main_for_tests([*argv, "--out", str(tmp_path)], episode_fn=fake_episode) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith(f"biped stress: error: argument {flag}: "), line


def test_cli_results_file_errors_name_out(tmp_path, capsys):
    """A results file that cannot be resumed is an error of --out (exit 2, one line)."""
    (tmp_path / RESULTS_FILE).write_text("not json\n")
    argv = ["--heights", "0.02", "--resume", "--out", str(tmp_path)]
    assert main_for_tests(argv, episode_fn=fake_episode) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith("biped stress: error: argument --out: ") and "line 1 is not JSON" in line
