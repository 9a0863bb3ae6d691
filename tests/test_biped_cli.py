"""The ``biped`` command line: JSON keys and error exits."""

from __future__ import annotations

import json

import pytest

from biped.cli import main

STAND_KEYS = {"fell", "max_tilt_deg", "zmp_error_rms_m", "base_position_error_m", "rtf"}


def exit_code(argv):
    try:
        return main(argv)
    except SystemExit as exit_:
        return exit_.code


def test_stand_json(capsys):
    assert (
        main(
            [
                "stand",
                "--duration",
                "1",
                "--push",
                "20",
                "--push-direction",
                "-x",
                "--push-time",
                "0.3",
                "--json",
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    result = json.loads(out)
    assert STAND_KEYS <= result.keys()
    assert result["fell"] is False and result["push_direction"] == "-x"
    _assert_versions(result["versions"])


def _assert_versions(found):
    """The versions a result carries are those of the running interpreter's packages, by
    their own attributes (not importlib.metadata, which biped.provenance reads)."""
    import platform

    import mujoco
    import numpy as np

    assert found["mujoco"] == mujoco.__version__
    assert found["numpy"] == np.__version__
    assert found["python"] == platform.python_version()
    assert found["placo"] and found["pcfs_walking"]


def test_versions_are_a_new_dictionary_each_call():
    """biped.provenance.versions: a caller's change to the dictionary it got does not reach
    the next caller (the lookup is cached once per process)."""
    from biped.provenance import versions

    first = versions()
    first["mujoco"] = "0.0"
    _assert_versions(versions())


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["stand", "--push", "40", "--push-direction", "z"], "'z'"),
        (["stand", "--duration", "-1"], "-1"),
        (["stand", "--duration", "4000"], "4000.0 (must be <= 3600)"),
        (["stand", "--push", "-5"], "-5"),
        (["stand", "--duration", "abc"], "abc"),
        (["stand", "--video", "/tmp/out.avi", "--duration", "0.1"], "out.avi"),
        (["stand", "--duration", "nan"], "argument --duration: nan (must be > 0)"),
        (["stand", "--duration", "inf"], "argument --duration: invalid duration [s]: inf"),
        (["stand", "--push", "inf"], "argument --push: inf (must be in [0, 1000] N)"),
        (["stand", "--push", "10", "--push-time", "1e6"], "argument --push-time: 1000000.0"),
        (["stand", "--push", "10", "--push-duration", "inf"], "argument --push-duration: inf"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(capsys, argv, fragment):
    assert exit_code(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    lines = [line for line in err if not line.startswith("WARNING")]
    assert len(lines) == 1 and fragment in lines[0]


def test_walk_json_and_log(tmp_path, capsys):
    log = tmp_path / "walk.npz"
    assert main(["walk", "--duration", "2", "--log", str(log), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    walk_keys = {
        "fell",
        "fall_time_s",
        "distance_m",
        "steps",
        "sim_time_s",
        "wall_time_s",
        "rtf",
        "zmp_error_rms_m",
        "max_tilt_deg",
    }
    assert walk_keys <= result.keys()
    _assert_versions(result["versions"])
    import numpy as np

    assert "zmp_x" in np.load(log).files


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["walk", "--vx", "2"], "2.0"),
        (["walk", "--terrain", "moon"], "moon"),
        (["walk", "--terrain", "step-up", "--height", "-0.02"], "-0.02"),
        (["walk", "--terrain", "step-up", "--height", "2"], "2.0 (must be <= 1)"),
        (["walk", "--terrain", "random-steps", "--seed", "-1"], "seed: -1"),
        (["walk", "--duration", "0"], "0"),
        (["walk", "--duration", "1e7"], "10000000.0 (must be <= 3600)"),
        (["walk", "--log", "out.csv"], "out.csv"),
        (["walk", "--landing", "hop"], "hop"),
        (["walk", "--feet", "wooden"], "wooden"),
        (["walk", "--terrain", "slope", "--angle", "45"], "45"),
        (["walk", "--terrain", "soft", "--stiffness", "-5"], "-5"),
        (["walk", "--noise", "-1"], "-1"),
        (["walk", "--terrain", "step-up+moon"], "'moon'"),
        (["walk", "--terrain", "flat+stairs"], "'flat'"),
        (["walk", "--terrain", "step-up+stairs", "--gap", "-1"], "gap [m]: -1"),
        (["walk", "--terrain", "stairs", "--gap", "0.5"], "only combinations"),
        (["walk", "--landing", "off", "--stance-reference"], "landing off"),
        (["walk", "--vx", "2"], "argument --vx: invalid vx: 2.0 (must be within ±0.3)"),
        (["walk", "--feet", "wooden"], "argument --feet: 'wooden' (must be one of pcfs, rigid)"),
        (["walk", "--landing", "hop"], "argument --landing: "),
        (["walk", "--com-observer", "imu"], "argument --com-observer: "),
        (["walk", "--push", "inf"], "argument --push: inf (must be in [0, 1000] N)"),
        (["walk", "--push", "1e6"], "argument --push: 1000000.0"),
        (["walk", "--push", "nan"], "argument --push: nan"),
        (["walk", "--push", "30", "--duration", "2"], "argument --push-time: 5.0"),
        (["walk", "--push", "30", "--push-duration", "inf"], "argument --push-duration: inf"),
        (["walk", "--push", "30", "--push-duration", "0"], "argument --push-duration: 0.0"),
        (["walk", "--push", "30", "--push-direction", "z"], "argument --push-direction: 'z'"),
        (["walk", "--duration", "nan"], "argument --duration: nan (must be > 0)"),
        (["walk", "--duration", "inf"], "argument --duration: invalid duration [s]: inf"),
        (["walk", "--terrain", "stairs", "--count", "0"], "argument --count: "),
        (["walk", "--terrain", "stairs", "--run", "9"], "argument --run: "),
        (["walk", "--terrain", "slope", "--angle", "nan"], "argument --angle: "),
        (["walk", "--single-support", "inf"], "argument --single-support: "),
        (["walk", "--noise", "nan"], "argument --noise: "),
        (["walk", "--yaw-rate", "1"], "argument --yaw-rate: "),
        (
            ["walk", "--contact-force", "1e6"],
            "argument --contact-force: 1000000.0 (must be <= 300 N)",
        ),
        (["walk", "--single-support", "1e6"], "argument --single-support: 1000000.0"),
        (["walk", "--noise", "1e6"], "argument --noise: 1000000.0 (must be <= 10)"),
        (["walk", "--terrain", "step-up", "--distance", "0.2"], "argument --distance: "),
        (["walk", "--distance", "21"], "terrain distance [m]: 21.0 (must be in [0.3, 20])"),
        (["walk", "--distance", "nan"], "argument --distance: "),
    ],
)
def test_walk_bad_input(capsys, argv, fragment):
    assert exit_code(argv) == 2
    lines = [x for x in capsys.readouterr().err.splitlines() if not x.startswith("WARNING")]
    assert len(lines) == 1 and fragment in lines[0]


def _no_run(*args, **kwargs):
    raise AssertionError("the simulation ran before its output file was checked")


@pytest.mark.parametrize("flag, name", [("--video", "out.mp4"), ("--log", "walk.npz")])
def test_unwritable_output_fails_before_the_run(tmp_path, capsys, monkeypatch, flag, name):
    """An output whose folder cannot be made (its parent is a file) is a usage error,
    reported before the walk is simulated."""
    import biped.episodes

    monkeypatch.setattr(biped.episodes, "run_walk", _no_run)
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    target = blocker / name
    assert exit_code(["walk", flag, str(target), "--json"]) == 2
    lines = [x for x in capsys.readouterr().err.splitlines() if not x.startswith("WARNING")]
    assert len(lines) == 1 and flag in lines[0] and str(target) in lines[0]
    assert "is a file, not a folder" in lines[0]


def test_output_that_is_a_folder_fails_before_the_run(tmp_path, capsys, monkeypatch):
    import biped.episodes

    monkeypatch.setattr(biped.episodes, "run_walk", _no_run)
    folder = tmp_path / "walk.npz"
    folder.mkdir()
    assert exit_code(["walk", "--log", str(folder)]) == 2
    assert "is a folder" in capsys.readouterr().err


def test_log_write_failure_after_the_run_keeps_the_results(tmp_path, capsys, monkeypatch):
    """A log that fails to write after the walk (here a full disk, simulated) still
    prints the walk's JSON; the error follows on stderr and the exit code is 1."""
    import numpy as np

    def full_disk(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(np, "savez", full_disk)
    log = tmp_path / "walk.npz"
    assert main(["walk", "--duration", "0.3", "--log", str(log), "--json"]) == 1
    captured = capsys.readouterr()
    result = json.loads(captured.out)
    assert result["sim_time_s"] == pytest.approx(0.3, abs=0.01) and "log" not in result
    assert "No space left on device" in captured.err and str(log) in captured.err


def test_video_write_failure_is_reported_not_raised():
    from biped.cli_common import write_video

    class BrokenVideo:
        path = "/nowhere/out.mp4"

        def write(self, progress=False):
            raise BrokenPipeError(32, "Broken pipe")

    out = {}
    failures = write_video(BrokenVideo(), out)
    assert out == {} and len(failures) == 1
    assert "/nowhere/out.mp4" in failures[0] and "Broken pipe" in failures[0]


def test_walk_terrain_landing_keys(capsys):
    """Issue 6 keys: the walking ones plus landings, peak impact, felt-height error and
    force convergence; a step-down course with the PI landing, cut short."""
    argv = ["walk", "--terrain", "step-down", "--landing", "pi", "--duration", "3", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    keys = {
        "landings",
        "peak_impact_N",
        "max_landing_height_error_m",
        "mean_force_convergence_s",
        "crossed",
        "landing",
        "feet",
        "fell",
        "distance_m",
    }
    assert keys <= out.keys()
    assert out["landing"] == "pi" and out["feet"] == "pcfs" and not out["crossed"]
    assert out["landings"] >= 2 and out["peak_impact_N"] > 0


def test_walk_run_and_count_keys(capsys):
    """``--run`` and ``--count`` reach the terrain and the JSON (``run_m``,
    ``stairs_count``); left out, ``run_m`` is the default."""
    argv = ["walk", "--terrain", "random-steps", "--duration", "0.5", "--json"]
    assert main([*argv, "--run", "0.4"]) == 0
    assert json.loads(capsys.readouterr().out)["run_m"] == 0.4
    assert main(argv) == 0
    assert json.loads(capsys.readouterr().out)["run_m"] == 0.25
    assert main(["walk", "--terrain", "flat", "--run", "0.4"]) == 2
    assert "only stairs, random-steps, soft" in capsys.readouterr().err
    stairs = ["walk", "--terrain", "stairs", "--count", "2", "--duration", "0.5", "--json"]
    assert main(stairs) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["stairs_count"] == 2 and out["run_m"] == 0.3


def test_walk_combined_terrain_keys(capsys):
    """A combined course reaches the JSON: its name, its ``gap_m`` and each part's own keys
    (the slope's angle, the stairs' count and run); a single terrain has no gap. And
    ``--no-stance-reference`` reaches the JSON (``stance_reference``), on by default (off
    with ``--landing off``)."""
    argv = ["walk", "--terrain", "slope+stairs", "--gap", "0.5", "--duration", "0.3", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["terrain"] == "slope+stairs" and out["gap_m"] == 0.5
    assert out["slope_deg"] == 10.0 and out["stairs_count"] == 5 and out["run_m"] == 0.3
    assert out["soft_stiffness_N_per_m"] is None and out["part_runs_m"] == [None, 0.3]
    # Parts whose default runs differ: no one run_m, each part's in part_runs_m.
    argv = ["walk", "--terrain", "stairs+soft", "--duration", "0.3", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["run_m"] is None and out["part_runs_m"] == [0.3, 0.25]
    assert main([*argv, "--run", "0.4"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["run_m"] == 0.4 and out["part_runs_m"] == [0.4, 0.4]
    assert main(["walk", "--terrain", "stairs", "--duration", "0.3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["gap_m"] is None and out["stance_reference"] is True
    assert main(["walk", "--duration", "0.3", "--no-stance-reference", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["stance_reference"] is False
    assert main(["walk", "--duration", "0.3", "--landing", "off", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["stance_reference"] is False


def _short_walk(capsys, *options: str) -> dict:
    """The JSON of a 0.3 s ``biped walk`` with ``options``."""
    assert main(["walk", "--duration", "0.3", "--json", *options]) == 0
    return json.loads(capsys.readouterr().out)


def _refused_walk(capsys, *options: str) -> str:
    """The one line of a ``biped walk`` with ``options`` that exits 2 (no traceback)."""
    assert main(["walk", "--duration", "0.3", "--json", *options]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert "Traceback" not in line
    return line


def test_walk_touchdown_rate(capsys):
    """``--touchdown-rate`` reaches the JSON (``touchdown_rate_m_per_s``: 0.1 without it,
    null for inf, as planned, and with ``--landing off``); a rate that is not > 0, or one
    with ``--landing off``, is one line naming it, exit 2."""
    assert _short_walk(capsys)["touchdown_rate_m_per_s"] == 0.1
    assert _short_walk(capsys, "--touchdown-rate", "0.2")["touchdown_rate_m_per_s"] == 0.2
    assert _short_walk(capsys, "--touchdown-rate", "inf")["touchdown_rate_m_per_s"] is None
    assert _short_walk(capsys, "--landing", "off")["touchdown_rate_m_per_s"] is None
    for bad in (["--touchdown-rate", "0"], ["--touchdown-rate", "0.1", "--landing", "off"]):
        assert "touchdown_rate [m/s]: " in _refused_walk(capsys, *bad)


def test_walk_contact_force(capsys):
    """``--contact-force`` reaches the JSON (``contact_force_N``: LandingParams' 50 N
    without it, null with ``--landing off``); one that is not above the 20 N convergence
    tolerance, or one with ``--landing off``, is one line naming it, exit 2."""
    assert _short_walk(capsys)["contact_force_N"] == 50.0
    assert _short_walk(capsys, "--contact-force", "60")["contact_force_N"] == 60.0
    assert _short_walk(capsys, "--landing", "off")["contact_force_N"] is None
    line = _refused_walk(capsys, "--contact-force", "20")
    assert "contact_force [N]: 20.0 (must be > converge_tolerance (20 N))" in line
    line = _refused_walk(capsys, "--contact-force", "50", "--landing", "off")
    assert "--contact-force 50 needs a landing" in line


def test_walk_foot_rise_ratio(capsys):
    """``--foot-rise-ratio`` reaches the JSON (``foot_rise_ratio``, the gait's 0 without
    it); one outside [0, 1) is one line naming it, exit 2."""
    assert _short_walk(capsys)["foot_rise_ratio"] == 0.0
    assert _short_walk(capsys, "--foot-rise-ratio", "0.2")["foot_rise_ratio"] == 0.2
    line = _refused_walk(capsys, "--foot-rise-ratio", "1")
    assert "foot_rise_ratio: 1.0 (must be in [0, 1))" in line


def test_walk_duration_defaults_to_the_course(monkeypatch):
    """Without ``--duration`` a walk lasts 30 s, and a terrain walk at least long enough to
    reach its course's goal at 60 % of ``--vx`` (run_course's rule): a combined course
    walked with the landing's waits outlasts 30 s (measured: stairs+slope+step-down at
    5.0 m of its 5.5 m goal after 30 s)."""
    import biped.episodes
    from biped.terrain import make_terrain

    seen = []

    def fake_walk(command, duration, **kwargs):
        seen.append(duration)
        raise RuntimeError("stop here")

    monkeypatch.setattr(biped.episodes, "run_walk", fake_walk)
    for argv in ([], ["--terrain", "step-up"], ["--terrain", "stairs+slope+step-down"]):
        with pytest.raises(RuntimeError, match="stop here"):
            main(["walk", *argv])
    with pytest.raises(RuntimeError, match="stop here"):
        main(["walk", "--terrain", "stairs+slope+step-down", "--duration", "12"])
    goal = make_terrain("stairs+slope+step-down", 0.04).goal_x
    assert goal > 5.0
    assert seen == [30.0, 30.0, pytest.approx(1.0 + goal / (0.6 * 0.2), abs=1e-12), 12.0]


def test_walk_foot_rise_ratio_reaches_the_walk(monkeypatch):
    """The gait that ``run_walk`` is given carries the ratio (not only the JSON's echo)."""
    import biped.episodes

    seen = []

    def fake_walk(*args, **kwargs):
        seen.append(kwargs["gait"].foot_rise_ratio)
        raise RuntimeError("stop here")

    monkeypatch.setattr(biped.episodes, "run_walk", fake_walk)
    for argv in (["--foot-rise-ratio", "0.2"], []):
        with pytest.raises(RuntimeError, match="stop here"):
            main(["walk", "--duration", "0.3", *argv])
    assert seen == [0.2, 0.0]


def test_walk_single_support(capsys, monkeypatch):
    """``--single-support`` reaches the JSON (``single_support_s``, the gait's 0.4 s without
    it) and the gait that ``run_walk`` is given; one that is not in (0, 2] s is one line
    naming it, exit 2."""
    assert _short_walk(capsys)["single_support_s"] == 0.4
    assert _short_walk(capsys, "--single-support", "0.35")["single_support_s"] == 0.35
    for bad in ("0", "-0.1", "inf"):
        line = _refused_walk(capsys, "--single-support", bad)
        assert "argument --single-support: " in line and bad in line
    import biped.episodes

    seen = []

    def fake_walk(*args, **kwargs):
        seen.append(kwargs["gait"])
        raise RuntimeError("stop here")

    monkeypatch.setattr(biped.episodes, "run_walk", fake_walk)
    with pytest.raises(RuntimeError, match="stop here"):
        main(["walk", "--duration", "0.3", "--single-support", "0.35", "--foot-rise-ratio", "0"])
    ((gait,),) = [seen]
    assert (gait.single_support_duration, gait.foot_rise_ratio) == (0.35, 0.0)


def test_walk_com_observer(capsys):
    """``--com-observer`` reaches the JSON, by default the feet's (zmp on PCFS feet,
    kinematic on rigid ones); a bad name is one line naming it, exit 2."""
    argv = ["walk", "--duration", "0.5", "--json"]
    assert main([*argv, "--com-observer", "kinematic"]) == 0
    assert json.loads(capsys.readouterr().out)["com_observer"] == "kinematic"
    assert main(argv) == 0
    assert json.loads(capsys.readouterr().out)["com_observer"] == "zmp"
    assert main([*argv, "--duration", "0.2", "--feet", "rigid"]) == 0
    assert json.loads(capsys.readouterr().out)["com_observer"] == "kinematic"
    assert main([*argv, "--com-observer", "imu"]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert "'imu'" in line and "kinematic, zmp" in line


def test_model_export_out_under_a_file(tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    assert main(["model", "export", "--out", str(blocker / "g1")]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert (
        line.startswith("biped model: error: --out ") and "a_file is a file, not a folder" in line
    )


def test_model_export_json(tmp_path, capsys):
    assert main(["model", "export", "--out", str(tmp_path), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert any(f.endswith("scene.xml") for f in result["files"])


def _subparsers(parser):
    """``{name: parser}`` of a parser's sub-commands."""
    import argparse

    (action,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return action.choices


@pytest.mark.parametrize("command", [("stand",), ("walk",), ("model", "export")])
def test_help_is_plain_text_with_defaults(command):
    """No RST backticks in the help, and every option that takes a value shows its default
    (argparse's ``(default: ...)``, or the words ``default: ...`` in its help)."""
    from biped.cli import build_parser

    parser = build_parser()
    assert "`" not in parser.format_help()
    for name in command:
        parser = _subparsers(parser)[name]
    assert "`" not in parser.format_help()
    formatter = parser._get_formatter()
    for action in parser._actions:
        if not action.option_strings or action.nargs == 0 or action.required:
            continue  # switches (--json, --help, --stance-reference), required options
        shown = formatter._get_help_string(action) % {"default": action.default}
        assert "default" in shown, action.option_strings


def _crossed_early(**changes):
    """A WalkResult of a course crossed after 13 s of a 30 s walk (made up, not simulated)."""
    from biped.episodes import WalkResult

    figures = dict(
        fell=False,
        fall_time_s=None,
        distance_m=2.2,
        steps=24,
        sim_time_s=13.0,
        wall_time_s=3.0,
        zmp_error_rms_m=0.016,
        max_tilt_deg=4.0,
        base_position_error_m=0.02,
        turned_rad=0.0,
        diverged=False,
        crossed=True,
        landing="pi",
        feet="pcfs",
        landings=24,
        peak_impact_N=480.0,
        max_landing_height_error_m=0.001,
        mean_force_convergence_s=0.08,
        waited_s=0.5,
        unsensed_contact_time_s=0.0,
    )
    return WalkResult(**{**figures, **changes})


def test_walk_progress_ends_at_100_percent_on_a_course_crossed_early(capsys, monkeypatch):
    """The bar follows the fraction run_walk reports (43 % of the planned 30 s, the last
    report before a course crossed at 13 s) and, once the walk has ended, stands at 100 %
    of what was walked: 13.0/13.0 s."""
    import sys

    import biped.episodes

    def crossed_at_13_s(command, duration, progress=None, **kwargs):
        assert duration == 30.0
        progress(0.433)
        return _crossed_early()

    monkeypatch.setattr(biped.episodes, "run_walk", crossed_at_13_s)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)  # the bar is drawn on a terminal
    assert main(["walk", "--terrain", "step-up", "--duration", "30"]) == 0
    captured = capsys.readouterr()
    states = captured.err.replace("\n", "\r").split("\r")
    final = [x for x in states if x.startswith("walking:")][-1]
    assert final.startswith("walking: 100%") and "13.0/13.0 s" in final
    assert "course CROSSED" in captured.out and "real-time factor 4.3" in captured.out


def test_walk_progress_is_off_with_json_or_without_a_terminal(capsys, monkeypatch):
    import biped.episodes

    def crossed_at_13_s(command, duration, progress=None, **kwargs):
        progress(0.5)
        return _crossed_early()

    monkeypatch.setattr(biped.episodes, "run_walk", crossed_at_13_s)
    assert main(["walk", "--terrain", "step-up", "--duration", "30"]) == 0  # not a terminal
    assert "walking" not in capsys.readouterr().err
    import sys

    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    assert main(["walk", "--terrain", "step-up", "--duration", "30", "--json"]) == 0
    captured = capsys.readouterr()
    assert "walking" not in captured.err and json.loads(captured.out)["crossed"] is True


def test_run_progress_finishes_at_100_percent():
    """pcfs.clitools.RunProgress: fed fractions, then finished on a run that ended early;
    and left where it was when closed after a failure."""
    import io

    from pcfs.clitools import RunProgress

    out = io.StringIO()
    bar = RunProgress("walking", 30.0, "s", enabled=True, file=out)
    bar(0.2)
    bar(0.433)
    assert bar.fraction == pytest.approx(0.433, abs=1e-12)
    bar.finish(13.0)
    assert bar.fraction == 1.0 and "100%" in out.getvalue().split("\r")[-1]
    failed = RunProgress("walking", 30.0, "s", enabled=True, file=io.StringIO())
    failed(0.5)
    failed.close()
    assert failed.fraction == pytest.approx(0.5, abs=1e-12)


def test_walk_distance_places_the_terrain(monkeypatch):
    """``--distance`` is where the course given to run_walk starts (default 1.175 m, the
    terrain's own default, which the parser states without importing it)."""
    import biped.episodes
    from biped.terrain import DEFAULT_DISTANCE
    from biped.walk_cli import DEFAULT_DISTANCE as CLI_DEFAULT

    seen = []

    def fake_walk(*args, **kwargs):
        seen.append(kwargs["terrain"].blocks[0].x0)
        raise RuntimeError("stop here")

    monkeypatch.setattr(biped.episodes, "run_walk", fake_walk)
    for argv in ([], ["--distance", "2.5"], ["--distance", "0.3"]):
        with pytest.raises(RuntimeError, match="stop here"):
            main(["walk", "--terrain", "step-up", *argv])
    assert CLI_DEFAULT == DEFAULT_DISTANCE
    assert seen == [DEFAULT_DISTANCE, 2.5, 0.3]
