"""Every example runs headless and produces its output."""

from __future__ import annotations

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
    proc = _run("g1_walk_flat.py", "--duration", "3", "--out", str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    assert "fell                     False" in proc.stdout
    assert (tmp_path / "zmp_com.png").stat().st_size > 10_000
    assert (tmp_path / "walk.mp4").stat().st_size > 1_000


def test_g1_unknown_steps_example(tmp_path):
    """Issue 6's demo: up 4 cm and down 4 cm, unknown to the planner, with the PI landing.
    Its worst felt toe is 1.0 mm (measured; README): within the issue's 5 mm, where with the
    kinematic CoM it was 2.5 mm, with 1 cm toes a toe resting on an edge's corner put the
    lower level 6.7 mm low (6.8 mm), and before the slip fix a toe that slid down the
    step's riser put it 14 mm high (19.9 mm)."""
    proc = _run("g1_unknown_steps.py", "--no-video", "--out", str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    assert "crossed                      True" in proc.stdout
    line = next(x for x in proc.stdout.splitlines() if x.startswith("max_landing_height_error_m"))
    assert float(line.split()[1]) <= 0.005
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
