"""Tests of the ``pcfs`` command line: JSON keys, values, and error exits."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from pcfs.cli import main
from pcfs.landing import LandingScenario, PIController, simulate_landings

LAND_KEYS = {
    "touchdown_time_s",
    "peak_force_N",
    "force_10ms_after_touchdown_N",
    "final_position_error_m",
    "final_force_error_N",
    "settling_time_s",
    "stable",
}
DROP_KEYS = {
    "peak_force_N",
    "force_10ms_after_touchdown_N",
    "final_position_error_m",
    "final_force_error_N",
    "settling_time_s",
    "zmp_error_rms_m",
    "stable",
}
ANALYZE_KEYS = {
    "pi_robust",
    "pi_worst_real_pole",
    "pid_counterexample",
    "sampled_max_spectral_radius",
    "sampled_stable_fraction",
}


def run_json(capsys, *argv):
    assert main(list(argv)) == 0
    out = capsys.readouterr().out
    assert out.count("\n") == 1  # one JSON object, one line
    return json.loads(out)


def test_land_json_matches_the_library(capsys):
    result = run_json(capsys, "land", "--h", "0.02", "--json")
    assert LAND_KEYS <= result.keys()
    direct = simulate_landings(PIController(), h=0.02).metrics()
    for key in LAND_KEYS:
        assert result[key] == pytest.approx(direct[key])


def test_land_without_touchdown_gives_null(capsys):
    result = run_json(capsys, "land", "--h", "-0.04", "--controller", "position", "--json")
    assert result["touchdown_time_s"] is None
    assert result["settling_time_s"] is None


def test_land_plot(tmp_path, capsys):
    png = tmp_path / "landing.png"
    result = run_json(capsys, "land", "--h", "0.04", "--plot", str(png), "--json")
    assert png.stat().st_size > 10_000
    assert result["plot"] == str(png)


def test_analyze_json(capsys):
    result = run_json(capsys, "analyze", "--json")
    assert ANALYZE_KEYS <= result.keys()
    assert result["pi_robust"] is True
    assert set(result["pid_counterexample"]) == {"K_g", "C_g", "max_real_pole"}


def test_analyze_without_derivative_has_no_counterexample(capsys):
    result = run_json(capsys, "analyze", "--kd", "0", "--grid", "20", "--json")
    assert result["pid_counterexample"] is None


def test_drop_json(capsys):
    result = run_json(capsys, "drop", "--foot", "3d", "--h", "0.01", "--tilt-deg", "5", "--json")
    assert DROP_KEYS <= result.keys()
    assert result["stable"] is True and result["all_contacts_loaded"] is True
    assert result["zmp_error_rms_m"] is not None


def test_drop_rigid_has_no_zmp(capsys):
    result = run_json(
        capsys, "drop", "--foot", "rigid", "--controller", "position", "--duration", "1.2", "--json"
    )
    assert result["zmp_error_rms_m"] is None


def test_drop_plot(tmp_path, capsys):
    png = tmp_path / "drop.png"
    run_json(capsys, "drop", "--foot", "2d", "--duration", "1.5", "--plot", str(png), "--json")
    assert png.stat().st_size > 10_000


def test_paper_writes_figures_and_summary(tmp_path, capsys):
    summary = run_json(capsys, "paper", "--out", str(tmp_path), "--sweep", "8", "--json")
    on_disk = json.loads((tmp_path / "summary.json").read_text())
    assert on_disk["pi_landings"] == summary["pi_landings"]
    for name in ("fig6", "fig7", "fig8", "fig9", "controllers"):
        assert (tmp_path / summary["figures"][name]).stat().st_size > 10_000
    assert summary["force_10ms_after_touchdown_h2cm"]["paper_N"] == 8.2
    assert set(summary["controllers"]) == {"pi", "pid", "position", "compliance"}
    mujoco = summary["mujoco"]
    assert mujoco["fig5"]["rigid_over_spring"] >= 3.0
    assert set(mujoco["landings_2d"]) == {"+4cm", "+2cm", "-2cm", "-4cm"}
    for name in ("fig5", "fig6_mujoco", "fig9_mujoco", "beyond_tilt_10deg"):
        assert (tmp_path / summary["figures"][name]).stat().st_size > 10_000


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["land", "--mass", "-1"], "-1"),
        (["land", "--foot-stiffness", "-5000"], "-5000"),
        (["land", "--ground-stiffness", "nan"], "nan"),
        (["land", "--ground-damping", "-3"], "-3"),
        (["land", "--controller", "fuzzy"], "fuzzy"),
        (["land", "--period", "0"], "0.0"),
        (["land", "--period", "-0.01"], "-0.01"),
        (["land", "--h", "abc"], "abc"),
        (["land", "--noise", "1", "--seed", "-1"], "seed: -1"),
        (["land", "--duration", "1e9"], "<= 60"),
        (["drop", "--seed", "-1"], "seed: -1"),
        (["analyze", "--period", "0"], "0.0"),
        (["analyze", "--kp", "nan"], "nan"),
        (["analyze", "--grid", "0"], "0"),
        (["paper", "--out", "/tmp/unused", "--sweep", "0"], "0"),
        (["drop", "--foot", "4d"], "4d"),
        (["drop", "--tilt-deg", "40"], "40"),
        (["drop", "--period", "0.0101"], "0.0101"),
        (["drop", "--ground-stiffness", "nan"], "nan"),
        (["drop", "--step-height", "-0.01"], "-0.01"),
        (["land", "--h", "1e6"], "argument --h: invalid h [m]: 1000000.0 (must be <= 0.1"),
        (["drop", "--h", "0.11"], "argument --h: invalid h [m]: 0.11 (must be <= 0.1"),
        (["land", "--period", "1e6"], "argument --period: "),
        (["land", "--delay", "300"], "argument --delay: "),
        (["analyze", "--grid", "501"], "--grid: 501 (must be <= 500)"),
        (["analyze", "--period", "0.2"], "--period: 0.2 (must be <= 0.1 s)"),
        (["analyze", "--delay", "51"], "--delay: 51 (must be <= 50 periods)"),
        (["paper", "--out", "/tmp/unused", "--sweep", "201"], "--sweep: 201 (must be <= 200)"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(capsys, argv, fragment):
    assert exit_code(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and fragment in err
    assert "Traceback" not in err


def exit_code(argv):
    """``main``'s return code, or the code argparse exits with."""
    try:
        return main(argv)
    except SystemExit as exit_:
        return exit_.code


def test_console_script_exit_code():
    proc = subprocess.run(
        [sys.executable, "-m", "pcfs.cli", "land", "--mass", "-1"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip().endswith("(must be > 0)")


@pytest.mark.parametrize("command", [["land", "--h", "0.02"], ["analyze"], ["drop"]])
def test_unwritable_plot_fails_before_the_run(tmp_path, capsys, monkeypatch, command):
    """``--plot`` under a file (not a folder) is a usage error, raised before the
    landing, the analysis or the drop is computed."""
    import pcfs.cli

    def no_run(*args, **kwargs):
        raise AssertionError("computed before the plot's path was checked")

    monkeypatch.setattr(pcfs.cli, "simulate_landings", no_run)
    monkeypatch.setattr("pcfs.stability.analyze", no_run)
    monkeypatch.setattr("pcfs.drop.run_drop", no_run)
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    target = blocker / "plot.png"
    assert exit_code([*command, "--plot", str(target)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(target) in err and "is a file, not a folder" in err


def test_check_output_file(tmp_path):
    from pcfs.clitools import check_output_file
    from pcfs.errors import OutputPathError

    assert check_output_file("--log", None) is None
    nested = tmp_path / "new" / "folder" / "run.npz"
    assert check_output_file("--log", str(nested), (".npz",)) == nested
    assert nested.parent.is_dir() and list(nested.parent.iterdir()) == []  # probe removed
    with pytest.raises(OutputPathError, match=r"must end in \.mp4 or \.gif"):
        check_output_file("--video", str(tmp_path / "v.avi"), (".mp4", ".gif"))
    with pytest.raises(OutputPathError, match="is a folder"):
        check_output_file("--log", str(tmp_path / "new"))
    assert check_output_file("--video", str(tmp_path / "V.MP4"), (".mp4",)) is not None


def test_check_output_dir(tmp_path):
    from pcfs.clitools import check_output_dir
    from pcfs.errors import OutputPathError

    nested = tmp_path / "new" / "folder"
    assert check_output_dir("--out", str(nested)) == nested
    assert nested.is_dir() and list(nested.iterdir()) == []  # made, probe removed
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    with pytest.raises(OutputPathError, match=r"^--out .*a_file: is a file, not a folder$"):
        check_output_dir("--out", str(blocker))
    with pytest.raises(OutputPathError, match=r"a_file is a file, not a folder$"):
        check_output_dir("--out", str(blocker / "x" / "y"))


def test_paper_out_under_a_file_fails_before_the_run(tmp_path, capsys, monkeypatch):
    def no_run(*args, **kwargs):
        raise AssertionError("computed before --out was checked")

    monkeypatch.setattr("pcfs.paper.run_paper", no_run)
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    target = blocker / "paper"
    assert exit_code(["paper", "--out", str(target)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"--out {target}" in err
    assert "a_file is a file, not a folder" in err


@pytest.mark.parametrize(
    "argv, flag, value",
    [
        (["land", "--h", "-1"], "--h", "-1.0"),
        (["land", "--h", "nan"], "--h", "nan"),
        (["land", "--kp", "-1"], "--kp", "-1.0"),
        (["land", "--ki", "inf"], "--ki", "inf"),
        (["land", "--kd", "-1"], "--kd", "-1.0"),
        (["land", "--kc", "0"], "--kc", "0.0"),
        (["land", "--mass", "0"], "--mass", "0.0"),
        (["land", "--foot-stiffness=-inf"], "--foot-stiffness", "-inf"),
        (["land", "--ground-stiffness", "0"], "--ground-stiffness", "0.0"),
        (["land", "--ground-damping", "-1"], "--ground-damping", "-1.0"),
        (["land", "--cutoff", "0"], "--cutoff", "0.0"),
        (["land", "--delay", "-1"], "--delay", "-1"),
        (["land", "--noise", "-1"], "--noise", "-1.0"),
        (["land", "--seed", "-1"], "--seed", "-1"),
        (["land", "--duration", "0"], "--duration", "0.0"),
        (["drop", "--duration", "inf"], "--duration", "inf"),
        (["analyze", "--grid", "0"], "--grid", "0"),
        (["analyze", "--grid", "501"], "--grid", "501"),
        (["analyze", "--delay", "51"], "--delay", "51"),
        (["analyze", "--ki", "0"], "--ki", "0.0"),
        (["paper", "--out", "/tmp/unused", "--sweep", "0"], "--sweep", "0"),
    ],
)
def test_bad_input_names_the_flag_and_the_value(capsys, argv, flag, value):
    """Every refused value: one line that names the flag (as argparse's own errors do,
    ``argument --flag: ...``) and the value, exit code 2."""
    assert exit_code(argv) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert f"argument {flag}: " in line and value in line and "Traceback" not in line


def test_landing_scenario_bounds_the_ground_error():
    """``h`` up to the start height: with the paper's control start at half the cosine
    descent (r = (1 - cos(pi/2)) / 2 = 1/2), the sole reference reaches the actual ground
    as landing control starts when h = start_height (1/r - 1) = start_height (exact)."""
    from pcfs.errors import InvalidParameterError

    assert LandingScenario().max_ground_error == pytest.approx(0.10, rel=1e-12)
    assert LandingScenario(h=0.0999).h == 0.0999
    with pytest.raises(InvalidParameterError, match=r"h \[m\]: 0\.1001"):
        LandingScenario(h=0.1001)
    # Control at a quarter of the descent: r = (1 - cos(pi/4)) / 2, limit 0.1 (1/r - 1).
    quarter = LandingScenario(control_start_fraction=0.25)
    r = (1.0 - np.cos(np.pi / 4.0)) / 2.0
    assert quarter.max_ground_error == pytest.approx(0.1 * (1.0 / r - 1.0), rel=1e-12)
    assert LandingScenario(control_start_fraction=0.0, h=5.0).max_ground_error == np.inf
    with pytest.raises(InvalidParameterError, match="<= 0.1"):
        LandingScenario(period=0.2)


def _subparsers(parser):
    """``{name: parser}`` of a parser's sub-commands."""
    import argparse

    (action,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return action.choices


def assert_help_is_plain_with_defaults(parser):
    """No RST backticks in the help, and every option that takes a value shows its
    default (argparse's ``(default: ...)``, or the words ``default: ...`` in its help)."""
    text = parser.format_help()
    assert "`" not in text, text
    formatter = parser._get_formatter()
    for action in parser._actions:
        if not action.option_strings or action.nargs == 0 or action.required:
            continue  # positionals, switches (--json, --help), required options
        shown = formatter._get_help_string(action) % {"default": action.default}
        assert "default" in shown, (parser.prog, action.option_strings)


@pytest.mark.parametrize("command", ["analyze", "land", "drop", "paper"])
def test_help_is_plain_text_with_defaults(command):
    from pcfs.cli import build_parser

    parser = build_parser()
    assert "`" not in parser.format_help()
    assert_help_is_plain_with_defaults(_subparsers(parser)[command])
