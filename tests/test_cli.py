"""Tests of the ``pcfs`` command line: JSON keys, values, and error exits."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from pcfs.cli import main
from pcfs.landing import PIController, simulate_landings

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
