"""Every example runs headless and produces its output."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _run(script: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(EXAMPLES / script), "--headless", *args],
        capture_output=True,
        text=True,
        check=False,
        timeout=600,
        env={**os.environ, "MUJOCO_GL": "egl"},
    )


def test_pcfs_landing_example(tmp_path):
    out = tmp_path / "plot.png"
    proc = _run("pcfs_landing.py", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert "pi" in proc.stdout and out.stat().st_size > 10_000


def test_g1_walk_flat_example(tmp_path):
    """The summary is biped walk's (biped.cli.walk_summary); progress bars on stderr
    follow the walk (to 100 %) and the rendering, done after the walk."""
    proc = _run("g1_walk_flat.py", "--duration", "3", "--out", str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("walked 3.0 s: did not fall;")
    assert "real-time factor" in proc.stdout and "course" not in proc.stdout
    assert "walking: 100%" in proc.stderr and "rendering: 100%" in proc.stderr
    assert (tmp_path / "zmp_com.png").stat().st_size > 10_000
    assert (tmp_path / "walk.mp4").stat().st_size > 1_000


def test_g1_unknown_steps_example(tmp_path):
    """Issue 6's demo: up 4 cm and down 4 cm, unknown to the planner, with the PI landing.
    Its worst felt toe is 1.0 mm (measured; README): within the issue's 5 mm, where with the
    kinematic CoM it was 2.5 mm, with 1 cm toes a toe resting on an edge's corner put the
    lower level 6.7 mm low (6.8 mm), and before the slip fix a toe that slid down the
    step's riser put it 14 mm high (19.9 mm)."""
    proc = _run("g1_unknown_steps.py", "--no-video", "--json", "--out", str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    figures = json.loads(proc.stdout)  # stdout: the JSON alone
    assert figures["crossed"] is True and not figures["fell"]
    assert figures["max_landing_height_error_m"] <= 0.005
    # The course is crossed at 17.9 s of the 30 s limit: the bar ends at 100 % all the same.
    assert "walking: 100%" in proc.stderr and "rendering" not in proc.stderr
    assert (tmp_path / "landings.png").stat().st_size > 10_000


@pytest.mark.parametrize(
    "script, out",
    [("pcfs_landing.py", "plot.png"), ("g1_walk_flat.py", "dir"), ("g1_unknown_steps.py", "dir")],
)
def test_examples_reject_an_unwritable_out(tmp_path, script, out):
    """``--out`` under a file (not a folder): one line, exit code 2, no traceback."""
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    proc = _run(script, "--out", str(blocker / out))
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr and "is a file, not a folder" in proc.stderr
    assert proc.stderr.strip().splitlines()[-1].startswith(f"{script}: error: --out")


@pytest.mark.parametrize(
    "script, argv, line",
    [
        ("g1_unknown_steps.py", ["--duration=-1"], "argument --duration: invalid duration [s]"),
        ("g1_walk_flat.py", ["--vx", "2"], "argument --vx: invalid vx: 2.0"),
        ("pcfs_landing.py", ["--h", "0.5"], "argument --h: invalid h [m]: 0.5 (must be <= 0.1"),
    ],
)
def test_examples_name_the_flag_of_a_bad_value(tmp_path, script, argv, line):
    """A refused value: the flag and the value on the last line, exit code 2, before any
    walk or landing is simulated."""
    out = tmp_path / ("plot.png" if script == "pcfs_landing.py" else "dir")
    proc = _run(script, *argv, "--out", str(out))
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.strip().splitlines()[-1].startswith(f"{script}: error: {line}")
